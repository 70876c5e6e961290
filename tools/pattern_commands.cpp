/// `pattern generate|check|bound|decode`: the pattern component on the command line.
#include <charconv>
#include <cstdio>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <string_view>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/pattern.hpp"

namespace onlinesurg::cli {
namespace {
namespace fs = std::filesystem;

/// One side of --size: decimal digits, 1..max_image_side (sscanf's %d wrapped 99999999999).
int parse_side(std::string_view text, const std::string& whole) {
  const int limit = input_limits().max_image_side;
  long long v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || v < 1 || v > limit) {
    throw InvalidArgument(detail::concat("--size must be N or WxH with sides in [1, ", limit,
                                         "] (max_image_side), e.g. 125 or 160x120, got '", whole,
                                         "'"));
  }
  return static_cast<int>(v);
}

// "125" or "160x120" -> width, height.
std::pair<int, int> parse_size(const std::string& text) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) {
    const int n = parse_side(text, text);
    return {n, n};
  }
  const std::string_view view(text);
  return {parse_side(view.substr(0, x), text), parse_side(view.substr(x + 1), text)};
}

/// `pattern generate`: the library's GeneratorOptions (width/height set from --size) and files.
struct GenerateArgs {
  /// The CLI verifies the achieved distance by default (--no-verify skips it); the library's
  /// GeneratorOptions::verify defaults to false, for callers that check the pattern themselves.
  pattern::GeneratorOptions options{.verify = true};
  std::string size = std::to_string(pattern::GeneratorOptions{}.width);
  std::string output;
};

const std::vector<std::pair<std::string, pattern::GeneratorMethod>> kGeneratorMethods = {
    {"search", pattern::GeneratorMethod::kSearch},
    {"pseudo-random-array", pattern::GeneratorMethod::kPseudoRandomArray}};
const std::vector<std::pair<std::string, pattern::IndexKind>> kIndexKinds = {
    {"multi-index-hash", pattern::IndexKind::kMultiIndexHash},
    {"brute-force", pattern::IndexKind::kBruteForce},
    {"trie", pattern::IndexKind::kTrie}};

void run_generate(const Context& context, const GenerateArgs& a) {
  const auto [width, height] = parse_size(a.size);
  check_argument(fs::path(a.output).extension() == ".png", "-o must name a .png file, got '",
                 a.output, "'");
  pattern::GeneratorOptions o = a.options;
  o.width = width;
  o.height = height;
  require_valid(o, {{"word_size", "--word"},
                    {"min_distance", "--min-distance"},
                    {"max_backtracks", "--max-backtracks"},
                    {"time_limit_s", "--time-limit"},
                    {"pattern size", "--size"}});
  const pattern::GeneratorResult r = pattern::generate_pattern(o, progress_bar(context));
  nlohmann::json result = {
      {"status", pattern::to_string(r.status)},
      {"message", r.message},
      {"width", width},
      {"height", height},
      {"word_size", o.word_size},
      {"min_distance", o.min_distance},
      {"seed", o.seed},
      {"index", std::string(pattern::to_string(o.index))},
      {"method", o.method == pattern::GeneratorMethod::kSearch ? "search" : "pseudo-random-array"},
      {"windows", r.windows},
      {"placed", r.placed},
      {"tries", r.tries},
      {"backtracks", r.backtracks},
      {"undone", r.undone},
      {"achieved_min_distance", r.achieved_min_distance},
      {"seconds", r.seconds}};
  if (o.method == pattern::GeneratorMethod::kPseudoRandomArray && r.sequence.degree > 0) {
    result["sequence"] = {{"degree", r.sequence.degree},
                          {"polynomial", r.sequence.polynomial},
                          {"torus", {r.sequence.rows, r.sequence.columns}},
                          {"code_min_weight", r.code_min_weight}};
  }
  if (r.ok()) {
    OutputSet set(fs::path(a.output).parent_path(), "", "");  // the PNG and its sidecar together
    pattern::write_pattern(set.stage(fs::path(a.output).filename()), r.pattern);
    set.commit(OutputGuard{});
    result["output"] = a.output;
    result["sidecar"] = pattern::sidecar_path(a.output).string();
  }
  emit(context, result, [&] {
    std::printf("%s\n", r.message.c_str());
    std::printf("windows %zu, tries %llu, dead ends %llu, steps undone %llu, %.3f s\n", r.windows,
                static_cast<unsigned long long>(r.tries),
                static_cast<unsigned long long>(r.backtracks),
                static_cast<unsigned long long>(r.undone), r.seconds);
    if (r.ok()) {
      if (r.achieved_min_distance >= 0)
        std::printf("achieved minimum distance %d\n", r.achieved_min_distance);
      std::printf("wrote %s and %s\n", a.output.c_str(),
                  pattern::sidecar_path(a.output).string().c_str());
    }
  });
  if (!r.ok()) throw std::runtime_error(r.message);
}

struct CheckArgs {
  std::string input;
  int word = 0;
};

void run_check(const Context& context, const CheckArgs& a) {
  const cv::Mat cells = pattern::read_pattern_cells(a.input);
  int n = a.word;
  if (n == 0) {
    std::error_code ec;
    check_argument(fs::exists(pattern::sidecar_path(a.input), ec), "--word is required when '",
                   a.input, "' has no JSON sidecar");
    n = pattern::read_pattern(a.input).info.word_size;
  }
  const pattern::CheckResult r =
      pattern::check_pattern(cells, {.word_size = n}, progress_bar(context));
  const nlohmann::json result = {
      {"input", a.input},
      {"word_size", n},
      {"windows", r.windows},
      {"pairs", r.pairs},
      {"unique", r.unique},
      {"duplicate_pairs", r.duplicate_pairs},
      {"min_distance", r.min_distance},
      {"closest_pair", {{r.closest_a.x, r.closest_a.y}, {r.closest_b.x, r.closest_b.y}}},
      {"seconds", r.seconds}};
  emit(context, result, [&] {
    std::printf("%s: %zu windows of %dx%d, %zu pairs compared\n", a.input.c_str(), r.windows, n, n,
                r.pairs);
    std::printf(
        "unique: %s (%zu duplicate pairs)\nmin_distance: %d (windows at (%d,%d) and (%d,%d))\n",
        r.unique ? "yes" : "no", r.duplicate_pairs, r.min_distance, r.closest_a.x, r.closest_a.y,
        r.closest_b.x, r.closest_b.y);
  });
}

struct BoundArgs {
  int word = 7;
  std::string size = "125";
};

void run_bound(const Context& context, const BoundArgs& a) {
  const auto [width, height] = parse_size(a.size);
  pattern::check_word_size(a.word, "--word");  // the real reason, before the size comparison
  const std::size_t required = pattern::window_count(width, height, a.word);
  const auto rows = pattern::bound_table(a.word, required);
  nlohmann::json table = nlohmann::json::array();
  for (const auto& r : rows) {
    table.push_back({{"d", r.min_distance},
                     {"t", r.radius},
                     {"ball", r.ball},
                     {"bound", r.bound},
                     {"feasible", r.feasible}});
  }
  emit(context,
       {{"word_size", a.word}, {"bits", a.word * a.word}, {"required", required}, {"rows", table}},
       [&] {
         std::printf(
             "Sphere-packing bound (3.45), corrected radius t = floor((d-1)/2), %dx%d words (N = "
             "%d)\n",
             a.word, a.word, a.word * a.word);
         std::printf("required for %dx%d: %zu windows (Fig. 3.14(b))\n", width, height, required);
         std::printf("%4s %4s %14s %14s  %s\n", "d", "t", "|S_t|", "bound |C|", "enough?");
         for (const auto& r : rows) {
           std::printf("%4d %4d %14.6g %14.6g  %s\n", r.min_distance, r.radius, r.ball, r.bound,
                       r.feasible ? "yes" : "no");
         }
       });
}

struct DecodeArgs {
  std::string image;
  std::string pattern_path;
  double alpha = 0.5;
  int radius = -1;
  int min_coherent = 1;
  double max_rotation = 0.0;
  std::string output;
};

void run_decode(const Context& context, const DecodeArgs& a) {
  check_argument(fs::path(a.output).extension() == ".png", "-o must name a .png file, got '",
                 a.output, "'");
  const fs::path csv = fs::path(a.output).replace_extension(".csv");
  OutputGuard guard;
  for (const fs::path& input :
       {fs::path(a.image), fs::path(a.pattern_path), pattern::sidecar_path(a.pattern_path)})
    guard.read(input);
  guard.check(a.output);
  guard.check(csv);
  const pattern::Pattern p = pattern::read_pattern(a.pattern_path);
  const cv::Mat image = io::read_image(a.image, io::ImageMode::kUnchanged);
  if (image.channels() != 1 && image.channels() != 3 && image.channels() != 4) {
    throw InputError(a.image, "expected a grey or colour image");
  }
  cv::Mat input = image;
  if (image.channels() == 4) cv::cvtColor(image, input, cv::COLOR_BGRA2BGR);
  if (input.depth() != CV_8U && input.depth() != CV_16U && input.depth() != CV_32F) {
    throw InputError(a.image, "expected an 8-bit, 16-bit or float image");
  }
  const pattern::DecodeResult r = pattern::decode(input, p,
                                                  {.alpha = a.alpha,
                                                   .correction_radius = a.radius,
                                                   .min_coherent_neighbors = a.min_coherent,
                                                   .max_rotation_deg = a.max_rotation});
  // Picture: red = cell x, green = cell y (scaled to the pattern size), black = not decoded.
  cv::Mat picture(r.cells.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < r.cells.rows; ++v) {
    for (int u = 0; u < r.cells.cols; ++u) {
      const cv::Vec2i c = r.cells.at<cv::Vec2i>(v, u);
      if (c[0] < 0) continue;
      picture.at<cv::Vec3b>(v, u) = {
          64, static_cast<std::uint8_t>(255.0 * c[1] / std::max(1, p.cells.rows - 1)),
          static_cast<std::uint8_t>(255.0 * c[0] / std::max(1, p.cells.cols - 1))};
    }
  }
  io::CsvTable table;
  table.header = {"u_px", "v_px", "cell_x", "cell_y", "distance", "confidence"};
  for (const auto& w : r.windows) {
    table.rows.push_back({w.image_px.x, w.image_px.y, static_cast<double>(w.cell.x),
                          static_cast<double>(w.cell.y), static_cast<double>(w.distance),
                          w.confidence});
  }
  // The picture and the CSV appear together, after both were written.
  OutputSet set(fs::path(a.output).parent_path(), "", "");
  io::write_image(set.stage(fs::path(a.output).filename()), picture);
  io::write_csv(set.stage(csv.filename()), table);
  set.commit(guard);
  const double cells = static_cast<double>(p.cells.total());
  const nlohmann::json result = {
      {"image", a.image},
      {"pattern", a.pattern_path},
      {"alpha", a.alpha},
      {"correction_radius", r.correction_radius},
      {"rotation_deg", r.rotation_deg},
      {"windows_total", r.windows_total},
      {"matched", r.windows_matched},
      {"decoded", r.windows_decoded},
      {"total", r.windows_total},
      {"percent_of_pattern_cells", 100.0 * static_cast<double>(r.windows_decoded) / cells},
      {"output", a.output},
      {"csv", csv.string()},
      {"seconds", r.seconds}};
  emit(context, result, [&] {
    std::printf(
        "decoded %zu of %zu windows (%zu matched within t = %d before the coherence check); %.2f%% "
        "of the %dx%d "
        "pattern cells (Table 3.3)\nwrote %s and %s\n",
        r.windows_decoded, r.windows_total, r.windows_matched, r.correction_radius,
        100.0 * static_cast<double>(r.windows_decoded) / cells, p.cells.cols, p.cells.rows,
        a.output.c_str(), csv.string().c_str());
  });
}

void add_generate_command(CLI::App& group, Context& context) {
  auto gen = std::make_shared<GenerateArgs>();
  pattern::GeneratorOptions& o = gen->options;
  CLI::App* generate = group.add_subcommand(
      "generate", "Generate a pattern: PNG (one pixel per cell) + JSON sidecar");
  generate->add_option("--size", gen->size, "Pattern size in cells: N or WxH");
  generate->add_option("--word", o.word_size, "Word size n (n x n windows), 1..16");
  generate->add_option("--min-distance", o.min_distance,
                       "Minimum Hamming distance d between all windows");
  generate->add_option("--seed", o.seed, "Random seed")->check(seed_value());
  add_enum_option(*generate, "--index", o.index, kIndexKinds,
                  "Codeword index: multi-index-hash, brute-force or trie");
  add_enum_option(*generate, "--method", o.method, kGeneratorMethods,
                  "search (Sec. 3.3.4, cell by cell with backtracking) or pseudo-random-array "
                  "(folded m-sequence, n <= 8, reaches larger d)");
  generate->add_option("--max-backtracks", o.max_backtracks, "Dead ends before giving up");
  generate->add_option("--time-limit", o.time_limit_s,
                       "Give up after this many seconds (0 = none)");
  generate->add_flag("!--no-verify", o.verify,
                     "Skip the brute-force check of the achieved distance (the CLI checks by "
                     "default; the library's GeneratorOptions::verify is off by default)");
  generate
      ->add_option("-o,--output", gen->output, "Output PNG; the sidecar goes next to it as .json")
      ->required();
  add_json_flag(*generate, context);
  generate->callback([&context, gen] { run_generate(context, *gen); });
}

}  // namespace

void add_pattern_commands(CLI::App& app, Context& context) {
  CLI::App* group =
      app.add_subcommand("pattern", "Globally unique Hamming projection patterns (Sec. 3.3.4)");
  group->require_subcommand(1);

  add_generate_command(*group, context);

  auto chk = std::make_shared<CheckArgs>();
  CLI::App* check =
      group->add_subcommand("check", "Brute-force check: uniqueness and exact minimum distance");
  check->add_option("input", chk->input, "Pattern PNG")->required();
  check->add_option("--word", chk->word, "Word size n (default: from the JSON sidecar)");
  add_json_flag(*check, context);
  check->callback([&context, chk] { run_check(context, *chk); });

  auto bnd = std::make_shared<BoundArgs>();
  CLI::App* bound =
      group->add_subcommand("bound", "Sphere-packing bound (3.45) over d (Fig. 3.14(b))");
  bound->add_option("--word", bnd->word, "Word size n");
  bound->add_option("--size", bnd->size, "Pattern size N or WxH for the required word count");
  add_json_flag(*bound, context);
  bound->callback([&context, bnd] { run_bound(context, *bnd); });

  auto dec = std::make_shared<DecodeArgs>();
  CLI::App* decode =
      group->add_subcommand("decode", "Decode a camera image: pattern cell per pixel (PNG + CSV)");
  decode->add_option("image", dec->image, "Camera image")->required();
  decode->add_option("--pattern", dec->pattern_path, "Pattern PNG with its JSON sidecar")
      ->required();
  decode->add_option("--alpha", dec->alpha, "Projector/camera resolution ratio (3.39)")
      ->check(in_range(pattern::kMinDecoderAlpha, 1.0));
  decode->add_option("--radius", dec->radius, "Correction radius (-1 = floor((d-1)/2))");
  decode
      ->add_option(
          "--max-rotation", dec->max_rotation,
          "Also try the image rotated by up to this many degrees (steps of 1.5), keep the best")
      ->check(in_range(0, 45));
  decode->add_option("--min-coherent", dec->min_coherent,
                     "Coherent neighbours a window needs (0..4)");
  decode
      ->add_option("-o,--output", dec->output,
                   "Output PNG (cell x in red, y in green); CSV next to it")
      ->required();
  add_json_flag(*decode, context);
  decode->callback([&context, dec] { run_decode(context, *dec); });
}

}  // namespace onlinesurg::cli

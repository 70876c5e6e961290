/// `stereo`: dense disparity of one rectified pair, or of every pair in a folder (the batch job).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/parallel.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/io/stereo_pairs.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/stereo.hpp"
#include "shard.hpp"

namespace onlinesurg::cli {
namespace {
namespace fs = std::filesystem;

/// `stereo`: the library's StereoOptions (cost, optimizer, smoothness model, BP iterations and
/// levels, labels, memory budget) and DecoderOptions (--pattern-alpha) bound to the options, so
/// --help shows their defaults; make_options adds the CLI's presets on top.
struct StereoArgs {
  std::string left, right, calib, gcps, gt, pairs, output, pattern;
  stereo::StereoOptions options;
  pattern::DecoderOptions decoder;
  int jobs = 0;
  double gt_scale = 0.0;
  double bad_threshold = stereo::DisparityMetrics{}.threshold;
  bool no_refine = false;
  std::string shard;  ///< --shard K/N (batch mode)
};

/// Names of the enums (the library's to_string), for CheckedTransformer.
template <typename Enum>
std::vector<std::pair<std::string, Enum>> enum_names(std::initializer_list<Enum> values) {
  std::vector<std::pair<std::string, Enum>> names;
  for (const Enum v : values) names.emplace_back(stereo::to_string(v), v);
  return names;
}

const std::vector<std::pair<std::string, stereo::SmoothnessModel>> kSmoothnessModels = {
    {"linear", stereo::SmoothnessModel::kTruncatedLinear},
    {"quadratic", stereo::SmoothnessModel::kTruncatedQuadratic}};

struct Pair {
  std::string name;
  fs::path left, right, gt;
  double gt_scale =
      0.0;  ///< from gt_scale.txt / NAME_gt_scale.txt in batch mode (0: use --gt-scale)
  fs::path gt_scale_file = {};  ///< the file gt_scale was read from (an input too)
};

/// Registers every file a pair is read from.
void read_pair_inputs(OutputGuard& guard, const Pair& p) {
  for (const fs::path& f : {p.left, p.right, p.gt, p.gt_scale_file}) guard.read(f);
}

/// Registers the inputs shared by all pairs: calibration, GCP CSV, pattern PNG and its sidecar.
OutputGuard shared_inputs(const StereoArgs& a) {
  OutputGuard guard;
  for (const std::string& f : {a.calib, a.gcps, a.pattern}) guard.read(f);
  if (!a.pattern.empty()) guard.read(pattern::sidecar_path(a.pattern));
  return guard;
}

/// The files run_pair writes for the stem `stem` (the GCP CSV only with --pattern).
std::vector<fs::path> pair_outputs(const fs::path& stem, bool pattern) {
  std::vector<fs::path> out{stem.string() + ".pfm", stem.string() + ".png"};
  if (pattern) out.emplace_back(stem.string() + "_gcps.csv");
  return out;
}

double read_scale_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return 0.0;
  const io::CsvTable t = io::read_csv(path, {.expected_columns = 1, .allow_header = false});
  if (t.rows.size() != 1 || !(t.rows[0][0] > 0))
    throw InputError(path.string(), "expected one positive number");
  return t.rows[0][0];
}

/// The bound options plus the CLI's presets: λ_s = 2 for the quadratic model, ×3 smoothness and a
/// cost truncation for the grey-level costs, --iterations also the expansion cycles, --no-refine.
stereo::StereoOptions make_options(const StereoArgs& a) {
  stereo::StereoOptions o = a.options;
  if (o.smoothness.model == stereo::SmoothnessModel::kTruncatedQuadratic) o.smoothness.lambda = 2;
  o.expansion.max_cycles = std::clamp(o.bp.iterations, 1, 100);
  if (o.cost.type != stereo::CostType::kCensus) {  // grey-level costs: larger units
    o.smoothness.lambda *= 3;
    o.smoothness.truncation *= 3;
    o.cost.truncation = o.cost.type == stereo::CostType::kAbsoluteDifference ? 60 : 0;
  }
  if (a.no_refine) {
    o.refinement.left_right_check = false;
    o.refinement.speckle_max_size = 0;
    o.refinement.fill_gaps = false;
  }
  require_valid(o, {{"num_disparities", "--max-disparity"},
                    {"iterations", "--iterations"},
                    {"levels", "--levels"},
                    {"max_cost_volume", "--max-cost-volume"},
                    {"threads", "--threads"}});
  require_valid(a.decoder, {{"alpha", "--pattern-alpha"}});  // the range of `pattern decode`
  return o;
}

/// GCPs of a CSV; a disparity outside the labels 0..D-1 is refused (a CSV of another rig or
/// scale), not clamped by the prior.
std::vector<stereo::GroundControlPoint> read_gcps(const std::string& path, int labels) {
  if (path.empty()) return {};
  const io::CsvTable t = io::read_csv(path);
  std::vector<stereo::GroundControlPoint> g;
  for (const auto& r : t.rows) {
    if (r.size() != 3 && r.size() != 4)
      throw InputError(path, "GCP lines need x,y,disparity[,confidence]");
    if (!(r[2] >= 0 && r[2] <= labels - 1)) {
      throw InputError(path, detail::concat("GCP ", g.size() + 1, " has disparity ", r[2],
                                            " outside the labels 0..", labels - 1,
                                            " (--max-disparity ", labels, ")"));
    }
    g.push_back({r[0], r[1], r[2], r.size() == 4 ? r[3] : 1.0});
  }
  return g;
}

/// The GCPs of --gcps lie in the left image and are finite, their confidence in (0, 1] (checked
/// here so the message names the CSV file; the library would refuse them without it).
void check_gcps_inside(const std::vector<stereo::GroundControlPoint>& gcps, cv::Size size,
                       const std::string& path) {
  for (std::size_t i = 0; i < gcps.size(); ++i) {
    const auto& g = gcps[i];
    if (!(g.x >= 0 && g.y >= 0 && g.x <= size.width - 1 && g.y <= size.height - 1)) {
      throw InputError(path,
                       detail::concat("GCP ", i + 1, " at (", g.x, ", ", g.y, ") is outside the ",
                                      size.width, "x", size.height, " px left image"));
    }
    if (!(g.confidence > 0 && g.confidence <= 1)) {
      throw InputError(path, detail::concat("GCP ", i + 1, " has confidence ", g.confidence,
                                            ", outside (0, 1]"));
    }
  }
}

std::optional<pattern::Pattern> read_projected_pattern(const StereoArgs& a) {
  if (a.pattern.empty()) return std::nullopt;
  return pattern::read_pattern(a.pattern);
}

/// The pair's ground truth in px (empty without one), read and checked before any work is done.
cv::Mat read_ground_truth(const Pair& p, const StereoArgs& a, cv::Size size) {
  if (p.gt.empty()) return {};
  const double scale = p.gt_scale > 0 ? p.gt_scale : a.gt_scale;
  check_argument(scale > 0,
                 "--gt-scale (or a gt_scale.txt beside the pair) is required with ground truth ",
                 p.gt.string(), " (e.g. 16 for tsukuba, 8 for venus)");
  check_argument(a.bad_threshold >= 0 && std::isfinite(a.bad_threshold),
                 "--bad-threshold must be >= 0 px, got ", a.bad_threshold);
  const cv::Mat image = io::read_image(p.gt, io::ImageMode::kGray);
  cv::Mat gt;
  try {
    gt = stereo::scaled_ground_truth(image, scale);
  } catch (const InvalidArgument& e) {  // e.g. a float image: the message names the file
    throw InputError(p.gt.string(), e.what());
  }
  if (gt.size() != size) {
    throw InputError(p.gt.string(), detail::concat("ground truth is ", gt.cols, "x", gt.rows,
                                                   " px, the left image '", p.left.string(), "' ",
                                                   size.width, "x", size.height, " px"));
  }
  return gt;
}

/// Runs one pair and writes <stem>.pfm, <stem>.png (and returns the JSON summary).
nlohmann::json run_pair(const Pair& p, const StereoArgs& a, const stereo::StereoOptions& o,
                        const std::vector<stereo::GroundControlPoint>& gcps,
                        const pattern::Pattern* projected, const fs::path& stem,
                        const fs::path& shown_stem, const ProgressCallback& progress) {
  stereo::StereoInput in{io::read_image(p.left, io::ImageMode::kColor),
                         io::read_image(p.right, io::ImageMode::kColor), gcps};
  for (const auto& [image, path] : {std::pair{&in.left, &p.left}, std::pair{&in.right, &p.right}})
    if (image->depth() != CV_8U) throw InputError(path->string(), "stereo images must be 8 bit");
  if (in.left.size() != in.right.size()) {
    throw InputError(
        p.right.string(),
        detail::concat("is ", in.right.cols, "x", in.right.rows, " px, the left image '",
                       p.left.string(), "' ", in.left.cols, "x", in.left.rows,
                       " px: a stereo pair needs two images of one size"));
  }
  check_gcps_inside(in.gcps, in.left.size(), a.gcps);
  stereo::check_cost_volume_budget(in.left.cols, in.left.rows, o);  // before any large buffer
  if (!a.calib.empty()) in = stereo::undistort_pair(camera::read_stereo_rig(a.calib), in);
  const cv::Mat gt = read_ground_truth(p, a, in.left.size());
  // GCPs from the projected pattern, decoded in both (rectified) images.
  nlohmann::json pattern_json;
  if (projected != nullptr) {
    stereo::PatternGcpOptions go;
    go.decoder.alpha = a.decoder.alpha;
    go.max_disparity = o.cost.num_disparities - 1.0;
    const stereo::PatternGcpResult g = stereo::gcps_from_pattern(in.left, in.right, *projected, go);
    in.gcps.insert(in.gcps.end(), g.gcps.begin(), g.gcps.end());
    io::CsvTable table;
    table.header = {"x", "y", "disparity", "confidence"};
    for (const auto& q : g.gcps) table.rows.push_back({q.x, q.y, q.disparity, q.confidence});
    io::write_csv(stem.string() + "_gcps.csv", table);
    const fs::path csv = shown_stem.string() + "_gcps.csv";
    pattern_json = {{"gcps", g.gcps.size()},
                    {"left_windows", g.left_windows},
                    {"right_windows", g.right_windows},
                    {"common_cells", g.common_cells},
                    {"rejected_rows", g.rejected_rows},
                    {"rejected_range", g.rejected_range},
                    {"seconds", g.seconds},
                    {"csv", csv.string()}};
  }
  const stereo::StereoResult r = stereo::compute_disparity(in, o, progress);
  const fs::path pfm = shown_stem.string() + ".pfm", png = shown_stem.string() + ".png";
  nlohmann::json j = {{"name", p.name},
                      {"left", p.left.string()},
                      {"right", p.right.string()},
                      {"width", in.left.cols},
                      {"height", in.left.rows},
                      {"cost", stereo::to_string(o.cost.type)},
                      {"optimizer", stereo::to_string(o.optimizer)},
                      {"labels", o.cost.num_disparities},
                      {"energy", r.energy},
                      {"iteration_energies", r.left.iteration_energies},
                      {"invalid_pixels", r.invalid_pixels},
                      {"gcps", in.gcps.size()},
                      {"gcp_clusters", r.gcp_clusters},
                      {"seconds", r.seconds},
                      {"pfm", pfm.string()},
                      {"png", png.string()}};
  if (projected != nullptr) j["pattern_gcps"] = pattern_json;
  if (!gt.empty()) {
    check_argument(gt.size() == r.disparity.size(), "ground truth ", p.gt.string(), " is ", gt.cols,
                   "x", gt.rows, ", the disparity ", r.disparity.cols, "x", r.disparity.rows);
    j["gt_scale"] = p.gt_scale > 0 ? p.gt_scale : a.gt_scale;
    const stereo::DisparityMetrics m = stereo::evaluate_disparity(r.disparity, gt, a.bad_threshold);
    j["metrics"] = {{"rms_px", m.rms},
                    {"bad_percent", m.bad_percent},
                    {"bad_half_px_percent", m.bad_half_px_percent},
                    {"invalid_percent", m.invalid_percent},
                    {"evaluated", m.evaluated},
                    {"threshold_px", m.threshold}};
  }
  // Written last, when every input and option passed (issue 14: nothing left after a refusal).
  io::write_pfm(stem.string() + ".pfm", r.disparity);
  io::write_image(
      stem.string() + ".png",
      io::colorize_with_legend(r.disparity, "disparity [px]", 0.0, o.cost.num_disparities - 1.0));
  return j;
}

/// The pairs of a folder (io::discover_stereo_pairs), with the ground truth scale read where a
/// gt_scale.txt is (its value per px of disparity; 0: use --gt-scale).
std::vector<Pair> discover_pairs(const fs::path& dir) {
  std::vector<Pair> pairs;
  for (const io::StereoPairFiles& f : io::discover_stereo_pairs(dir))
    pairs.push_back({f.name, f.left, f.right, f.gt, read_scale_file(f.gt_scale), f.gt_scale});
  return pairs;
}

fs::path output_stem(const std::string& output) {
  fs::path p(output);
  if (p.extension() == ".pfm" || p.extension() == ".png") p.replace_extension();
  return p;
}

void run_single(const Context& context, const StereoArgs& a) {
  check_argument(!a.left.empty() && !a.right.empty(),
                 "LEFT and RIGHT images are required (or --pairs DIR)");
  check_argument(!a.output.empty(), "-o OUT is required (writes OUT.pfm and OUT.png)");
  check_argument(a.gt.empty() || a.gt_scale > 0,
                 "--gt needs --gt-scale (e.g. 16 for tsukuba, 8 for venus)");
  const fs::path stem = output_stem(a.output);
  const Pair p{fs::path(a.left).stem().string(), a.left, a.right, a.gt};
  OutputGuard guard = shared_inputs(a);
  read_pair_inputs(guard, p);
  for (const fs::path& out : pair_outputs(stem, true)) guard.check(out);
  const stereo::StereoOptions o = make_options(a);
  const std::optional<pattern::Pattern> projected = read_projected_pattern(a);
  // OUT.pfm, OUT.png (and OUT_gcps.csv) appear together, only after the whole pair succeeded.
  OutputSet set(stem.parent_path(), "", "");
  const nlohmann::json j = run_pair(p, a, o, read_gcps(a.gcps, o.cost.num_disparities),
                                    projected ? &*projected : nullptr, set.stage(stem.filename()),
                                    stem, progress_bar(context));
  set.commit(guard);
  emit(context, j, [&] {
    std::printf("disparity %dx%d, %d labels, %s + %s: energy %.0f, %d invalid px, %.3f s\n",
                j["width"].get<int>(), j["height"].get<int>(), o.cost.num_disparities,
                j["cost"].get<std::string>().c_str(), j["optimizer"].get<std::string>().c_str(),
                j["energy"].get<double>(), j["invalid_pixels"].get<int>(),
                j["seconds"].get<double>());
    if (j.contains("metrics")) {
      std::printf(
          "bad > %.2g px: %.2f %%   bad > 0.5 px: %.2f %%   RMS: %.3f px   (%d px with "
          "ground truth)\n",
          a.bad_threshold, j["metrics"]["bad_percent"].get<double>(),
          j["metrics"]["bad_half_px_percent"].get<double>(), j["metrics"]["rms_px"].get<double>(),
          j["metrics"]["evaluated"].get<int>());
    }
    std::printf("wrote %s and %s\n", j["pfm"].get<std::string>().c_str(),
                j["png"].get<std::string>().c_str());
  });
}

/// The human form of a batch: a Markdown table of the pairs.
void print_batch_summary(const nlohmann::json& table, int failed, const fs::path& outdir) {
  std::printf(
      "| pair | size | energy | invalid px | bad%% | RMS px | s "
      "|\n|---|---|---|---|---|---|---|\n");
  for (const auto& r : table) {
    if (r.contains("error")) {
      std::printf("| %s | failed: %s |||||\n", r["name"].get<std::string>().c_str(),
                  r["error"].get<std::string>().c_str());
      continue;
    }
    const bool m = r.contains("metrics");
    std::printf("| %s | %dx%d | %.0f | %d | %s | %s | %.2f |\n",
                r["name"].get<std::string>().c_str(), r["width"].get<int>(), r["height"].get<int>(),
                r["energy"].get<double>(), r["invalid_pixels"].get<int>(),
                m ? std::to_string(r["metrics"]["bad_percent"].get<double>()).c_str() : "-",
                m ? std::to_string(r["metrics"]["rms_px"].get<double>()).c_str() : "-",
                r["seconds"].get<double>());
  }
  std::printf("%zu pair(s), %d failed; per-pair JSON and summary.json in %s\n", table.size(),
              failed, outdir.string().c_str());
}

/// The options that shape a batch's results, recorded in every shard (merge compares them).
nlohmann::json batch_settings(const StereoArgs& a, const stereo::StereoOptions& o) {
  return {
      {"cost", stereo::to_string(o.cost.type)},
      {"optimizer", stereo::to_string(o.optimizer)},
      {"smoothness",
       o.smoothness.model == stereo::SmoothnessModel::kTruncatedLinear ? "linear" : "quadratic"},
      {"labels", o.cost.num_disparities},
      {"iterations", o.bp.iterations},
      {"levels", o.bp.levels},
      {"max_cost_volume", o.max_cost_volume},
      {"refine", !a.no_refine},
      {"calib", a.calib},
      {"pattern", a.pattern},
      {"pattern_alpha", a.decoder.alpha},
      {"gt_scale", a.gt_scale},
      {"bad_threshold_px", a.bad_threshold}};
}

/// Runs `pairs` in parallel into `set` (files of pair p as OUTDIR/p.*); one result a pair, an
/// {name, error} entry for a failed one.
nlohmann::json run_pairs(const Context& context, const StereoArgs& a,
                         const std::vector<Pair>& pairs, const stereo::StereoOptions& o,
                         const pattern::Pattern* projected, const OutputSet& set,
                         const fs::path& outdir) {
  std::vector<nlohmann::json> results(pairs.size());
  std::vector<std::string> errors(pairs.size());
  size_t done = 0;
  std::mutex mutex;
  const ProgressCallback progress = progress_bar(context);
  report_progress(progress, 0, pairs.size(), "stereo pairs");
  // Each pair writes only its own slot and its own staged files. With several pairs at once the
  // cores are taken by the pairs: --threads 0 ("all") then means one thread per pair.
  const int jobs = std::min<int>(resolve_thread_count(a.jobs), static_cast<int>(pairs.size()));
  stereo::StereoOptions per_pair = o;
  if (jobs > 1 && per_pair.threads == 0) per_pair.threads = 1;
  parallel_for(0, pairs.size(), jobs, [&](size_t i) {
    try {
      results[i] = run_pair(pairs[i], a, per_pair, {}, projected, set.stage(pairs[i].name),
                            outdir / pairs[i].name, {});
      io::write_json(set.stage(pairs[i].name + ".json"), results[i]);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
    const std::lock_guard lock(mutex);
    report_progress(progress, ++done, pairs.size(), "stereo pairs");
  });
  nlohmann::json table = nlohmann::json::array();
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!errors[i].empty())
      table.push_back({{"name", pairs[i].name}, {"error", errors[i]}});
    else
      table.push_back(std::move(results[i]));
  }
  return table;
}

void run_batch(const Context& context, const StereoArgs& a) {
  check_argument(!a.output.empty(), "-o OUTDIR is required with --pairs");
  check_argument(a.left.empty() && a.right.empty(),
                 "give either LEFT RIGHT or --pairs DIR, not both");
  check_argument(a.gcps.empty(), "--gcps applies to a single pair only");
  const ShardSpec shard = a.shard.empty() ? ShardSpec{} : parse_shard(a.shard);
  const std::vector<Pair> all = discover_pairs(a.pairs);
  check_argument(fs::weakly_canonical(a.output) != fs::weakly_canonical(a.pairs),
                 "-o must differ from --pairs");
  std::vector<Pair> pairs;
  std::vector<std::string> names;
  for (const Pair& p : all) names.push_back(p.name);
  for (const std::size_t i : shard_positions(all.size(), shard)) pairs.push_back(all[i]);
  // A shard writes into its own folder OUT/shard-K-of-N (shard.hpp).
  const fs::path outdir =
      shard.active() ? fs::path(a.output) / shard.folder_name() : fs::path(a.output);
  // Every output of every pair is checked against every input of every pair before any work.
  OutputGuard guard = shared_inputs(a);
  for (const Pair& p : all) read_pair_inputs(guard, p);
  guard.check(outdir / "summary.json");
  for (const Pair& p : pairs) {
    for (const fs::path& out : pair_outputs(outdir / p.name, !a.pattern.empty())) guard.check(out);
    guard.check(outdir / (p.name + ".json"));
  }
  const stereo::StereoOptions o = make_options(a);
  const std::optional<pattern::Pattern> projected = read_projected_pattern(a);
  // The folder's result is one set: summary.json last, files of pairs gone since a rerun removed.
  OutputSet set(outdir, "stereo", "summary.json");
  nlohmann::json summary = stereo_batch_summary(
      run_pairs(context, a, pairs, o, projected ? &*projected : nullptr, set, outdir));
  if (shard.active()) summary["shard"] = shard_json(shard, "stereo", names, batch_settings(a, o));
  io::write_json(set.stage("summary.json"), summary);
  set.commit(guard);
  const int failed = summary["failed"].get<int>();
  emit(context, summary, [&] {
    print_batch_summary(summary["results"], failed, outdir);
    print_pooled(summary);
    if (shard.active())
      std::printf(
          "shard %zu of %zu (0-based): %zu of %zu pair(s); `onlinesurg merge %s` combines "
          "the shards\n",
          shard.index, shard.count, pairs.size(), all.size(), a.output.c_str());
  });
  if (failed > 0)
    throw std::runtime_error(detail::concat(failed, " of ", pairs.size(), " pair(s) failed"));
}

}  // namespace

nlohmann::json stereo_batch_summary(nlohmann::json results) {
  int failed = 0;
  std::vector<stereo::DisparityMetrics> metrics;
  for (const nlohmann::json& r : results) {
    const auto name = io::json_get<std::string>(r, "name", "stereo results");
    if (r.contains("error")) {
      ++failed;
      continue;
    }
    if (!r.contains("metrics")) continue;
    const nlohmann::json& m = r.at("metrics");
    const std::string source = "the metrics of pair '" + name + "'";
    const bool no_rms = m.contains("rms_px") && m.at("rms_px").is_null();  // NaN: no valid px
    metrics.push_back({.rms = no_rms ? std::nan("") : io::json_get<double>(m, "rms_px", source),
                       .bad_percent = io::json_get<double>(m, "bad_percent", source),
                       .invalid_percent = io::json_get<double>(m, "invalid_percent", source),
                       .evaluated = io::json_get<int>(m, "evaluated", source),
                       .threshold = io::json_get<double>(m, "threshold_px", source),
                       // absent in results written before it was reported: not pooled then
                       .bad_half_px_percent = io::json_get_or<double>(m, "bad_half_px_percent",
                                                                      std::nan(""), source)});
  }
  nlohmann::json summary = {{"pairs", results.size()}, {"failed", failed}};
  summary["results"] = std::move(results);
  if (!metrics.empty()) {
    // Over all pixels with ground truth (each pixel once), not an average of the pairs' rates.
    const stereo::PooledDisparityMetrics p = stereo::pool_metrics(metrics);
    summary["metrics"] = {{"pairs", p.images},
                          {"evaluated", p.evaluated},
                          {"rms_px", p.rms},
                          {"bad_percent", p.bad_percent},
                          {"invalid_percent", p.invalid_percent},
                          {"threshold_px", p.threshold}};
    if (!std::isnan(p.bad_half_px_percent))
      summary["metrics"]["bad_half_px_percent"] = p.bad_half_px_percent;
  }
  return summary;
}

void add_stereo_commands(CLI::App& app, Context& context) {
  auto args = std::make_shared<StereoArgs>();
  CLI::App* cmd = app.add_subcommand(
      "stereo",
      "Dense disparity (census/AD/SAD + GCP prior, BP or graph cuts, refinement) of a rectified "
      "pair, or of every "
      "pair in a folder with --pairs (sub-folders with left.*, right.*, optional gt.*; or files "
      "NAME_left.*, "
      "NAME_right.*, optional NAME_gt.*; a gt_scale.txt / NAME_gt_scale.txt gives the GT scale per "
      "pair). Writes OUT.pfm (float px, NaN invalid) and OUT.png (colour map + legend).");
  cmd->add_option("left", args->left, "Left (reference) image, 8 bit grey or colour");
  cmd->add_option("right", args->right, "Right image, same size");
  cmd->add_option("--pairs", args->pairs,
                  "Folder of pairs (batch mode); -o is then the output folder");
  cmd->add_option("-o,--output", args->output,
                  "Output stem OUT (OUT.pfm, OUT.png), or folder with --pairs")
      ->required();
  cmd->add_option("--calib", args->calib, "Stereo calibration YAML: undistort both images first");
  cmd->add_option("--gcps", args->gcps,
                  "CSV of ground-control points x,y,disparity[,confidence] (left pixels)");
  cmd->add_option("--pattern", args->pattern,
                  "Projected pattern PNG (+ JSON sidecar): decode it in both images and use the "
                  "matches as GCPs; writes OUT_gcps.csv");
  stereo::StereoOptions& o = args->options;
  cmd->add_option("--pattern-alpha", args->decoder.alpha,
                  "Pattern cells per image pixel (alpha, 1/k: 0.5 = 2 px per cell)");
  using stereo::CostType, stereo::OptimizerType;
  add_enum_option(*cmd, "--cost", o.cost.type,
                  enum_names({CostType::kCensus, CostType::kAbsoluteDifference,
                              CostType::kSumAbsoluteDifferences}),
                  "census | ad | sad");
  add_enum_option(*cmd, "--optimizer", o.optimizer,
                  enum_names({OptimizerType::kBeliefPropagation, OptimizerType::kAlphaExpansion,
                              OptimizerType::kWinnerTakesAll}),
                  "bp | gc (alpha-expansion) | wta");
  add_enum_option(*cmd, "--smoothness", o.smoothness.model, kSmoothnessModels,
                  "linear | quadratic (truncated)");
  add_enum_option(*cmd, "--subpixel", o.refinement.subpixel.fit,
                  enum_names({stereo::SubpixelFit::kNone, stereo::SubpixelFit::kParabola,
                              stereo::SubpixelFit::kEquiangular}),
                  "Sub-pixel fit of the unary costs: none | parabola | equiangular");
  add_enum_option(*cmd, "--pruning", o.pruning.mode,
                  enum_names({stereo::LabelPruningMode::kAuto, stereo::LabelPruningMode::kOff,
                              stereo::LabelPruningMode::kOn}),
                  "Coarse-to-fine label-pruned BP: auto (from 96 labels) | off | on");
  // Ranges: StereoOptions::is_valid (make_options), the reason naming the option.
  cmd->add_option("--iterations", o.bp.iterations, "BP iterations per level / expansion cycles");
  cmd->add_option("--levels", o.bp.levels, "BP pyramid levels");
  cmd->add_option("--max-disparity", o.cost.num_disparities, "Number of disparity labels 0..D-1");
  // An unsigned field: "-1" would wrap to 2^64 - 1 without the check.
  cmd->add_option("--max-cost-volume", o.max_cost_volume,
                  "Memory budget: width x height x labels of one cost volume (~24 bytes each)")
      ->check(in_range(1, 1e15));
  cmd->add_option("--gt", args->gt, "Ground-truth disparity image (integer, 0 = unknown)");
  cmd->add_option("--gt-scale", args->gt_scale,
                  "Ground-truth value per px of disparity (tsukuba 16, venus 8)")
      ->check(positive(1e6));
  cmd->add_option("--bad-threshold", args->bad_threshold, "δ_b of the bad-pixel rate, px")
      ->check(in_range(0, 1e6));
  cmd->add_option("--threads", o.threads,
                  "Threads of one pair's cost volume and BP row bands (0 = all cores, or 1 per "
                  "pair when --pairs runs several at once; results identical for any count)")
      ->check(in_range(0, 1024));
  cmd->add_option("--jobs", args->jobs, "Pairs processed in parallel (default: all cores)")
      ->check(in_range(0, 1024));
  cmd->add_flag("--no-refine", args->no_refine, "Skip LR check, speckle removal and gap filling");
  add_shard_option(*cmd, args->shard);
  add_json_flag(*cmd, context);
  cmd->callback([args, &context] {
    check_argument(args->shard.empty() || !args->pairs.empty(),
                   "--shard splits a batch: it needs --pairs DIR");
    if (!args->pairs.empty())
      run_batch(context, *args);
    else
      run_single(context, *args);
  });
}

}  // namespace onlinesurg::cli

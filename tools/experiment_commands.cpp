/// `experiment`: the dissertation's evaluations reproduced on the command line.
///   experiment decoding — Table 3.3 (Sec. 3.3.7): pattern decoding on the simulated planar scene.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/sim/decoding_experiment.hpp"
#include "onlinesurg/sim/output.hpp"
#include "plot.hpp"

namespace onlinesurg::cli {
namespace {

struct DecodingArgs {
  double distance = 10.0;
  std::uint64_t pattern_seed = 1;
  std::uint64_t seed = 1;
  int samples = 4;
  int threads = 0;
  bool single_phase = false;
  std::vector<int> distances;  // empty = 1, 4, 8 (Table 3.3)
  std::string output;
};

std::string condition_label(const sim::DecodingCondition& c) {
  char text[96];
  std::snprintf(text, sizeof(text), "d=%d  noise %.2f  level %d  rot %.1f", c.min_distance,
                c.noise_sigma, c.brightness_level, c.projector_rotation_deg);
  return text;
}

std::string condition_stem(const sim::DecodingCondition& c) {
  char text[96];
  std::snprintf(text, sizeof(text), "d%d_noise%.2f_level%d_rot%.1f", c.min_distance, c.noise_sigma,
                c.brightness_level, c.projector_rotation_deg);
  return text;
}

/// Horizontal bars per condition: the dissertation's percentage (grey) above ours (blue).
cv::Mat render_chart(const sim::DecodingExperimentResult& r) {
  plot::BarChart chart{.title = "Decoded pattern cells, % of the pattern (Table 3.3)",
                       .series_names = {"dissertation", "onlinesurg (correct decodings only)"},
                       .series_colours = {{160, 160, 160}, {30, 110, 200}},
                       .unit = "%"};
  for (const auto& row : r.rows) {
    chart.row_labels.push_back(condition_label(row.condition));
    chart.values.push_back(
        {row.reference ? row.reference->percent : NAN, row.score.percent_correct()});
  }
  return plot::bar_chart(chart);
}

/// Decoded cells as pattern coordinates (CV_32FC2, NaN where none) for sim::cell_map_picture.
cv::Mat decoded_coords(const cv::Mat& cells) {
  cv::Mat out(cells.size(), CV_32FC2);
  for (int v = 0; v < cells.rows; ++v) {
    for (int u = 0; u < cells.cols; ++u) {
      const cv::Vec2i c = cells.at<cv::Vec2i>(v, u);
      out.at<cv::Vec2f>(v, u) = c[0] < 0
                                    ? cv::Vec2f(NAN, NAN)
                                    : cv::Vec2f(static_cast<float>(c[0]), static_cast<float>(c[1]));
    }
  }
  return out;
}

void run_decoding(const Context& context, const DecodingArgs& a) {
  namespace fs = std::filesystem;
  sim::DecodingExperimentOptions options;
  options.distance_mm = a.distance;
  options.pattern_seed = a.pattern_seed;
  options.seed = a.seed;
  options.samples_per_pixel = a.samples;
  options.threads = a.threads;
  options.keep_images = !a.output.empty();
  options.all_phases = !a.single_phase;
  if (!a.distances.empty()) {
    std::vector<sim::DecodingCondition> kept;
    for (const auto& c : options.conditions) {
      if (std::find(a.distances.begin(), a.distances.end(), c.min_distance) != a.distances.end())
        kept.push_back(c);
    }
    for (int d : a.distances) {
      check_argument(
          std::any_of(kept.begin(), kept.end(), [d](const auto& c) { return c.min_distance == d; }),
          "--hamming ", d, " is not a distance of Table 3.3 (1, 4, 8)");
    }
    options.conditions = kept;
  }
  std::string why;
  check_argument(options.is_valid(&why), why);

  const auto progress = progress_bar(context);
  const sim::DecodingExperimentResult r = sim::run_decoding_experiment(options, progress);

  nlohmann::json rows = nlohmann::json::array();
  io::CsvTable table;
  table.header = {"min_distance",  "noise_sigma",       "brightness_level",  "rotation_deg",
                  "cells_correct", "percent_correct",   "cells_wrong",       "windows_decoded",
                  "agreement",     "reference_decoded", "reference_percent", "visible_cells"};
  std::size_t at_or_above = 0;
  std::size_t with_reference = 0;
  for (const auto& row : r.rows) {
    const auto& c = row.condition;
    const auto& s = row.score;
    nlohmann::json j = {{"min_distance", c.min_distance},
                        {"noise_sigma", c.noise_sigma},
                        {"brightness_level", c.brightness_level},
                        {"projector_rotation_deg", c.projector_rotation_deg},
                        {"cells_correct", s.cells_correct},
                        {"percent_correct", s.percent_correct()},
                        {"cells_wrong", s.cells_wrong},
                        {"windows_decoded", s.windows_decoded},
                        {"windows_correct", s.windows_correct},
                        {"agreement", s.agreement()},
                        {"visible_cells", s.visible_cells},
                        {"correction_radius", row.correction_radius},
                        {"signal_step", row.signal_step},
                        {"render_seconds", row.render_seconds},
                        {"decode_seconds", row.decode_seconds}};
    if (row.reference) {
      ++with_reference;
      if (s.cells_correct >= row.reference->decoded) ++at_or_above;
      j["reference"] = {{"decoded", row.reference->decoded}, {"percent", row.reference->percent}};
    }
    rows.push_back(j);
    const auto count = [](std::size_t n) { return static_cast<double>(n); };
    table.rows.push_back({static_cast<double>(c.min_distance), c.noise_sigma,
                          static_cast<double>(c.brightness_level), c.projector_rotation_deg,
                          count(s.cells_correct), s.percent_correct(), count(s.cells_wrong),
                          count(s.windows_decoded), s.agreement(),
                          row.reference ? count(row.reference->decoded) : NAN,
                          row.reference ? row.reference->percent : NAN, count(s.visible_cells)});
  }
  nlohmann::json listed = nlohmann::json::array();
  if (!a.output.empty()) {
    const fs::path out(a.output);
    OutputSet set(out, "experiment-decoding", "decoding_table.csv");  // one set, table last
    io::write_csv(set.stage("decoding_table.csv"), table);
    io::write_image(set.stage("decoding_chart.png"), render_chart(r));
    listed.push_back((out / "decoding_table.csv").string());
    listed.push_back((out / "decoding_chart.png").string());
    for (const auto& row : r.rows) {
      const std::string stem = condition_stem(row.condition);
      const int cols = options.pattern_size;
      io::write_image(set.stage(stem + "_left.png"), row.image);
      io::write_image(set.stage(stem + "_decoded.png"),
                      sim::cell_map_picture(decoded_coords(row.decoded_cells), cols, cols));
      io::write_image(set.stage(stem + "_truth.png"),
                      sim::cell_map_picture(row.truth_coords, cols, cols));
      for (const char* suffix : {"_left.png", "_decoded.png", "_truth.png"})
        listed.push_back((out / (stem + suffix)).string());
    }
    set.commit(OutputGuard{});  // the experiment reads no file
  }
  const nlohmann::json result = {{"experiment", "decoding"},
                                 {"table", "3.3"},
                                 {"distance_mm", a.distance},
                                 {"pattern_size", options.pattern_size},
                                 {"word_size", options.word_size},
                                 {"pattern_seed", a.pattern_seed},
                                 {"all_phases", options.all_phases},
                                 {"rows", rows},
                                 {"rows_at_or_above_reference", at_or_above},
                                 {"rows_with_reference", with_reference},
                                 {"seconds", r.seconds},
                                 {"outputs", listed}};
  emit(context, result, [&] {
    std::printf("Table 3.3: decoding on the simulated plane at %g mm, %dx%d pattern, %dx%d words\n",
                a.distance, options.pattern_size, options.pattern_size, options.word_size,
                options.word_size);
    std::printf("%-4s %-6s %-6s %-5s | %8s %7s | %8s %7s | %6s %9s\n", "d_H", "noise", "level",
                "rot", "thesis", "%", "ours", "%", "wrong", "agreement");
    for (const auto& row : r.rows) {
      const auto& c = row.condition;
      const auto& s = row.score;
      if (row.reference) {
        std::printf("%-4d %-6.2f %-6d %-5.1f | %8zu %7.2f | %8zu %7.2f | %6zu %8.2f%%\n",
                    c.min_distance, c.noise_sigma, c.brightness_level, c.projector_rotation_deg,
                    row.reference->decoded, row.reference->percent, s.cells_correct,
                    s.percent_correct(), s.cells_wrong, 100.0 * s.agreement());
      } else {
        std::printf("%-4d %-6.2f %-6d %-5.1f | %8s %7s | %8zu %7.2f | %6zu %8.2f%%\n",
                    c.min_distance, c.noise_sigma, c.brightness_level, c.projector_rotation_deg,
                    "-", "-", s.cells_correct, s.percent_correct(), s.cells_wrong,
                    100.0 * s.agreement());
      }
    }
    std::printf("%zu of %zu rows at or above the dissertation's count (%.1f s)\n", at_or_above,
                with_reference, r.seconds);
    if (!listed.empty()) std::printf("Wrote %zu files to %s\n", listed.size(), a.output.c_str());
  });
}

}  // namespace

void add_experiment_commands(CLI::App& app, Context& context) {
  CLI::App* group = app.add_subcommand("experiment", "Reproduce the dissertation's evaluations");
  group->require_subcommand(1);

  auto a = std::make_shared<DecodingArgs>();
  CLI::App* decoding = group->add_subcommand(
      "decoding",
      "Table 3.3: decode the pattern on the simulated plane (Hamming distance, noise, brightness, "
      "projector rotation) and compare with the dissertation");
  decoding->add_option("--distance", a->distance, "Distance of the plane, mm")
      ->check(positive(1e5));
  decoding->add_option("--hamming", a->distances, "Only these Hamming distances (1, 4, 8)")
      ->check(in_range(1, 256))
      ->default_str("");  // empty: all three
  decoding->add_option("--pattern-seed", a->pattern_seed, "Seed of the pattern generator")
      ->check(seed_value());
  decoding->add_option("--seed", a->seed, "Seed of jitter and sensor noise")->check(seed_value());
  decoding->add_option("--samples", a->samples, "Rays per pixel (a square number)")
      ->check(in_range(1, 4096));
  decoding->add_option("--threads", a->threads, "Render threads (0 = all cores)")
      ->check(in_range(0, 1024));
  decoding->add_option("-o,--output", a->output,
                       "Folder for the table (CSV), a chart and the images of every condition");
  decoding->add_flag("--single-phase", a->single_phase,
                     "Decode at one sampling phase only (the plain decoder) instead of all phases");
  add_json_flag(*decoding, context);
  decoding->callback([&context, a] { run_decoding(context, *a); });

  add_stereo_experiments(*group, context);
}

}  // namespace onlinesurg::cli

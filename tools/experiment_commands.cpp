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

/// `experiment decoding`: the library's DecodingExperimentOptions, the --hamming selection of
/// its conditions and the output folder.
struct DecodingArgs {
  sim::DecodingExperimentOptions options;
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

/// Keeps the conditions of Table 3.3 with the Hamming distances of --hamming (all when empty).
std::vector<sim::DecodingCondition> select_distances(
    const std::vector<sim::DecodingCondition>& conditions, const std::vector<int>& distances) {
  if (distances.empty()) return conditions;
  std::vector<sim::DecodingCondition> kept;
  for (const auto& c : conditions) {
    if (std::find(distances.begin(), distances.end(), c.min_distance) != distances.end())
      kept.push_back(c);
  }
  for (int d : distances) {
    check_argument(
        std::any_of(kept.begin(), kept.end(), [d](const auto& c) { return c.min_distance == d; }),
        "--hamming ", d, " is not a distance of Table 3.3 (1, 4, 8)");
  }
  return kept;
}

/// Writes the table, the chart and every condition's images into `out` as one set; returns them.
nlohmann::json write_decoding_outputs(const std::filesystem::path& out,
                                      const sim::DecodingExperimentOptions& options,
                                      const sim::DecodingExperimentResult& r) {
  nlohmann::json listed = nlohmann::json::array();
  OutputSet set(out, "experiment-decoding", "decoding_table.csv");  // one set, table last
  io::write_csv(set.stage("decoding_table.csv"), sim::decoding_table(r));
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
  return listed;
}

void print_decoding(const DecodingArgs& a, const sim::DecodingExperimentOptions& options,
                    const sim::DecodingExperimentResult& r, std::size_t files) {
  std::printf("Table 3.3: decoding on the simulated plane at %g mm, %dx%d pattern, %dx%d words\n",
              options.distance_mm, options.pattern_size, options.pattern_size, options.word_size,
              options.word_size);
  std::printf("%-4s %-6s %-6s %-5s | %8s %7s | %8s %7s | %6s %9s\n", "d_H", "noise", "level", "rot",
              "thesis", "%", "ours", "%", "wrong", "agreement");
  for (const auto& row : r.rows) {
    const auto& c = row.condition;
    const auto& s = row.score;
    if (row.reference) {
      std::printf("%-4d %-6.2f %-6d %-5.1f | %8zu %7.2f | %8zu %7.2f | %6zu %8.2f%%\n",
                  c.min_distance, c.noise_sigma, c.brightness_level, c.projector_rotation_deg,
                  row.reference->decoded, row.reference->percent, s.cells_correct,
                  s.percent_correct(), s.cells_wrong, 100.0 * s.agreement());
    } else {
      std::printf("%-4d %-6.2f %-6d %-5.1f | %8s %7s | %8zu %7.2f | %6zu %8.2f%%\n", c.min_distance,
                  c.noise_sigma, c.brightness_level, c.projector_rotation_deg, "-", "-",
                  s.cells_correct, s.percent_correct(), s.cells_wrong, 100.0 * s.agreement());
    }
  }
  std::printf("%zu of %zu rows at or above the dissertation's count (%.1f s)\n",
              r.rows_at_or_above_reference(), r.rows_with_reference(), r.seconds);
  if (files > 0) std::printf("Wrote %zu files to %s\n", files, a.output.c_str());
}

void run_decoding(const Context& context, const DecodingArgs& a) {
  sim::DecodingExperimentOptions options = a.options;
  options.keep_images = !a.output.empty();
  options.conditions = select_distances(options.conditions, a.distances);
  require_valid(options, {{"distance_mm", "--distance"}, {"samples_per_pixel", "--samples"}});

  const sim::DecodingExperimentResult r =
      sim::run_decoding_experiment(options, progress_bar(context));
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r.rows) rows.push_back(sim::to_json(row));
  const nlohmann::json listed =
      a.output.empty() ? nlohmann::json::array() : write_decoding_outputs(a.output, options, r);
  const nlohmann::json result = {{"experiment", "decoding"},
                                 {"table", "3.3"},
                                 {"distance_mm", options.distance_mm},
                                 {"pattern_size", options.pattern_size},
                                 {"word_size", options.word_size},
                                 {"pattern_seed", options.pattern_seed},
                                 {"all_phases", options.all_phases},
                                 {"rows", rows},
                                 {"rows_at_or_above_reference", r.rows_at_or_above_reference()},
                                 {"rows_with_reference", r.rows_with_reference()},
                                 {"seconds", r.seconds},
                                 {"outputs", listed}};
  emit(context, result, [&] { print_decoding(a, options, r, listed.size()); });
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
  sim::DecodingExperimentOptions& o = a->options;
  decoding->add_option("--distance", o.distance_mm, "Distance of the plane, mm")
      ->check(positive(1e5));
  decoding->add_option("--hamming", a->distances, "Only these Hamming distances (1, 4, 8)")
      ->check(in_range(1, 256))
      ->default_str("");  // empty: all three
  decoding->add_option("--pattern-seed", o.pattern_seed, "Seed of the pattern generator")
      ->check(seed_value());
  decoding->add_option("--seed", o.seed, "Seed of jitter and sensor noise")->check(seed_value());
  decoding->add_option("--samples", o.samples_per_pixel, "Rays per pixel (a square number)")
      ->check(in_range(1, 4096));
  decoding->add_option("--threads", o.threads, "Render threads (0 = all cores)")
      ->check(in_range(0, 1024));
  decoding->add_option("-o,--output", a->output,
                       "Folder for the table (CSV), a chart and the images of every condition");
  decoding->add_flag("!--single-phase", o.all_phases,
                     "Decode at one sampling phase only (the plain decoder) instead of all phases");
  add_json_flag(*decoding, context);
  decoding->callback([&context, a] { run_decoding(context, *a); });

  add_stereo_experiments(*group, context);
}

}  // namespace onlinesurg::cli

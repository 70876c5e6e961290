/// `experiment gcp` (Fig. 3.20) and `experiment optimizers` (BP vs graph cuts): the depth chain of
/// the reference task on simulated NanEye pairs, scored against the simulator's exact disparity.
/// Orchestration only: the simulator renders, the pattern decoder gives the GCPs, stereo matches.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/sim.hpp"
#include "onlinesurg/stereo.hpp"

namespace onlinesurg::cli {
namespace {
namespace fs = std::filesystem;

struct SimulatedPair {
  stereo::StereoInput rectified;  ///< undistorted pair (the NanEye rig has R = I)
  cv::Mat truth;                  ///< exact disparity on the rectified left grid
  cv::Mat mask;                   ///< CV_8UC1: truth known and the point visible in the right view
  stereo::PatternGcpResult gcps;  ///< decoded from both images
};

SimulatedPair simulate_pair(const std::string& scene_name, double distance, double tilt,
                            double noise, std::uint64_t seed, const pattern::Pattern& projected) {
  const std::optional<sim::SceneKind> kind = sim::parse_scene_kind(scene_name);
  check_argument(kind.has_value(), "--scene must be plane, tilted, sphere, tissue or tooth, got '",
                 scene_name, "'");
  const camera::StereoRig rig = sim::naneye_stereo_rig();
  const sim::Scene scene =
      sim::make_scene({.kind = *kind, .distance_mm = distance, .tilt_deg = tilt});
  const sim::Projector projector = sim::Projector::with_camera_lens(rig.left, projected.cells);
  sim::RenderOptions render{.samples_per_pixel = 4, .seed = seed};
  render.sensor.noise_sigma = noise;
  const sim::StereoFrame frame = sim::StereoRenderer(rig, render).render(scene, &projector);
  SimulatedPair p;
  p.rectified = stereo::undistort_pair(rig, {frame.left.image, frame.right.image, {}});
  p.truth = frame.disparity;
  // Evaluated: truth known, the point seen by the right camera and its match inside the rectified
  // right image (u − d ≥ 0; the distorted lens sees wider than the undistorted grid).
  p.mask = frame.visible_right.clone();
  for (int v = 0; v < p.mask.rows; ++v) {
    for (int u = 0; u < p.mask.cols; ++u) {
      const float d = frame.disparity.at<float>(v, u);
      if (!std::isfinite(d) || u - d < 0.0F) p.mask.at<std::uint8_t>(v, u) = 0;
    }
  }
  p.gcps = stereo::gcps_from_pattern(p.rectified.left, p.rectified.right, projected);
  return p;
}

struct Run {
  std::string name;
  stereo::StereoResult result;
  stereo::DisparityMetrics metrics;
};

/// Matches the pair with `options`, with or without its decoded GCPs, and scores it on the mask.
Run match(const SimulatedPair& pair, std::string name, const stereo::StereoOptions& options,
          bool with_gcps) {
  Run r;
  r.name = std::move(name);
  const stereo::StereoInput input{
      pair.rectified.left, pair.rectified.right,
      with_gcps ? pair.gcps.gcps : std::vector<stereo::GroundControlPoint>{}};
  r.result = stereo::compute_disparity(input, options);
  r.metrics = stereo::evaluate_disparity(r.result.disparity, pair.truth, 1.0, pair.mask);
  return r;
}

nlohmann::json run_json(const Run& r) {
  return {{"name", r.name},
          {"bad_percent", r.metrics.bad_percent},
          {"rms_px", r.metrics.rms},
          {"invalid_percent", r.metrics.invalid_percent},
          {"evaluated_pixels", r.metrics.evaluated},
          {"energy", r.result.energy},
          {"iteration_energies", r.result.left.iteration_energies},
          {"gcp_clusters", r.result.gcp_clusters},
          {"seconds", r.result.seconds}};
}

/// Writes the colour maps into `out` as one set, after every name passed `guard` (the pattern).
void save_maps(const fs::path& out, const SimulatedPair& pair, const std::vector<Run>& runs,
               const OutputGuard& guard, nlohmann::json& listed) {
  OutputSet set(out, "", "");
  double lo = 0.0;
  double hi = 0.0;
  cv::minMaxLoc(pair.truth, &lo, &hi, nullptr, nullptr, pair.mask);
  const auto save = [&](const std::string& name, const cv::Mat& image) {
    io::write_image(set.stage(name), image);
    listed.push_back((out / name).string());
  };
  save("left.png", pair.rectified.left);
  save("truth.png", io::colorize_with_legend(pair.truth, "true disparity [px]", lo, hi));
  for (const Run& r : runs) {
    save(r.name + ".png", io::colorize_with_legend(r.result.disparity, r.name + " [px]", lo, hi));
  }
  set.commit(guard);
}

/// The pattern file and its sidecar, inputs no colour map may overwrite.
OutputGuard pattern_inputs(const fs::path& pattern_png) {
  OutputGuard guard;
  guard.read(pattern_png);
  guard.read(pattern::sidecar_path(pattern_png));
  return guard;
}

// --- experiment gcp (Fig. 3.20) ------------------------------------------------------------------

struct GcpArgs {
  std::string scene = "tilted";
  double distance = 10.0;
  double tilt = 30.0;
  double noise = 0.16;
  std::uint64_t seed = 1;
  std::string pattern;
  std::string output;
};

void run_gcp(const Context& context, const GcpArgs& a) {
  const fs::path pattern_png =
      a.pattern.empty() ? data_file("pattern/pattern_125_7_8.png") : fs::path(a.pattern);
  const pattern::Pattern projected = pattern::read_pattern(pattern_png);
  check_argument(a.noise >= 0.0 && a.noise <= 1.0, "--noise must be in [0, 1], got ", a.noise);
  const auto progress = progress_bar(context);
  report_progress(progress, 0, 7, "experiment gcp");
  const SimulatedPair pair = simulate_pair(a.scene, a.distance, a.tilt, a.noise, a.seed, projected);
  report_progress(progress, 1, 7, "experiment gcp");

  // The settings of Fig. 3.20: BP stopped after 4 or 8 iterations on one level (no coarse-to-fine
  // help), AD cost, speckle removal only; then census with the same GCPs.
  const auto options = [](stereo::CostType cost, int iterations) {
    stereo::StereoOptions o;
    o.cost.type = cost;
    if (cost == stereo::CostType::kAbsoluteDifference) {
      o.cost.truncation = 60;
      o.smoothness.lambda = 8;
      o.smoothness.truncation = 60;
      o.gcp.lambda = 30;
    }
    o.bp.iterations = iterations;
    o.bp.levels = 1;
    o.refinement.left_right_check = false;
    o.refinement.fill_gaps = false;
    return o;
  };
  struct Setting {
    const char* name;
    stereo::CostType cost;
    int iterations;
    bool gcps;
  };
  const Setting settings[] = {
      {"ad_4it_smoothness_only", stereo::CostType::kAbsoluteDifference, 4, false},
      {"ad_8it_smoothness_only", stereo::CostType::kAbsoluteDifference, 8, false},
      {"ad_4it_gcp", stereo::CostType::kAbsoluteDifference, 4, true},
      {"ad_8it_gcp", stereo::CostType::kAbsoluteDifference, 8, true},
      {"census_8it_smoothness_only", stereo::CostType::kCensus, 8, false},
      {"census_8it_gcp", stereo::CostType::kCensus, 8, true},
  };
  std::vector<Run> runs;
  for (const Setting& s : settings) {
    runs.push_back(match(pair, s.name, options(s.cost, s.iterations), s.gcps));
    report_progress(progress, runs.size() + 1, 7, "experiment gcp");
  }
  nlohmann::json listed = nlohmann::json::array();
  if (!a.output.empty()) save_maps(a.output, pair, runs, pattern_inputs(pattern_png), listed);
  nlohmann::json rows = nlohmann::json::array();
  for (const Run& r : runs) rows.push_back(run_json(r));
  const bool gcp4_beats_smooth8 = runs[2].metrics.bad_percent < runs[1].metrics.bad_percent;
  const nlohmann::json result = {{"experiment", "gcp"},
                                 {"figure", "3.20"},
                                 {"scene", a.scene},
                                 {"distance_mm", a.distance},
                                 {"tilt_deg", a.tilt},
                                 {"noise_sigma", a.noise},
                                 {"gcps",
                                  {{"count", pair.gcps.gcps.size()},
                                   {"left_windows", pair.gcps.left_windows},
                                   {"right_windows", pair.gcps.right_windows},
                                   {"rejected_rows", pair.gcps.rejected_rows}}},
                                 {"runs", rows},
                                 {"gcp_after_4_beats_smoothness_after_8", gcp4_beats_smooth8},
                                 {"outputs", listed}};
  emit(context, result, [&] {
    std::printf(
        "Fig. 3.20: %s scene at %g mm, noise %.2f, default pattern; %zu GCPs decoded from both "
        "images\n",
        a.scene.c_str(), a.distance, a.noise, pair.gcps.gcps.size());
    std::printf("%-28s %8s %8s %14s %8s\n", "run", "bad>1px", "RMS px", "energy", "s");
    for (const Run& r : runs) {
      std::printf("%-28s %7.2f%% %8.3f %14.0f %8.3f\n", r.name.c_str(), r.metrics.bad_percent,
                  r.metrics.rms, r.result.energy, r.result.seconds);
    }
    std::printf("GCPs after 4 iterations %s smoothness only after 8 (%.2f %% vs %.2f %%)\n",
                gcp4_beats_smooth8 ? "beat" : "do NOT beat", runs[2].metrics.bad_percent,
                runs[1].metrics.bad_percent);
  });
}

// --- experiment optimizers (BP vs graph cuts) ----------------------------------------------------

struct OptimizersArgs {
  std::string scene = "tissue";
  double distance = 8.0;
  double noise = 0.0;
  std::uint64_t seed = 1;
  int iterations = 8;
  std::string output;
};

void run_optimizers(const Context& context, const OptimizersArgs& a) {
  const fs::path pattern_png = data_file("pattern/pattern_125_7_8.png");
  const pattern::Pattern projected = pattern::read_pattern(pattern_png);
  check_argument(a.noise >= 0.0 && a.noise <= 1.0, "--noise must be in [0, 1], got ", a.noise);
  check_argument(a.iterations >= 1 && a.iterations <= 100, "--iterations must be in [1, 100]");
  const auto progress = progress_bar(context);
  report_progress(progress, 0, 5, "experiment optimizers");
  const SimulatedPair pair = simulate_pair(a.scene, a.distance, 30.0, a.noise, a.seed, projected);
  report_progress(progress, 1, 5, "experiment optimizers");
  // The same energy for both: census data term, truncated linear smoothness, GCP prior. The energy
  // is that of each optimiser's labels; the accuracy is after the default refinement.
  std::vector<Run> runs;
  for (const bool gcps : {false, true}) {
    for (const auto type :
         {stereo::OptimizerType::kBeliefPropagation, stereo::OptimizerType::kAlphaExpansion}) {
      stereo::StereoOptions o;
      o.optimizer = type;
      o.bp.iterations = a.iterations;
      o.expansion.max_cycles = a.iterations;
      const std::string name =
          std::string(type == stereo::OptimizerType::kBeliefPropagation ? "bp" : "gc") +
          (gcps ? "_gcp" : "");
      runs.push_back(match(pair, name, o, gcps));
      report_progress(progress, runs.size() + 1, 5, "experiment optimizers");
    }
  }
  nlohmann::json listed = nlohmann::json::array();
  if (!a.output.empty()) save_maps(a.output, pair, runs, pattern_inputs(pattern_png), listed);
  nlohmann::json rows = nlohmann::json::array();
  for (const Run& r : runs) rows.push_back(run_json(r));
  const nlohmann::json result = {{"experiment", "optimizers"},
                                 {"scene", a.scene},
                                 {"distance_mm", a.distance},
                                 {"noise_sigma", a.noise},
                                 {"gcps", pair.gcps.gcps.size()},
                                 {"runs", rows},
                                 {"outputs", listed}};
  emit(context, result, [&] {
    std::printf("BP vs alpha-expansion on the same energy: %s scene at %g mm, noise %.2f\n",
                a.scene.c_str(), a.distance, a.noise);
    std::printf("%-8s %14s %8s %8s %8s\n", "run", "energy", "bad>1px", "RMS px", "s");
    for (const Run& r : runs) {
      std::printf("%-8s %14.0f %7.2f%% %8.3f %8.3f\n", r.name.c_str(), r.result.energy,
                  r.metrics.bad_percent, r.metrics.rms, r.result.seconds);
    }
  });
}

}  // namespace

void add_stereo_experiments(CLI::App& group, Context& context) {
  auto g = std::make_shared<GcpArgs>();
  CLI::App* gcp = group.add_subcommand(
      "gcp",
      "Fig. 3.20: AD + BP after 4 and 8 iterations with and without the decoded-pattern GCP "
      "prior, and census + GCP, on a simulated NanEye pair (bad pixels vs the exact disparity)");
  gcp->add_option("--scene", g->scene, "plane|tilted|sphere|tissue|tooth")->capture_default_str();
  gcp->add_option("--distance", g->distance, "Working distance, mm")
      ->capture_default_str()
      ->check(positive(1e5));
  gcp->add_option("--tilt", g->tilt, "Tilt of the 'tilted' plane, degrees")
      ->capture_default_str()
      ->check(in_range(-90, 90));
  gcp->add_option("--noise", g->noise, "Sensor noise sigma on [0,1] intensities")
      ->capture_default_str()
      ->check(in_range(0, 10));
  gcp->add_option("--seed", g->seed, "Seed of jitter and noise")
      ->capture_default_str()
      ->check(seed_value());
  gcp->add_option("--pattern", g->pattern, "Pattern PNG + sidecar (default: the embedded one)");
  gcp->add_option("-o,--output", g->output, "Folder for the disparity colour maps");
  add_json_flag(*gcp, context);
  gcp->callback([&context, g] { run_gcp(context, *g); });

  auto o = std::make_shared<OptimizersArgs>();
  CLI::App* opt = group.add_subcommand(
      "optimizers",
      "Belief propagation vs alpha-expansion (graph cuts) on the same energy: energy reached, "
      "accuracy and time, with and without GCPs");
  opt->add_option("--scene", o->scene, "plane|tilted|sphere|tissue|tooth")->capture_default_str();
  opt->add_option("--distance", o->distance, "Working distance, mm")
      ->capture_default_str()
      ->check(positive(1e5));
  opt->add_option("--noise", o->noise, "Sensor noise sigma on [0,1] intensities")
      ->capture_default_str()
      ->check(in_range(0, 10));
  opt->add_option("--seed", o->seed, "Seed of jitter and noise")
      ->capture_default_str()
      ->check(seed_value());
  opt->add_option("--iterations", o->iterations, "BP iterations per level / expansion cycles")
      ->capture_default_str()
      ->check(in_range(0, 10000));
  opt->add_option("-o,--output", o->output, "Folder for the disparity colour maps");
  add_json_flag(*opt, context);
  opt->callback([&context, o] { run_optimizers(context, *o); });
}

}  // namespace onlinesurg::cli

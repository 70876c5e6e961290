/// `experiment gcp` (Fig. 3.20) and `experiment optimizers` (BP vs graph cuts): the depth chain of
/// the reference task on simulated NanEye pairs, scored against the simulator's exact disparity by
/// experiment::evaluate_simulated_pair. Parse, call, print (and save the colour maps).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/experiment/simulated_pair.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/sim.hpp"
#include "onlinesurg/stereo.hpp"

namespace onlinesurg::cli {
namespace {
namespace fs = std::filesystem;

/// The procedural scene of --scene, refused by name when unknown.
sim::ProceduralOptions scene_options(const std::string& scene_name, double distance, double tilt) {
  const std::optional<sim::SceneKind> kind = sim::parse_scene_kind(scene_name);
  check_argument(kind.has_value(), "--scene must be plane, tilted, sphere, tissue or tooth, got '",
                 scene_name, "'");
  return {.kind = *kind, .distance_mm = distance, .tilt_deg = tilt};
}

using experiment::MatcherRunResult;
using experiment::SimulatedPair;

/// Writes the colour maps into `out` as one set, after every name passed `guard` (the pattern).
void save_maps(const fs::path& out, const SimulatedPair& pair,
               const std::vector<MatcherRunResult>& runs, const OutputGuard& guard,
               nlohmann::json& listed) {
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
  for (const MatcherRunResult& r : runs) {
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
  const experiment::SimulatedPairResult r =
      experiment::evaluate_simulated_pair(projected,
                                          {.scene = scene_options(a.scene, a.distance, a.tilt),
                                           .noise_sigma = a.noise,
                                           .seed = a.seed,
                                           .runs = experiment::fig_3_20_runs()},
                                          progress_bar(context));
  const SimulatedPair& pair = r.pair;
  const std::vector<MatcherRunResult>& runs = r.runs;
  nlohmann::json listed = nlohmann::json::array();
  if (!a.output.empty()) save_maps(a.output, pair, runs, pattern_inputs(pattern_png), listed);
  const bool gcp4_beats_smooth8 = runs[2].metrics.bad_percent < runs[1].metrics.bad_percent;
  const nlohmann::json result = {{"experiment", "gcp"},
                                 {"figure", "3.20"},
                                 {"scene", a.scene},
                                 {"distance_mm", a.distance},
                                 {"tilt_deg", a.tilt},
                                 {"noise_sigma", a.noise},
                                 {"gcps", experiment::gcps_json(pair)},
                                 {"runs", experiment::to_json(r)["runs"]},
                                 {"gcp_after_4_beats_smoothness_after_8", gcp4_beats_smooth8},
                                 {"outputs", listed}};
  emit(context, result, [&] {
    std::printf(
        "Fig. 3.20: %s scene at %g mm, noise %.2f, default pattern; %zu GCPs decoded from both "
        "images\n",
        a.scene.c_str(), a.distance, a.noise, pair.gcps.gcps.size());
    std::printf("%-28s %8s %8s %14s %8s\n", "run", "bad>1px", "RMS px", "energy", "s");
    for (const MatcherRunResult& run : runs) {
      std::printf("%-28s %7.2f%% %8.3f %14.0f %8.3f\n", run.name.c_str(), run.metrics.bad_percent,
                  run.metrics.rms, run.result.energy, run.result.seconds);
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
  stereo::SubpixelOptions subpixel;
  std::string output;
};

void run_optimizers(const Context& context, const OptimizersArgs& a) {
  const fs::path pattern_png = data_file("pattern/pattern_125_7_8.png");
  const pattern::Pattern projected = pattern::read_pattern(pattern_png);
  check_argument(a.noise >= 0.0 && a.noise <= 1.0, "--noise must be in [0, 1], got ", a.noise);
  check_argument(a.iterations >= 1 && a.iterations <= 100, "--iterations must be in [1, 100]");
  // The same energy for both: census data term, truncated linear smoothness, GCP prior. The energy
  // is that of each optimiser's labels; the accuracy is after the default refinement.
  std::vector<experiment::MatcherRun> matcher_runs =
      experiment::optimizer_comparison_runs(a.iterations);
  for (experiment::MatcherRun& run : matcher_runs) run.options.refinement.subpixel = a.subpixel;
  const experiment::SimulatedPairResult r =
      experiment::evaluate_simulated_pair(projected,
                                          {.scene = scene_options(a.scene, a.distance, 30.0),
                                           .noise_sigma = a.noise,
                                           .seed = a.seed,
                                           .runs = matcher_runs},
                                          progress_bar(context));
  const SimulatedPair& pair = r.pair;
  const std::vector<MatcherRunResult>& runs = r.runs;
  nlohmann::json listed = nlohmann::json::array();
  if (!a.output.empty()) save_maps(a.output, pair, runs, pattern_inputs(pattern_png), listed);
  const nlohmann::json result = {{"experiment", "optimizers"},
                                 {"scene", a.scene},
                                 {"distance_mm", a.distance},
                                 {"noise_sigma", a.noise},
                                 {"gcps", pair.gcps.gcps.size()},
                                 {"runs", experiment::to_json(r)["runs"]},
                                 {"outputs", listed}};
  emit(context, result, [&] {
    std::printf("BP vs alpha-expansion on the same energy: %s scene at %g mm, noise %.2f\n",
                a.scene.c_str(), a.distance, a.noise);
    std::printf("%-8s %14s %8s %8s %8s %8s\n", "run", "energy", "bad>1px", "bad>.5px", "RMS px",
                "s");
    for (const MatcherRunResult& run : runs) {
      std::printf("%-8s %14.0f %7.2f%% %7.2f%% %8.3f %8.3f\n", run.name.c_str(), run.result.energy,
                  run.metrics.bad_percent, run.metrics.bad_half_px_percent, run.metrics.rms,
                  run.result.seconds);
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
  add_enum_option(*opt, "--subpixel", o->subpixel.fit,
                  {{"none", stereo::SubpixelFit::kNone},
                   {"parabola", stereo::SubpixelFit::kParabola},
                   {"equiangular", stereo::SubpixelFit::kEquiangular}},
                  "Sub-pixel fit of the unary costs");
  opt->add_option("--subpixel-window", o->subpixel.window_radius,
                  "Radius of the sub-pixel cost window, px")
      ->capture_default_str()
      ->check(in_range(0, 5));
  opt->add_option("-o,--output", o->output, "Folder for the disparity colour maps");
  add_json_flag(*opt, context);
  opt->callback([&context, o] { run_optimizers(context, *o); });
}

}  // namespace onlinesurg::cli

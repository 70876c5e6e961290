#include "onlinesurg/experiment/simulated_pair.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/sim/ground_truth.hpp"
#include "onlinesurg/sim/projector.hpp"
#include "onlinesurg/sim/rig.hpp"

namespace onlinesurg::experiment {
namespace {

sim::RenderOptions render_options(const SimulatedPairOptions& o) {
  sim::RenderOptions render{
      .samples_per_pixel = o.samples_per_pixel, .threads = o.threads, .seed = o.seed};
  render.sensor.noise_sigma = o.noise_sigma;
  return render;
}

/// Median |d_gcp − d_true| over the GCPs whose rounded pixel has a finite truth (0 when none).
double gcp_median_error(const std::vector<stereo::GroundControlPoint>& gcps, const cv::Mat& truth) {
  std::vector<double> errors;
  for (const auto& g : gcps) {
    const float d =
        truth.at<float>(static_cast<int>(std::lround(g.y)), static_cast<int>(std::lround(g.x)));
    if (std::isfinite(d)) errors.push_back(std::abs(g.disparity - d));
  }
  if (errors.empty()) return 0.0;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  return errors[errors.size() / 2];
}

/// Pattern → rendered NanEye pair → undistorted pair, truth, mask and decoded GCPs. The
/// simulator's disparity grid is the undistorted left image for this ideal rig (R = I), which is
/// what stereo::undistort_pair produces.
SimulatedPair simulate_pair(const pattern::Pattern& projected, const SimulatedPairOptions& o) {
  const camera::StereoRig rig = sim::naneye_stereo_rig();
  const sim::Scene scene = sim::make_scene(o.scene);
  const sim::Projector projector = sim::Projector::with_camera_lens(rig.left, projected.cells);
  const sim::StereoFrame frame =
      sim::StereoRenderer(rig, render_options(o)).render(scene, &projector);
  SimulatedPair p;
  p.left_sensor = frame.left.image;
  p.render = frame.summary;
  Stopwatch watch;
  p.rectified = stereo::undistort_pair(rig, {frame.left.image, frame.right.image, {}});
  p.undistort_seconds = watch.seconds();
  p.truth = frame.disparity;
  p.visible_right = frame.visible_right;
  p.mask = sim::stereo_evaluation_mask(frame);
  p.gcps = stereo::gcps_from_pattern(p.rectified.left, p.rectified.right, projected);
  p.gcp_median_error_px = gcp_median_error(p.gcps.gcps, p.truth);
  return p;
}

MatcherRunResult match(const SimulatedPair& pair, const MatcherRun& run, double threshold) {
  MatcherRunResult r;
  r.name = run.name;
  r.with_gcps = run.with_gcps;
  const stereo::StereoInput input{
      pair.rectified.left, pair.rectified.right,
      run.with_gcps ? pair.gcps.gcps : std::vector<stereo::GroundControlPoint>{}};
  r.result = stereo::compute_disparity(input, run.options);
  r.metrics = stereo::evaluate_disparity(r.result.disparity, pair.truth, threshold, pair.mask);
  return r;
}

}  // namespace

bool SimulatedPairOptions::is_valid(std::string* why) const {
  const auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  std::string reason;
  if (!scene.is_valid(&reason)) return fail("scene: " + reason);
  if (!(noise_sigma >= 0.0 && noise_sigma <= 1.0))
    return fail(detail::concat("noise_sigma must be in [0, 1], got ", noise_sigma));
  if (!(bad_threshold_px >= 0.0))
    return fail(detail::concat("bad_threshold_px must be >= 0, got ", bad_threshold_px));
  if (!render_options(*this).is_valid(&reason)) return fail("render: " + reason);
  for (const MatcherRun& run : runs) {
    if (!run.options.is_valid(&reason)) return fail("run '" + run.name + "': " + reason);
  }
  return true;
}

SimulatedPairResult evaluate_simulated_pair(const pattern::Pattern& pattern,
                                            const SimulatedPairOptions& options,
                                            const ProgressCallback& progress) {
  std::string why;
  check_argument(options.is_valid(&why), "SimulatedPairOptions: ", why);
  const std::size_t steps = options.runs.size() + 1;
  Stopwatch watch;
  report_progress(progress, 0, steps, "simulated pair");
  SimulatedPairResult r;
  r.pair = simulate_pair(pattern, options);
  report_progress(progress, 1, steps, "simulated pair");
  for (const MatcherRun& run : options.runs) {
    r.runs.push_back(match(r.pair, run, options.bad_threshold_px));
    report_progress(progress, r.runs.size() + 1, steps, "simulated pair");
  }
  r.seconds = watch.seconds();
  return r;
}

std::vector<MatcherRun> fig_3_20_runs() {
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
  using stereo::CostType;
  return {{"ad_4it_smoothness_only", options(CostType::kAbsoluteDifference, 4), false},
          {"ad_8it_smoothness_only", options(CostType::kAbsoluteDifference, 8), false},
          {"ad_4it_gcp", options(CostType::kAbsoluteDifference, 4), true},
          {"ad_8it_gcp", options(CostType::kAbsoluteDifference, 8), true},
          {"census_8it_smoothness_only", options(CostType::kCensus, 8), false},
          {"census_8it_gcp", options(CostType::kCensus, 8), true}};
}

std::vector<MatcherRun> optimizer_comparison_runs(int iterations) {
  std::vector<MatcherRun> runs;
  for (const bool gcps : {false, true}) {
    for (const auto type :
         {stereo::OptimizerType::kBeliefPropagation, stereo::OptimizerType::kAlphaExpansion}) {
      stereo::StereoOptions o;
      o.optimizer = type;
      o.bp.iterations = iterations;
      o.expansion.max_cycles = iterations;
      const std::string name =
          std::string(type == stereo::OptimizerType::kBeliefPropagation ? "bp" : "gc") +
          (gcps ? "_gcp" : "");
      runs.push_back({name, o, gcps});
    }
  }
  return runs;
}

std::vector<MatcherRun> depth_chain_runs() {
  return {{"census_bp_gcp", stereo::StereoOptions{}, true},
          {"census_bp", stereo::StereoOptions{}, false}};
}

nlohmann::json to_json(const MatcherRunResult& r) {
  return {{"name", r.name},
          {"bad_percent", r.metrics.bad_percent},
          {"bad_half_px_percent", r.metrics.bad_half_px_percent},
          {"rms_px", r.metrics.rms},
          {"invalid_percent", r.metrics.invalid_percent},
          {"evaluated_pixels", r.metrics.evaluated},
          {"energy", r.result.energy},
          {"iteration_energies", r.result.left.iteration_energies},
          {"gcp_clusters", r.result.gcp_clusters},
          {"seconds", r.result.seconds}};
}

nlohmann::json gcps_json(const SimulatedPair& pair) {
  return {{"count", pair.gcps.gcps.size()},
          {"left_windows", pair.gcps.left_windows},
          {"right_windows", pair.gcps.right_windows},
          {"rejected_rows", pair.gcps.rejected_rows}};
}

nlohmann::json to_json(const SimulatedPairResult& result) {
  nlohmann::json runs = nlohmann::json::array();
  for (const MatcherRunResult& r : result.runs) runs.push_back(to_json(r));
  return {{"gcps", gcps_json(result.pair)},
          {"gcp_median_error_px", result.pair.gcp_median_error_px},
          {"runs", runs},
          {"render_seconds", result.pair.render.seconds},
          {"seconds", result.seconds}};
}

}  // namespace onlinesurg::experiment

#pragma once
/// The depth chain of the reference task (dissertation Fig. 1.6, step 4) on a simulated pair,
/// scored against the simulator's exact disparity: the projection pattern lit onto a procedural
/// scene, seen by the NanEye-like micro stereo rig (sim), undistorted, decoded into GCPs and
/// matched (stereo), every matcher setting scored by one rule: bad pixels (3.37) and RMS (3.36)
/// over sim::stereo_evaluation_mask (truth known, point seen by the right camera, its match inside
/// the rectified right image). `experiment gcp` (Fig. 3.20), `experiment optimizers` and `demo`
/// are this evaluation with different matcher settings.
///
/// Usage:
///   const experiment::SimulatedPairResult r =
///       experiment::evaluate_simulated_pair(pattern, {.runs = experiment::depth_chain_runs()});
///   std::printf("%.2f %% bad\n", r.runs[0].metrics.bad_percent);

#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/renderer.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/metrics.hpp"
#include "onlinesurg/stereo/pattern_gcps.hpp"

namespace onlinesurg::experiment {

/// One matcher setting to run on the pair.
struct MatcherRun {
  std::string name;                 ///< label of the run (file stem of its colour map in the CLI)
  stereo::StereoOptions options{};  ///< default: the library's one setting for all scenes
  bool with_gcps = true;            ///< default true; use the GCPs decoded from both images
};

struct SimulatedPairOptions {
  /// default: the tissue scene at 8 mm (the demo's scene); tilt 30° for the tilted plane
  sim::ProceduralOptions scene{.kind = sim::SceneKind::kTissue, .distance_mm = 8.0};
  int samples_per_pixel = 4;      ///< default 4 (2×2 stratified); a square number in [1, 256]
  double noise_sigma = 0.0;       ///< default 0; sensor noise σ on [0, 1] intensities, [0, 1]
  std::uint64_t seed = 1;         ///< default 1; seed of jitter and noise
  int threads = 0;                ///< default 0 = all cores; render threads, [0, 256]
  double bad_threshold_px = 1.0;  ///< default 1 px; δ_b of the bad-pixel rate (3.37), ≥ 0
  std::vector<MatcherRun> runs;   ///< default none (the pair is only rendered and decoded)

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The rendered, undistorted pair with its ground truth and decoded GCPs.
struct SimulatedPair {
  cv::Mat left_sensor;            ///< the left sensor image as rendered (distorted lens)
  stereo::StereoInput rectified;  ///< undistorted pair without GCPs (the NanEye rig has R = I)
  cv::Mat truth;                  ///< CV_32FC1 exact disparity on the rectified left grid
  cv::Mat visible_right;          ///< CV_8UC1 255 where the right camera sees the point
  cv::Mat mask;                   ///< CV_8UC1 sim::stereo_evaluation_mask: pixels scored
  stereo::PatternGcpResult gcps;  ///< decoded from both rectified images
  /// median |d_gcp − d_true| over GCPs whose (rounded) pixel has a finite truth, px (0: none)
  double gcp_median_error_px = 0.0;
  sim::RenderSummary render;       ///< rays and time of the rendering
  double undistort_seconds = 0.0;  ///< stereo::undistort_pair of both images
};

/// One matcher setting's result and its score on the mask.
struct MatcherRunResult {
  std::string name;
  bool with_gcps = true;
  stereo::StereoResult result;
  stereo::DisparityMetrics metrics;  ///< over SimulatedPair::mask
};

struct SimulatedPairResult {
  SimulatedPair pair;
  std::vector<MatcherRunResult> runs;  ///< in the order of SimulatedPairOptions::runs
  double seconds = 0.0;                ///< the whole evaluation
};

/// Renders the pair with `pattern` projected through a projector with the left camera's lens,
/// decodes the GCPs, runs every matcher setting and scores it. Throws InvalidArgument for invalid
/// options (and for invalid StereoOptions of a run). `progress` gets (steps done, runs + 1,
/// "simulated pair"): the rendering and decoding is the first step, each run one more.
[[nodiscard]] SimulatedPairResult evaluate_simulated_pair(const pattern::Pattern& pattern,
                                                          const SimulatedPairOptions& options,
                                                          const ProgressCallback& progress = {});

/// The matcher settings of Fig. 3.20: AD + BP stopped after 4 or 8 iterations on one level (no
/// coarse-to-fine help), without and with the GCP prior, then census + BP after 8 iterations
/// without and with GCPs; speckle removal only (no left-right check, no gap filling).
[[nodiscard]] std::vector<MatcherRun> fig_3_20_runs();
/// Belief propagation and α-expansion on the same energy (census, truncated linear smoothness,
/// GCP prior), `iterations` BP iterations per level / expansion cycles, without and with GCPs:
/// bp, gc, bp_gcp, gc_gcp, default refinement.
[[nodiscard]] std::vector<MatcherRun> optimizer_comparison_runs(int iterations);
/// The demo's depth chain: the default setting with the pattern's GCPs ("census_bp_gcp"), then the
/// same without GCPs ("census_bp").
[[nodiscard]] std::vector<MatcherRun> depth_chain_runs();

/// {name, bad_percent, rms_px, invalid_percent, evaluated_pixels, energy, iteration_energies,
/// gcp_clusters, seconds}
[[nodiscard]] nlohmann::json to_json(const MatcherRunResult& run);
/// {count, left_windows, right_windows, rejected_rows} of the decoded GCPs
[[nodiscard]] nlohmann::json gcps_json(const SimulatedPair& pair);
/// {gcps: gcps_json, gcp_median_error_px, runs: [to_json(run)...], render_seconds, seconds}
[[nodiscard]] nlohmann::json to_json(const SimulatedPairResult& result);

}  // namespace onlinesurg::experiment

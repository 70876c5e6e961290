#pragma once
/// The dense stereo pipeline (Fig. 3.9): cost volume (+ GCP prior) → global optimiser → refinement.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/stereo/alpha_expansion.hpp"
#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/cost.hpp"
#include "onlinesurg/stereo/gcp.hpp"
#include "onlinesurg/stereo/mrf.hpp"
#include "onlinesurg/stereo/pruned_bp.hpp"
#include "onlinesurg/stereo/refinement.hpp"

namespace onlinesurg::stereo {

enum class OptimizerType {
  kBeliefPropagation,  ///< BeliefPropagation
  kAlphaExpansion,     ///< AlphaExpansion
  kWinnerTakesAll,     ///< no smoothness: argmin of the unary costs (a baseline)
};
/// Parses "bp", "gc", "wta"; throws InvalidArgument otherwise.
[[nodiscard]] OptimizerType parse_optimizer_type(const std::string& name);
[[nodiscard]] std::string to_string(OptimizerType type);

/// Everything the pipeline needs. The defaults are one setting for all scenes (not tuned per
/// scene).
struct StereoOptions {
  CostOptions cost;
  SmoothnessOptions smoothness;
  OptimizerType optimizer = OptimizerType::kBeliefPropagation;
  BeliefPropagationOptions bp;
  /// Coarse-to-fine label pruning of BP (pruned_bp.hpp): default kAuto, i.e. pruned from 96
  /// labels on when the problem is covered (census, truncated linear, no GCPs), else the full path.
  LabelPruningOptions pruning;
  AlphaExpansionOptions expansion;
  GcpOptions gcp;
  RefinementOptions refinement;
  /// Memory budget: pixels × disparity labels of one cost volume, checked before anything is
  /// built. Default 100,000,000 (e.g. 1280×720 px at 96 labels, ≈ 2.5 GB with BP at about 24
  /// bytes per entry); range ≥ 1. The CLI raises it with --max-cost-volume.
  std::uint64_t max_cost_volume = 100'000'000;
  /// Threads of the cost volume and of BP's row bands (the 8-bit kernels); 0 = all hardware
  /// threads (default), range [0, 1024]. Results are identical for every count.
  int threads = 0;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// True if compute_disparity runs the label-pruned BP path (pruned_bp.hpp) for these options,
/// `labels` disparities and GCPs present or not; throws InvalidArgument when pruning is kOn but
/// the problem is not covered.
[[nodiscard]] bool uses_label_pruning(const StereoOptions& options, bool has_gcps);

/// Throws InvalidArgument naming StereoOptions::max_cost_volume when width × height ×
/// num_disparities exceeds it (compute_disparity and build_problem call it first).
void check_cost_volume_budget(int width, int height, const StereoOptions& options);

/// A rectified pair (CV_8UC1 or CV_8UC3, equal size), left image the reference, and optional GCPs
/// in left-image pixels.
struct StereoInput {
  cv::Mat left;
  cv::Mat right;
  std::vector<GroundControlPoint> gcps;
};

enum class StereoStatus {
  kOk,
  kNoValidPixels,  ///< refinement invalidated everything (the map is all NaN)
};

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(StereoStatus status) {
  return enum_name(status, {"ok", "no_valid_pixels"});
}

struct StereoResult {
  StereoStatus status = StereoStatus::kOk;
  cv::Mat disparity;       ///< CV_32FC1, px (sub-pixel), NaN = invalid (after refinement)
  cv::Mat raw_disparity;   ///< CV_32FC1, the optimiser's labels of the left view
  OptimizerResult left;    ///< optimiser summary of the left view
  double energy = 0.0;     ///< (3.49) reached for the left view
  int invalid_pixels = 0;  ///< NaN pixels in `disparity`
  int gcp_clusters = 0;
  double seconds = 0.0;
};

/// Runs the pipeline. Throws InvalidArgument for invalid options, empty or mismatched images,
/// num_disparities >= width, a volume over max_cost_volume, or GCPs outside the image.
[[nodiscard]] StereoResult compute_disparity(const StereoInput& input, const StereoOptions& options,
                                             const ProgressCallback& progress = {});

/// The unary costs + GCP prior + edge weights of the left view, as the pipeline builds them.
[[nodiscard]] MrfProblem build_problem(const StereoInput& input, const StereoOptions& options);

/// Removes the lens distortion of both images with their own calibration (the NanEye pair is built
/// on one die, R ≈ I, so undistortion is the whole rectification, Sec. 3.3.7). Image sizes must
/// match the calibration.
[[nodiscard]] StereoInput undistort_pair(const camera::StereoRig& rig, const StereoInput& input);

}  // namespace onlinesurg::stereo

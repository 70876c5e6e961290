#pragma once
/// Coarse-to-fine label-pruned belief propagation (issue 16, scale; the idea of constant-space BP,
/// Yang, Wang & Ahuja, CVPR 2010, with a contiguous label window instead of CSBP's k best labels).
///
/// 1. Coarse: both images are halved (area average), census costs over ceil(L / 2) labels and the
///    ordinary coarse-to-fine BP (BeliefPropagationOptions, the fast 8-bit kernels) solve the half
///    resolution problem over the full disparity range.
/// 2. Fine: every full-resolution pixel keeps only kPrunedWindow = 16 consecutive labels, [b, b +
///    16) with b = clamp(2 c - 7, 0, L - 16) around twice its coarse parent's label c (the coarse
///    label's ± 7 / + 8 px at full resolution: a coarse error of up to 3 coarse labels is still
///    inside). Census costs are evaluated only there, and min-sum BP (truncated linear, the same
///    energy (3.49) restricted to the windows) runs with messages over the receiver's window: the
///    message from p to q at q's label b_q + j is min_i h_p(i) + min(s |b_q + j - b_p - i|, t), the
///    distance transform of p's window extrapolated linearly past its ends and read at the shift
///    b_q - b_p. One pixel's 16 labels are one SSE2 register of 8-bit saturating values (exact
///    under the same bounds as the fast kernels: t <= 63, and t <= 8 s so that three doubling steps
///    of the transform reach every label that can beat the truncation).
///
/// Memory and time are pixels × 16 instead of pixels × L at full resolution (plus the coarse
/// problem, a quarter of the pixels at half the labels). Measured (bench_stereo_stereo, whole
/// pipeline, both views + refinement, one thread, 2-core machine at load ≈ 7): 640×480×128 159 ms
/// CPU / 117 MB peak RSS vs 557 ms / 438 MB for the full path. The fine messages start from the
/// coarse labelling (see prepare_fine_row in pruned_bp.cpp), not from zero. The labels differ from
/// the full path's where the truth leaves the window (a depth edge the coarse level misplaced, thin
/// structures lost at half resolution); see the tests for the measured agreement and Middlebury
/// accuracy.
///
/// Not covered (the pipeline runs the full path): GCPs (their prior needs every label), the
/// truncated quadratic smoothness, AD / SAD costs, α-expansion / WTA, non-x86 builds.

#include <cstddef>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/cost.hpp"
#include "onlinesurg/stereo/mrf.hpp"
#include "onlinesurg/stereo/refinement.hpp"

namespace onlinesurg::stereo {

/// Labels each full-resolution pixel keeps in the pruned path.
inline constexpr int kPrunedWindow = 16;

enum class LabelPruningMode {
  kAuto,  ///< pruned when the problem has >= LabelPruningOptions::auto_min_labels and is covered
  kOff,   ///< always the full path
  kOn,    ///< always pruned; compute_disparity throws InvalidArgument where it is not covered
};

/// The mode as the CLI spells it (`stereo --pruning`).
[[nodiscard]] constexpr const char* to_string(LabelPruningMode mode) {
  return enum_name(mode, {"auto", "off", "on"});
}

/// When and how the pipeline's BP prunes labels (see the file comment).
struct LabelPruningOptions {
  LabelPruningMode mode = LabelPruningMode::kAuto;
  /// kAuto prunes problems with at least this many labels; default 96, range [32, 1024]. Why 96:
  /// at 640×480×128 the pruned path is several times faster with a fraction of the memory
  /// (bench BM_Stereo_Scale_Pipeline vs ..._PipelineFullBP), while at the NanEye's 64 labels and
  /// on the Middlebury scenes (16 / 20 labels) the full path is fast enough and exact.
  int auto_min_labels = 96;
  /// Iterations at full resolution (one checkerboard colour each, as BeliefPropagationOptions),
  /// messages start from the coarse guesses; default 4, range [1, 1000]. Why 4: on Middlebury
  /// upsampled 2x (bad > 2 px, the pruned_bp test) tsukuba 8.57 % at 4, 8.60 % at 8, 8.50 % at
  /// 64; venus 0.97 / 0.94 / 0.88 % (the full path: 9.85 / 1.22 %); 640×480×128 whole pipeline
  /// 164 ms CPU at 4 vs 202 ms at 8.
  int fine_iterations = 4;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Empty string if the pruned path covers the problem these options and labels describe, else
/// why not (quadratic smoothness, non-census cost, truncations outside the 8-bit bounds, too few
/// labels, non-x86 build). GCPs are the caller's check.
[[nodiscard]] std::string pruning_unsupported_reason(const CostOptions& cost,
                                                     const SmoothnessOptions& smoothness);

namespace detail {
struct PrunedWorkspace;
using PrunedWorkspacePtr = std::shared_ptr<PrunedWorkspace>;
[[nodiscard]] PrunedWorkspacePtr make_pruned_workspace();
[[nodiscard]] std::size_t pruned_workspace_bytes(const PrunedWorkspace& ws);

/// One view of the pruned path (left image the reference): coarse BP in `bp`, the fine pruned BP
/// in `ws`, rows on up to `threads` threads (identical results for every count). Fills
/// result.labels (full range [0, L)), energy (3.49) of the full-resolution problem with
/// image_edge_weights(left), iteration_energies (the fine iterations, with
/// bp.record_energies) and returns the sub-pixel disparity, equal to subpixel_disparity() of the
/// full cost volume at these labels. Throws InvalidArgument when not covered (see above).
[[nodiscard]] cv::Mat pruned_view(const cv::Mat& left, const cv::Mat& right,
                                  const CostOptions& cost, const SmoothnessOptions& smoothness,
                                  const BeliefPropagationOptions& bp,
                                  const LabelPruningOptions& pruning,
                                  const SubpixelOptions& subpixel, int threads, BpWorkspace& bp_ws,
                                  PrunedWorkspace& ws, OptimizerResult& result);
}  // namespace detail

}  // namespace onlinesurg::stereo

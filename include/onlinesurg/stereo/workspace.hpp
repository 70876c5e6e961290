#pragma once
/// Buffers of the dense stereo pipeline kept across frames and across the two views of a frame:
/// the cost volume and edge weights, BP's pyramid and messages, and the mirrored images of the
/// right view. A video loop or a batch worker keeps one StereoWorkspace; after the first frame of
/// a size no large buffer is allocated or first touched again (no per-frame page-fault storm).

#include <cstddef>
#include <opencv2/core.hpp>

#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/mrf.hpp"

namespace onlinesurg::stereo {

/// Reusable pipeline buffers. Not shared between concurrent calls (one per thread or stream).
class StereoWorkspace {
 public:
  /// Bytes its large buffers hold (capacities of the volume, edge weights and BP buffers).
  [[nodiscard]] std::size_t reserved_bytes() const;

 private:
  friend StereoResult compute_disparity(const StereoInput&, const StereoOptions&, StereoWorkspace&,
                                        const ProgressCallback&);
  MrfProblem problem_;  ///< the view being optimised (its vectors keep their capacity)
  BpWorkspace bp_;      ///< the full path's BP, or the pruned path's coarse level
  detail::PrunedWorkspacePtr pruned_ = detail::make_pruned_workspace();  ///< the pruned path
  cv::Mat flipped_left_, flipped_right_;  ///< the mirrored pair of the right view
};

/// compute_disparity in `workspace`: the same result, bit for bit, as the overload without one
/// (which runs in a per-thread workspace kept by the calling thread) or in a fresh workspace;
/// both views reuse the workspace's buffers.
[[nodiscard]] StereoResult compute_disparity(const StereoInput& input, const StereoOptions& options,
                                             StereoWorkspace& workspace,
                                             const ProgressCallback& progress = {});

}  // namespace onlinesurg::stereo

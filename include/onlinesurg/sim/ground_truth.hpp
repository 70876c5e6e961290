#pragma once
/// Numbers derived from a rendered frame's exact ground truth: where a stereo match can be scored,
/// and the summary `simulate` reports (disparity range, pattern cells seen).

#include <cstddef>
#include <opencv2/core.hpp>

#include "onlinesurg/sim/renderer.hpp"

namespace onlinesurg::sim {

/// CV_8UC1 on the rectified left grid, 255 where a disparity estimate can be scored: the truth is
/// finite, the point is seen by the right camera (`visible_right`) and its match u − d lies inside
/// the rectified right image (u − d ≥ 0; the distorted lens sees wider than the undistorted grid,
/// so a point seen by the right camera may still have no match on the rectified right grid).
[[nodiscard]] cv::Mat stereo_evaluation_mask(const StereoFrame& frame);

/// Summary of a frame's ground truth.
struct GroundTruthSummary {
  std::size_t disparity_valid = 0;     ///< pixels of the rectified grid with a finite disparity
  std::size_t pixels = 0;              ///< pixels of the rectified grid
  double disparity_min_px = 0.0;       ///< smallest finite disparity (0 when none)
  double disparity_max_px = 0.0;       ///< largest finite disparity (0 when none)
  std::size_t cells_visible_left = 0;  ///< distinct pattern cells lighting a left-image pixel
  /// disparity_valid / pixels (0 for an empty grid)
  [[nodiscard]] double disparity_valid_fraction() const;
};

/// Counts the ground truth of `frame` (its disparity and its left view's cell map).
[[nodiscard]] GroundTruthSummary summarize_ground_truth(const StereoFrame& frame);

}  // namespace onlinesurg::sim

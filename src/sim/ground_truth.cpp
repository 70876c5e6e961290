#include "onlinesurg/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

namespace onlinesurg::sim {

cv::Mat stereo_evaluation_mask(const StereoFrame& frame) {
  cv::Mat mask = frame.visible_right.clone();
  for (int v = 0; v < mask.rows; ++v) {
    for (int u = 0; u < mask.cols; ++u) {
      const float d = frame.disparity.at<float>(v, u);
      if (!std::isfinite(d) || static_cast<float>(u) - d < 0.0F) mask.at<std::uint8_t>(v, u) = 0;
    }
  }
  return mask;
}

double GroundTruthSummary::disparity_valid_fraction() const {
  return pixels > 0 ? static_cast<double>(disparity_valid) / static_cast<double>(pixels) : 0.0;
}

GroundTruthSummary summarize_ground_truth(const StereoFrame& frame) {
  GroundTruthSummary s;
  s.pixels = frame.disparity.total();
  double lo = INFINITY;
  double hi = -INFINITY;
  for (int r = 0; r < frame.disparity.rows; ++r) {
    for (int c = 0; c < frame.disparity.cols; ++c) {
      const float d = frame.disparity.at<float>(r, c);
      if (!std::isfinite(d)) continue;
      ++s.disparity_valid;
      lo = std::min<double>(lo, d);
      hi = std::max<double>(hi, d);
    }
  }
  if (s.disparity_valid > 0) {
    s.disparity_min_px = lo;
    s.disparity_max_px = hi;
  }
  std::unordered_set<int> cells;
  for (int r = 0; r < frame.left.cells.rows; ++r) {
    for (int c = 0; c < frame.left.cells.cols; ++c) {
      if (frame.left.cells.at<int>(r, c) >= 0) cells.insert(frame.left.cells.at<int>(r, c));
    }
  }
  s.cells_visible_left = cells.size();
  return s;
}

}  // namespace onlinesurg::sim

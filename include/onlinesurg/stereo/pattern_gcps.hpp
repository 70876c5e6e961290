#pragma once
/// Ground-control points from the projected pattern (Sec. 3.3.5 "GCPs"): both rectified images are
/// decoded against the pattern; a pattern cell decoded in the left and in the right image gives one
/// correspondence, hence a disparity, independent of the image texture. Rectified rows must agree
/// (the epipolar check rejects wrong decodings the coherence check let through).
///
/// Usage:
///   const stereo::StereoInput rect = stereo::undistort_pair(rig, {left, right, {}});
///   const auto g = stereo::gcps_from_pattern(rect.left, rect.right, pattern, {});
///   const auto result = stereo::compute_disparity({rect.left, rect.right, g.gcps}, options);

#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/pattern/decoder.hpp"
#include "onlinesurg/stereo/gcp.hpp"

namespace onlinesurg::stereo {

struct PatternGcpOptions {
  /// default α = 0.5 (125-cell pattern, 250-px images), t = ⌊(d−1)/2⌋
  pattern::DecoderOptions decoder{};
  bool all_phases = true;       ///< default true; decode at every sampling phase (more GCPs)
  double max_row_offset = 1.0;  ///< default 1 px; |y_left − y_right| allowed, ≥ 0
  double min_disparity = 0.0;   ///< default 0 px; GCPs outside [min, max] are dropped
  double max_disparity = 64.0;  ///< default 64 px (the default label count), > min_disparity
  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct PatternGcpResult {
  std::vector<GroundControlPoint> gcps;  ///< at the left window centres; confidence = min of both
  std::size_t left_windows = 0;          ///< decoded windows in the left image
  std::size_t right_windows = 0;         ///< decoded windows in the right image
  std::size_t common_cells = 0;          ///< cells decoded in both
  std::size_t rejected_rows = 0;         ///< of those, dropped by the row (epipolar) check
  std::size_t rejected_range = 0;        ///< dropped for a disparity outside the range
  double seconds = 0.0;
};

/// Decodes both rectified images and pairs their windows by pattern cell. Throws InvalidArgument
/// for invalid options, empty images or images of different size (decoder errors pass through).
[[nodiscard]] PatternGcpResult gcps_from_pattern(const cv::Mat& left_rectified,
                                                 const cv::Mat& right_rectified,
                                                 const pattern::Pattern& pattern,
                                                 const PatternGcpOptions& options = {});

}  // namespace onlinesurg::stereo

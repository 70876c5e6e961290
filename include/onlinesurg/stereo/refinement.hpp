#pragma once
/// Disparity refinement (Sec. 3.3.6): left-right consistency (3.63, ERRATA: mean of both, invalid
/// pixels NaN), speckle removal, gap interpolation, bilateral mean filter (3.64).
/// Disparity maps are CV_32FC1 in px, NaN = invalid, left image as reference unless stated.

#include <opencv2/core.hpp>
#include <string>

namespace onlinesurg::stereo {

struct RefinementOptions {
  bool left_right_check = true;   ///< (3.63)
  double lr_tolerance = 1.0;      ///< δ_t in px, >= 0
  int speckle_max_size = 20;      ///< segments with fewer pixels are removed; 0 = off
  double speckle_max_diff = 1.0;  ///< neighbours within this many px belong to one segment, > 0
  bool fill_gaps = true;          ///< interpolate invalid pixels (background-biased)
  int bilateral_radius = 0;       ///< window radius of (3.64) in px; 0 = off
  double bilateral_sigma_space = 2.0;      ///< σ_s in px, > 0
  double bilateral_sigma_disparity = 1.0;  ///< σ_c in px of disparity, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// (3.63): for left pixel p with disparity D_l and the right disparity D_r at p - D_l (rounded),
/// the result is (D_l + D_r)/2 when |D_l - D_r| <= tolerance, else NaN. `right` is the disparity of
/// the right image (right (x, y) matches left (x + D_r, y)). Sizes must match.
[[nodiscard]] cv::Mat left_right_check(const cv::Mat& left, const cv::Mat& right, double tolerance);

/// Sets to NaN every 4-connected segment (neighbours differing by <= max_diff) with fewer than
/// max_size pixels; returns how many pixels were invalidated.
int remove_speckles(cv::Mat& disparity, int max_size, double max_diff);

/// Fills NaN runs along each row with the smaller (farther, background) of the valid values at both
/// ends (one end: that value); rows left without any value are filled from the nearest filled row.
/// An all-NaN map is returned unchanged.
void fill_gaps(cv::Mat& disparity);

/// Bilateral mean filter (3.64) over a (2r+1)² window: spatial Gaussian σ_s, disparity Gaussian
/// σ_c; NaN pixels neither contribute nor change.
[[nodiscard]] cv::Mat bilateral_filter(const cv::Mat& disparity, int radius, double sigma_space,
                                       double sigma_disparity);

}  // namespace onlinesurg::stereo

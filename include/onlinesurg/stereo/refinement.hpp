#pragma once
/// Disparity refinement (Sec. 3.3.6): sub-pixel disparity from the unary costs, left-right
/// consistency (3.63, ERRATA: mean of both, invalid pixels NaN), speckle removal, gap
/// interpolation, bilateral mean filter (3.64).
/// Disparity maps are CV_32FC1 in px, NaN = invalid, left image as reference unless stated.

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/stereo/cost.hpp"

namespace onlinesurg::stereo {

/// How a label d becomes a sub-pixel disparity d + δ from the costs c₋, c₀, c₊ at d - 1, d, d + 1.
enum class SubpixelFit {
  kNone,      ///< integer labels (quantised: RMS ≈ 1/√12 ≈ 0.29 px on a slanted surface)
  kParabola,  ///< δ = (c₋ - c₊) / (2 (c₋ - 2 c₀ + c₊)): exact for costs quadratic in d (SSD)
  kEquiangular,  ///< δ = (c₋ - c₊) / (2 max(c₋ - c₀, c₊ - c₀)): exact for V-shaped costs (SAD,
                 ///< census Hamming); Shimizu & Okutomi, ICCV 2001
};
/// Parses "none", "parabola", "equiangular"; throws InvalidArgument otherwise.
[[nodiscard]] SubpixelFit parse_subpixel_fit(const std::string& name);
[[nodiscard]] std::string to_string(SubpixelFit fit);

/// The sub-pixel step. It fits the unary costs (data term + GCP prior, as the optimiser saw them),
/// not BP's beliefs: the beliefs add the smoothness messages, whose truncated linear penalty is a
/// V around the neighbours' labels and would pull δ towards the integer; the unary costs are the
/// measurement, and every optimiser (BP, α-expansion, WTA) has them. The costs are summed over a
/// (2 r + 1)² window at the centre pixel's three labels before the fit: census costs of one pixel
/// are integers of a few bits, the window averages their noise (a slanted surface keeps its mean
/// disparity: the window is symmetric). Measured on the simulated tissue at 8 mm (BP, no GCPs):
/// RMS 0.314 px integer, 0.297 / 0.227 / 0.178 / 0.148 px at r = 0 / 1 / 2 / 3 (window across
/// depth edges), 0.146 / 0.128 / 0.119 px at r = 3 / 4 / 5 with the same-surface window; the
/// parabola at r = 1 0.227 px.
struct SubpixelOptions {
  SubpixelFit fit = SubpixelFit::kEquiangular;  ///< default equiangular (census costs are L1-like)
  /// r of the (2r+1)² cost window, px; default 5, range [0, 5]. Why 5 (issue 16, BP accuracy,
  /// default pipeline, bad > 1 px / bad > 0.5 px, all pixels with GT): r = 3 → 5 takes tsukuba
  /// from 7.57 / 31.4 % to 6.02 / 29.8 %, venus from 1.32 / 4.07 % to 1.30 / 2.60 %, the tissue at
  /// 8 mm from RMS 0.146 to 0.119 px (with GCPs 0.141 → 0.116; at 12 mm 0.132 → 0.104). The fit's
  /// noise is what moves tsukuba's many labels that are off its integer ground truth by exactly 1
  /// past 1 px; a larger window averages it. Beyond 5 venus' bad > 1 px rises again (1.33 % at
  /// r = 6, 1.36 % at 7), so 5 is the largest radius that improves every scene.
  int window_radius = 5;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// δ ∈ [−0.5, 0.5] of the sub-pixel fit through the costs (−1, c_minus), (0, c0), (1, c_plus)
/// around an integer label; 0 where the fit has no minimum (flat or concave costs).
[[nodiscard]] double subpixel_offset(SubpixelFit fit, double c_minus, double c0, double c_plus);

/// Sub-pixel disparities d + δ (CV_32FC1, px) of a labelling (row-major, labels in [0, L)).
/// δ is the fit of `options` on the window-summed costs, clamped to [-0.5, 0.5] (a label the
/// optimiser moved off the data minimum by smoothness moves at most half a pixel towards it); δ is
/// 0 at the first and last label (one neighbour only) and where the fit has no minimum (the
/// parabola's curvature or the V's steeper slope is <= 0). Window pixels outside the image, and
/// those whose label differs from d by more than 1 (another surface, across a depth edge), are
/// left out.
/// Throws InvalidArgument on a size mismatch, a label outside [0, L) or invalid options.
[[nodiscard]] cv::Mat subpixel_disparity(const CostVolume& unary, const std::vector<int>& labels,
                                         const SubpixelOptions& options);

struct RefinementOptions {
  SubpixelOptions subpixel;       ///< applied to both views before the LR check (3.63)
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

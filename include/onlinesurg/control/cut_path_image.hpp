#pragma once
/// The structure to cut, extracted from the micro-camera image, dissertation Sec. 4.4.3: segment
/// the curve (a single dark or bright structure on a uniform background, Otsu threshold), thin it
/// to its skeleton (Zhang–Suen, OpenCV ximgproc), and fit a penalised regression spline y(x)
/// (P-spline: cubic B-splines on equidistant knots with a second-order difference penalty, Eilers &
/// Marx 1996, [52]); the blade deviation is then measured in px.
///
/// Not real-time (runs at the 25 frames/s vision rate, allocates). Thread safety: pure functions;
/// a PSpline is immutable after fitting.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>
#include "onlinesurg/core/enum_names.hpp"

namespace onlinesurg::control {

struct PSplineOptions {
  int segments = 20;    ///< default 20; number of equidistant knot intervals, ≥ 1
  double lambda = 1.0;  ///< default 1; smoothing weight of the difference penalty, ≥ 0
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// y(x) as a cubic B-spline on [x_min, x_max].
class PSpline {
 public:
  /// Least-squares fit of (x_i, y_i) minimising Σ(y_i − s(x_i))² + λ‖D₂c‖². Throws InvalidArgument
  /// for fewer than 4 points, non-finite values or all x equal.
  static PSpline fit(std::span<const Eigen::Vector2d> points, const PSplineOptions& options = {});
  [[nodiscard]] double operator()(double x) const;
  [[nodiscard]] double derivative(double x) const;
  [[nodiscard]] double x_min() const noexcept { return x0_; }
  [[nodiscard]] double x_max() const noexcept { return x1_; }
  [[nodiscard]] const Eigen::VectorXd& coefficients() const noexcept { return c_; }

 private:
  double x0_ = 0.0, x1_ = 1.0;
  int segments_ = 1;
  Eigen::VectorXd c_;
};

enum class CutPathStatus { kOk, kNoStructure };

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(CutPathStatus status) {
  return enum_name(status, {"ok", "no_structure"});
}

struct CutPathOptions {
  PSplineOptions spline{};
  bool dark_structure = true;    ///< default true; the structure is darker than the background
  int min_skeleton_points = 20;  ///< default 20; fewer skeleton pixels: kNoStructure, ≥ 4
  /// default 1; thin the mask on a grid this many times coarser (area-averaged), for wide
  /// structures at the vision rate: thinning costs ∝ pixels × half-width; in [1, 16]
  int thinning_downscale = 1;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct CutPathResult {
  CutPathStatus status = CutPathStatus::kNoStructure;
  PSpline spline;
  std::vector<Eigen::Vector2d> skeleton;  ///< skeleton pixels (x, y), px
  double residual_rms_px = 0.0;           ///< RMS of skeleton − spline, px
  std::string message;
};

/// Extracts the cut path from an 8-bit grey or BGR image. Throws InvalidArgument for an empty image
/// or an unsupported type; a missing structure is a status.
[[nodiscard]] CutPathResult extract_cut_path(const cv::Mat& image,
                                             const CutPathOptions& options = {});

/// Signed deviation of the blade pixel from the fitted path, px, measured along the local normal
/// (first order: (y_b − s(x_b)) / sqrt(1 + s'(x_b)²)); positive below the curve in image
/// coordinates.
[[nodiscard]] double deviation_px(const PSpline& spline, const Eigen::Vector2d& blade_px);

}  // namespace onlinesurg::control

#include "onlinesurg/control/cut_path_image.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {

bool PSplineOptions::is_valid(std::string* why) const {
  if (segments < 1 || segments > 1000)
    return invalid(why, detail::concat("segments must be in [1, 1000], got ", segments));
  if (!(lambda >= 0.0 && std::isfinite(lambda)))
    return invalid(why, detail::concat("lambda must be >= 0, got ", lambda));
  return true;
}

bool CutPathOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!spline.is_valid(&inner)) return invalid(why, "spline: " + inner);
  if (min_skeleton_points < 4) return invalid(why, "min_skeleton_points must be >= 4");
  if (thinning_downscale < 1 || thinning_downscale > 16)
    return invalid(why, "thinning_downscale must be in [1, 16]");
  return true;
}

namespace {
/// Uniform cubic B-spline basis values at local coordinate u ∈ [0, 1) of one interval.
void basis(double u, double* b) {
  const double v = 1.0 - u;
  b[0] = v * v * v / 6.0;
  b[1] = (3 * u * u * u - 6 * u * u + 4) / 6.0;
  b[2] = (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6.0;
  b[3] = u * u * u / 6.0;
}
void basis_derivative(double u, double* b) {
  const double v = 1.0 - u;
  b[0] = -v * v / 2.0;
  b[1] = (9 * u * u - 12 * u) / 6.0;
  b[2] = (-9 * u * u + 6 * u + 3) / 6.0;
  b[3] = u * u / 2.0;
}
}  // namespace

PSpline PSpline::fit(std::span<const Eigen::Vector2d> points, const PSplineOptions& options) {
  check_options(options, "PSplineOptions");
  check_argument(points.size() >= 4, "PSpline::fit: needs >= 4 points, got ", points.size());
  PSpline s;
  s.x0_ = INFINITY;
  s.x1_ = -INFINITY;
  for (const Eigen::Vector2d& p : points) {
    check_argument(p.allFinite(), "PSpline::fit: points must be finite");
    s.x0_ = std::min(s.x0_, p.x());
    s.x1_ = std::max(s.x1_, p.x());
  }
  check_argument(s.x1_ > s.x0_, "PSpline::fit: all x are equal");
  s.segments_ = options.segments;
  const int n = s.segments_ + 3;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
  const double h = (s.x1_ - s.x0_) / s.segments_;
  for (const Eigen::Vector2d& p : points) {
    const double t = (p.x() - s.x0_) / h;
    const int i = std::clamp(static_cast<int>(std::floor(t)), 0, s.segments_ - 1);
    double w[4];
    basis(t - i, w);
    for (int r = 0; r < 4; ++r) {
      b(i + r) += w[r] * p.y();
      for (int c = 0; c < 4; ++c) A(i + r, i + c) += w[r] * w[c];
    }
  }
  // Second-order difference penalty λ DᵀD (Eilers & Marx); a tiny ridge keeps empty regions
  // solvable.
  for (int k = 0; k + 2 < n; ++k) {
    const double d[3] = {1.0, -2.0, 1.0};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(k + r, k + c) += options.lambda * d[r] * d[c];
  }
  A.diagonal().array() += 1e-9;
  s.c_ = A.ldlt().solve(b);
  return s;
}

double PSpline::operator()(double x) const {
  const double h = (x1_ - x0_) / segments_;
  const double t = (std::clamp(x, x0_, x1_) - x0_) / h;
  const int i = std::clamp(static_cast<int>(std::floor(t)), 0, segments_ - 1);
  double w[4];
  basis(t - i, w);
  return w[0] * c_(i) + w[1] * c_(i + 1) + w[2] * c_(i + 2) + w[3] * c_(i + 3);
}

double PSpline::derivative(double x) const {
  const double h = (x1_ - x0_) / segments_;
  const double t = (std::clamp(x, x0_, x1_) - x0_) / h;
  const int i = std::clamp(static_cast<int>(std::floor(t)), 0, segments_ - 1);
  double w[4];
  basis_derivative(t - i, w);
  return (w[0] * c_(i) + w[1] * c_(i + 1) + w[2] * c_(i + 2) + w[3] * c_(i + 3)) / h;
}

CutPathResult extract_cut_path(const cv::Mat& image, const CutPathOptions& options) {
  check_options(options, "CutPathOptions");
  check_argument(!image.empty(), "extract_cut_path: empty image");
  check_argument(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3),
                 "extract_cut_path: expected CV_8UC1 or CV_8UC3, got type ", image.type());
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  CutPathResult result;
  double lo, hi;
  cv::minMaxLoc(grey, &lo, &hi);
  if (hi - lo < 10.0) {
    result.message = "no contrast in the image";
    return result;
  }
  cv::Mat mask;
  cv::threshold(
      grey, mask, 0, 255,
      (options.dark_structure ? cv::THRESH_BINARY_INV : cv::THRESH_BINARY) | cv::THRESH_OTSU);
  cv::Mat skeleton;
  const int f = options.thinning_downscale;
  if (f > 1 && mask.cols >= 4 * f && mask.rows >= 4 * f) {
    // Thin the area-averaged mask on an f× coarser grid (cost ∝ pixels × half-width); map the
    // skeleton pixel centres back: x = (x' + ½)f − ½.
    cv::Mat small;
    cv::resize(mask(cv::Rect(0, 0, mask.cols / f * f, mask.rows / f * f)), small,
               cv::Size(mask.cols / f, mask.rows / f), 0, 0, cv::INTER_AREA);
    cv::threshold(small, small, 127, 255, cv::THRESH_BINARY);
    cv::ximgproc::thinning(small, skeleton, cv::ximgproc::THINNING_ZHANGSUEN);
  } else {
    cv::ximgproc::thinning(mask, skeleton, cv::ximgproc::THINNING_ZHANGSUEN);
  }
  const double scale = skeleton.cols == mask.cols ? 1.0 : static_cast<double>(f);
  std::vector<cv::Point> pixels;
  cv::findNonZero(skeleton, pixels);
  for (const cv::Point& p : pixels)
    result.skeleton.emplace_back((p.x + 0.5) * scale - 0.5, (p.y + 0.5) * scale - 0.5);
  if (static_cast<int>(result.skeleton.size()) < options.min_skeleton_points) {
    result.message = "too few skeleton pixels";
    return result;
  }
  result.spline = PSpline::fit(result.skeleton, options.spline);
  double sum = 0;
  for (const Eigen::Vector2d& p : result.skeleton) sum += std::pow(p.y() - result.spline(p.x()), 2);
  result.residual_rms_px = std::sqrt(sum / static_cast<double>(result.skeleton.size()));
  result.status = CutPathStatus::kOk;
  return result;
}

double deviation_px(const PSpline& spline, const Eigen::Vector2d& blade_px) {
  const double slope = spline.derivative(blade_px.x());
  return (blade_px.y() - spline(blade_px.x())) / std::sqrt(1.0 + slope * slope);
}

}  // namespace onlinesurg::control

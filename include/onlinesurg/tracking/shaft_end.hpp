#pragma once
/// The transition between shaft and functional part: rays from inside the shaft end with an
/// adaptive gradient threshold (3.26)-(3.27) on the colour gradient (BGR distance; the text's
/// intensity gradient misses a shaft as bright as the tissue), a RANSAC line (3.28)-(3.29) through
/// the features, and its intersection with the shaft axis, which gives tx, ty.
///
/// Thread safety: free functions without shared state.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "onlinesurg/tracking/shaft_model.hpp"

namespace onlinesurg::tracking {

/// The implicit line θ1·x + θ2·y + θ3 = 0 of (3.28), normalised so that θ1² + θ2² = 1.
struct ImplicitLine {
  Eigen::Vector3d theta = {1.0, 0.0, 0.0};
  /// Unsigned distance of a point, the summand of (3.29).
  [[nodiscard]] double distance(const Eigen::Vector2d& p) const {
    return std::abs(theta[0] * p.x() + theta[1] * p.y() + theta[2]);
  }
  /// The line through two distinct points.
  [[nodiscard]] static ImplicitLine through(const Eigen::Vector2d& p, const Eigen::Vector2d& q);
};

struct RansacLineOptions {
  int max_iterations = 200;          ///< default 200; upper bound on random samples, ≥ 1
  double inlier_threshold_px = 1.5;  ///< default 1.5 px; inlier distance, > 0
  double confidence =
      0.999;               ///< default 0.999; stop when this sure of an outlier-free sample, (0, 1)
  int min_inliers = 3;     ///< default 3; fewer inliers is no line, ≥ 2
  std::uint64_t seed = 1;  ///< default 1; the samples are reproducible

  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct RansacLineResult {
  bool found = false;
  ImplicitLine line;         ///< total least squares refit over the inliers
  std::vector<char> inlier;  ///< per input point
  int inliers = 0;
  double error = 0.0;  ///< (3.29) summed over the inliers, px
  int iterations = 0;
};

/// RANSAC line fit (Fischler & Bolles 1981) with an adaptive number of iterations and a total
/// least squares refit. Non-finite points are never inliers. Throws InvalidArgument for invalid
/// options.
[[nodiscard]] RansacLineResult fit_line_ransac(std::span<const Eigen::Vector2d> points,
                                               const RansacLineOptions& options = {});
/// The same fit into `result`, reusing its inlier buffer (no allocation once it has the capacity).
void fit_line_ransac(std::span<const Eigen::Vector2d> points, const RansacLineOptions& options,
                     RansacLineResult& result);

struct ShaftEndOptions {
  int rays = 9;                   ///< default 9; N of (3.26), ≥ 2
  double ray_span = 0.75;         ///< default 0.75; rays cover ±ray_span·hx across, (0, 1]
  double start_inside_px = 22.0;  ///< default 22 px; rays start this far inside the model end, ≥ 0
  double search_length_px = 44.0;  ///< default 44 px; L of (3.26), > 0
  double step_px = 1.0;            ///< default 1 px; sampling distance L/l along a ray, > 0
  double threshold_min = 10.0;     ///< default 10 (BGR distance per px); lower bound of φ_n, > 0
  double threshold_ratio =
      0.5;  ///< default 0.5; φ_n = ratio·mean peak of the preceding rays, (0, 1]
  double search_slack_px = 12.0;  ///< default 12 px; L_n = mean found distance + slack, > 0
  double blur_sigma = 1.0;        ///< default 1 px; Gaussian pre-filter, ≥ 0
  double max_tilt = 0.6;  ///< default 0.6; |cos| between line and axis must stay below, (0, 1]
  /// default true: the end seen in the image is the near half of the distal rim, an ellipse
  /// (semi-axes hx across, b ≥ 0 along the axis) that bulges towards the functional part by
  /// b = r·sin(tilt into depth) (12 px for a PAL shaft 27° into depth, issue 17); the features
  /// are fitted by u(o) = c + b·√(1 − (o/hx)²) and (tx, ty) is the rim's centre c, where the
  /// kinematic prediction puts it. false: where the RANSAC line crosses the axis (3.28)-(3.29).
  bool rim_arc = true;
  RansacLineOptions ransac;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct ShaftEndResult {
  bool found = false;
  Eigen::Vector2d end = Eigen::Vector2d::Zero();  ///< px, new (tx, ty)
  ImplicitLine line;
  std::vector<Eigen::Vector2d> features;  ///< f_n of (3.27), rays without one omitted
  int inliers = 0;
  double bulge_px = 0.0;  ///< b of the rim arc (0 without rim_arc)
};

/// Finds the shaft end along the axis of `s` in `image` (CV_8UC3 BGR). Throws InvalidArgument for
/// invalid options or another image type; an end it cannot find is `found == false`.
[[nodiscard]] ShaftEndResult detect_shaft_end(const cv::Mat& image, const ShaftState& s,
                                              const ShaftEndOptions& options = {});

/// Buffers of detect_shaft_end, reused from call to call: the blurred colour ROI (grown when a
/// larger ROI comes), the Gaussian kernel, the gradient profile, the features and the RANSAC
/// inliers. Once they have grown, a call allocates nothing.
struct ShaftEndWorkspace {
  cv::Mat colour;   ///< CV_32FC3, at least the ROI size
  cv::Mat scratch;  ///< CV_32FC3, horizontal blur pass
  std::vector<float> kernel;
  double kernel_sigma = -1.0;
  std::vector<double> grad;
  RansacLineResult ransac;
  ShaftEndResult result;
};
/// Separable Gaussian blur of a CV_32FC3 image in place, cv::GaussianBlur(Size(0, 0), σ) with its
/// default reflect-101 border, through `scratch` (same size and type); the kernel is rebuilt only
/// when σ ≠ `kernel_sigma`. Allocation free once `kernel` has its size. Throws InvalidArgument
/// for other types or sizes.
void gaussian_blur_reflect101(cv::Mat& image, cv::Mat& scratch, double sigma,
                              std::vector<float>& kernel, double& kernel_sigma);

/// detect_shaft_end with reused buffers; the result lives in `workspace` until the next call.
/// The Gaussian pre-filter is a separable 9-tap (σ = 1) kernel with reflect-101 borders, as
/// cv::GaussianBlur computes it.
const ShaftEndResult& detect_shaft_end(const cv::Mat& image, const ShaftState& s,
                                       const ShaftEndOptions& options,
                                       ShaftEndWorkspace& workspace);

}  // namespace onlinesurg::tracking

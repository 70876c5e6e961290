#include "onlinesurg/tracking/shaft_end.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::tracking {

ImplicitLine ImplicitLine::through(const Eigen::Vector2d& p, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = q - p;
  const double len = d.norm();
  ImplicitLine line;
  if (!(len > 0.0)) return line;
  const Eigen::Vector2d n(-d.y() / len, d.x() / len);
  line.theta = {n.x(), n.y(), -n.dot(p)};
  return line;
}

bool RansacLineOptions::is_valid(std::string* why) const {
  if (max_iterations < 1) return invalid(why, "max_iterations must be >= 1");
  if (!(inlier_threshold_px > 0.0)) return invalid(why, "inlier_threshold_px must be > 0");
  if (!(confidence > 0.0 && confidence < 1.0)) return invalid(why, "confidence must be in (0, 1)");
  if (min_inliers < 2) return invalid(why, "min_inliers must be >= 2");
  return true;
}

RansacLineResult fit_line_ransac(std::span<const Eigen::Vector2d> points,
                                 const RansacLineOptions& options) {
  RansacLineResult result;
  fit_line_ransac(points, options, result);
  return result;
}

void fit_line_ransac(std::span<const Eigen::Vector2d> points, const RansacLineOptions& options,
                     RansacLineResult& result) {
  check_options(options, "RansacLineOptions");
  result.found = false;
  result.line = ImplicitLine{};
  result.inliers = 0;
  result.error = 0.0;
  result.iterations = 0;
  const std::size_t n = points.size();
  result.inlier.assign(n, 0);
  if (n < 2) return;
  Random rng(options.seed);
  int best = -1;
  ImplicitLine best_line;
  int needed = options.max_iterations;
  for (int it = 0; it < needed && it < options.max_iterations; ++it) {
    result.iterations = it + 1;
    const std::size_t i = rng.index(n);
    std::size_t j = rng.index(n - 1);
    if (j >= i) ++j;
    if (!points[i].allFinite() || !points[j].allFinite() || (points[i] - points[j]).norm() < 1e-9)
      continue;
    const ImplicitLine line = ImplicitLine::through(points[i], points[j]);
    int count = 0;
    for (const auto& p : points)
      count += p.allFinite() && line.distance(p) <= options.inlier_threshold_px;
    if (count > best) {
      best = count;
      best_line = line;
      // Adaptive bound: k = log(1 − p) / log(1 − w²).
      const double w = static_cast<double>(count) / static_cast<double>(n);
      const double denom = std::log(std::max(1e-12, 1.0 - w * w));
      if (denom < 0.0)
        needed =
            std::min(options.max_iterations,
                     static_cast<int>(std::ceil(std::log(1.0 - options.confidence) / denom)) + 1);
    }
  }
  if (best < options.min_inliers) return;
  // Total least squares over the inliers, then the inlier set of the refined line.
  ImplicitLine line = best_line;
  for (int refine = 0; refine < 2; ++refine) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    int count = 0;
    for (const auto& p : points) {
      if (p.allFinite() && line.distance(p) <= options.inlier_threshold_px) {
        mean += p;
        ++count;
      }
    }
    if (count < 2) break;
    mean /= count;
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (const auto& p : points) {
      if (p.allFinite() && line.distance(p) <= options.inlier_threshold_px)
        scatter += (p - mean) * (p - mean).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
    const Eigen::Vector2d normal = eig.eigenvectors().col(0);
    ImplicitLine refined;
    refined.theta = {normal.x(), normal.y(), -normal.dot(mean)};
    line = refined;
  }
  result.line = line;
  for (std::size_t k = 0; k < n; ++k) {
    const bool in =
        points[k].allFinite() && line.distance(points[k]) <= options.inlier_threshold_px;
    result.inlier[k] = in ? 1 : 0;
    if (in) {
      ++result.inliers;
      result.error += line.distance(points[k]);  // (3.29)
    }
  }
  result.found = result.inliers >= options.min_inliers;
}

bool ShaftEndOptions::is_valid(std::string* why) const {
  if (rays < 2) return invalid(why, "rays must be >= 2");
  if (!(ray_span > 0.0 && ray_span <= 1.0)) return invalid(why, "ray_span must be in (0, 1]");
  if (!(start_inside_px >= 0.0)) return invalid(why, "start_inside_px must be >= 0");
  if (!(search_length_px > 0.0)) return invalid(why, "search_length_px must be > 0");
  if (!(step_px > 0.0)) return invalid(why, "step_px must be > 0");
  if (!(threshold_min > 0.0)) return invalid(why, "threshold_min must be > 0");
  if (!(threshold_ratio > 0.0 && threshold_ratio <= 1.0))
    return invalid(why, "threshold_ratio must be in (0, 1]");
  if (!(search_slack_px > 0.0)) return invalid(why, "search_slack_px must be > 0");
  if (!(blur_sigma >= 0.0)) return invalid(why, "blur_sigma must be >= 0");
  if (!(max_tilt > 0.0 && max_tilt <= 1.0)) return invalid(why, "max_tilt must be in (0, 1]");
  return ransac.is_valid(why);
}

ShaftEndResult detect_shaft_end(const cv::Mat& image, const ShaftState& s,
                                const ShaftEndOptions& options) {
  ShaftEndWorkspace workspace;
  return detect_shaft_end(image, s, options, workspace);
}

namespace {

// Separable Gaussian of a CV_32FC3 image in place (reflect-101 borders, cv::GaussianBlur's
// kernel size for float images), through `scratch`; no allocation once the buffers are sized.
void gaussian_blur_in_place(cv::Mat& img, cv::Mat& scratch, const std::vector<float>& k) {
  const int R = static_cast<int>(k.size() / 2), W = img.cols, H = img.rows;
  auto reflect = [](int i, int n) {
    if (n == 1) return 0;
    while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
    return i;
  };
  for (int y = 0; y < H; ++y) {
    const auto* src = img.ptr<cv::Vec3f>(y);
    auto* dst = scratch.ptr<cv::Vec3f>(y);
    for (int x = 0; x < W; ++x) {
      cv::Vec3f acc(0, 0, 0);
      for (int j = -R; j <= R; ++j)
        acc += k[static_cast<std::size_t>(j + R)] * src[reflect(x + j, W)];
      dst[x] = acc;
    }
  }
  for (int y = 0; y < H; ++y) {
    auto* dst = img.ptr<cv::Vec3f>(y);
    for (int x = 0; x < W; ++x) {
      cv::Vec3f acc(0, 0, 0);
      for (int j = -R; j <= R; ++j)
        acc += k[static_cast<std::size_t>(j + R)] * scratch.ptr<cv::Vec3f>(reflect(y + j, H))[x];
      dst[x] = acc;
    }
  }
}

}  // namespace

void gaussian_blur_reflect101(cv::Mat& image, cv::Mat& scratch, double sigma,
                              std::vector<float>& kernel, double& kernel_sigma) {
  check_argument(
      image.type() == CV_32FC3 && scratch.type() == CV_32FC3 && scratch.size() == image.size(),
      "gaussian_blur_reflect101: image and scratch must be CV_32FC3 of one size");
  check_argument(sigma > 0.0 && std::isfinite(sigma),
                 "gaussian_blur_reflect101: sigma must be > 0");
  if (kernel_sigma != sigma || kernel.empty()) {
    // cv::GaussianBlur's size for float images: round(σ·8 + 1) | 1 taps.
    const int taps = static_cast<int>(std::lround(sigma * 8.0 + 1.0)) | 1;
    kernel.resize(static_cast<std::size_t>(taps));
    double sum = 0.0;
    for (int i = 0; i < taps; ++i) {
      const double x = i - (taps - 1) / 2.0;
      const double v = std::exp(-x * x / (2.0 * sigma * sigma));
      kernel[static_cast<std::size_t>(i)] = static_cast<float>(v);
      sum += v;
    }
    for (float& v : kernel) v = static_cast<float>(v / sum);
    kernel_sigma = sigma;
  }
  gaussian_blur_in_place(image, scratch, kernel);
}

namespace {

// A view of `buffer` of the given size, growing the buffer (at least 128², with 50 % headroom)
// when it is too small, so that a slowly growing ROI reallocates rarely.
cv::Mat view_of(cv::Mat& buffer, int rows, int cols) {
  if (buffer.empty() || buffer.rows < rows || buffer.cols < cols) {
    const int r = buffer.empty() ? 0 : buffer.rows, c = buffer.empty() ? 0 : buffer.cols;
    buffer.create(std::max({128, r, rows + rows / 2}), std::max({128, c, cols + cols / 2}),
                  CV_32FC3);
  }
  return buffer(cv::Rect(0, 0, cols, rows));
}

/// The region of interest covering every search ray (padded for the blur), clipped to the image.
cv::Rect search_roi(const ShaftState& s, const ShaftEndOptions& options, const cv::Mat& image) {
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const double side : {-1.0, 1.0}) {
    for (const double along :
         {options.start_inside_px, options.start_inside_px - options.search_length_px}) {
      const Eigen::Vector2d p = t + along * a + side * options.ray_span * s.hx * n;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  const int pad = 4 + static_cast<int>(std::ceil(3 * options.blur_sigma));
  return cv::Rect(cv::Point(static_cast<int>(std::floor(lo.x())) - pad,
                            static_cast<int>(std::floor(lo.y())) - pad),
                  cv::Point(static_cast<int>(std::ceil(hi.x())) + pad,
                            static_cast<int>(std::ceil(hi.y())) + pad)) &
         cv::Rect(0, 0, image.cols, image.rows);
}

/// The blurred colour ROI; colour edges use the Euclidean BGR difference, so a shaft whose grey
/// level equals the tissue's (green, red-brown) still shows its end.
class ColourRoi {
 public:
  ColourRoi(const cv::Mat& image, const cv::Rect& roi, double blur_sigma, ShaftEndWorkspace& ws)
      : roi_(roi), colour_(view_of(ws.colour, roi.height, roi.width)) {
    image(roi).convertTo(colour_, CV_32FC3);
    if (blur_sigma > 0.0) {
      cv::Mat scratch = view_of(ws.scratch, roi.height, roi.width);
      gaussian_blur_reflect101(colour_, scratch, blur_sigma, ws.kernel, ws.kernel_sigma);
    }
  }

  /// Bilinear colour at image point p; false outside the ROI.
  bool value(const Eigen::Vector2d& p, Eigen::Vector3d* out) const {
    const double x = p.x() - roi_.x, y = p.y() - roi_.y;
    if (!(x >= 0.0 && y >= 0.0 && x < colour_.cols - 1.001 && y < colour_.rows - 1.001))
      return false;
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    const double fx = x - x0, fy = y - y0;
    const auto* r0 = colour_.ptr<cv::Vec3f>(y0) + x0;
    const auto* r1 = colour_.ptr<cv::Vec3f>(y0 + 1) + x0;
    for (int c = 0; c < 3; ++c) {
      (*out)[c] = (1 - fy) * (r0[0][c] + fx * (r0[1][c] - r0[0][c])) +
                  fy * (r1[0][c] + fx * (r1[1][c] - r1[0][c]));
    }
    return true;
  }

 private:
  cv::Rect roi_;
  cv::Mat colour_;
};

/// The colour gradient profile along one ray (3.26) into `grad` (steps + 1 entries).
struct RayProfile {
  double peak = 0.0;  ///< largest gradient
  int valid = 0;      ///< samples inside the ROI
};

RayProfile ray_profile(const ColourRoi& colour, const Eigen::Vector2d& start,
                       const Eigen::Vector2d& dir, int steps, double step_px,
                       std::vector<double>& grad) {
  RayProfile out;
  for (int l = 0; l <= steps; ++l) {
    const Eigen::Vector2d p = start + (l * step_px) * dir;  // (3.26)
    Eigen::Vector3d v0, v1;
    if (colour.value(p - dir, &v0) && colour.value(p + dir, &v1)) {
      grad[static_cast<std::size_t>(l)] = 0.5 * (v1 - v0).norm();
      ++out.valid;
    } else {
      grad[static_cast<std::size_t>(l)] = 0.0;
    }
    out.peak = std::max(out.peak, grad[static_cast<std::size_t>(l)]);
  }
  return out;
}

/// Distance along the ray of the first edge above `phi` within `max_d` px: the local maximum it
/// climbs to, refined by a parabola through its neighbours; negative when there is none.
double first_edge(const std::vector<double>& grad, int steps, double step_px, double phi,
                  double max_d) {
  for (int l = 0; l <= steps && l * step_px <= max_d; ++l) {
    if (grad[static_cast<std::size_t>(l)] <= phi) continue;
    int m = l;  // climb to the local maximum of the edge
    while (m + 1 <= steps &&
           grad[static_cast<std::size_t>(m + 1)] >= grad[static_cast<std::size_t>(m)])
      ++m;
    // Sub-pixel: parabola through the maximum and its neighbours.
    double frac = 0.0;
    if (m > 0 && m < steps) {
      const double g0 = grad[static_cast<std::size_t>(m - 1)],
                   g1 = grad[static_cast<std::size_t>(m)],
                   g2 = grad[static_cast<std::size_t>(m + 1)];
      const double den = g0 - 2 * g1 + g2;
      if (den < 0.0) frac = std::clamp(0.5 * (g0 - g2) / den, -0.5, 0.5);
    }
    return (m + frac) * step_px;
  }
  return -1.0;
}

/// Edge features along `options.rays` rays across the shaft end, with the adaptive threshold
/// and search length from the preceding rays (3.27).
void collect_edge_features(const ColourRoi& colour, const ShaftState& s,
                           const ShaftEndOptions& options, ShaftEndWorkspace& workspace) {
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  const Eigen::Vector2d dir = -a;  // from the shaft towards the functional part
  const int steps = static_cast<int>(options.search_length_px / options.step_px);
  double peak_sum = 0.0, found_sum = 0.0;
  int peak_count = 0, found_count = 0;
  std::vector<double>& grad = workspace.grad;
  grad.resize(static_cast<std::size_t>(steps + 1));
  for (int r = 0; r < options.rays; ++r) {
    const double offset = options.ray_span * s.hx * (2.0 * r / (options.rays - 1) - 1.0);
    const Eigen::Vector2d start = t + options.start_inside_px * a + offset * n;
    const RayProfile profile = ray_profile(colour, start, dir, steps, options.step_px, grad);
    if (profile.valid == 0) continue;
    const double ref = peak_count > 0 ? peak_sum / peak_count : profile.peak;
    const double phi = std::max(options.threshold_min, options.threshold_ratio * ref);
    const double max_d =
        found_count > 0
            ? std::min(options.search_length_px, found_sum / found_count + options.search_slack_px)
            : options.search_length_px;
    peak_sum += profile.peak;
    ++peak_count;
    const double d = first_edge(grad, steps, options.step_px, phi, max_d);
    if (d < 0.0) continue;
    workspace.result.features.push_back(start + d * dir);
    found_sum += d;
    ++found_count;
  }
}

/// Least-squares fit of the rim arc u = c + b·w (w = √(1 − (o/hx)²), b ≥ 0) to the features whose
/// residual under `previous` (c, b) is at most `gate` (all when gate < 0); the number used.
int fit_rim_arc(const std::vector<Eigen::Vector2d>& features, const ShaftState& s, double gate,
                double& c, double& b) {
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  double sn = 0, sw = 0, sww = 0, su = 0, swu = 0;
  const double c0 = c, b0 = b;
  for (const Eigen::Vector2d& p : features) {
    const double u = (t - p).dot(a);  // beyond t towards the functional part
    const double o = (p - t).dot(n) / s.hx;
    const double w = std::sqrt(std::max(0.0, 1.0 - o * o));
    if (gate >= 0.0 && std::abs(c0 + b0 * w - u) > gate) continue;
    sn += 1;
    sw += w;
    sww += w * w;
    su += u;
    swu += w * u;
  }
  if (sn < 1) return 0;
  const double det = sn * sww - sw * sw;
  b = det > 1e-9 * sn * sn ? (sn * swu - sw * su) / det : 0.0;
  if (b < 0.0) b = 0.0;
  c = (su - b * sw) / sn;
  return static_cast<int>(sn);
}

}  // namespace

const ShaftEndResult& detect_shaft_end(const cv::Mat& image, const ShaftState& s,
                                       const ShaftEndOptions& options,
                                       ShaftEndWorkspace& workspace) {
  check_options(options, "ShaftEndOptions");
  check_argument(image.empty() || image.type() == CV_8UC3,
                 "detect_shaft_end: image must be CV_8UC3, got type ", image.type());
  ShaftEndResult& result = workspace.result;
  result.found = false;
  result.end = Eigen::Vector2d::Zero();
  result.line = ImplicitLine{};
  result.features.clear();
  result.inliers = 0;
  if (image.empty() || !s.finite() || !(s.hx > 0.0)) return result;
  const cv::Rect roi = search_roi(s, options, image);
  if (roi.width < 4 || roi.height < 4) return result;
  const ColourRoi colour(image, roi, options.blur_sigma, workspace);
  collect_edge_features(colour, s, options, workspace);
  if (static_cast<int>(result.features.size()) < options.ransac.min_inliers) return result;
  RansacLineResult& line = workspace.ransac;
  fit_line_ransac(result.features, options.ransac, line);  // (3.28)-(3.29)
  if (!line.found) return result;
  const Eigen::Vector2d a = s.axis(), t = s.end();
  const Eigen::Vector2d normal(line.line.theta[0], line.line.theta[1]);
  const double along = normal.dot(a);
  // The end line runs across the shaft: its normal is close to the axis.
  if (std::sqrt(std::max(0.0, 1.0 - along * along)) > options.max_tilt || std::abs(along) < 1e-6)
    return result;
  const double lambda = -(normal.dot(t) + line.line.theta[2]) / along;
  result.end = t + lambda * a;
  if (options.rim_arc) {
    double c = 0.0, b = 0.0;
    fit_rim_arc(result.features, s, -1.0, c, b);
    const double c_all = c, b_all = b;
    // One robust pass: refit without the features the first fit misses by more than 2 gates.
    if (fit_rim_arc(result.features, s, 2.0 * options.ransac.inlier_threshold_px, c, b) <
        options.ransac.min_inliers) {
      c = c_all;
      b = b_all;
    }
    result.end = t - c * a;
    result.bulge_px = b;
  }
  result.line = line.line;
  result.inliers = line.inliers;
  result.found = result.end.allFinite();
  return result;
}

}  // namespace onlinesurg::tracking

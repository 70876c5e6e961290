#include "onlinesurg/control/structure_extraction.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::control {

bool StructureExtractionOptions::is_valid(std::string* why) const {
  if (!(smoothing_px > 0.0 && smoothing_px <= 50.0))
    return invalid(why, detail::concat("smoothing_px must be in (0, 50], got ", smoothing_px));
  if (!(background_px > smoothing_px && background_px <= 200.0))
    return invalid(
        why, detail::concat("background_px must be in (smoothing_px, 200], got ", background_px));
  if (!(threshold > 0.0 && threshold < 1.0))
    return invalid(why, detail::concat("threshold must be in (0, 1), got ", threshold));
  if (!(min_background >= 0.0 && min_background < 1.0))
    return invalid(why, detail::concat("min_background must be in [0, 1), got ", min_background));
  if (envelope_px < 0 || envelope_px > 20) return invalid(why, "envelope_px must be in [0, 20]");
  if (min_area_px < 1) return invalid(why, "min_area_px must be >= 1");
  if (min_length_px < 4) return invalid(why, "min_length_px must be >= 4");
  if (profile_radius_px < 1 || profile_radius_px > 50)
    return invalid(why, "profile_radius_px must be in [1, 50]");
  if (!(spacing_px >= 0.5 && spacing_px <= 50.0))
    return invalid(why, detail::concat("spacing_px must be in [0.5, 50], got ", spacing_px));
  if (!(path_smoothing >= 0.0 && path_smoothing <= 50.0))
    return invalid(why, detail::concat("path_smoothing must be in [0, 50], got ", path_smoothing));
  if (disparity_radius_px < 0 || disparity_radius_px > 20)
    return invalid(why, "disparity_radius_px must be in [0, 20]");
  if (!(depth_smoothing >= 0.0 && depth_smoothing <= 100.0))
    return invalid(why,
                   detail::concat("depth_smoothing must be in [0, 100], got ", depth_smoothing));
  if (!(outlier_factor > 0.0 && std::isfinite(outlier_factor)))
    return invalid(why, "outlier_factor must be finite and > 0");
  if (!(min_planarity >= 0.0 && min_planarity < 1.0))
    return invalid(why, detail::concat("min_planarity must be in [0, 1), got ", min_planarity));
  return true;
}

namespace {

/// Local mean / background mean of the grey image, and the mask of the largest dark component.
cv::Mat segment(const cv::Mat& left, const StructureExtractionOptions& o, cv::Mat& ratio) {
  cv::Mat grey;
  if (left.channels() == 3) {
    cv::cvtColor(left, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = left;
  }
  grey.convertTo(grey, CV_32F);
  if (o.envelope_px > 0) {  // the lit envelope: the brightest cell near each pixel
    const int k = 2 * o.envelope_px + 1;
    cv::dilate(grey, grey, cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k}));
  }
  cv::Mat local, background;
  cv::GaussianBlur(grey, local, cv::Size(), o.smoothing_px, o.smoothing_px, cv::BORDER_REFLECT);
  cv::GaussianBlur(local, background, cv::Size(), o.background_px, o.background_px,
                   cv::BORDER_REFLECT);
  double max_bg = 0.0;
  cv::minMaxLoc(background, nullptr, &max_bg);
  const float floor = static_cast<float>(std::max(o.min_background * max_bg, 1e-6));
  ratio = cv::Mat(grey.size(), CV_32F);
  cv::Mat mask = cv::Mat::zeros(grey.size(), CV_8U);
  for (int y = 0; y < grey.rows; ++y) {
    for (int x = 0; x < grey.cols; ++x) {
      const float b = background.at<float>(y, x);
      const float r = b > floor ? local.at<float>(y, x) / b : 1.0f;
      ratio.at<float>(y, x) = r;
      if (r < o.threshold) mask.at<std::uint8_t>(y, x) = 255;
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area > best_area) best = i, best_area = area;
  }
  if (best_area < o.min_area_px) return cv::Mat::zeros(grey.size(), CV_8U);
  return labels == best;
}

/// The longest 8-connected path of a skeleton (two breadth-first searches: the farthest pixel
/// from any pixel is an end of the longest path of a tree), as pixel centres.
std::vector<Eigen::Vector2d> longest_path(const cv::Mat& skeleton) {
  std::vector<cv::Point> pixels;
  cv::findNonZero(skeleton, pixels);
  if (pixels.empty()) return {};
  cv::Mat index(skeleton.size(), CV_32S, cv::Scalar(-1));
  for (std::size_t i = 0; i < pixels.size(); ++i) index.at<int>(pixels[i]) = static_cast<int>(i);
  std::vector<int> parent(pixels.size());
  const auto bfs = [&](int from) {
    std::fill(parent.begin(), parent.end(), -2);
    std::deque<int> queue{from};
    parent[static_cast<std::size_t>(from)] = -1;
    int last = from;
    while (!queue.empty()) {
      last = queue.front();
      queue.pop_front();
      const cv::Point p = pixels[static_cast<std::size_t>(last)];
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const cv::Point q(p.x + dx, p.y + dy);
          if (q.x < 0 || q.y < 0 || q.x >= skeleton.cols || q.y >= skeleton.rows) continue;
          const int k = index.at<int>(q);
          if (k < 0 || parent[static_cast<std::size_t>(k)] != -2) continue;
          parent[static_cast<std::size_t>(k)] = last;
          queue.push_back(k);
        }
      }
    }
    return last;  // breadth-first: the last visited is the farthest in hops
  };
  const int a = bfs(bfs(0));
  std::vector<Eigen::Vector2d> path;
  for (int k = a; k >= 0; k = parent[static_cast<std::size_t>(k)])
    path.emplace_back(pixels[static_cast<std::size_t>(k)].x, pixels[static_cast<std::size_t>(k)].y);
  return path;
}

float bilinear(const cv::Mat& image, double x, double y) {
  x = std::clamp(x, 0.0, image.cols - 1.001);
  y = std::clamp(y, 0.0, image.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const auto ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const float* r0 = image.ptr<float>(y0);
  const float* r1 = image.ptr<float>(y0 + 1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) +
         ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

/// Moves every point to the darkness centroid of its normal profile (weights threshold − ratio
/// where positive, samples every 0.5 px over ±radius).
std::vector<Eigen::Vector2d> refine(const std::vector<Eigen::Vector2d>& path, const cv::Mat& ratio,
                                    const StructureExtractionOptions& o) {
  std::vector<Eigen::Vector2d> out(path.size());
  const auto n = static_cast<long>(path.size());
  for (long i = 0; i < n; ++i) {
    const Eigen::Vector2d d = path[static_cast<std::size_t>(std::min(n - 1, i + 3))] -
                              path[static_cast<std::size_t>(std::max(0L, i - 3))];
    const Eigen::Vector2d& p = path[static_cast<std::size_t>(i)];
    out[static_cast<std::size_t>(i)] = p;
    if (d.norm() == 0.0) continue;
    const Eigen::Vector2d normal(-d.y() / d.norm(), d.x() / d.norm());
    double sw = 0.0, sws = 0.0;
    for (double s = -o.profile_radius_px; s <= o.profile_radius_px + 1e-9; s += 0.5) {
      const Eigen::Vector2d q = p + s * normal;
      const double w = std::max(0.0, o.threshold - bilinear(ratio, q.x(), q.y()));
      sw += w;
      sws += w * s;
    }
    if (sw > 0.0) out[static_cast<std::size_t>(i)] = p + (sws / sw) * normal;
  }
  return out;
}

/// Resampled every `step` along the polyline's arc length.
std::vector<Eigen::Vector2d> resample(const std::vector<Eigen::Vector2d>& p, double step) {
  std::vector<Eigen::Vector2d> out{p.front()};
  double carried = 0.0;  // arc length since the last output sample
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double seg = (p[i] - p[i - 1]).norm();
    double at = step - carried;
    while (at <= seg) {
      out.push_back(p[i - 1] + (at / seg) * (p[i] - p[i - 1]));
      at += step;
    }
    carried = seg - (at - step);
  }
  if ((p.back() - out.back()).norm() > 0.25 * step) out.push_back(p.back());
  return out;
}

/// Local linear smoothing along the index (a Gaussian-weighted straight-line fit around each
/// entry, σ in samples, evaluated there): unlike a moving average it leaves linear trends
/// unbiased, also at the ends where the window is one-sided. Entries where `valid` is false are
/// left out of every fit; an entry without a valid neighbour stays `nan`.
template <class T>
std::vector<T> smooth(const std::vector<T>& v, const std::vector<bool>& valid, double sigma,
                      const T& nan) {
  std::vector<T> out(v.size(), nan);
  const auto n = static_cast<long>(v.size());
  const long h = sigma > 0.0 ? static_cast<long>(std::ceil(3.0 * sigma)) : 0;
  for (long i = 0; i < n; ++i) {
    double s0 = 0.0, s1 = 0.0, s2 = 0.0;
    T t0 = v[static_cast<std::size_t>(i)] * 0.0, t1 = t0;
    for (long j = std::max(0L, i - h); j <= std::min(n - 1, i + h); ++j) {
      if (!valid[static_cast<std::size_t>(j)]) continue;
      const auto k = static_cast<double>(j - i);
      const double w = sigma > 0.0 ? std::exp(-0.5 * k * k / (sigma * sigma)) : 1.0;
      s0 += w;
      s1 += w * k;
      s2 += w * k * k;
      t0 = t0 + w * v[static_cast<std::size_t>(j)];
      t1 = t1 + (w * k) * v[static_cast<std::size_t>(j)];
    }
    if (!(s0 > 0.0)) continue;
    const double det = s0 * s2 - s1 * s1;
    if (det > 1e-9 * s0 * s0) {
      out[static_cast<std::size_t>(i)] = (s2 * t0 - s1 * t1) / det;
    } else {
      out[static_cast<std::size_t>(i)] = t0 / s0;
    }
  }
  return out;
}

/// Median of the positive finite disparities in the window; NaN when none.
double window_disparity(const cv::Mat& disparity, const Eigen::Vector2d& p, int r) {
  std::vector<float> values;
  const int cx = static_cast<int>(std::lround(p.x())), cy = static_cast<int>(std::lround(p.y()));
  for (int y = std::max(0, cy - r); y <= std::min(disparity.rows - 1, cy + r); ++y) {
    for (int x = std::max(0, cx - r); x <= std::min(disparity.cols - 1, cx + r); ++x) {
      const float d = disparity.at<float>(y, x);
      if (std::isfinite(d) && d > 0.0f) values.push_back(d);
    }
  }
  if (values.empty()) return std::nan("");
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

/// Least-squares plane of the points: {centroid, unit normal, eigenvalues ascending}.
struct Plane {
  Eigen::Vector3d centroid, normal;
  Eigen::Vector3d eigenvalues;
};
Plane fit_plane(const std::vector<Eigen::Vector3d>& points) {
  Plane plane;
  plane.centroid.setZero();
  for (const auto& p : points) plane.centroid += p;
  plane.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const auto& p : points) c += (p - plane.centroid) * (p - plane.centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c / static_cast<double>(points.size()));
  plane.normal = eig.eigenvectors().col(0);
  plane.eigenvalues = eig.eigenvalues();
  return plane;
}

/// The ordered, sub-pixel, smoothed centre line of the mask; empty when too short.
std::vector<Eigen::Vector2d> centre_line(const cv::Mat& mask, const cv::Mat& ratio,
                                         const StructureExtractionOptions& o) {
  cv::Mat skeleton;
  cv::ximgproc::thinning(mask, skeleton, cv::ximgproc::THINNING_ZHANGSUEN);
  const std::vector<Eigen::Vector2d> ordered = longest_path(skeleton);
  if (ordered.size() < 4) return {};
  double length = 0.0;
  for (std::size_t i = 1; i < ordered.size(); ++i) length += (ordered[i] - ordered[i - 1]).norm();
  if (length < o.min_length_px) return {};
  const std::vector<Eigen::Vector2d> sampled = resample(refine(ordered, ratio, o), o.spacing_px);
  return smooth(sampled, std::vector<bool>(sampled.size(), true), o.path_smoothing,
                Eigen::Vector2d(Eigen::Vector2d::Constant(std::nan(""))));
}

/// Triangulates the centre line with smoothed depth; drops points without any depth.
void triangulate(StructureExtractionResult& r, const cv::Mat& disparity, const RectifiedCamera& cam,
                 const StructureExtractionOptions& o) {
  const camera::Intrinsics& K = cam.intrinsics;
  std::vector<double> z(r.centreline_px.size());
  std::vector<bool> valid(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) {
    const double d = window_disparity(disparity, r.centreline_px[i], o.disparity_radius_px);
    valid[i] = std::isfinite(d);
    z[i] = valid[i] ? camera::depth_from_disparity(K.fx, cam.baseline_mm, d) : 0.0;
  }
  const std::vector<double> zs = smooth(z, valid, o.depth_smoothing, std::nan(""));
  std::vector<Eigen::Vector2d> kept;
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!std::isfinite(zs[i])) continue;
    const Eigen::Vector2d& u = r.centreline_px[i];
    r.points_cam.emplace_back((u.x() - K.cx) / K.fx * zs[i], (u.y() - K.cy) / K.fy * zs[i], zs[i]);
    kept.push_back(u);
  }
  r.centreline_px = std::move(kept);
}

/// Plane fit with one pass of outlier rejection, the cut frame and the planar path.
void fit_cut_plane(StructureExtractionResult& r, const StructureExtractionOptions& o) {
  Plane plane = fit_plane(r.points_cam);
  double ss = 0.0;
  for (const auto& p : r.points_cam) ss += std::pow((p - plane.centroid).dot(plane.normal), 2);
  const double rms0 = std::sqrt(ss / static_cast<double>(r.points_cam.size()));
  std::vector<Eigen::Vector3d> inliers;
  for (const auto& p : r.points_cam)
    if (std::abs((p - plane.centroid).dot(plane.normal)) <= o.outlier_factor * rms0 + 1e-12)
      inliers.push_back(p);
  r.outliers = static_cast<int>(r.points_cam.size() - inliers.size());
  if (inliers.size() >= 4) plane = fit_plane(inliers);
  const Eigen::Vector3d& l = plane.eigenvalues;
  if (!(l(2) > 0.0) || std::sqrt(std::max(0.0, l(1)) / l(2)) < o.min_planarity) {
    r.status = StructureStatus::kFailed;
    r.message = "the path is straight: its plane is not determined";
    return;
  }
  Eigen::Vector3d n = plane.normal;
  if (n.dot(plane.centroid) < 0.0) n = -n;  // away from the camera
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - n.x() * n;
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - n.y() * n;  // viewed edge-on along x
  x.normalize();
  r.T_cam_cut.setIdentity();
  r.T_cam_cut.linear() << x, n.cross(x), n;
  r.T_cam_cut.translation() = plane.centroid;
  double s2 = 0.0;
  for (const auto& p : inliers) {
    const double e = (p - plane.centroid).dot(n);
    s2 += e * e;
    r.plane_max_mm = std::max(r.plane_max_mm, std::abs(e));
  }
  r.plane_rms_mm = std::sqrt(s2 / static_cast<double>(inliers.size()));
  for (const auto& p : r.points_cam) r.path_mm.push_back(to_cut_plane(r.T_cam_cut, p));
  if (r.path_mm.front().x() > r.path_mm.back().x()) {
    std::reverse(r.path_mm.begin(), r.path_mm.end());
    std::reverse(r.points_cam.begin(), r.points_cam.end());
    std::reverse(r.centreline_px.begin(), r.centreline_px.end());
  }
  r.path.emplace(r.path_mm);
  r.status = StructureStatus::kOk;
}

/// Finite focal lengths > 0, a finite principal point and a finite baseline > 0.
void check_camera(const RectifiedCamera& camera, const char* who) {
  const camera::Intrinsics& K = camera.intrinsics;
  check_argument(K.fx > 0 && K.fy > 0 && std::isfinite(K.fx) && std::isfinite(K.fy) &&
                     std::isfinite(K.cx) && std::isfinite(K.cy),
                 who, ": the focal lengths must be finite and > 0");
  check_argument(camera.baseline_mm > 0 && std::isfinite(camera.baseline_mm), who,
                 ": baseline_mm must be finite and > 0, got ", camera.baseline_mm);
}

}  // namespace

StructureExtractionResult extract_structure(const cv::Mat& left, const cv::Mat& disparity,
                                            const RectifiedCamera& camera,
                                            const StructureExtractionOptions& options) {
  check_options(options, "StructureExtractionOptions");
  check_argument(
      !left.empty() && left.depth() == CV_8U && (left.channels() == 1 || left.channels() == 3),
      "extract_structure: the left image must be a non-empty CV_8UC1 or CV_8UC3");
  check_argument(disparity.type() == CV_32FC1 && disparity.size() == left.size(),
                 "extract_structure: the disparity must be CV_32FC1 of the left image's size");
  check_camera(camera, "extract_structure");
  Stopwatch watch;
  StructureExtractionResult r;
  cv::Mat ratio;
  r.mask = segment(left, options, ratio);
  r.centreline_px = cv::countNonZero(r.mask) > 0 ? centre_line(r.mask, ratio, options)
                                                 : std::vector<Eigen::Vector2d>{};
  if (r.centreline_px.empty()) {
    r.message = "no marking visible: nothing darker than " + std::to_string(options.threshold) +
                " of its surroundings over " + std::to_string(options.min_area_px) + " px and " +
                std::to_string(options.min_length_px) + " px long";
  } else {
    triangulate(r, disparity, camera, options);
    if (r.points_cam.size() < 4) {
      r.status = StructureStatus::kFailed;
      r.message = "the marking has no disparity: " + std::to_string(r.points_cam.size()) +
                  " points could be triangulated";
    } else {
      fit_cut_plane(r, options);
    }
  }
  r.seconds = watch.seconds();
  return r;
}

std::vector<Eigen::Vector3d> disparity_points(const cv::Mat& disparity,
                                              const RectifiedCamera& camera, int stride) {
  check_argument(disparity.type() == CV_32FC1, "disparity_points: the disparity must be CV_32FC1");
  check_camera(camera, "disparity_points");
  check_argument(stride >= 1 && stride <= 1000,
                 "disparity_points: stride must be in [1, 1000], got ", stride);
  const camera::Intrinsics& K = camera.intrinsics;
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < disparity.rows; v += stride) {
    const float* row = disparity.ptr<float>(v);
    for (int u = 0; u < disparity.cols; u += stride) {
      const double d = row[u];
      if (!(std::isfinite(d) && d > 0.0)) continue;
      const double z = camera::depth_from_disparity(K.fx, camera.baseline_mm, d);
      points.emplace_back((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
    }
  }
  return points;
}

Eigen::Vector2d to_cut_plane(const Eigen::Isometry3d& T_cam_cut, const Eigen::Vector3d& p_cam) {
  return (T_cam_cut.inverse() * p_cam).head<2>();
}

PathDeviation path_deviation(const PlanarPath& reference, std::span<const Eigen::Vector2d> points) {
  PathDeviation d;
  double s2 = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const double e = (reference.evaluate(reference.closest(p)).position - p).norm();
    s2 += e * e;
    d.max = std::max(d.max, e);
    ++d.count;
  }
  d.rms = d.count > 0 ? std::sqrt(s2 / static_cast<double>(d.count)) : 0.0;
  return d;
}

}  // namespace onlinesurg::control

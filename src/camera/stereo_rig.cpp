#include "onlinesurg/camera/stereo_rig.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::camera {

namespace {

/// Whether the image of the other camera's centre `centre` (in this camera's frame, mm) lies
/// inside this camera's image, in either direction along the axis (an epipole behind the camera
/// is as degenerate for rectification as one in front).
bool epipole_inside(const PinholeCamera& camera, const Eigen::Vector3d& centre) {
  if (std::abs(centre.z()) < 1e-12 * centre.norm()) return false;  // epipole at infinity
  const Eigen::Vector2d e = camera.ideal_pixel(centre.head<2>() / centre.z());
  return camera.contains(e);
}

}  // namespace

bool StereoRig::is_valid(std::string* why) const {
  const Eigen::Vector3d t = T_right_left.translation();
  // Beyond 1 km (1e6 mm) no rig is a stereo camera, and |T|² overflows from 1e154 mm on
  // (hostile-input finding: T_z = 1e300 passed and rectification failed without the file).
  constexpr double kMaxBaselineMm = 1e6;
  if (!T_right_left.matrix().allFinite() || !(t.norm() > 0.0) || !(t.norm() <= kMaxBaselineMm)) {
    return invalid(why, detail::concat("the stereo baseline must be finite, non-zero and at most ",
                                       kMaxBaselineMm, " mm, got T = (", t.x(), ", ", t.y(), ", ",
                                       t.z(), ") mm"));
  }
  const Eigen::Vector3d right_centre_in_left = -(T_right_left.linear().transpose() * t);
  if (epipole_inside(left, right_centre_in_left) || epipole_inside(right, t)) {
    return invalid(why, detail::concat("the stereo baseline T = (", t.x(), ", ", t.y(), ", ", t.z(),
                                       ") mm points (almost) along the optical axis: an epipole "
                                       "lies inside the image, so the pair cannot be rectified"));
  }
  return true;
}

std::optional<Triangulation> intersect_rays(std::span<const Ray> rays) {
  // Minimise Σ ‖(I − d dᵀ)(x − o)‖²: the normal equations are Σ(I − d dᵀ) x = Σ(I − d dᵀ) o.
  if (rays.size() < 2) return std::nullopt;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Ray& ray : rays) {
    const double n = ray.direction.norm();
    if (!(n > 0.0) || !ray.origin.allFinite() || !std::isfinite(n)) return std::nullopt;
    const Eigen::Vector3d d = ray.direction / n;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += P;
    b += P * ray.origin;
  }
  // Parallel rays make A rank 2; reject when the smallest eigenvalue is negligible.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  if (!(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(2))) return std::nullopt;
  Triangulation t;
  t.point = A.ldlt().solve(b);
  for (const Ray& ray : rays) {
    const Eigen::Vector3d d = ray.direction.normalized();
    const Eigen::Vector3d v = t.point - ray.origin;
    t.max_ray_distance = std::max(t.max_ray_distance, (v - v.dot(d) * d).norm());
  }
  return t;
}

std::optional<Triangulation> triangulate(const StereoRig& rig, const Eigen::Vector2d& pixel_left,
                                         const Eigen::Vector2d& pixel_right) {
  const auto left = rig.left.ray(pixel_left);
  const auto right = rig.right.ray(pixel_right);
  if (!left || !right) return std::nullopt;
  // Right camera centre and ray direction in the left frame: x_l = Rᵀ (x_r − t).
  const Eigen::Isometry3d T_left_right = rig.T_right_left.inverse();
  const Ray rays[2] = {Ray{Eigen::Vector3d::Zero(), *left},
                       Ray{T_left_right.translation(), T_left_right.linear() * *right}};
  return intersect_rays(rays);
}

double depth_from_disparity(double focal_px, double baseline, double disparity_px) {
  check_argument(disparity_px > 0.0, "depth_from_disparity: disparity must be > 0, got ",
                 disparity_px);
  return focal_px * baseline / disparity_px;
}

double disparity_from_depth(double focal_px, double baseline, double depth) {
  check_argument(depth > 0.0, "disparity_from_depth: depth must be > 0, got ", depth);
  return focal_px * baseline / depth;
}

double depth_error(double depth, double focal_px, double baseline, double disparity_error_px) {
  check_argument(depth > 0.0 && focal_px > 0.0 && baseline > 0.0,
                 "depth_error: depth, focal length and baseline must be > 0");
  return depth * depth * disparity_error_px / (focal_px * baseline + depth * disparity_error_px);
}

double depth_error_linear(double depth, double focal_px, double baseline,
                          double disparity_error_px) {
  check_argument(focal_px > 0.0 && baseline > 0.0,
                 "depth_error_linear: focal length and baseline must be > 0");
  return depth * depth * disparity_error_px / (focal_px * baseline);
}

double overlap_distance(double baseline, double field_of_view_rad) {
  check_argument(field_of_view_rad > 0.0 && field_of_view_rad < M_PI,
                 "overlap_distance: field of view must be in (0, pi) rad, got ", field_of_view_rad);
  return baseline / (2.0 * std::tan(0.5 * field_of_view_rad));
}

DisparityTable disparity_table(double focal_px, std::span<const double> baselines,
                               std::span<const double> distances) {
  check_argument(focal_px > 0.0, "disparity_table: focal length must be > 0, got ", focal_px);
  DisparityTable table;
  table.baselines.assign(baselines.begin(), baselines.end());
  table.distances.assign(distances.begin(), distances.end());
  for (const double b : baselines) {
    check_argument(b > 0.0, "disparity_table: baselines must be > 0, got ", b);
    auto& row = table.disparity.emplace_back();
    auto& rounded = table.rounded.emplace_back();
    for (const double z : distances) {
      row.push_back(disparity_from_depth(focal_px, b, z));
      rounded.push_back(std::lround(row.back()));
    }
  }
  return table;
}

}  // namespace onlinesurg::camera

#include "onlinesurg/camera/pinhole_camera.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::camera {

PinholeCamera::PinholeCamera(int width, int height, const Intrinsics& intrinsics,
                             const Distortion& distortion)
    : width_(width), height_(height), intrinsics_(intrinsics), distortion_(distortion) {
  check_argument(width > 0 && height > 0, "PinholeCamera: image size must be positive, got ", width,
                 "x", height);
  check_argument(std::isfinite(intrinsics.fx) && intrinsics.fx > 0.0,
                 "PinholeCamera: fx must be > 0, got ", intrinsics.fx);
  check_argument(std::isfinite(intrinsics.fy) && intrinsics.fy > 0.0,
                 "PinholeCamera: fy must be > 0, got ", intrinsics.fy);
  check_finite(intrinsics.cx, "PinholeCamera: cx");
  check_finite(intrinsics.cy, "PinholeCamera: cy");
  check_finite(intrinsics.skew, "PinholeCamera: skew");
  check_argument(distortion.all_finite(), "PinholeCamera: distortion coefficients must be finite");
}

PinholeCamera PinholeCamera::from_sensor_ratios(int width, int height, const SensorRatios& ratios,
                                                const Distortion& distortion) {
  check_argument(width > 0 && height > 0, "from_sensor_ratios: image size must be positive, got ",
                 width, "x", height);
  return PinholeCamera(width, height,
                       Intrinsics{ratios.fx * width, ratios.fy * height, ratios.cx * width - 0.5,
                                  ratios.cy * height - 0.5, 0.0},
                       distortion);
}

SensorRatios PinholeCamera::sensor_ratios() const {
  return {intrinsics_.fx / width_, intrinsics_.fy / height_, (intrinsics_.cx + 0.5) / width_,
          (intrinsics_.cy + 0.5) / height_};
}

PinholeCamera PinholeCamera::resized(int width, int height) const {
  return from_sensor_ratios(width, height, sensor_ratios(), distortion_);
}

Eigen::Matrix3d PinholeCamera::K() const {
  Eigen::Matrix3d K;
  K << intrinsics_.fx, intrinsics_.skew, intrinsics_.cx, 0.0, intrinsics_.fy, intrinsics_.cy, 0.0,
      0.0, 1.0;
  return K;
}

Eigen::Vector2d PinholeCamera::ideal_pixel(const Eigen::Vector2d& xn) const {
  return {intrinsics_.fx * xn.x() + intrinsics_.skew * xn.y() + intrinsics_.cx,
          intrinsics_.fy * xn.y() + intrinsics_.cy};
}

Eigen::Vector2d PinholeCamera::normalized_to_pixel(const Eigen::Vector2d& xn) const {
  return ideal_pixel(distort(distortion_, xn));
}

Eigen::Vector2d PinholeCamera::pixel_to_distorted(const Eigen::Vector2d& pixel) const {
  const double y = (pixel.y() - intrinsics_.cy) / intrinsics_.fy;
  return {(pixel.x() - intrinsics_.cx - intrinsics_.skew * y) / intrinsics_.fx, y};
}

UndistortResult PinholeCamera::pixel_to_normalized(const Eigen::Vector2d& pixel,
                                                   const UndistortOptions& options) const {
  return undistort(distortion_, pixel_to_distorted(pixel), options);
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& point_cam) const {
  if (!(point_cam.z() > 0.0) || !point_cam.allFinite()) return std::nullopt;
  return normalized_to_pixel(point_cam.head<2>() / point_cam.z());
}

std::optional<Eigen::Vector3d> PinholeCamera::ray(const Eigen::Vector2d& pixel,
                                                  const UndistortOptions& options) const {
  const UndistortResult r = pixel_to_normalized(pixel, options);
  if (!r.converged()) return std::nullopt;
  return Eigen::Vector3d(r.point.x(), r.point.y(), 1.0).normalized();
}

std::vector<Eigen::Vector3d> PinholeCamera::rays(std::span<const Eigen::Vector2d> pixels) const {
  std::vector<Eigen::Vector2d> xd(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) xd[i] = pixel_to_distorted(pixels[i]);
  std::vector<Eigen::Vector2d> xn(pixels.size());
  undistort_points(distortion_, xd, xn);  // (A.4)
  std::vector<Eigen::Vector3d> out(pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const bool ok = xn[i].allFinite() && (distort(distortion_, xn[i]) - xd[i]).norm() <= 1e-9;
    out[i] = ok ? Eigen::Vector3d(xn[i].x(), xn[i].y(), 1.0).normalized()
                : Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  return out;
}

bool PinholeCamera::contains(const Eigen::Vector2d& pixel, double margin) const {
  return pixel.x() >= -0.5 + margin && pixel.y() >= -0.5 + margin &&
         pixel.x() <= width_ - 0.5 - margin && pixel.y() <= height_ - 0.5 - margin;
}

bool PinholeCamera::distortion_invertible_over_image(std::string* why) const {
  // The distorted radius reachable by the invertible part of the radial map, reduced by the largest
  // tangential shift there, must exceed the distorted radius of every image corner.
  const Distortion& d = distortion_;
  const double r_mono = d.monotonic_radius();
  const double r2 = r_mono * r_mono;
  const double reach = r_mono * (1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3)));
  const double tangential = 3.0 * (std::abs(d.p1) + std::abs(d.p2)) * r2;
  double corner = 0.0;
  for (const auto& c : std::array<Eigen::Vector2d, 4>{
           Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(width_ - 0.5, -0.5),
           Eigen::Vector2d(-0.5, height_ - 0.5), Eigen::Vector2d(width_ - 0.5, height_ - 0.5)}) {
    corner = std::max(corner, pixel_to_distorted(c).norm());
  }
  if (corner < reach - tangential) return true;
  return invalid(
      why,
      detail::concat("lens distortion is not invertible over the image: the radial polynomial ",
                     "turns back at normalised radius ", r_mono, " (distorted radius ", reach,
                     "), but the image corners reach ", corner));
}

}  // namespace onlinesurg::camera

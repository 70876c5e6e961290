#pragma once
/// Stereo rig and triangulation, dissertation Sec. 2.2 and 3.3.2, (2.9)-(2.10), (3.32)-(3.33).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "onlinesurg/camera/pinhole_camera.hpp"

namespace onlinesurg::camera {

/// Two calibrated cameras; `T_right_left` maps left-camera coordinates into the right camera
/// (OpenCV's stereoCalibrate R, T). Table 3.2: T ≈ (−1.2, 0, 0) mm, R ≈ I.
struct StereoRig {
  PinholeCamera left;
  PinholeCamera right;
  Eigen::Isometry3d T_right_left = Eigen::Isometry3d::Identity();

  /// Distance between the optical centres, mm.
  [[nodiscard]] double baseline() const { return T_right_left.translation().norm(); }

  /// False (with the reason) for a rig the stereo pipeline cannot use: a zero or non-finite
  /// baseline, or an epipole inside either image, i.e. a baseline (almost) along an optical axis:
  /// rectification needs both epipoles outside the images (Pollefeys et al. 1999), otherwise the
  /// rows cannot be made parallel. The lens distortion is ignored for the epipoles.
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A ray `origin + s·direction` (s ≥ 0) in some frame.
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

struct Triangulation {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< least-squares intersection
  double max_ray_distance =
      0.0;  ///< largest distance from the point to any ray (mm): calibration error
};

/// Least-squares intersection of ≥ 2 rays: the point minimising the summed squared distances to all
/// rays (for two rays the midpoint of the shortest segment, Sec. 2.2). nullopt when the rays are
/// (nearly) parallel or fewer than two are given.
[[nodiscard]] std::optional<Triangulation> intersect_rays(std::span<const Ray> rays);

/// Triangulates a left/right pixel correspondence into the left camera frame (mm).
/// nullopt when a pixel cannot be undistorted or the rays are parallel.
[[nodiscard]] std::optional<Triangulation> triangulate(const StereoRig& rig,
                                                       const Eigen::Vector2d& pixel_left,
                                                       const Eigen::Vector2d& pixel_right);

/// Depth from disparity z = f·b/d (2.10); f in px, b in mm, d in px (> 0).
[[nodiscard]] double depth_from_disparity(double focal_px, double baseline, double disparity_px);
/// Disparity of a depth d = f·b/z (inverse of (2.10)).
[[nodiscard]] double disparity_from_depth(double focal_px, double baseline, double depth);
/// Depth error for a correspondence error ε_d, exact form of (3.32): z²ε / (f b + z ε).
[[nodiscard]] double depth_error(double depth, double focal_px, double baseline,
                                 double disparity_error_px = 1.0);
/// First-order form of (3.32): z² ε / (f b).
[[nodiscard]] double depth_error_linear(double depth, double focal_px, double baseline,
                                        double disparity_error_px = 1.0);
/// Distance at which both fields of view start to overlap, (3.33): b / (2 tan(θ/2)); θ in rad.
[[nodiscard]] double overlap_distance(double baseline, double field_of_view_rad);

/// Table 3.1: disparity (px, rounded half away from zero) for each baseline (rows) and distance
/// (columns). The dissertation's table uses f = 125 px (ERRATA).
struct DisparityTable {
  std::vector<double> baselines;               ///< mm
  std::vector<double> distances;               ///< mm
  std::vector<std::vector<double>> disparity;  ///< [baseline][distance], px, exact
  std::vector<std::vector<long>> rounded;      ///< as printed in Table 3.1
};
[[nodiscard]] DisparityTable disparity_table(double focal_px, std::span<const double> baselines,
                                             std::span<const double> distances);

}  // namespace onlinesurg::camera

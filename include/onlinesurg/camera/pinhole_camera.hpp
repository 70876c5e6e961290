#pragma once
/// Pinhole camera with Bouguet distortion, dissertation (2.4)-(2.8) and A.1.
///
/// Pixel convention (as OpenCV): the centre of the top-left pixel is (0, 0), u to the right,
/// v down. Camera frame: x right, y down, z forward (along the optical axis), in mm.
/// A pixel is `K · distort(x_n)` with normalised x_n = (X/Z, Y/Z).

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "onlinesurg/camera/distortion.hpp"

namespace onlinesurg::camera {

/// The calibration matrix entries of (2.4), in pixels.
struct Intrinsics {
  double fx = 1.0;
  double fy = 1.0;
  double cx = 0.0;
  double cy = 0.0;
  double skew = 0.0;  ///< σ of (2.5); zero for CCD/CMOS sensors
};

/// Intrinsics as ratios of the sensor size (A.1): fx/width, fy/height, cx/width, cy/height, so one
/// calibration serves every simulated resolution. Distortion is resolution independent already.
struct SensorRatios {
  double fx = 1.0;
  double fy = 1.0;
  double cx = 0.5;
  double cy = 0.5;
};

/// A calibrated camera. Immutable value type; thread safe for concurrent reads.
class PinholeCamera {
 public:
  /// Throws InvalidArgument for non-positive sizes or focal lengths, or non-finite values.
  PinholeCamera(int width, int height, const Intrinsics& intrinsics,
                const Distortion& distortion = {});

  /// A camera of the given resolution from sensor-size ratios (A.1). The pixel centre convention
  /// is kept: cx = ratio·width − 0.5 maps the ratio 0.5 onto the image centre.
  [[nodiscard]] static PinholeCamera from_sensor_ratios(int width, int height,
                                                        const SensorRatios& ratios,
                                                        const Distortion& distortion = {});
  [[nodiscard]] SensorRatios sensor_ratios() const;
  /// The same lens on a sensor of another resolution.
  [[nodiscard]] PinholeCamera resized(int width, int height) const;

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }
  [[nodiscard]] const Intrinsics& intrinsics() const noexcept { return intrinsics_; }
  [[nodiscard]] const Distortion& distortion() const noexcept { return distortion_; }
  /// The 3×3 calibration matrix K of (2.4)/(2.7).
  [[nodiscard]] Eigen::Matrix3d K() const;

  /// Pixel of normalised undistorted coordinates: K · distort(x_n), (A.1)-(A.3).
  [[nodiscard]] Eigen::Vector2d normalized_to_pixel(const Eigen::Vector2d& xn) const;
  /// Pixel of normalised coordinates without distortion: K · x_n.
  [[nodiscard]] Eigen::Vector2d ideal_pixel(const Eigen::Vector2d& xn) const;
  /// K⁻¹ applied to a pixel: distorted normalised coordinates x_d.
  [[nodiscard]] Eigen::Vector2d pixel_to_distorted(const Eigen::Vector2d& pixel) const;
  /// Undistorted normalised coordinates of a pixel, with the inversion's report (A.4).
  [[nodiscard]] UndistortResult pixel_to_normalized(const Eigen::Vector2d& pixel,
                                                    const UndistortOptions& options = {}) const;
  /// Projects a point in the camera frame, (2.6)-(2.8); nullopt behind the camera (z ≤ 0).
  [[nodiscard]] std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& point_cam) const;
  /// Unit ray direction (camera frame) through a pixel; nullopt when the inversion fails.
  [[nodiscard]] std::optional<Eigen::Vector3d> ray(const Eigen::Vector2d& pixel,
                                                   const UndistortOptions& options = {}) const;
  /// Unit rays through many pixels (the batch ray(), on undistort_points): NaN where the
  /// inversion fails or its result does not distort back onto the pixel (1e-9, normalised).
  [[nodiscard]] std::vector<Eigen::Vector3d> rays(std::span<const Eigen::Vector2d> pixels) const;
  /// True when the pixel lies inside the image (with `margin` px inside the border).
  [[nodiscard]] bool contains(const Eigen::Vector2d& pixel, double margin = 0.0) const;

  /// Checks that the distortion is invertible over the whole image: the radial polynomial must not
  /// turn back before the image corners. Returns false with the reason otherwise.
  [[nodiscard]] bool distortion_invertible_over_image(std::string* why) const;

 private:
  int width_;
  int height_;
  Intrinsics intrinsics_;
  Distortion distortion_;
};

}  // namespace onlinesurg::camera

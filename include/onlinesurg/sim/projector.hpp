#pragma once
/// The pattern projector of Sec. 3.3.3: a point light behind a pattern texture plane and a lens
/// (Fig. 3.11). For a scene point s the light is sampled without the pattern, then attenuated by
/// the pattern cell that the lens maps s onto — the pseudo-code of Sec. 3.3.3 with (3.34)-(3.35):
///   l = s − light.position;  x = (l_x/l_z, l_y/l_z);  x_d = distort(x);  pixel = K·x_d;
///   intensity · tex2D(T, pixel) inside the texture, 0 outside.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "onlinesurg/camera/pinhole_camera.hpp"

namespace onlinesurg::sim {

/// Where the projector sits relative to the left camera and how bright it is (Fig. 3.18).
struct ProjectorPlacement {
  /// default (0.6, 0.6, 0) mm: 0.6 mm from each camera of a 1.2 mm rig and 0.6 mm below (y down)
  Eigen::Vector3d position_mm{0.6, 0.6, 0.0};
  double rotation_deg =
      0.0;  ///< default 0; rotation about the projector's optical axis (+z), degrees
  double tilt_x_deg = 0.0;  ///< default 0; rotation about the projector x axis (aiming), degrees
  double tilt_y_deg = 0.0;  ///< default 0; rotation about the projector y axis (aiming), degrees
  /// default 80 (intensity·mm²): radiant intensity I of the point light, so an on-axis surface at
  /// distance z facing it receives I/z² (0.8 at 10 mm, "level 1"); ≥ 0
  double intensity = 80.0;

  /// Intensity of brightness "level 1" (sufficient, 80) and "level 2" (strongly reduced, 20).
  [[nodiscard]] static double level_intensity(int level);
  /// T_projector_left: maps left-camera (world) coordinates into the projector frame.
  [[nodiscard]] Eigen::Isometry3d T_projector_world() const;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Where a scene point falls on the pattern.
struct PatternSample {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  ///< texture coordinates, px of the pattern
                                                    ///< (cell centres at integers)
  int row = -1;                                     ///< cell row, −1 outside the pattern
  int col = -1;                                     ///< cell column
  double attenuation = 0.0;                         ///< pattern value in [0, 1] (0 = blocked)
};

/// A pattern projector. Immutable after construction; thread safe for concurrent reads.
class Projector {
 public:
  /// `lens`: intrinsics and distortion at the pattern resolution (its width/height must equal the
  /// pattern's cols/rows); `pattern`: CV_8UC1, one pixel per cell, 0 blocks and 255 passes light.
  /// Throws InvalidArgument on size/type mismatch, an empty pattern or an invalid placement.
  Projector(const camera::PinholeCamera& lens, const cv::Mat& pattern,
            const ProjectorPlacement& placement = {});

  /// A projector whose lens is `camera_lens` resized to the pattern (same lens as the cameras,
  /// Sec. 3.3.7): a 125×125 pattern behind a 250-px lens gives cells of 2 camera pixels (α = 0.5).
  [[nodiscard]] static Projector with_camera_lens(const camera::PinholeCamera& camera_lens,
                                                  const cv::Mat& pattern,
                                                  const ProjectorPlacement& placement = {});

  /// Texture lookup of a world point (pseudo-code of Sec. 3.3.3); nullopt behind the projector or
  /// outside the pattern.
  [[nodiscard]] std::optional<PatternSample> sample(const Eigen::Vector3d& point_world) const;
  /// Irradiance factor of the bare point light at a point with unit normal n: I·max(0, n·l̂)/|l|²
  /// with l̂ pointing from the point to the light.
  [[nodiscard]] double point_light(const Eigen::Vector3d& point_world,
                                   const Eigen::Vector3d& normal) const;

  [[nodiscard]] Eigen::Vector3d position() const { return position_; }
  [[nodiscard]] const camera::PinholeCamera& lens() const noexcept { return lens_; }
  [[nodiscard]] const cv::Mat& pattern() const noexcept { return pattern_; }
  [[nodiscard]] const ProjectorPlacement& placement() const noexcept { return placement_; }
  [[nodiscard]] const Eigen::Isometry3d& T_projector_world() const noexcept {
    return T_projector_world_;
  }

 private:
  camera::PinholeCamera lens_;
  cv::Mat pattern_;
  ProjectorPlacement placement_;
  Eigen::Isometry3d T_projector_world_;
  Eigen::Vector3d position_;
};

/// A random binary pattern (CV_8UC1, 0/255, P(255) = `fill`) for tests and when no pattern file is
/// given; reproducible from `seed`.
[[nodiscard]] cv::Mat random_binary_pattern(int rows, int cols, std::uint64_t seed,
                                            double fill = 0.5);

}  // namespace onlinesurg::sim

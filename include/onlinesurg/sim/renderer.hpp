#pragma once
/// Ray-traced images of the micro stereo endoscope with exact ground truth (Sec. 3.3.3, A.1).
///
/// Every camera ray goes through the inverted Bouguet model (camera::undistort_points, (A.4)), so
/// images are distorted exactly like the real lens. A pixel is the mean of n×n stratified
/// (jittered) samples; with an aperture each sample also gets a point on the thin-lens disc
/// (defocus). Radiance of a hit point with material (ρ, k_s, n) lit by projector intensity I
/// (Sec. 3.3.3):
///   L = ρ·a + [lit] · t·(ρ·I·cos θ/r² + k_s·I·max(0, r̂·v̂)^n / r²),
/// a the ambient level, t the pattern attenuation, θ the angle between normal and light, r the
/// distance to the light, [lit] = in the pattern, facing the light and not shadowed (a shadow ray).
/// Sensor: v = clamp(L, 0, 1)^(1/γ) + N(0, σ²), clamped to [0, 1] and quantised to 8 or 16 bits.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/sim/projector.hpp"
#include "onlinesurg/sim/rig.hpp"
#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim {

/// Thin-lens defocus (the f/4 NanEye has its best focus at 5 mm, Sec. 5.2.2).
struct LensOptions {
  /// default 0 (pinhole, everything sharp); aperture diameter in mm, [0, 1]. The NanEye f/4 lens
  /// (f ≈ 0.65 mm) has about 0.16 mm.
  double aperture_mm = 0.0;
  double focus_distance_mm = 5.0;  ///< default 5 mm; depth of the plane in focus, > 0
};

/// The sensor model applied to the radiance.
struct SensorOptions {
  double noise_sigma =
      0.0;             ///< default 0; std of additive Gaussian noise on [0, 1] intensities, [0, 1]
  double gamma = 1.0;  ///< default 1 (linear); output = radiance^(1/γ), > 0
  int bit_depth = 8;   ///< default 8; 8 (CV_8U) or 16 (CV_16U)
};

struct RenderOptions {
  int samples_per_pixel = 4;  ///< default 4; a square number n² in [1, 256] (n×n stratified grid)
  bool jitter = true;         ///< default true; jitter inside each stratum (false: stratum centres)
  bool shadows = true;        ///< default true; shadow rays towards the projector
  LensOptions lens{};
  SensorOptions sensor{};
  int threads = 0;         ///< default 0 = hardware concurrency; [0, 256]
  std::uint64_t seed = 1;  ///< default 1; seeds jitter, lens samples and noise

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// One rendered view with its ground truth.
struct ViewImages {
  cv::Mat image;     ///< CV_8UC1 or CV_16UC1: the sensor output
  cv::Mat radiance;  ///< CV_32FC1: linear radiance before the sensor model (no noise)
  cv::Mat depth;     ///< CV_32FC1: z (mm) in this camera's frame of the point seen at the pixel
                     ///< centre, NaN if none
  /// CV_32SC1: index row·cols + col of the pattern cell whose light reaches the point seen at the
  /// pixel centre (black cells included: the reference for decoding), −1 when none does
  cv::Mat cells;
  cv::Mat pattern_coords;  ///< CV_32FC2: continuous pattern coordinates (px) of that point, NaN
                           ///< when none
};

struct RenderSummary {
  std::size_t camera_rays = 0;  ///< supersampled rays of both images
  std::size_t shadow_rays = 0;
  std::size_t truth_rays = 0;  ///< pixel-centre rays for depth, cells and disparity
  std::size_t dead_pixels =
      0;  ///< pixels whose lens inversion failed (outside the invertible lens region)
  double seconds = 0.0;
  [[nodiscard]] double rays_per_second() const {
    return seconds > 0 ? static_cast<double>(camera_rays + shadow_rays + truth_rays) / seconds
                       : 0.0;
  }
};

/// A rendered stereo pair.
struct StereoFrame {
  ViewImages left;
  ViewImages right;
  /// CV_32FC1 on the rectified left grid (see Rectification): f·b/z_rect of the surface point seen
  /// through each rectified pixel, NaN where no surface is hit
  cv::Mat disparity;
  cv::Mat visible_right;  ///< CV_8UC1 on the same grid: 255 where that point is also seen by the
                          ///< right camera
  Rectification rectification;
  RenderSummary summary;
};

/// Renders stereo frames of a fixed rig. Construction precomputes the ray tables (the lens
/// inversion); render() may then be called for many scenes. Thread safety: render() is const and
/// reentrant; it uses `options.threads` threads internally.
class StereoRenderer {
 public:
  /// Throws InvalidArgument for invalid options or cameras of different size.
  explicit StereoRenderer(const camera::StereoRig& rig, const RenderOptions& options = {});

  /// Renders both views; `projector` may be null (ambient light only). The scene must be
  /// committed; throws InvalidArgument when a camera or the projector sits inside an object.
  [[nodiscard]] StereoFrame render(const Scene& scene, const Projector* projector,
                                   const ProgressCallback& progress = {}) const;

  [[nodiscard]] const camera::StereoRig& rig() const noexcept { return rig_; }
  [[nodiscard]] const RenderOptions& options() const noexcept { return options_; }
  /// Camera-frame unit ray directions of the supersamples of pixel (col, row) of camera 0 (left) or
  /// 1 (right), in sample order; empty entries are NaN (failed inversion). For tests.
  [[nodiscard]] std::vector<Eigen::Vector3d> sample_directions(int camera, int col, int row) const;
  /// The sub-pixel positions (px) those samples were generated for.
  [[nodiscard]] std::vector<Eigen::Vector2d> sample_pixels(int col, int row) const;

  struct RayTable {
    std::vector<Eigen::Vector3f> origin;  ///< camera frame, per sample (non-zero with an aperture)
    std::vector<Eigen::Vector3f> direction;  ///< camera frame, unit; NaN for a failed inversion
    std::vector<Eigen::Vector3d> centre;     ///< per pixel centre, double, unit; NaN when failed
    std::size_t dead_pixels = 0;
  };

 private:
  camera::StereoRig rig_;
  RenderOptions options_;
  Rectification rectification_;
  std::vector<Eigen::Vector2f> offsets_;  ///< per pixel and sample: sub-pixel offset
  RayTable tables_[2];
};

}  // namespace onlinesurg::sim

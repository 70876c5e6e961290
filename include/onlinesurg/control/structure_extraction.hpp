#pragma once
/// The structure to cut, extracted from the micro stereo camera (dissertation Fig. 1.6, step 4;
/// Sec. 4.4.3): a dark marked line in the rectified left image, lit by the projector's pattern,
/// is segmented (the pattern's lit envelope, a maximum filter, smoothed and divided by a wide
/// background mean of itself, so neither the pattern's dark cells nor the light's fall-off count
/// as structure; threshold; largest connected component),
/// thinned to its skeleton (Zhang–Suen, OpenCV ximgproc), ordered as the longest path of the
/// skeleton (spurs dropped), refined to sub-pixel along the local normal (darkness centroid of the
/// profile), resampled by arc length and smoothed (local linear fits); then each point is
/// triangulated with the disparity of step 4 (z = f·b/d on the rectified grid, (2.10)), a plane is
/// fitted to the 3D points (least squares, SVD, one pass of outlier rejection), and the points
/// projected into that plane give the planar path the cut follows (control::PlanarPath, (4.27)).
/// The depth is smoothed along the line before triangulating: a depth error moves a point sideways
/// by the error times the slant of its ray, which off the image centre is most of the lateral
/// error.
///
/// The cut frame K: origin the centroid of the path's 3D points, z its plane's normal pointing
/// away from the camera, x the camera's x axis projected into the plane, y = z × x (≈ the camera's
/// y); the path runs towards +x. Everything geometric is in mm, image positions in px.
///
/// Not real-time (runs at the vision rate, allocates). Thread safety: pure function.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/core/enum_names.hpp"

namespace onlinesurg::control {

struct StructureExtractionOptions {
  /// default 2; half size of the maximum filter taken first: the lit envelope of the projected
  /// pattern (a bright cell lies within a 2 px disc around every pixel of a pattern of ~2 px
  /// cells), so the pattern's dark cells vanish and only the surface's albedo and light remain; it
  /// narrows a dark line by 2·envelope_px symmetrically (its centre stays), px, [0, 20] (0: off)
  int envelope_px = 2;
  /// default 1.5; σ of the local mean of that envelope, px, (0, 50]
  double smoothing_px = 1.5;
  /// default 15; σ of the background mean the local mean is divided by (several line widths),
  /// px, > smoothing_px, ≤ 200
  double background_px = 15.0;
  /// default 0.7; a pixel is structure where local / background mean < this, (0, 1)
  double threshold = 0.7;
  /// default 0.05; background means below this fraction of the image's largest are unlit (not
  /// structure), [0, 1)
  double min_background = 0.05;
  int min_area_px = 100;      ///< default 100; smaller components are no structure, ≥ 1
  int min_length_px = 30;     ///< default 30; a shorter ordered centre line is none, ≥ 4
  int profile_radius_px = 6;  ///< default 6; half length of the sub-pixel normal profile, [1, 50]
  double spacing_px = 3.0;    ///< default 3; resampling step along the centre line, px, [0.5, 50]
  /// default 2; σ of the Gaussian smoothing along the resampled centre line, in samples, [0, 50]
  double path_smoothing = 2.0;
  int disparity_radius_px = 3;  ///< default 3; median disparity window half size, px, [0, 20]
  /// default 5; σ of the Gaussian smoothing of the depth along the centre line (the surface is
  /// smooth along a few mm; the disparity's noise is not), in samples, [0, 100]
  double depth_smoothing = 5.0;
  /// default 3; 3D points farther from the first plane than this × its RMS are dropped before
  /// the final fit, > 0
  double outlier_factor = 3.0;
  /// default 0.02; the path's second principal extent over its first below this: a straight
  /// path, whose plane is not determined (status kFailed), [0, 1)
  double min_planarity = 0.02;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The rectified micro stereo camera the disparity is defined on: d = u_left − u_right = f·b/z.
struct RectifiedCamera {
  camera::Intrinsics intrinsics{};  ///< fx (= fy), cx, cy of the rectified left image, px
  double baseline_mm = 1.2;         ///< default 1.2 (the NanEye-like rig), mm, > 0
};

enum class StructureStatus {
  kOk,           ///< the path and its plane were found
  kNoStructure,  ///< no marking visible (nothing segmented, or too small or too short)
  kFailed,       ///< seen but not usable: too few points with a disparity, or a straight path
};

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(StructureStatus status) {
  return enum_name(status, {"ok", "no_structure", "failed"});
}

struct StructureExtractionResult {
  StructureStatus status = StructureStatus::kNoStructure;
  std::string message;                         ///< why, when not kOk
  cv::Mat mask;                                ///< CV_8UC1 255 on the segmented structure
  std::vector<Eigen::Vector2d> centreline_px;  ///< ordered, sub-pixel, resampled, smoothed, px
  std::vector<Eigen::Vector3d> points_cam;     ///< the triangulated centre line, camera frame, mm
  Eigen::Isometry3d T_cam_cut = Eigen::Isometry3d::Identity();  ///< the cut frame K in the camera
  std::vector<Eigen::Vector2d> path_mm;                         ///< points_cam in K (x, y), mm
  std::optional<PlanarPath> path;  ///< the path through path_mm (kOk only)
  double plane_rms_mm = 0.0;       ///< fit residual of the kept points, mm RMS
  double plane_max_mm = 0.0;       ///< ... largest |residual|, mm
  int outliers = 0;                ///< 3D points dropped from the final fit
  double seconds = 0.0;
};

/// Extracts the marked structure from the rectified left image (CV_8UC1 or CV_8UC3) with the
/// disparity on the same grid (CV_32FC1, NaN or ≤ 0 invalid). Throws InvalidArgument for empty
/// or mismatched images, invalid options or camera; a missing structure is a status.
[[nodiscard]] StructureExtractionResult extract_structure(
    const cv::Mat& left, const cv::Mat& disparity, const RectifiedCamera& camera,
    const StructureExtractionOptions& options = {});

/// The disparity triangulated on the rectified grid, z = f·b/d (2.10) at pixel (u, v) = (column,
/// row): one camera-frame point (mm) per valid pixel (finite, > 0) of every `stride`-th row and
/// column, rows first: the surface the micro stereo camera saw (the report's point cloud; the
/// centre line of extract_structure is triangulated the same way). Throws InvalidArgument for a
/// disparity that is not CV_32FC1, an invalid camera or a stride outside [1, 1000].
[[nodiscard]] std::vector<Eigen::Vector3d> disparity_points(const cv::Mat& disparity,
                                                            const RectifiedCamera& camera,
                                                            int stride = 1);

/// Expresses a camera-frame point in the cut frame K, projected into its plane (x, y), mm.
[[nodiscard]] Eigen::Vector2d to_cut_plane(const Eigen::Isometry3d& T_cam_cut,
                                           const Eigen::Vector3d& p_cam);

/// Deviation of points from a reference path: the distance of each to its closest point (4.28).
struct PathDeviation {
  double rms = 0.0;
  double max = 0.0;
  std::size_t count = 0;
};
/// The deviation of `points` from `reference` (same unit as both).
[[nodiscard]] PathDeviation path_deviation(const PlanarPath& reference,
                                           std::span<const Eigen::Vector2d> points);

}  // namespace onlinesurg::control

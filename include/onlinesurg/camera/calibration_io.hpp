#pragma once
/// Calibration files in OpenCV FileStorage YAML, as OpenCV's calibration tools write them.
///
/// Single camera: `camera_matrix` (3×3), `distortion_coefficients` (4 or 5, OpenCV order; longer
/// vectors only when the extra rational/prism terms are zero), `image_width`, `image_height`.
/// Stereo (OpenCV's stereo_calib sample): `M1`, `D1`, `M2`, `D2`, `R` (3×3 or a 3-vector
/// Rodrigues), `T` (3×1, mm), `image_width`, `image_height`.

#include <filesystem>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/camera/stereo_rig.hpp"

namespace onlinesurg::camera {

/// Reads a single-camera calibration; throws InputError naming the file and key.
[[nodiscard]] PinholeCamera read_camera(const std::filesystem::path& path);
/// Reads a stereo calibration; throws InputError naming the file and key.
[[nodiscard]] StereoRig read_stereo_rig(const std::filesystem::path& path);
/// Reads either kind: a stereo file gives its left camera.
[[nodiscard]] PinholeCamera read_camera_or_left(const std::filesystem::path& path);

/// Writes atomically in the formats above.
void write_camera(const std::filesystem::path& path, const PinholeCamera& camera);
void write_stereo_rig(const std::filesystem::path& path, const StereoRig& rig);

}  // namespace onlinesurg::camera

#pragma once
/// The simulated micro stereo endoscope (Sec. 3.3.2, 5.2.2, Fig. 3.18): NanEye-like defaults,
/// the rectified frame the ground-truth disparity is defined in, and calibration perturbation.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "onlinesurg/camera/stereo_rig.hpp"

namespace onlinesurg::sim {

/// The NanEye-like rig of Sec. 3.3.2/5.2.2 with an ideal assembly: 250×250 px, f = 216 px,
/// principal point at the image centre, the wide-angle lens of data/calibration/naneye_stereo.yaml
/// (k1 = −0.45, k2 = 0.18, p1 = 6e-4, p2 = −4e-4, k3 = −0.02) on both cameras, R = I and
/// T = (−1.2, 0, 0) mm (the designed values of Table 3.2).
[[nodiscard]] camera::StereoRig naneye_stereo_rig();

/// The rectified frame of the ground-truth disparity. Its origin is the left optical centre; its
/// rotation `R_rect_left` (Fusiello et al. 2000) has x along the baseline towards the right camera,
/// y = z_left × x, z = x × y; both rectified cameras share it and the pinhole matrix
/// K_rect = [f 0 cx; 0 f cy] with the left camera's fx, cx, cy. A point at depth z_rect in this
/// frame has disparity d = u_left − u_right = f·b/z_rect (2.10) exactly. For a rig with R = I and
/// T = (−b, 0, 0) it is the undistorted left camera.
struct Rectification {
  Eigen::Matrix3d R_rect_left =
      Eigen::Matrix3d::Identity();  ///< left camera → rectified (OpenCV's R1)
  Eigen::Matrix3d R_rect_right =
      Eigen::Matrix3d::Identity();  ///< right camera → rectified (OpenCV's R2)
  double focal_px = 1.0;
  double cx = 0.0;
  double cy = 0.0;
  double baseline_mm = 0.0;
  int width = 0;
  int height = 0;

  /// Disparity of a point given in the left camera frame; NaN when it lies behind the rectified
  /// frame.
  [[nodiscard]] double disparity(const Eigen::Vector3d& point_left) const;
  /// 3×4 projection matrices in OpenCV's convention (P2 has the −f·b term) and the 4×4 Q.
  [[nodiscard]] Eigen::Matrix<double, 3, 4> P1() const;
  [[nodiscard]] Eigen::Matrix<double, 3, 4> P2() const;
  [[nodiscard]] Eigen::Matrix4d Q() const;
};

/// Throws InvalidArgument for a zero baseline.
[[nodiscard]] Rectification rectification(const camera::StereoRig& rig);

/// Standard deviations of the calibration error handed to reconstruction (Sec. 3.3.3: "a standard
/// deviation of the camera parameters to avoid a perfect calibration"). Each parameter gets an
/// independent zero-mean Gaussian error.
struct CalibrationPerturbation {
  double focal_px = 0.0;      ///< default 0; std of fx and fy, px, ≥ 0
  double principal_px = 0.0;  ///< default 0; std of cx and cy, px, ≥ 0
  double distortion =
      0.0;  ///< default 0; std of each of k1, k2, p1, p2, k3 (normalised units), ≥ 0
  double rotation_rad =
      0.0;  ///< default 0; std of each component of the extrinsic rotation vector, rad, ≥ 0
  double translation_mm = 0.0;  ///< default 0; std of each component of T, mm, ≥ 0
  std::uint64_t seed = 1;       ///< default 1

  [[nodiscard]] bool is_zero() const {
    return focal_px == 0 && principal_px == 0 && distortion == 0 && rotation_rad == 0 &&
           translation_mm == 0;
  }
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The rig with every parameter perturbed as `perturbation` says (reproducible from its seed).
[[nodiscard]] camera::StereoRig perturb_calibration(const camera::StereoRig& rig,
                                                    const CalibrationPerturbation& perturbation);

}  // namespace onlinesurg::sim

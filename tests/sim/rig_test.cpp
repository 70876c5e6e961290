#include "onlinesurg/sim/rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/sim/projector.hpp"

namespace onlinesurg::sim {
namespace {
TEST(Rig, NanEyeDefaultsMatchTheDissertation) {
  const camera::StereoRig rig = naneye_stereo_rig();
  EXPECT_EQ(rig.left.width(), 250);
  EXPECT_EQ(rig.left.height(), 250);
  EXPECT_DOUBLE_EQ(rig.left.intrinsics().fx, 216.0);
  EXPECT_DOUBLE_EQ(rig.baseline(), 1.2);
  std::string why;
  EXPECT_TRUE(rig.left.distortion_invertible_over_image(&why)) << why;
  // Same lens as the embedded calibration file.
  const camera::StereoRig file =
      camera::read_stereo_rig(std::string(ONLINESURG_DATA_DIR) + "/calibration/naneye_stereo.yaml");
  EXPECT_EQ(file.left.distortion().coefficients(), rig.left.distortion().coefficients());
  const ProjectorPlacement placement;
  EXPECT_EQ(placement.position_mm,
            Eigen::Vector3d(0.6, 0.6, 0.0));  // 0.6 mm from each camera, 0.6 mm below
  EXPECT_DOUBLE_EQ(ProjectorPlacement::level_intensity(2),
                   0.25 * ProjectorPlacement::level_intensity(1));
  EXPECT_THROW((void)ProjectorPlacement::level_intensity(3), InvalidArgument);
}

TEST(Rectification, RotatedRigPutsTheRightCentreOnTheXAxis) {
  camera::StereoRig rig = naneye_stereo_rig();
  const Eigen::Vector3d r(0.00151, -0.00854, -0.00602);
  rig.T_right_left.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  rig.T_right_left.translation() = Eigen::Vector3d(-1.20088, -0.00424, 0.01008);
  const Rectification rect = rectification(rig);
  EXPECT_NEAR(
      (rect.R_rect_left * rect.R_rect_left.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0,
      1e-12);
  EXPECT_NEAR(rect.R_rect_left.determinant(), 1.0, 1e-12);
  const Eigen::Vector3d c_right = rig.T_right_left.inverse().translation();
  EXPECT_NEAR((rect.R_rect_left * c_right - Eigen::Vector3d(rect.baseline_mm, 0, 0)).norm(), 0.0,
              1e-12);
  // A point seen by both rectified cameras lands on the same row, disparity f·b/z.
  const Eigen::Vector3d X(0.7, -1.1, 9.0);
  const Eigen::Vector3d left = rect.R_rect_left * X;
  const Eigen::Vector3d right = rect.R_rect_right * (rig.T_right_left * X);
  EXPECT_NEAR(left.y() / left.z(), right.y() / right.z(), 1e-12);
  const double d = rect.focal_px * (left.x() / left.z() - right.x() / right.z());
  EXPECT_NEAR(d, rect.disparity(X), 1e-9);
  // OpenCV's Q reprojects (u, v, d) to the point.
  const Eigen::Vector4d uvd1(rect.focal_px * left.x() / left.z() + rect.cx,
                             rect.focal_px * left.y() / left.z() + rect.cy, d, 1.0);
  const Eigen::Vector4d h = rect.Q() * uvd1;
  EXPECT_NEAR((h.head<3>() / h[3] - left).norm(), 0.0, 1e-9);
  // The ideal rig rectifies to the left camera itself.
  EXPECT_NEAR((rectification(naneye_stereo_rig()).R_rect_left - Eigen::Matrix3d::Identity()).norm(),
              0.0, 1e-15);
  camera::StereoRig zero = naneye_stereo_rig();
  zero.T_right_left.translation().setZero();
  EXPECT_THROW((void)rectification(zero), InvalidArgument);
}

TEST(CalibrationPerturbation, ZeroIsIdentityAndStdMatches) {
  const camera::StereoRig rig = naneye_stereo_rig();
  const camera::StereoRig same = perturb_calibration(rig, {});
  EXPECT_EQ(same.left.intrinsics().fx, rig.left.intrinsics().fx);
  EXPECT_TRUE(same.T_right_left.isApprox(rig.T_right_left));
  double sum2_f = 0.0;
  double sum2_t = 0.0;
  double sum2_r = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const camera::StereoRig p =
        perturb_calibration(rig, {.focal_px = 2.0,
                                  .rotation_rad = 0.001,
                                  .translation_mm = 0.01,
                                  .seed = static_cast<std::uint64_t>(i + 1)});
    sum2_f += std::pow(p.left.intrinsics().fx - 216.0, 2);
    sum2_t += std::pow(p.T_right_left.translation().x() + 1.2, 2);
    sum2_r += std::pow(Eigen::AngleAxisd(p.T_right_left.linear()).angle(), 2);
    EXPECT_EQ(p.left.intrinsics().cx, 124.5);  // not perturbed
  }
  EXPECT_NEAR(std::sqrt(sum2_f / n), 2.0, 0.1);
  EXPECT_NEAR(std::sqrt(sum2_t / n), 0.01, 0.0005);
  EXPECT_NEAR(std::sqrt(sum2_r / n), 0.001 * std::sqrt(3.0), 0.0001);  // three components
  const auto a = perturb_calibration(rig, {.focal_px = 1.0, .seed = 9});
  const auto b = perturb_calibration(rig, {.focal_px = 1.0, .seed = 9});
  EXPECT_EQ(a.right.intrinsics().fy, b.right.intrinsics().fy);
  EXPECT_THROW((void)perturb_calibration(rig, {.focal_px = -1.0}), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::sim

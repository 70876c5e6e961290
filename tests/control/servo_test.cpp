#include "onlinesurg/control/servo.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "onlinesurg/control/servo_simulation.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Feature of a static world point seen from a camera moved by exp(h·twist) (twist in the camera
/// frame).
Eigen::Vector2d feature_after_motion(const Eigen::Vector3d& p_cam, const Vector6d& twist,
                                     double h) {
  const Eigen::Isometry3d T_old_new = exp_se3(h * twist);
  const Eigen::Vector3d p_new = T_old_new.inverse() * p_cam;
  return {p_new.x() / p_new.z(), p_new.y() / p_new.z()};
}

TEST(PointInteractionMatrix, HandDerivedCase) {
  // x = 0.5, y = −0.25, z = 2: first row [−1/2, 0, 1/4, −1/8, −5/4, −1/4].
  const auto L = point_interaction_matrix(0.5, -0.25, 2.0);
  Eigen::Matrix<double, 2, 6> expected;
  expected << -0.5, 0, 0.25, -0.125, -1.25, -0.25, 0, -0.5, -0.125, 1.0625, 0.125, -0.5;
  EXPECT_LT((L - expected).norm(), 1e-15);
}

TEST(PointInteractionMatrix, MatchesFiniteDifferences) {
  const Eigen::Vector3d p(12.0, -7.0, 85.0);
  const auto L = point_interaction_matrix(p.x() / p.z(), p.y() / p.z(), p.z());
  for (int i = 0; i < 6; ++i) {
    Vector6d twist = Vector6d::Zero();
    twist(i) = 1.0;
    const double h = 1e-6;
    const Eigen::Vector2d fd =
        (feature_after_motion(p, twist, h) - feature_after_motion(p, twist, -h)) / (2 * h);
    EXPECT_LT((L.col(i) - fd).norm(), 1e-8) << "column " << i;
  }
}

TEST(StereoInteractionMatrix, RightBlockMatchesMovingTheLeftCamera) {
  const Eigen::Isometry3d T_right_left = make_transform(
      rotation_from_rodrigues(Eigen::Vector3d(0.01, -0.02, 0.005)), Eigen::Vector3d(-5, 0.1, 0.2));
  const Eigen::Vector3d p_left(3, 4, 90), p_right = T_right_left * p_left;
  const auto L =
      stereo_interaction_matrix(p_left.head<2>() / p_left.z(), p_left.z(),
                                p_right.head<2>() / p_right.z(), p_right.z(), T_right_left);
  for (int i = 0; i < 6; ++i) {
    Vector6d twist = Vector6d::Zero();
    twist(i) = 1.0;
    const double h = 1e-6;
    // Rigid rig: moving the left camera by exp(h ξ) moves the right camera accordingly.
    auto right_feature = [&](double hh) {
      const Eigen::Isometry3d T_left_newleft = exp_se3(hh * twist);
      const Eigen::Vector3d pr = T_right_left * (T_left_newleft.inverse() * p_left);
      return Eigen::Vector2d(pr.x() / pr.z(), pr.y() / pr.z());
    };
    const Eigen::Vector2d fd = (right_feature(h) - right_feature(-h)) / (2 * h);
    EXPECT_LT((L.block<2, 1>(2, i) - fd).norm(), 1e-8) << "column " << i;
  }
}

TEST(CameraInteractionMatrix, MatchesConstrainedMotionFiniteDifferences) {
  // (4.24) against moving the camera with [v_x, v_y, 0, −v_y/d, v_x/d, 0] (ERRATA (4.23)).
  const double d = 40.0;
  const Eigen::Vector3d p(-9, 6, 120);
  const Eigen::Matrix2d L = camera_interaction_matrix(p.x() / p.z(), p.y() / p.z(), p.z(), d);
  for (int i = 0; i < 2; ++i) {
    const double vx = i == 0 ? 1.0 : 0.0, vy = i == 1 ? 1.0 : 0.0;
    Vector6d twist;
    twist << vx, vy, 0, -vy / d, vx / d, 0;
    const double h = 1e-6;
    const Eigen::Vector2d fd =
        (feature_after_motion(p, twist, h) - feature_after_motion(p, twist, -h)) / (2 * h);
    EXPECT_LT((L.col(i) - fd).norm(), 1e-9) << "column " << i;
  }
}

TEST(AdaptiveGain, SaturatesSpeedFarAndIsConstantNear) {
  EXPECT_DOUBLE_EQ(adaptive_gain(5.0, 2.0, 10.0) * 10.0, 5.0);  // speed = λ0
  EXPECT_DOUBLE_EQ(adaptive_gain(5.0, 2.0, 0.5), 2.5);          // λ0/a
  EXPECT_DOUBLE_EQ(adaptive_gain(5.0, 2.0, 0.01), 2.5);
  EXPECT_DOUBLE_EQ(adaptive_gain(5.0, 2.0, kNaN), 2.5);
}

TEST(DampedPseudoInverse, EqualsPseudoInverseWithoutDamping) {
  Eigen::Matrix<double, 4, 3> A;
  A << 1, 2, 3, 0, 1, 4, 5, 6, 0, 1, 0, 1;
  const Eigen::Matrix<double, 3, 4> expected = (A.transpose() * A).inverse() * A.transpose();
  const Eigen::Matrix<double, 3, 4> damped = damped_pseudo_inverse<4, 3>(A, 0.0);
  EXPECT_LT((damped - expected).norm(), 1e-12);
  const Eigen::Matrix<double, 4, 3> wide_inv = damped_pseudo_inverse<3, 4>(A.transpose(), 0.0);
  EXPECT_LT((wide_inv - expected.transpose()).norm(), 1e-12);
}

TEST(InstrumentServo, CommandRespectsTrocarAndReducesError) {
  const InstrumentServo servo({.lambda0 = 5.0, .threshold = 2.0});
  const Eigen::Isometry3d T_right_left =
      make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-5, 0, 0));
  const Eigen::Vector3d p(10, 5, 80), target = p + Eigen::Vector3d(0.02, -0.01, 0.03);
  auto feat = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d r = T_right_left * x;
    return Eigen::Vector4d(x.x() / x.z(), x.y() / x.z(), r.x() / r.z(), r.y() / r.z());
  };
  const ServoCommand c = servo.step(feat(p), feat(target), p.z(), p.z(), T_right_left,
                                    Eigen::Matrix3d::Identity(), 60.0);
  ASSERT_EQ(c.status, ServoStatus::kOk);
  EXPECT_NEAR(c.twist.head<3>().norm(), 2.5 * (target - p).norm(), 1e-3);  // λ0/a near the goal
  EXPECT_LT(c.twist.head<3>().normalized().dot((target - p).normalized()), 1.0 + 1e-12);
  EXPECT_GT(c.twist.head<3>().normalized().dot((target - p).normalized()),
            0.999);  // Gauss–Newton step
  EXPECT_DOUBLE_EQ(c.twist(3), -c.twist(1) / 60.0);
  EXPECT_DOUBLE_EQ(c.twist(4), c.twist(0) / 60.0);
}

TEST(InstrumentServo, BadInputsGiveZeroCommandAndReason) {
  const InstrumentServo servo;
  const Eigen::Isometry3d T =
      make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-5, 0, 0));
  const Eigen::Vector4d s(0.1, 0.1, 0.05, 0.1), g = Eigen::Vector4d::Zero();
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  EXPECT_EQ(servo.step(Eigen::Vector4d::Constant(kNaN), g, 80, 80, T, R, 50).status,
            ServoStatus::kInvalidInput);
  EXPECT_EQ(servo.step(s, g, 80, 80, T, R, 0.0).status, ServoStatus::kZeroDepth);
  EXPECT_EQ(servo.step(s, g, -1, 80, T, R, 50).status, ServoStatus::kBadDepth);
  EXPECT_EQ(servo.step(s, g, 80, 80, T, R, kNaN).status, ServoStatus::kInvalidInput);
  for (const auto& c : {servo.step(Eigen::Vector4d::Constant(kNaN), g, 80, 80, T, R, 50),
                        servo.step(s, g, 80, 80, T, R, 0.0)}) {
    EXPECT_TRUE(c.twist.isZero());
  }
  // Singular L (both features coincide at infinite depth): bounded, finite.
  const ServoCommand c = servo.step(s, g, 1e12, 1e12, T, R, 50);
  EXPECT_TRUE(c.twist.allFinite());
  EXPECT_LE(c.twist.head<3>().norm(), servo.options().lambda0 + 1e-9);
  EXPECT_THROW(InstrumentServo({.lambda0 = -1.0}), InvalidArgument);
}

TEST(CameraServo, BadInputsGiveZeroCommand) {
  const CameraServo servo;
  EXPECT_EQ(servo.step({kNaN, 0}, 100, 40).status, ServoStatus::kInvalidInput);
  EXPECT_EQ(servo.step({0.1, 0}, 100, 0).status, ServoStatus::kZeroDepth);
  EXPECT_EQ(servo.step({0.1, 0}, 0, 40).status, ServoStatus::kBadDepth);
  const ServoCommand c = servo.step({0.1, -0.05}, 100, 40);
  EXPECT_EQ(c.status, ServoStatus::kOk);
  EXPECT_LE(c.twist.head<2>().norm(), servo.options().lambda0 + 1e-12);
}

TEST(ServoSimulation, InstrumentConvergesBelowOnePixelWithin200Iterations) {
  const ServoSimulationResult r = simulate_servo({.task = ServoTask::kInstrument});
  EXPECT_EQ(r.status, ServoSimulationStatus::kConverged);
  ASSERT_GE(r.iterations_to_1px, 0);
  EXPECT_LT(r.iterations_to_1px, 200);
  EXPECT_LT(r.max_rcm_distance, 1e-6);    // 1e-9 m
  EXPECT_LT(r.max_twist_residual, 1e-9);  // every commanded twist is realisable through the trocar
  EXPECT_LT(r.final_error_3d, 0.05);
  // Error decays monotonically once image-based (up to numerical noise).
  for (std::size_t k = static_cast<std::size_t>(r.switch_iteration) + 1; k < r.samples.size();
       ++k) {
    EXPECT_LE(r.samples[k].error_px, r.samples[k - 1].error_px + 1e-6) << k;
  }
}

TEST(ServoSimulation, StartsPositionBasedOutsideTheViewAndSwitches) {
  ServoSimulationOptions o{.task = ServoTask::kInstrument, .iterations = 600};
  o.instrument_start = Eigen::Vector3d(60, 30, 70);  // outside the 640×480 view
  const ServoSimulationResult r = simulate_servo(o);
  ASSERT_GT(r.switch_iteration, 0);
  EXPECT_FALSE(r.samples.front().image_based);
  EXPECT_EQ(r.status, ServoSimulationStatus::kConverged);
  EXPECT_LT(r.final_error_3d, 0.05);  // the kinematic bias (≈3.5 mm) is removed by IBVS
}

TEST(ServoSimulation, CameraCentresTheInstrument) {
  const ServoSimulationResult r = simulate_servo({.task = ServoTask::kCamera});
  EXPECT_EQ(r.status, ServoSimulationStatus::kConverged);
  EXPECT_LT(r.final_error_px, 1.0);
  EXPECT_LT(r.max_rcm_distance, 1e-6);
  EXPECT_LT(r.max_twist_residual, 1e-9);
  EXPECT_GT(r.samples.front().error_px, 50.0);
}

TEST(ServoSimulation, RejectsInvalidOptions) {
  EXPECT_THROW((void)simulate_servo({.iterations = 0}), InvalidArgument);
  ServoSimulationOptions o;
  o.target.z() = -5;
  EXPECT_THROW((void)simulate_servo(o), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::control

#include "onlinesurg/control/servo.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <limits>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::control {
namespace {
using namespace test;  // helpers of hostile.hpp

/// Feature of a static world point seen from a camera moved by exp(h·twist) (twist in the camera
/// frame).
Eigen::Vector2d feature_after_motion(const Eigen::Vector3d& p_cam, const Vector6d& twist,
                                     double h) {
  const Eigen::Isometry3d T_old_new = exp_se3(h * twist);
  const Eigen::Vector3d p_new = T_old_new.inverse() * p_cam;
  return {p_new.x() / p_new.z(), p_new.y() / p_new.z()};
}

// Property tests on hostile input (issue 14): NaN, ±Inf, ±1e300, ±DBL_MAX, denormals, time going
// backwards or jumping, zero insertion depth, singular interaction matrices, degenerate paths.
// Whatever comes in, what comes out is finite and within the documented saturation limits, and the
// filters recover once valid input returns.

/// Asserts the documented saturation of a servo command.
void expect_saturated(const ServoCommand& c, const ServoOptions& o, int k) {
  ASSERT_TRUE(c.twist.allFinite()) << k << " " << to_string(c.status);
  ASSERT_LE(c.twist.head<3>().norm(), o.lambda0 * (1 + 1e-9)) << k;
  ASSERT_LE(c.twist.tail<3>().norm(), o.lambda0 / o.min_depth * (1 + 1e-9)) << k;
  ASSERT_TRUE(std::isfinite(c.error_px) && c.error_px >= 0.0) << k;
  ASSERT_TRUE(std::isfinite(c.gain) && c.gain >= 0.0) << k;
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

TEST(InstrumentServoProperty, HostileAndSingularInputGivesFiniteSaturatedTwists) {
  const ServoOptions o;
  const InstrumentServo servo(o);
  Random rng(1407);
  int singular = 0, ok = 0;
  for (int k = 0; k < 100000; ++k) {
    const double p_hostile = rng.uniform() < 0.5 ? 0.0 : 0.1;
    Eigen::Vector4d s, sd;
    for (int i = 0; i < 4; ++i) {
      s(i) = draw(rng, 0.6, p_hostile);
      sd(i) = draw(rng, 0.6, p_hostile);
    }
    Eigen::Isometry3d T_right_left =
        make_transform(random_rotation(rng), Eigen::Vector3d(-5, 0, 0));
    const double u = rng.uniform();
    if (u < 0.2) {  // coincident cameras and features: L_v has rank 2
      T_right_left = Eigen::Isometry3d::Identity();
      s.tail<2>() = s.head<2>();
    } else if (u < 0.25) {  // a matrix that is not a rotation
      T_right_left.linear() *= draw(rng, 1e3, 1.0);
    }
    Eigen::Matrix3d R_E_left = random_rotation(rng);
    if (rng.uniform() < 0.05) R_E_left(0, 0) = draw(rng, 1e300, 1.0);
    const std::array<double, 6> depths = {0.0, 1e-300, o.min_depth, 1e300, -1.0, 1e-3};
    const double z_left = rng.uniform() < 0.2 ? depths[rng.index(6)] : rng.uniform(10, 200);
    const double z_right = rng.uniform() < 0.2 ? draw(rng, 100, 1.0) : rng.uniform(10, 200);
    const double d = rng.uniform() < 0.2 ? depths[rng.index(6)] : rng.uniform(1, 200);
    const ServoCommand c = servo.step(s, sd, z_left, z_right, T_right_left, R_E_left, d);
    expect_saturated(c, o, k);
    singular += c.status == ServoStatus::kSingular;
    ok += c.status == ServoStatus::kOk;
    const Eigen::Vector3d p(draw(rng, 100, p_hostile), draw(rng, 100, p_hostile), 80);
    expect_saturated(servo.step_position(p, -p, R_E_left, d), o, k);
  }
  EXPECT_GT(singular, 1000);  // the coincident case is exercised
  EXPECT_GT(ok, 10000);
}

TEST(InstrumentServo, RejectsFeaturesBeyondTheFieldOfViewAndTinyDepths) {
  const InstrumentServo servo;
  const Eigen::Isometry3d T = make_transform(Eigen::Matrix3d::Identity(), {-5, 0, 0});
  const Eigen::Vector4d s(0.1, 0.0, 0.05, 0.0);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // A goal at 1e300: the pixel error used to be inf.
  EXPECT_EQ(servo.step(s, Eigen::Vector4d(1e300, 0, 0, 0), 80, 80, T, I, 50).status,
            ServoStatus::kInvalidInput);
  EXPECT_EQ(servo.step(s, s, 1e-300, 80, T, I, 50).status, ServoStatus::kBadDepth);
  EXPECT_EQ(servo.step(s, s, 0.0, 80, T, I, 50).status, ServoStatus::kBadDepth);
  EXPECT_EQ(servo.step(s, Eigen::Vector4d::Zero(), 80, 80, T, 1e300 * I, 50).status,
            ServoStatus::kInvalidInput);
  EXPECT_EQ(servo.step(s, Eigen::Vector4d::Zero(), 80, 80, T, I, 0.0).status,
            ServoStatus::kZeroDepth);
  EXPECT_EQ(servo.step(s, Eigen::Vector4d::Zero(), 80, 80, T, I, 50).status, ServoStatus::kOk);
}

TEST(CameraServoProperty, HostileInputGivesFiniteSaturatedTwists) {
  const ServoOptions o;
  const CameraServo servo(o);
  Random rng(1408);
  for (int k = 0; k < 100000; ++k) {
    const double p_hostile = rng.uniform() < 0.5 ? 0.0 : 0.2;
    const Eigen::Vector2d s = draw2(rng, 0.6, p_hostile), sd = draw2(rng, 0.3, p_hostile / 2);
    const double z = rng.uniform() < 0.3 ? draw(rng, 100, 1.0) : rng.uniform(10, 200);
    const double d = rng.uniform() < 0.3 ? draw(rng, 100, 1.0) : rng.uniform(1, 200);
    expect_saturated(servo.step(s, z, d, sd), o, k);
  }
  // Regression: a tiny positive feature depth gave a NaN twist (L overflowed).
  const ServoCommand c = servo.step({0.1, 0.1}, 1e-300, 50);
  EXPECT_TRUE(c.twist.allFinite());
  EXPECT_EQ(c.status, ServoStatus::kBadDepth);
}

TEST(DampedPseudoInverseProperty, SingularMatricesGiveBoundedInverses) {
  Random rng(1409);
  for (int k = 0; k < 20000; ++k) {
    Eigen::Matrix<double, 4, 3> A;
    const int rank = static_cast<int>(rng.index(3));  // 0, 1 or 2: always rank deficient
    A.setZero();
    for (int r = 0; r < rank; ++r) {
      Eigen::Vector4d a;
      Eigen::Vector3d b;
      for (int i = 0; i < 4; ++i) a(i) = rng.uniform(-100, 100);
      for (int i = 0; i < 3; ++i) b(i) = rng.uniform(-100, 100);
      A += a * b.transpose();
    }
    const double mu = rng.uniform() < 0.5 ? 1e-4 : 1e-2;
    const Eigen::Matrix<double, 3, 4> P = damped_pseudo_inverse<4, 3>(A, mu);
    ASSERT_TRUE(P.allFinite()) << k;
    // σ/(σ² + μ²) ≤ 1/(2μ): the damped inverse of any matrix is bounded.
    const Eigen::JacobiSVD<Eigen::Matrix<double, 3, 4>> svd(P);
    ASSERT_LE(svd.singularValues()(0), 1.0 / (2.0 * mu) * (1 + 1e-6)) << k;
    const Eigen::Matrix<double, 3, 4> P0 = damped_pseudo_inverse<4, 3>(A, 0.0);
    ASSERT_TRUE(P0.allFinite()) << k;
    const Eigen::Matrix<double, 2, 4> W = A.leftCols<2>().transpose();  // wide form
    ASSERT_TRUE((damped_pseudo_inverse<2, 4>(W, mu)).allFinite()) << k;
  }
}

TEST(InteractionMatrices, CoincidentAndCollinearFeaturesAreSingularButFinite) {
  // The same point in two coincident cameras: rows of L_v repeat, rank 2 < 3.
  const Eigen::Vector2d x(0.1, -0.2);
  const auto L = stereo_interaction_matrix(x, 80, x, 80, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(L.allFinite());
  const Eigen::JacobiSVD<Eigen::Matrix<double, 4, 3>> svd(L.leftCols<3>());
  EXPECT_LT(svd.singularValues()(2), 1e-12);
  const InstrumentServo servo;
  const ServoCommand c = servo.step({0.1, -0.2, 0.1, -0.2}, {0, 0, 0, 0}, 80, 80,
                                    Eigen::Isometry3d::Identity(), Eigen::Matrix3d::Identity(), 50);
  EXPECT_EQ(c.status, ServoStatus::kSingular);
  EXPECT_TRUE(c.twist.allFinite());
  EXPECT_LE(c.twist.head<3>().norm(), servo.options().lambda0 * (1 + 1e-9));
  // L_C,v (4.24) is negative definite for z, d > 0: never singular, finite for tiny d.
  const Eigen::Matrix2d Lc = camera_interaction_matrix(0.3, 0.3, 80, 1e-3);
  EXPECT_TRUE(Lc.allFinite());
  EXPECT_GT(Lc.determinant(), 0.0);
}

}  // namespace
}  // namespace onlinesurg::control

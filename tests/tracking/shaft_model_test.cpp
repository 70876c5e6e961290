#include "onlinesurg/tracking/shaft_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::tracking {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(WrapAngle, LandsInHalfOpenIntervalAndDiffersByWholeTurns) {
  EXPECT_DOUBLE_EQ(wrap_angle(1.5 * kPi), -0.5 * kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);  // (−π, π]: −π maps to +π
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(0.25), 0.25);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  for (int i = 0; i < 1000; ++i) {
    const double a = u(rng), w = wrap_angle(a);
    ASSERT_GT(w, -kPi) << a;
    ASSERT_LE(w, kPi) << a;
    const double turns = (a - w) / (2 * kPi);
    ASSERT_NEAR(turns, std::round(turns), 1e-9) << a;
  }
  EXPECT_TRUE(std::isnan(wrap_angle(std::numeric_limits<double>::quiet_NaN())));
}

TEST(ShaftState, AxisAndSideAreOrthonormalAndVectorRoundTrips) {
  const ShaftState s{12.0, -3.0, 7.0, 80.0, 0.7};
  EXPECT_NEAR(s.axis().norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.side().norm(), 1.0, 1e-15);
  EXPECT_NEAR(s.axis().dot(s.side()), 0.0, 1e-15);
  EXPECT_NEAR(s.axis().x(), std::cos(0.7), 1e-15);
  EXPECT_NEAR(s.side().x(), -std::sin(0.7), 1e-15);  // n = (−sin θ, cos θ)
  EXPECT_EQ(ShaftState::from_vector(s.vector()).vector(), s.vector());
  ShaftState bad = s;
  bad.hx = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(bad.finite());
}

/// u = fx·x/z + cx, v = fy·y/z + cy: the undistorted pinhole (2.6)-(2.8) written out.
Eigen::Vector2d pinhole(const Eigen::Vector3d& p) {
  return {500.0 * p.x() / p.z() + 320.0, 500.0 * p.y() / p.z() + 240.0};
}

TEST(ProjectAxis, VirtualPointsAreTheProjectedSilhouetteCornersAndAxisPoint) {
  // (3.4)-(3.5): k1, k2 = distal end ± r along d × (distal end), k3 = distal end + L·d.
  const camera::PinholeCamera cam(640, 480, {500, 500, 320, 240});
  ShaftAxis axis;
  axis.distal_end_mm = {10, 20, 100};
  axis.direction = {0, -2, 0};  // not normalised on purpose
  axis.radius_mm = 4.0;
  axis.model_length_mm = 60.0;
  axis.tip_mm = {10, 30, 100};
  const auto p = project_axis(axis, cam, 0.5);
  ASSERT_TRUE(p.has_value());
  const Eigen::Vector3d d(0, -1, 0);
  const Eigen::Vector3d perp = d.cross(axis.distal_end_mm).normalized();
  const Eigen::Vector2d a = pinhole(axis.distal_end_mm + 4.0 * perp);
  const Eigen::Vector2d b = pinhole(axis.distal_end_mm - 4.0 * perp);
  // Either order of the corners, k1 on the +n side of the state's axis.
  const bool ab = (p->k1 - a).norm() < 1e-9;
  EXPECT_NEAR((p->k1 - (ab ? a : b)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((p->k2 - (ab ? b : a)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((p->k3 - pinhole({10, -40, 100})).norm(), 0.0, 1e-9);
  EXPECT_NEAR((p->tip - pinhole(axis.tip_mm)).norm(), 0.0, 1e-9);
  EXPECT_EQ(p->position_mm, axis.distal_end_mm);
  EXPECT_EQ(p->time_s, 0.5);
  const ShaftState s = state_from_prediction(*p);
  EXPECT_GT((p->k1 - s.end()).dot(s.side()), 0.0);
  // The state (t, hx, hy, θ) of the definitions in state_from_prediction.
  const Eigen::Vector2d t = 0.5 * (a + b);
  EXPECT_NEAR(s.tx, t.x(), 1e-9);
  EXPECT_NEAR(s.ty, t.y(), 1e-9);
  EXPECT_NEAR(s.hx, 0.5 * (a - b).norm(), 1e-9);
  EXPECT_NEAR(s.hy, (pinhole({10, -40, 100}) - t).norm(), 1e-9);
  EXPECT_NEAR(s.theta, -kPi / 2, 1e-2);         // the axis points up the image (−y)
  EXPECT_NEAR(s.hx, 500.0 * 4.0 / 100.0, 0.2);  // ≈ f·r/z
}

TEST(ProjectAxis, BehindTheCameraOrAlongTheViewingRayGivesNothing) {
  const camera::PinholeCamera cam(640, 480, {500, 500, 320, 240});
  ShaftAxis behind;
  behind.distal_end_mm = {0, 0, -50};
  behind.tip_mm = {0, 0, -50};
  EXPECT_FALSE(project_axis(behind, cam, 0.0).has_value());
  ShaftAxis along;
  along.distal_end_mm = {0, 0, 100};
  along.direction = {0, 0, 1};
  EXPECT_FALSE(project_axis(along, cam, 0.0).has_value());
  ShaftAxis nan_axis;
  nan_axis.distal_end_mm.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(project_axis(nan_axis, cam, 0.0).has_value());
  ShaftAxis thin;
  thin.radius_mm = 0.0;
  EXPECT_THROW((void)project_axis(thin, cam, 0.0), InvalidArgument);
  ShaftAxis pointless;
  pointless.direction = Eigen::Vector3d::Zero();
  EXPECT_THROW((void)project_axis(pointless, cam, 0.0), InvalidArgument);
}

TEST(VisibleFraction, ShareOfTheCentreLineInsideTheImage) {
  // Axis along −x from x = 10: the samples at 10 − 20 (i + 0.5)/32 are inside for i ≤ 15.
  const ShaftState half{10.0, 50.0, 5.0, 40.0, kPi};
  EXPECT_DOUBLE_EQ(visible_fraction(half, 100, 100, 20.0), 0.5);
  const ShaftState inside{50.0, 50.0, 5.0, 40.0, 0.3};
  EXPECT_DOUBLE_EQ(visible_fraction(inside, 100, 100, 30.0), 1.0);
  // Clipped to hy: a model of length 8 from x = 10 along −x is all inside.
  const ShaftState shorter{10.0, 50.0, 5.0, 8.0, kPi};
  EXPECT_DOUBLE_EQ(visible_fraction(shorter, 100, 100, 20.0), 1.0);
  const ShaftState outside{-50.0, 50.0, 5.0, 40.0, kPi};
  EXPECT_DOUBLE_EQ(visible_fraction(outside, 100, 100, 20.0), 0.0);
  ShaftState nan_state = inside;
  nan_state.theta = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(visible_fraction(nan_state, 100, 100, 20.0), 0.0);
  EXPECT_DOUBLE_EQ(visible_fraction(inside, 0, 100, 20.0), 0.0);
}

}  // namespace
}  // namespace onlinesurg::tracking

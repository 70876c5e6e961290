// Property tests of the controllers and filters on hostile input (issue 14): NaN, ±Inf, ±1e300,
// ±DBL_MAX, denormals, time going backwards or jumping, zero insertion depth, singular
// interaction matrices, degenerate paths. Whatever comes in, what comes out is finite and within
// the documented saturation limits, and the filters recover once valid input returns.

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "onlinesurg/control/gaze.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/control/predictor.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/control/tremor_filter.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr std::array<double, 11> kHostile = {kNaN,  kInf, -kInf,  1e300,   -1e300, kMax,
                                             -kMax, 0.0,  1e-300, -5e-324, 1e30};

/// A hostile value with probability `p_hostile`, otherwise uniform in [−scale, scale].
double draw(Random& rng, double scale, double p_hostile = 0.3) {
  if (rng.uniform() < p_hostile) return kHostile[rng.index(kHostile.size())];
  return rng.uniform(-scale, scale);
}

Eigen::Vector2d draw2(Random& rng, double scale, double p_hostile = 0.3) {
  return {draw(rng, scale, p_hostile), draw(rng, scale, p_hostile)};
}

Eigen::Matrix3d random_rotation(Random& rng) {
  return rotation_from_rodrigues(
      Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
}

void expect_bounded(const HapticOutput& out, const HapticGuideOptions& o, int k) {
  ASSERT_TRUE(out.force.allFinite()) << k;
  ASSERT_LE(out.force.norm(), o.force.max_force * (1 + 1e-12)) << k;
  ASSERT_TRUE(std::isfinite(out.v) && out.v >= 0.0 && out.v <= o.max_speed) << k;
  ASSERT_TRUE(std::isfinite(out.omega) && std::abs(out.omega) <= o.law.max_omega) << k;
  ASSERT_TRUE(std::isfinite(out.blade_angle)) << k;
  ASSERT_TRUE(out.blade_estimate.allFinite()) << k;
  ASSERT_TRUE(std::isfinite(out.errors.r) && out.errors.r >= 0.0) << k;
}

TEST(HapticGuideProperty, HostileInputGivesFiniteSaturatedOutputAndTheGuideRecovers) {
  const PlanarPath path = make_sine_path();
  const HapticGuideOptions o;
  Random rng(1401);
  for (int trial = 0; trial < 12; ++trial) {
    HapticGuide guide(path, o);
    guide.engage({5, 0}, 0.0, {0, 0});
    HapticOutput out;
    for (int k = 0; k < 3000; ++k) {  // 3 s of garbage from the stylus and the camera
      HapticInput in;
      in.device_position = draw2(rng, 50);
      in.has_vision = rng.uniform() < 0.2;
      in.vision_blade = draw2(rng, 100);
      out = guide.step(in);
      expect_bounded(out, o, k);
    }
    // 6 s of valid input: blade seen at 25 frames/s at x = 20 mm on the path, stylus pushed
    // forward along the commanded blade direction at 3 mm/s.
    const Eigen::Vector2d blade = path.evaluate(20.0).position;
    Eigen::Vector2d device(0, 0);
    for (int k = 0; k < 6000; ++k) {
      HapticInput in;
      device += 0.003 * Eigen::Vector2d(std::cos(out.blade_angle), std::sin(out.blade_angle));
      in.device_position = device;
      in.has_vision = k % 40 == 0;
      in.vision_blade = blade;
      out = guide.step(in);
      expect_bounded(out, o, k);
    }
    EXPECT_LT((out.blade_estimate - blade).norm(), 0.5) << trial;
    EXPECT_GT(out.v, 1.0) << trial;  // the tremor filter was not left at a rejected extreme
    EXPECT_EQ(out.flags & (kHapticVisionStale | kHapticDeviceRejected), 0u) << trial;
  }
}

TEST(HapticGuideProperty, PositionsBeyondTheWorkspaceAreRejected) {
  const PlanarPath path = make_sine_path();
  HapticGuide guide(path);
  guide.engage({5, 0}, 0.0, {0, 0});
  HapticInput in;
  in.device_position = {1e300, 0};
  in.has_vision = true;
  in.vision_blade = {-1e300, 0};
  const HapticOutput out = guide.step(in);
  EXPECT_TRUE(out.flags & kHapticDeviceRejected);
  EXPECT_TRUE(out.flags & kHapticVisionRejected);
  EXPECT_LT((out.blade_estimate - Eigen::Vector2d(5, 0)).norm(), 1e-6);
}

TEST(HapticGuide, StaleVisionFadesTheFixtureToAHold) {
  const PlanarPath path = make_sine_path();
  const HapticGuideOptions o;  // stale_after 0.2 s, stale_fade 0.5 s
  HapticGuide guide(path, o);
  guide.engage({5, 0}, 0.0, {0, 0});
  HapticInput in;  // the stylus rests at the origin; the camera sees the blade 2 mm to the left
  in.has_vision = true;
  in.vision_blade = {5, 2};
  HapticOutput out = guide.step(in);
  for (int k = 0; k < 1000; ++k) {
    in.has_vision = k % 40 == 39;
    out = guide.step(in);
  }
  const double pulled = out.force.norm();
  EXPECT_GT(pulled, 0.5);  // the fixture pulls the stylus towards the proxy (≈ kp · 2 mm)
  in.has_vision = false;   // vision lost
  double previous = pulled, max_step = 0.0;
  for (int k = 0; k < 1000; ++k) {
    out = guide.step(in);
    max_step = std::max(max_step, std::abs(out.force.norm() - previous));
    previous = out.force.norm();
    if (k == 100) {  // not stale yet: still guided
      EXPECT_GT(out.force.norm(), 0.5 * pulled);
    }
  }
  EXPECT_TRUE(out.flags & kHapticVisionStale);
  EXPECT_EQ(out.v, 0.0);
  EXPECT_EQ(out.omega, 0.0);
  EXPECT_EQ(out.force.norm(), 0.0);         // 1 s after the last frame: faded out, stylus at rest
  EXPECT_LT(max_step, 2.0 * pulled / 500);  // a linear fade over 500 steps, no force step
  // Vision back: the fixture returns at the same rate, without a jump.
  in.has_vision = true;
  out = guide.step(in);
  EXPECT_LT(out.force.norm(), 2.0 * pulled / 500);
  in.has_vision = false;
  for (int k = 0; k < 600; ++k) {
    in.has_vision = k % 40 == 39;
    out = guide.step(in);
  }
  EXPECT_NEAR(out.force.norm(), pulled, 0.2 * pulled);
}

TEST(HapticGuideOptions, RejectsBadFadeAndWorkspace) {
  std::string why;
  EXPECT_FALSE((HapticGuideOptions{.stale_fade = 0.0}).is_valid(&why));
  EXPECT_NE(why.find("stale_fade"), std::string::npos);
  EXPECT_FALSE((HapticGuideOptions{.max_position = kNaN}).is_valid(&why));
  EXPECT_NE(why.find("max_position"), std::string::npos);
  EXPECT_FALSE((PathFollowingOptions{.max_s_dot = -1}).is_valid(&why));
  EXPECT_TRUE(HapticGuideOptions{}.is_valid(&why));
}

TEST(PathFollowingLawProperty, HostileErrorsGiveBoundedCommands) {
  const PathFollowingOptions o;
  Random rng(1402);
  for (int k = 0; k < 200000; ++k) {
    PathErrors e;
    e.s1 = draw(rng, 20);
    e.y1 = draw(rng, 20);
    e.theta = draw(rng, 3.2);
    e.kappa = draw(rng, 2);
    const double v = rng.uniform() < 0.2 ? draw(rng, 10, 1.0) : rng.uniform(0, 10);
    const PathFollowingCommand c = path_following_law(e, v, o);
    ASSERT_TRUE(std::isfinite(c.omega) && std::abs(c.omega) <= o.max_omega) << k;
    ASSERT_TRUE(std::isfinite(c.s_dot) && std::abs(c.s_dot) <= o.max_s_dot) << k;
    if (std::isfinite(e.y1)) {
      ASSERT_LE(std::abs(c.delta), o.theta_a) << k;
    }
  }
}

TEST(PlanarPathProperty, DegeneratePathsAreRefusedAndQueriesStayOnThePath) {
  EXPECT_THROW(PlanarPath(std::span<const Eigen::Vector2d>{}), InvalidArgument);
  const std::array<Eigen::Vector2d, 2> two = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0)};
  EXPECT_THROW(PlanarPath{two}, InvalidArgument);
  // Finite points whose spacing overflows: refused (was accepted with an infinite length).
  const std::array<Eigen::Vector2d, 3> far = {Eigen::Vector2d(-1e300, 0), Eigen::Vector2d(0, 0),
                                              Eigen::Vector2d(1e300, 1e300)};
  EXPECT_THROW(PlanarPath{far}, InvalidArgument);
  const std::array<Eigen::Vector2d, 3> same = {Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0),
                                               Eigen::Vector2d(1, 0)};
  EXPECT_THROW(PlanarPath{same}, InvalidArgument);

  const PlanarPath path = make_sine_path();
  Random rng(1403);
  for (int k = 0; k < 5000; ++k) {
    const Eigen::Vector2d q = draw2(rng, 200);
    const double hint = draw(rng, 200);
    const double r = path.closest(q), rl = path.closest_local(q, hint);
    ASSERT_TRUE(r >= 0.0 && r <= path.length()) << k;
    ASSERT_TRUE(rl >= 0.0 && rl <= path.length()) << k;
    const PathPoint p = path.evaluate(hint);
    ASSERT_TRUE(p.position.allFinite() && p.d1.allFinite() && p.d2.allFinite()) << k;
  }
}

TEST(TremorFilterProperty, OutputIsAlwaysFiniteAndRecovers) {
  Random rng(1404);
  for (int trial = 0; trial < 20; ++trial) {
    TremorFilter<2> filter, moderate;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector2d y = filter.step(draw2(rng, 100, 0.5));
      ASSERT_TRUE(y.allFinite()) << trial << " " << k;
      // NaN/Inf among moderate samples: skipped, the filter goes on.
      const Eigen::Vector2d x = draw2(rng, 100, 0.5);
      ASSERT_TRUE(moderate.step(x.allFinite() ? x.cwiseMax(-100).cwiseMin(100) : x).allFinite());
    }
    const Eigen::Vector2d c(3.0, -4.0);
    Eigen::Vector2d y;
    for (int k = 0; k < 10000; ++k) y = moderate.step(c);  // 10 s of a constant input at 1 kHz
    EXPECT_LT((y - c).norm(), 1e-4) << trial;
  }
  // Alternating ±DBL_MAX used to overflow the state to ±Inf and then NaN for ever.
  TremorFilter<1> filter;
  for (int k = 0; k < 10; ++k) {
    const auto y = filter.step(Eigen::Matrix<double, 1, 1>(k % 2 ? -kMax : kMax));
    ASSERT_TRUE(y.allFinite()) << k;
  }
  for (int k = 0; k < 5000; ++k) {
    ASSERT_TRUE(filter.step(Eigen::Matrix<double, 1, 1>(1.0)).allFinite()) << k;
  }
}

TEST(FeaturePredictorProperty, HostileMeasurementsAndTimeStepsKeepAFiniteState) {
  Random rng(1405);
  for (int trial = 0; trial < 20; ++trial) {
    FeaturePredictor<2> p(HapticGuideOptions{}.predictor);
    for (int k = 0; k < 3000; ++k) {
      if (rng.uniform() < 0.3) (void)p.correct(draw2(rng, 100, 0.5));
      const double dt = rng.uniform() < 0.5 ? draw(rng, 1.0, 1.0) : 1e-3;  // backwards, NaN, 1e300
      p.predict(dt);
      ASSERT_TRUE(p.position().allFinite() && p.velocity().allFinite()) << trial << " " << k;
      ASSERT_TRUE(p.filter().covariance().allFinite()) << trial << " " << k;
      ASSERT_TRUE(std::isfinite(p.time_since_measurement()) && p.time_since_measurement() >= 0.0);
    }
    const Eigen::Vector2d z(7.0, -2.0);
    for (int k = 0; k < 50; ++k) {
      p.predict(0.04);
      ASSERT_TRUE(p.correct(z)) << trial << " " << k;
    }
    EXPECT_LT((p.position() - z).norm(), 0.05) << trial;
  }
  // Regression: ±DBL_MAX measurements overflowed the residual and left the state at ±Inf.
  FeaturePredictor<1> p;
  EXPECT_TRUE(p.correct(Eigen::Matrix<double, 1, 1>(1.0)));
  EXPECT_FALSE(p.correct(Eigen::Matrix<double, 1, 1>(kMax)));
  EXPECT_FALSE(p.correct(Eigen::Matrix<double, 1, 1>(1e300)));
  EXPECT_NEAR(p.position()(0), 1.0, 1e-12);
}

TEST(FeaturePredictor, HugeTimeGapHoldsInsteadOfOverflowing) {
  FeaturePredictor<2> p;
  p.correct({1, 2});
  p.predict(0.04);
  p.correct({1.4, 2});  // 10 mm/s
  p.predict(1e300);     // a clock jump
  EXPECT_TRUE(p.filter().covariance().allFinite());
  EXPECT_LT((p.position() - Eigen::Vector2d(1.4, 2)).norm(), 0.5 * 10 + 1e-9);  // ≤ max_horizon
  EXPECT_TRUE(p.correct({1.5, 2}));
  EXPECT_TRUE(p.position().allFinite());
}

TEST(GazeFilterProperty, ValueStaysFiniteInsideTheSamplesUsed) {
  Random rng(1406);
  for (int trial = 0; trial < 20; ++trial) {
    GazeFilter filter;
    double t = 0.0;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(kInf), hi = -lo;
    for (int k = 0; k < 5000; ++k) {
      const double u = rng.uniform();
      // Forward steps, repeats, time going backwards, huge gaps, NaN/Inf timestamps.
      const double step = u < 0.6    ? 1.0 / 220
                          : u < 0.7  ? 0.0
                          : u < 0.8  ? -0.5
                          : u < 0.85 ? 1e6
                                     : kNaN;
      const double when = u < 0.9 ? t + step : kHostile[rng.index(kHostile.size())];
      const Eigen::Vector2d z = draw2(rng, 2000, 0.3);
      if (filter.add(when, z)) {
        t = when;
        lo = lo.cwiseMin(z);
        hi = hi.cwiseMax(z);
      }
      if (!filter.initialized()) continue;
      const Eigen::Vector2d x = filter.value();
      ASSERT_TRUE(x.allFinite()) << trial << " " << k;
      const Eigen::Vector2d slack = 1e-12 * (lo.cwiseAbs() + hi.cwiseAbs());
      ASSERT_TRUE(((x - lo).array() >= -slack.array()).all()) << trial << " " << k;
      ASSERT_TRUE(((hi - x).array() >= -slack.array()).all()) << trial << " " << k;
      ASSERT_TRUE(filter.gain() > 0.0 && filter.gain() <= 1.0) << trial << " " << k;
    }
  }
  // ±DBL_MAX samples are refused (they used to overflow (A.28) to Inf).
  GazeFilter filter;
  EXPECT_TRUE(filter.add(0.0, {100, 100}));
  EXPECT_FALSE(filter.add(0.01, {kMax, -kMax}));
  EXPECT_FALSE(filter.add(0.02, {2e6, 0}));
  EXPECT_TRUE(filter.value().isApprox(Eigen::Vector2d(100, 100)));
}

/// Asserts the documented saturation of a servo command.
void expect_saturated(const ServoCommand& c, const ServoOptions& o, int k) {
  ASSERT_TRUE(c.twist.allFinite()) << k << " " << to_string(c.status);
  ASSERT_LE(c.twist.head<3>().norm(), o.lambda0 * (1 + 1e-9)) << k;
  ASSERT_LE(c.twist.tail<3>().norm(), o.lambda0 / o.min_depth * (1 + 1e-9)) << k;
  ASSERT_TRUE(std::isfinite(c.error_px) && c.error_px >= 0.0) << k;
  ASSERT_TRUE(std::isfinite(c.gain) && c.gain >= 0.0) << k;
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

#include "onlinesurg/control/haptics.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/testing/counting_new.hpp"

namespace onlinesurg::control {
namespace {

using namespace test;  // helpers of hostile.hpp

/// Integrates the Serret–Frenet model (4.33)–(4.35) on a straight path under the law.
double settle_lateral(double y0, double theta0) {
  const PathFollowingOptions o;
  double s1 = 0, y1 = y0, th = theta0;
  const double v = 3.0, dt = 1e-3;
  for (int k = 0; k < 20000; ++k) {
    const auto c = path_following_law({.s1 = s1, .y1 = y1, .theta = th}, v, o);
    s1 += dt * (v * std::cos(th) - c.s_dot);
    y1 += dt * (v * std::sin(th));
    th += dt * c.omega;
  }
  return std::abs(y1) + std::abs(th) + std::abs(s1);
}

HapticGuideOptions test_guide_options() { return {}; }

TEST(PathFollowingLaw, ApproachAngleIsOddAndBounded) {
  const PathFollowingOptions o;
  for (double y : {0.1, 1.0, 10.0, 1e6}) {
    EXPECT_DOUBLE_EQ(approach_angle(-y, o), -approach_angle(y, o));
    EXPECT_LT(std::abs(approach_angle(y, o)), o.theta_a + 1e-15);
    EXPECT_LT(approach_angle(y, o), 0.0);  // left of the path → steer right
  }
}

TEST(PathFollowingLaw, StraightPathOnPathGivesZeroTurn) {
  const PathErrors e{};  // on the path, aligned, κ = 0
  const auto c = path_following_law(e, 2.0, {});
  EXPECT_DOUBLE_EQ(c.omega, 0.0);
  EXPECT_DOUBLE_EQ(c.s_dot, 2.0);
  // Curvature feed-forward (4.37): ω = κṡ when all errors are zero.
  const auto curved = path_following_law({.kappa = 0.05}, 2.0, {});
  EXPECT_NEAR(curved.omega, 0.1, 1e-12);
}

TEST(PathFollowingLaw, ConvergesFromBothSides) {
  EXPECT_LT(settle_lateral(2.0, 0.0), 1e-4);
  EXPECT_LT(settle_lateral(-2.0, 0.0), 1e-4);
  EXPECT_LT(settle_lateral(0.5, 0.6), 1e-4);
  EXPECT_LT(settle_lateral(-0.5, -0.6), 1e-4);
}

TEST(PathFollowingLaw, PrintedEvenApproachAngleFailsFromOneSide) {
  // ERRATA (4.38): with δ = k3·y1² the blade cannot steer back from one side. Emulate it.
  const PathFollowingOptions o;
  auto run = [&](double y0) {
    double y1 = y0, th = 0;
    for (int k = 0; k < 20000; ++k) {
      const double delta = o.k3 * y1 * y1 * 0.1;
      const double dth = -o.k2 * (th - delta);
      th += 1e-3 * dth;
      y1 += 1e-3 * 3.0 * std::sin(th);
    }
    return std::abs(y1);
  };
  EXPECT_GT(std::max(run(1.0), run(-1.0)), 1.0);
}

TEST(HapticForces, DampingOpposesMotionAndIsBounded) {
  const HapticForceOptions o;
  const Eigen::Vector2d f = damping_force({0, 0}, {0.01, 0}, 1e-3, o);
  EXPECT_LT(f.x(), 0.0);
  EXPECT_NEAR(f.y(), 0.0, 1e-15);
  // 20 mm/s → (1 − e⁻¹) f_max.
  EXPECT_NEAR(damping_force({0, 0}, {0.02, 0}, 1e-3, o).norm(),
              (1 - std::exp(-1.0)) * o.damping_max_force, 1e-12);
  EXPECT_LE(damping_force({0, 0}, {1e9, 0}, 1e-3, o).norm(), o.damping_max_force + 1e-12);
  EXPECT_TRUE(damping_force({1, 1}, {1, 1}, 1e-3, o).isZero());
}

TEST(HapticForces, FixturePullsTowardsProxy) {
  const HapticForceOptions o{.kp = 0.5, .kd = 0.1};
  const Eigen::Vector2d f = fixture_force({1, 2}, {0, 0}, {0, 0}, {0, 0}, o);
  EXPECT_NEAR(f.x(), 0.5, 1e-15);
  EXPECT_NEAR(f.y(), 1.0, 1e-15);
  const Eigen::Vector2d g = fixture_force({0, 0}, {0, 0}, {0, 0}, {2, 0}, o);
  EXPECT_NEAR(g.x(), -0.2, 1e-15);  // opposes the relative velocity
}

TEST(HapticGuide, StepAllocatesNothing) {
  const PlanarPath path = make_sine_path();
  HapticGuide guide(path, test_guide_options());
  guide.engage({1, 1}, 0.5, {0, 0});
  HapticInput in;
  testing::AllocationCounter counter;
  for (int k = 0; k < 2000; ++k) {
    in.device_position = Eigen::Vector2d(0.003 * k, 0.0001 * k);
    in.has_vision = k % 40 == 0;
    in.vision_blade = Eigen::Vector2d(1 + 0.003 * k, 1);
    if (k == 500) in.device_position.x() = kNaN;
    (void)guide.step(in);
  }
  EXPECT_EQ(counter.count().allocations, 0);
  // The counter does count: a vector allocation is seen.
  testing::AllocationCounter check;
  {
    std::vector<double> v(10);
    v[0] = 1;
  }
  EXPECT_GT(check.count().allocations, 0);
}

TEST(HapticGuide, GarbageInputGivesFiniteBoundedOutput) {
  const PlanarPath path = make_sine_path();
  HapticGuideOptions o = test_guide_options();
  HapticGuide guide(path, o);
  EXPECT_EQ(guide.step({}).flags & kHapticNotEngaged, kHapticNotEngaged);
  guide.engage({1, 0.5}, 0.0, {0, 0});
  const double values[] = {kNaN, kInf, -kInf, 1e300, -1e300, 0.0, 1e-300};
  std::uint32_t seen = 0;
  for (int k = 0; k < 3000; ++k) {
    HapticInput in;
    in.device_position = Eigen::Vector2d(values[k % 7], values[(k / 7) % 7]);
    in.has_vision = k % 3 == 0;
    in.vision_blade = Eigen::Vector2d(values[(k / 3) % 7], values[(k / 5) % 7]);
    const HapticOutput out = guide.step(in);
    seen |= out.flags;
    ASSERT_TRUE(out.force.allFinite()) << k;
    ASSERT_LE(out.force.norm(), o.force.max_force + 1e-9);
    ASSERT_TRUE(std::isfinite(out.v) && out.v >= 0.0 && out.v <= o.max_speed);
    ASSERT_TRUE(std::isfinite(out.omega) && std::abs(out.omega) <= o.law.max_omega);
    ASSERT_TRUE(std::isfinite(out.blade_angle));
  }
  EXPECT_TRUE(seen & kHapticDeviceRejected);
  EXPECT_TRUE(seen & kHapticVisionRejected);
}

TEST(HapticGuide, StaleVisionStopsTheBlade) {
  const PlanarPath path = make_sine_path();
  HapticGuide guide(path);
  guide.engage({1, 0.0}, 0.0, {0, 0});
  HapticOutput out;
  for (int k = 0; k < 500; ++k) {  // moving stylus, no vision for 0.5 s
    HapticInput in;
    in.device_position = Eigen::Vector2d(0.005 * k, 0);
    out = guide.step(in);
  }
  EXPECT_TRUE(out.flags & kHapticVisionStale);
  EXPECT_EQ(out.v, 0.0);
  EXPECT_EQ(out.omega, 0.0);
}

// Property tests on hostile input (issue 14): NaN, ±Inf, ±1e300, ±DBL_MAX, denormals, time going
// backwards or jumping, zero insertion depth, singular interaction matrices, degenerate paths.
// Whatever comes in, what comes out is finite and within the documented saturation limits, and the
// filters recover once valid input returns.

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

}  // namespace
}  // namespace onlinesurg::control

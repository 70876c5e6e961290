#include "onlinesurg/control/path.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::control {
namespace {

using namespace test;  // helpers of hostile.hpp

constexpr double kPi = std::numbers::pi;

TEST(PlanarPath, CircleCurvatureAndTangent) {
  // Counter-clockwise circle of radius 20: κ = +1/20, tangent angle = φ + π/2.
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 200; ++i) {
    const double phi = kPi * i / 200.0;
    pts.emplace_back(20 * std::cos(phi), 20 * std::sin(phi));
  }
  const PlanarPath path(pts);
  EXPECT_NEAR(path.length(), 20 * kPi, 1e-2);
  for (double r : {10.0, 30.0, 50.0}) {
    const PathPoint p = path.evaluate(r);
    const double phi = std::atan2(p.position.y(), p.position.x());
    EXPECT_NEAR(p.position.norm(), 20.0, 1e-5);
    EXPECT_NEAR(p.curvature(), 1.0 / 20.0, 1e-4);
    EXPECT_NEAR(wrap_angle(p.tangent_angle() - phi - kPi / 2), 0.0, 1e-5);
  }
}

TEST(PlanarPath, SineCurvatureMatchesGraphFormula) {
  // (A.11) κ = y''/(1 + y'²)^{3/2} for the graph y = A sin(kx).
  const PlanarPath path = make_sine_path(7.0, 60.0, 120.0, 481);
  const double k = 2 * kPi / 60.0;
  for (double x : {7.0, 15.0, 31.0, 50.0}) {
    const double r = path.closest({x, 7.0 * std::sin(k * x)});
    const PathPoint p = path.evaluate(r);
    const double xx = p.position.x();
    const double yp = 7 * k * std::cos(k * xx), ypp = -7 * k * k * std::sin(k * xx);
    EXPECT_NEAR(p.curvature(), ypp / std::pow(1 + yp * yp, 1.5), 2e-4) << x;
  }
}

TEST(PlanarPath, ClosestPointMatchesBruteForce) {
  const PlanarPath path = make_sine_path();
  for (const Eigen::Vector2d& q :
       {Eigen::Vector2d(10, 3), Eigen::Vector2d(47, -9), Eigen::Vector2d(90, 0.5),
        Eigen::Vector2d(-5, 1), Eigen::Vector2d(30, 12)}) {
    double best = INFINITY, best_r = 0;
    for (int i = 0; i <= 200000; ++i) {
      const double r = path.length() * i / 200000.0;
      const double d = (path.evaluate(r).position - q).norm();
      if (d < best) best = d, best_r = r;
    }
    const double r = path.closest(q);
    EXPECT_NEAR((path.evaluate(r).position - q).norm(), best, 1e-6) << q.transpose();
    EXPECT_NEAR(r, best_r, 1e-2);
    // At the closest interior point the error is normal to the path: s1 = 0.
    if (r > 0 && r < path.length()) {
      EXPECT_NEAR(path.errors(q, 0.0, r).s1, 0.0, 1e-6);
    }
  }
}

TEST(PlanarPath, RejectsDegenerateInput) {
  std::vector<Eigen::Vector2d> two = {{0, 0}, {1, 0}};
  EXPECT_THROW(PlanarPath{two}, InvalidArgument);
  std::vector<Eigen::Vector2d> dup = {{0, 0}, {0, 0}, {1, 0}};
  EXPECT_THROW(PlanarPath{dup}, InvalidArgument);
  std::vector<Eigen::Vector2d> nan = {{0, 0}, {kNaN, 0}, {1, 0}};
  EXPECT_THROW(PlanarPath{nan}, InvalidArgument);
}

// Property tests on hostile input (issue 14): NaN, ±Inf, ±1e300, ±DBL_MAX, denormals, time going
// backwards or jumping, zero insertion depth, singular interaction matrices, degenerate paths.
// Whatever comes in, what comes out is finite and within the documented saturation limits, and the
// filters recover once valid input returns.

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

}  // namespace
}  // namespace onlinesurg::control

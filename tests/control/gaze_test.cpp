#include "onlinesurg/control/gaze.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::control {
namespace {

using namespace test;  // helpers of hostile.hpp

TEST(GazeFilter, EqualsBruteForceExponentialWeightedMean) {
  GazeFilter f({.tau = 0.3});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 800), jitter(0.002, 0.008);
  std::vector<double> ts;
  std::vector<Eigen::Vector2d> zs;
  double t = 0;
  for (int n = 0; n < 300; ++n) {
    t += jitter(rng);  // ~220 Hz with irregular timestamps
    const Eigen::Vector2d z(u(rng), u(rng));
    ts.push_back(t);
    zs.push_back(z);
    ASSERT_TRUE(f.add(t, z));
    if (n % 50 == 0 || n == 299) {
      Eigen::Vector2d num = Eigen::Vector2d::Zero();
      double den = 0;
      for (std::size_t i = 0; i < ts.size(); ++i) {
        const double w = std::exp(-(t - ts[i]) / 0.3);
        num += w * zs[i];
        den += w;
      }
      EXPECT_LT((f.value() - num / den).norm(), 1e-9) << n;
    }
  }
}

TEST(GazeFilter, SteadyGainAndBadSamples) {
  GazeFilter f({.tau = 0.1});
  for (int n = 0; n < 2000; ++n) f.add(n * 0.005, {1, 1});
  EXPECT_NEAR(f.gain(), 1.0 - std::exp(-0.005 / 0.1), 1e-12);
  const Eigen::Vector2d before = f.value();
  EXPECT_FALSE(f.add(20.0, {std::numeric_limits<double>::quiet_NaN(), 0}));
  EXPECT_FALSE(f.add(1.0, {5, 5}));  // time going back
  EXPECT_EQ(f.value(), before);
  EXPECT_THROW(GazeFilter({.tau = 0.0}), InvalidArgument);
}

TEST(GazeFilter, CameraCommandMovesTowardsGaze) {
  const CameraServo servo;
  const ServoCommand c = gaze_camera_command(servo, {500, 240}, 800, {320, 240}, 100, 40);
  ASSERT_EQ(c.status, ServoStatus::kOk);
  EXPECT_GT(c.twist(0), 0.0);  // gaze right of centre → camera moves right
  EXPECT_NEAR(c.twist(1), 0.0, 1e-12);
  EXPECT_EQ(gaze_camera_command(servo, {500, 240}, 0, {320, 240}, 100, 40).status,
            ServoStatus::kInvalidInput);
}

// Property tests on hostile input (issue 14): NaN, ±Inf, ±1e300, ±DBL_MAX, denormals, time going
// backwards or jumping, zero insertion depth, singular interaction matrices, degenerate paths.
// Whatever comes in, what comes out is finite and within the documented saturation limits, and the
// filters recover once valid input returns.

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

TEST(GazeFilter, WhiteNoiseReductionMatchesClosedForm) {
  // Stationary gaze + white noise: the steady filter is x ← x + k(z − x), whose output variance
  // is k/(2 − k) of the input variance.
  const double tau = 0.3, dt = 1.0 / 220.0, sigma = 15.0;
  GazeFilter f({.tau = tau});
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, sigma);
  double sum2 = 0;
  int n = 0;
  for (int i = 0; i < 200000; ++i) {
    ASSERT_TRUE(f.add(i * dt, Eigen::Vector2d(400 + g(rng), 300 + g(rng))));
    if (i > 2000) {
      sum2 += (f.value() - Eigen::Vector2d(400, 300)).squaredNorm() / 2;
      ++n;
    }
  }
  const double k = 1 - std::exp(-dt / tau);
  EXPECT_NEAR(sigma / std::sqrt(sum2 / n), std::sqrt((2 - k) / k), 0.03 * std::sqrt((2 - k) / k));
}

}  // namespace
}  // namespace onlinesurg::control

#include "onlinesurg/control/predictor.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>

#include "hostile.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/testing/predictor_bridge.hpp"

namespace onlinesurg::control {
namespace {

using namespace test;  // helpers of hostile.hpp

TEST(FeaturePredictor, TracksConstantVelocityBetweenFrames) {
  FeaturePredictor<2> p({.acceleration_noise = 1.0, .measurement_noise = 1e-6});
  const Eigen::Vector2d v(3.0, -1.0);
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 1e-3;
    if (k % 40 == 0) p.correct(v * t);
    if (k < 1000) p.predict(1e-3);
  }
  EXPECT_LT((p.position() - v * 1.0).norm(), 1e-4);
  EXPECT_LT((p.velocity() - v).norm(), 1e-2);
  // A prediction grows the covariance.
  const double before = p.filter().covariance().trace();
  p.predict(0.01);
  EXPECT_GT(p.filter().covariance().trace(), before);
  EXPECT_FALSE(p.correct({kNaN, 0}));
}

TEST(FeaturePredictor, StaleTrackHoldsInsteadOfDrifting) {
  FeaturePredictor<2> p({.max_horizon = 0.1});
  p.correct({0, 0});
  p.predict(0.04);
  p.correct({0.4, 0});  // 10 mm/s
  for (int k = 0; k < 2000; ++k) p.predict(1e-3);
  EXPECT_LT(p.position().norm(), 2.0);  // held after 0.1 s instead of drifting 20 mm
}

TEST(FeaturePredictor, KalmanBridgeBeatsHoldBetweenFrames) {
  // Without noise, hold lags by up to one frame: RMS = v·T/√3 (T = 40 ms), independent check.
  const double hold0 = testing::bridge_rms(false, 3.0, 0.0);
  EXPECT_NEAR(hold0, 3.0 * 0.04 / std::sqrt(3.0), 0.05 * hold0);
  const double kalman0 = testing::bridge_rms(true, 3.0, 0.0);
  // With the simulation's vision noise (0.01 mm).
  const double hold = testing::bridge_rms(false, 3.0, 0.01),
               kalman = testing::bridge_rms(true, 3.0, 0.01);
  std::printf(
      "25 Hz -> 1 kHz bridge at 3 mm/s: hold %.4f mm, Kalman %.4f mm RMS (x%.1f); "
      "noise-free hold %.4f, Kalman %.5f (x%.0f)\n",
      hold, kalman, hold / kalman, hold0, kalman0, hold0 / kalman0);
  EXPECT_GT(hold0 / kalman0, 10.0);
  EXPECT_GT(hold / kalman, 3.0);
}

// Property tests on hostile input (issue 14): NaN, ±Inf, ±1e300, ±DBL_MAX, denormals, time going
// backwards or jumping, zero insertion depth, singular interaction matrices, degenerate paths.
// Whatever comes in, what comes out is finite and within the documented saturation limits, and the
// filters recover once valid input returns.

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

}  // namespace
}  // namespace onlinesurg::control

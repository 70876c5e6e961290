#include "onlinesurg/control/tremor_filter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "hostile.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::control {
namespace {

using namespace test;  // helpers of hostile.hpp

constexpr double kPi = std::numbers::pi;

TEST(TremorFilter, MatchesButterworthResponse) {
  TremorFilter<1> f({.cutoff_hz = 2.0, .sample_rate_hz = 1000.0});
  for (double hz : {0.2, 1.0, 2.0, 5.0, 10.0}) {
    // Bilinear transform: analog |H| at the pre-warped frequency.
    const double w = std::tan(kPi * hz / 1000.0) / std::tan(kPi * 2.0 / 1000.0);
    EXPECT_NEAR(f.gain(hz), 1.0 / std::sqrt(1.0 + std::pow(w, 8)), 1e-9) << hz;
  }
  EXPECT_LT(20 * std::log10(f.gain(8.0)), -45.0);  // physiological tremor band
  // Time-domain check: a 10 Hz sine of amplitude 1 comes out with amplitude |H(10)|.
  double peak = 0;
  for (int k = 0; k < 5000; ++k) {
    const double y = f.step(Eigen::Matrix<double, 1, 1>(std::sin(2 * kPi * 10 * k / 1000.0)))(0);
    if (k > 3000) peak = std::max(peak, std::abs(y));
  }
  EXPECT_NEAR(peak, f.gain(10.0), 1e-4);
  // Non-finite samples are ignored.
  const double before = f.output()(0);
  EXPECT_EQ(f.step(Eigen::Matrix<double, 1, 1>(kNaN))(0), before);
}

// Property tests on hostile input (issue 14): NaN, ±Inf, ±1e300, ±DBL_MAX, denormals, time going
// backwards or jumping, zero insertion depth, singular interaction matrices, degenerate paths.
// Whatever comes in, what comes out is finite and within the documented saturation limits, and the
// filters recover once valid input returns.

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

}  // namespace
}  // namespace onlinesurg::control

#include "onlinesurg/core/random.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace onlinesurg {
namespace {

TEST(Random, SameSeedSameSequence) {
  Random a(42);
  Random b(42);
  Random c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs |= x != c.normal();
  }
  EXPECT_TRUE(differs);
}

TEST(Random, MomentsOfNormalAndUniform) {
  Random rng(7);
  const int n = 200000;
  double sum = 0, sum2 = 0, usum = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal(1.0, 2.0);
    sum += x;
    sum2 += x * x;
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    usum += u;
  }
  const double mean = sum / n;
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum2 / n - mean * mean), 2.0, 0.02);
  EXPECT_NEAR(usum / n, 0.5, 0.005);
}

TEST(Random, IndexStaysInRange) {
  Random rng(9);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 50000; ++i) {
    const auto k = rng.index(5);
    ASSERT_LT(k, 5u);
    ++counts[k];
  }
  for (const int c : counts) EXPECT_NEAR(c, 10000, 500);
}

}  // namespace
}  // namespace onlinesurg

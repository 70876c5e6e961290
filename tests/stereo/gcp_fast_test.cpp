// The fast GCP energy (gcp.hpp) against the implementation it replaced
// (detail::add_gcp_energy_reference): the threshold-rounded energy against lround(λ ψ) per entry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "onlinesurg/stereo/gcp.hpp"

namespace onlinesurg::stereo {
namespace {

/// A prior with every branch of (3.61): confident pixels (c up to 1), c <= γ, NaN prior, and
/// priors outside the label range (the kNN mean of GCPs beyond it).
GcpPrior random_prior(int w, int h, int labels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  GcpPrior p{cv::Mat(h, w, CV_32FC1), cv::Mat(h, w, CV_32FC1), 0};
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const float r = u(rng);
      p.disparity.at<float>(y, x) = r < 0.05f   ? std::numeric_limits<float>::quiet_NaN()
                                    : r < 0.1f  ? -5.0f + 3 * u(rng)
                                    : r < 0.15f ? labels + 4 * u(rng)
                                                : (labels - 1) * u(rng);
      p.confidence.at<float>(y, x) = u(rng) < 0.2f ? 0.05f * u(rng) : u(rng);
    }
  }
  return p;
}

TEST(GcpEnergyFast, EqualsPerEntryRoundingUpToHalfIntegerTies) {
  const int w = 40, h = 30;
  for (const int labels : {2, 17, 64}) {
    for (const double lambda : {0.0, 0.7, 4.0, 30.0, 3000.0}) {
      GcpOptions o;
      o.lambda = lambda;
      const GcpPrior prior = random_prior(w, h, labels, 11 + labels);
      CostVolume base(w, h, labels);
      std::mt19937 rng(3);
      for (auto& c : base.cost) c = static_cast<int16_t>(rng() % 200);
      CostVolume fast = base, reference = base;
      add_gcp_energy(fast, prior, o);
      detail::add_gcp_energy_reference(reference, prior, o);
      int differ = 0;
      for (size_t i = 0; i < fast.cost.size(); ++i) {
        ASSERT_LE(std::abs(fast.cost[i] - reference.cost[i]), 1) << i;
        differ += fast.cost[i] != reference.cost[i];
      }
      // Ties of λ ψ with a half integer within rounding are rare: none are expected here.
      EXPECT_LE(differ, static_cast<int>(fast.cost.size() / 10000))
          << "labels " << labels << ", lambda " << lambda;
      if (lambda > 0) {
        EXPECT_NE(fast.cost, base.cost);  // the prior did something
      }
    }
  }
}

TEST(GcpEnergyFast, ClampsAtTheLargestCost) {
  GcpOptions o;
  o.lambda = 1e6;  // every confident entry away from the prior saturates
  const GcpPrior prior = random_prior(8, 4, 16, 5);
  CostVolume fast(8, 4, 16), reference(8, 4, 16);
  add_gcp_energy(fast, prior, o);
  detail::add_gcp_energy_reference(reference, prior, o);
  EXPECT_EQ(fast.cost, reference.cost);
}

}  // namespace
}  // namespace onlinesurg::stereo

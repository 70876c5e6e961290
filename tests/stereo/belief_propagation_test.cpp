#include <gtest/gtest.h>

#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/stereo/belief_propagation.hpp"
#include "random_mrf.hpp"

namespace onlinesurg::stereo {
namespace {

using test::brute_force_minimum;
using test::random_problem;

TEST(DistanceTransform, MatchesBruteForceForBothModels) {
  std::mt19937 rng(1);
  for (auto model : {SmoothnessModel::kTruncatedLinear, SmoothnessModel::kTruncatedQuadratic}) {
    for (int slope : {0, 1, 3, 7}) {
      for (int trunc : {0, 5, 40, 1000}) {
        for (int L : {1, 2, 9, 33}) {
          std::uniform_int_distribution<int> v(0, 300);
          std::vector<int16_t> h(static_cast<size_t>(L)), out(static_cast<size_t>(L));
          for (auto& x : h) x = static_cast<int16_t>(v(rng));
          std::vector<int> want(static_cast<size_t>(L));
          for (int d = 0; d < L; ++d) {
            int best = 1 << 30;
            for (int e = 0; e < L; ++e)
              best = std::min(best,
                              h[static_cast<size_t>(e)] + pairwise_cost(model, slope, trunc, d, e));
            want[static_cast<size_t>(d)] = best;
          }
          const int m = *std::min_element(want.begin(), want.end());
          detail::distance_transform(model, slope, trunc, L, h.data(), out.data());
          for (int d = 0; d < L; ++d)
            ASSERT_EQ(out[static_cast<size_t>(d)], want[static_cast<size_t>(d)] - m)
                << "model " << int(model) << " slope " << slope << " trunc " << trunc << " L " << L
                << " d " << d;
        }
      }
    }
  }
}

TEST(BeliefPropagation, ExactOnChainsAgainstBruteForce) {
  // A chain is a tree: min-sum BP is exact once messages crossed it.
  for (auto model : {SmoothnessModel::kTruncatedLinear, SmoothnessModel::kTruncatedQuadratic}) {
    for (unsigned seed = 0; seed < 6; ++seed) {
      const MrfProblem p = random_problem(7, 1, 4, seed, model, 3, 9);
      const OptimizerResult r = BeliefPropagation({.iterations = 20, .levels = 1}).minimize(p);
      EXPECT_DOUBLE_EQ(r.energy, brute_force_minimum(p)) << "seed " << seed;
      EXPECT_DOUBLE_EQ(r.energy, energy(p, r.labels));
      EXPECT_EQ(r.iteration_energies.size(), 20u);
    }
  }
}

TEST(BeliefPropagation, ReachesMinimumOnSmallGridsWithStrongData) {
  // Loopy BP is not exact in general; with data dominating it must find the minimum.
  for (unsigned seed = 0; seed < 5; ++seed) {
    const MrfProblem p =
        random_problem(3, 3, 3, seed + 10, SmoothnessModel::kTruncatedLinear, 2, 4, 30);
    const OptimizerResult r = BeliefPropagation({.iterations = 30, .levels = 2}).minimize(p);
    EXPECT_DOUBLE_EQ(r.energy, brute_force_minimum(p)) << "seed " << seed;
  }
}

// The 8-bit SIMD kernels against the int16 reference: identical labels and per-iteration
// energies on random problems with random edge weights (zero slopes, slopes above the truncation,
// zero truncations), odd and even sizes, 1..5 levels, costs large enough to saturate 8 bits.
TEST(BeliefPropagation, FastKernelsMatchReferenceExactly) {
  std::mt19937 rng(11);
  const BpKernel kernels[] = {BpKernel::kSse2, BpKernel::kAvx2, BpKernel::kAvx512};
  int tested = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 41), h = 1 + static_cast<int>(rng() % 23);
    const int L = trial == 0 ? 1 : 2 + static_cast<int>(rng() % (trial % 4 == 0 ? 80 : 20));
    const int max_cost = trial % 3 == 0 ? 16000 : trial % 3 == 1 ? 300 : 48;
    const auto model =
        trial % 2 ? SmoothnessModel::kTruncatedQuadratic : SmoothnessModel::kTruncatedLinear;
    MrfProblem p = random_problem(w, h, L, 100 + static_cast<unsigned>(trial), model, 1 + trial % 9,
                                  31, max_cost);
    std::uniform_int_distribution<int> sl(0, 70), tr(0, 63);
    for (size_t i = 0; i < p.edges.down_slope.size(); ++i) {
      p.edges.down_slope[i] = static_cast<int16_t>(sl(rng));
      p.edges.down_trunc[i] = static_cast<int16_t>(tr(rng));
    }
    ASSERT_TRUE(bp_fast_kernels_exact(p));
    BeliefPropagationOptions o{.iterations = 1 + trial % 8, .levels = 1 + trial % 5};
    o.record_energies = (trial / 2) % 2 == 0;
    o.kernel = BpKernel::kReference;
    const OptimizerResult want = BeliefPropagation(o).minimize(p);
    for (BpKernel k : kernels) {
      if (!bp_kernel_supported(k)) continue;
      o.kernel = k;
      const OptimizerResult got = BeliefPropagation(o).minimize(p);
      ASSERT_EQ(got.labels, want.labels)
          << to_string(k) << " trial " << trial << " " << w << "x" << h << "x" << L;
      EXPECT_EQ(got.energy, want.energy);
      EXPECT_EQ(got.iteration_energies, want.iteration_energies);
      ++tested;
    }
  }
  EXPECT_GE(tested, 24);  // SSE2 at least on every x86-64
}

TEST(BeliefPropagation, FastKernelChosenWhenExactReferenceOtherwise) {
  MrfProblem p = random_problem(9, 7, 5, 3, SmoothnessModel::kTruncatedLinear, 2, 20);
  const BeliefPropagation bp;
  if (bp_kernel_supported(BpKernel::kSse2)) {
    EXPECT_NE(bp.kernel_for(p), BpKernel::kReference);
  }
  p.edges.right_trunc[0] = 64;  // one truncation too large for 8 bits
  EXPECT_FALSE(bp_fast_kernels_exact(p));
  EXPECT_EQ(bp.kernel_for(p), BpKernel::kReference);
  BeliefPropagationOptions o;
  o.kernel = BpKernel::kSse2;
  if (bp_kernel_supported(BpKernel::kSse2)) {
    EXPECT_THROW((void)BeliefPropagation(o).minimize(p), InvalidArgument);
  }
  MrfProblem q = random_problem(9, 7, 300, 3, SmoothnessModel::kTruncatedQuadratic, 2, 20);
  EXPECT_FALSE(bp_fast_kernels_exact(q));  // more than 256 labels
  EXPECT_EQ(bp.kernel_for(q), BpKernel::kReference);
}

TEST(BeliefPropagation, RejectsBadOptions) {
  EXPECT_THROW(BeliefPropagation({.iterations = 0}), InvalidArgument);
  EXPECT_THROW(BeliefPropagation({.levels = 0}), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::stereo

#include <gtest/gtest.h>

#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/stereo/alpha_expansion.hpp"
#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/max_flow.hpp"

namespace onlinesurg::stereo {
namespace {

MrfProblem random_problem(int w, int h, int L, unsigned seed, SmoothnessModel model, int lambda,
                          int trunc, int max_cost = 20) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> cost(0, max_cost), weight(0, 2);
  CostVolume v(w, h, L);
  for (auto& c : v.cost) c = static_cast<int16_t>(cost(rng));
  SmoothnessOptions so;
  so.lambda = lambda;
  so.truncation = trunc;
  EdgeWeights e = uniform_edge_weights(w, h, so);
  for (size_t i = 0; i < e.right_slope.size(); ++i) {  // random per-edge weights 0..2
    const int k = weight(rng);
    e.right_slope[i] = static_cast<int16_t>(lambda * k);
    e.right_trunc[i] = static_cast<int16_t>(trunc * k);
  }
  return make_problem(std::move(v), model, std::move(e));
}

double brute_force_minimum(const MrfProblem& p) {
  const size_t n = static_cast<size_t>(p.unary.pixels());
  std::vector<int> labels(n, 0);
  double best = 1e300;
  while (true) {
    best = std::min(best, energy(p, labels));
    size_t i = 0;
    while (i < n && ++labels[i] == p.labels()) labels[i++] = 0;
    if (i == n) break;
  }
  return best;
}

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

TEST(MaxFlow, EqualsBruteForceMinimumCut) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 7;
    std::uniform_int_distribution<int> cap(0, 9), node(0, n - 1);
    std::vector<std::array<int, 3>> edges;
    std::vector<int> src(static_cast<size_t>(n)), snk(static_cast<size_t>(n));
    MaxFlow g(n);
    for (int i = 0; i < n; ++i) {
      src[static_cast<size_t>(i)] = cap(rng);
      snk[static_cast<size_t>(i)] = cap(rng);
      g.add_terminal(i, src[static_cast<size_t>(i)], snk[static_cast<size_t>(i)]);
    }
    for (int k = 0; k < 2 * n; ++k) {
      const int a = node(rng), b = node(rng);
      if (a == b) continue;
      const int c1 = cap(rng), c2 = cap(rng);
      g.add_edge(a, b, c1, c2);
      edges.push_back({a, b, c1});
      edges.push_back({b, a, c2});
    }
    const int64_t flow = g.solve();
    auto cut_cost = [&](unsigned sink_mask) {  // bit i set: node i on the sink side
      int64_t c = 0;
      for (int i = 0; i < n; ++i)
        c += (sink_mask >> i & 1) ? src[static_cast<size_t>(i)] : snk[static_cast<size_t>(i)];
      for (const auto& e : edges)
        if (!(sink_mask >> e[0] & 1) && (sink_mask >> e[1] & 1)) c += e[2];
      return c;
    };
    int64_t best = INT64_MAX;
    for (unsigned m = 0; m < (1u << n); ++m) best = std::min(best, cut_cost(m));
    ASSERT_EQ(flow, best) << "trial " << trial;
    unsigned found = 0;
    for (int i = 0; i < n; ++i)
      if (!g.source_side(i)) found |= 1u << i;
    ASSERT_EQ(cut_cost(found), best) << "the reported cut is a minimum cut, trial " << trial;
  }
}

TEST(AlphaExpansion, ExactOnBinaryProblems) {
  // Two labels: one expansion move is an exact submodular binary minimisation.
  for (unsigned seed = 0; seed < 8; ++seed) {
    const MrfProblem p = random_problem(3, 3, 2, seed, SmoothnessModel::kTruncatedLinear, 6, 20);
    const OptimizerResult r = AlphaExpansion({.start_from_wta = false}).minimize(p);
    EXPECT_DOUBLE_EQ(r.energy, brute_force_minimum(p)) << "seed " << seed;
  }
}

TEST(AlphaExpansion, LocalMinimumWithRespectToEveryExpansionMove) {
  for (auto model : {SmoothnessModel::kTruncatedLinear, SmoothnessModel::kTruncatedQuadratic}) {
    for (unsigned seed = 0; seed < 4; ++seed) {
      const MrfProblem p = random_problem(3, 2, 4, seed + 30, model, 4, 12);
      const OptimizerResult r = AlphaExpansion({.max_cycles = 20}).minimize(p);
      EXPECT_EQ(r.status, OptimizerStatus::kConverged);
      const double brute = brute_force_minimum(p);
      EXPECT_GE(r.energy, brute);
      if (model == SmoothnessModel::kTruncatedLinear) {
        // Brute force over all expansion moves of the result: none may lower the energy.
        for (int alpha = 0; alpha < p.labels(); ++alpha) {
          for (unsigned mask = 0; mask < 64; ++mask) {
            std::vector<int> moved = r.labels;
            for (int i = 0; i < 6; ++i)
              if (mask >> i & 1) moved[static_cast<size_t>(i)] = alpha;
            ASSERT_GE(energy(p, moved), r.energy) << "alpha " << alpha << " mask " << mask;
          }
        }
      }
    }
  }
}

TEST(AlphaExpansion, EnergyNeverIncreasesAndMatchesBruteForceOftenEnough) {
  int exact = 0;
  for (unsigned seed = 0; seed < 10; ++seed) {
    const MrfProblem p =
        random_problem(4, 2, 3, seed + 50, SmoothnessModel::kTruncatedLinear, 3, 9);
    const OptimizerResult r = AlphaExpansion({.max_cycles = 10}).minimize(p);
    const double start = energy(p, winner_takes_all(p.unary));
    double prev = start;
    for (double e : r.iteration_energies) {
      EXPECT_LE(e, prev);
      prev = e;
    }
    exact += r.energy == brute_force_minimum(p);
  }
  // The reported energy (accumulated from per-move changes) is the true energy of the labels,
  // on larger problems with both models too.
  for (auto model : {SmoothnessModel::kTruncatedLinear, SmoothnessModel::kTruncatedQuadratic}) {
    for (unsigned seed = 0; seed < 4; ++seed) {
      const MrfProblem p = random_problem(13, 9, 7, seed + 70, model, 2, 11);
      const OptimizerResult r = AlphaExpansion({.max_cycles = 3}).minimize(p);
      EXPECT_EQ(r.energy, energy(p, r.labels)) << "seed " << seed;
      ASSERT_FALSE(r.iteration_energies.empty());
      EXPECT_EQ(r.iteration_energies.back(), r.energy);
    }
  }
  EXPECT_GE(exact,
            8);  // expansion is a strong local optimum: on tiny problems it is nearly always exact
}

TEST(Optimizers, RejectBadOptionsAndLabellings) {
  EXPECT_THROW(BeliefPropagation({.iterations = 0}), InvalidArgument);
  EXPECT_THROW(AlphaExpansion({.max_cycles = 0}), InvalidArgument);
  const MrfProblem p = random_problem(3, 2, 3, 1, SmoothnessModel::kTruncatedLinear, 1, 2);
  EXPECT_THROW((void)energy(p, std::vector<int>(5, 0)), InvalidArgument);
  EXPECT_THROW((void)energy(p, std::vector<int>(6, 3)), InvalidArgument);
  EXPECT_THROW((void)AlphaExpansion().minimize_from(p, std::vector<int>(6, -1)), InvalidArgument);
  SmoothnessOptions so;
  so.lambda = 5000;
  EXPECT_FALSE(so.is_valid(nullptr));
}

}  // namespace
}  // namespace onlinesurg::stereo

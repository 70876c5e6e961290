#include <gtest/gtest.h>

#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/stereo/alpha_expansion.hpp"
#include "random_mrf.hpp"

namespace onlinesurg::stereo {
namespace {

using test::brute_force_minimum;
using test::random_problem;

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

TEST(AlphaExpansion, RejectsBadOptionsAndStartLabellings) {
  EXPECT_THROW(AlphaExpansion({.max_cycles = 0}), InvalidArgument);
  const MrfProblem p = random_problem(3, 2, 3, 1, SmoothnessModel::kTruncatedLinear, 1, 2);
  EXPECT_THROW((void)AlphaExpansion().minimize_from(p, std::vector<int>(6, -1)), InvalidArgument);
  EXPECT_THROW((void)AlphaExpansion().minimize_from(p, std::vector<int>(5, 0)), InvalidArgument);
}

TEST(AlphaExpansion, FastPathReachesTheReferencePathsEnergy) {
  // The fast path (grid max-flow, label skipping) solves the same moves as the reference path;
  // only a different choice among equal minimum cuts can make the runs diverge. Documented
  // tolerance: the fast energy is within 0.5 % of the reference energy, and on most problems it is
  // the same labelling.
  int same = 0, runs = 0;
  for (auto model : {SmoothnessModel::kTruncatedLinear, SmoothnessModel::kTruncatedQuadratic}) {
    for (unsigned seed = 0; seed < 6; ++seed) {
      const MrfProblem p = random_problem(23, 17, 9, seed + 90, model, 3, 14, 40);
      const OptimizerResult fast = AlphaExpansion({.max_cycles = 6}).minimize(p);
      const OptimizerResult ref =
          AlphaExpansion({.max_cycles = 6, .reference_path = true}).minimize(p);
      EXPECT_EQ(fast.energy, energy(p, fast.labels)) << "seed " << seed;
      EXPECT_LE(fast.energy, ref.energy * 1.005) << "seed " << seed;
      double prev = energy(p, winner_takes_all(p.unary));
      for (double e : fast.iteration_energies) {  // every accepted move lowers the energy
        EXPECT_LE(e, prev) << "seed " << seed;
        prev = e;
      }
      same += fast.labels == ref.labels;
      ++runs;
    }
  }
  EXPECT_GE(same, runs - 2);
}

TEST(AlphaExpansion, FewestSwitchesStaysCloseToTheReferenceEnergy) {
  // Same moves, the other extreme minimum cut of each: every accepted move still lowers the
  // energy, and the energy reached stays within the documented 3 % of the reference path's.
  for (auto model : {SmoothnessModel::kTruncatedLinear, SmoothnessModel::kTruncatedQuadratic}) {
    for (unsigned seed = 0; seed < 6; ++seed) {
      const MrfProblem p = random_problem(23, 17, 9, seed + 90, model, 3, 14, 40);
      const OptimizerResult fewest =
          AlphaExpansion({.max_cycles = 6, .fewest_switches = true}).minimize(p);
      const OptimizerResult ref =
          AlphaExpansion({.max_cycles = 6, .reference_path = true}).minimize(p);
      EXPECT_EQ(fewest.energy, energy(p, fewest.labels)) << "seed " << seed;
      EXPECT_LE(fewest.energy, ref.energy * 1.03) << "seed " << seed;
      double prev = energy(p, winner_takes_all(p.unary));
      for (double e : fewest.iteration_energies) {
        EXPECT_LE(e, prev) << "seed " << seed;
        prev = e;
      }
    }
  }
}

TEST(AlphaExpansion, ReferencePathPassesTheSameChecks) {
  for (unsigned seed = 0; seed < 4; ++seed) {
    const MrfProblem p = random_problem(3, 3, 2, seed, SmoothnessModel::kTruncatedLinear, 6, 20);
    const OptimizerResult r =
        AlphaExpansion({.start_from_wta = false, .reference_path = true}).minimize(p);
    EXPECT_DOUBLE_EQ(r.energy, brute_force_minimum(p)) << "seed " << seed;
  }
}

}  // namespace
}  // namespace onlinesurg::stereo

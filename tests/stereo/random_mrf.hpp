#pragma once
/// Shared helpers of the optimiser tests: small random MRF problems and their exact minimum by
/// enumeration (the independent reference every optimiser is checked against).
#include <algorithm>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "onlinesurg/stereo/mrf.hpp"

namespace onlinesurg::stereo::test {

/// A w×h×L problem with uniform random costs in [0, max_cost] and random per-edge weights 0..2 on
/// the horizontal edges (vertical edges keep weight 1).
inline MrfProblem random_problem(int w, int h, int L, unsigned seed, SmoothnessModel model,
                                 int lambda, int trunc, int max_cost = 20) {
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

/// Minimum energy (3.49) over all L^(w·h) labellings (tiny problems only).
inline double brute_force_minimum(const MrfProblem& p) {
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

}  // namespace onlinesurg::stereo::test

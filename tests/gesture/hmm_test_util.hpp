#pragma once
/// What the discrete and the Gaussian HMM tests share: random stochastic vectors, and the
/// independent reference, every state path of a short sequence enumerated: P(O) = Σ over paths,
/// the best path, and the state posteriors P(q_t = j | O), for any emission model (discrete or
/// Gaussian) given as a callable b(j, t).
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "onlinesurg/core/random.hpp"

namespace onlinesurg::gesture::test {

/// A random probability vector without zeros (entries 0.05 + U(0, 1), normalised).
inline Eigen::VectorXd random_distribution(Random& rng, int size) {
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = 0.05 + rng.uniform();
  return v / v.sum();
}

struct BruteForce {
  double probability = 0;  ///< P(O)
  double best = 0;         ///< the most likely path's joint probability
  std::vector<int> best_path;
  Eigen::MatrixXd posterior;  ///< T×N, P(q_t = j | O)
};

template <typename Emission>
BruteForce enumerate_paths(const Eigen::VectorXd& initial, const Eigen::MatrixXd& transition,
                           std::size_t t_len, Emission&& b) {
  const int n = static_cast<int>(initial.size());
  BruteForce r;
  r.posterior = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(t_len), n);
  std::vector<int> path(t_len, 0);
  while (true) {
    double p = initial[path[0]] * b(path[0], std::size_t{0});
    for (std::size_t t = 1; t < t_len; ++t) p *= transition(path[t - 1], path[t]) * b(path[t], t);
    r.probability += p;
    for (std::size_t t = 0; t < t_len; ++t) r.posterior(static_cast<Eigen::Index>(t), path[t]) += p;
    if (p > r.best) {
      r.best = p;
      r.best_path = path;
    }
    std::size_t k = 0;
    while (k < t_len && ++path[k] == n) path[k++] = 0;  // the next path, odometer order
    if (k == t_len) break;
  }
  if (r.probability > 0) r.posterior /= r.probability;
  return r;
}

}  // namespace onlinesurg::gesture::test

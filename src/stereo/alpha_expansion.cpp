#include "onlinesurg/stereo/alpha_expansion.hpp"

#include <algorithm>
#include <cstdint>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/stereo/max_flow.hpp"

namespace onlinesurg::stereo {

bool AlphaExpansionOptions::is_valid(std::string* why) const {
  if (max_cycles < 1 || max_cycles > 100) {
    if (why) *why = onlinesurg::detail::concat("max_cycles must be in [1, 100], got ", max_cycles);
    return false;
  }
  return true;
}

AlphaExpansion::AlphaExpansion(AlphaExpansionOptions options) : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InvalidArgument("AlphaExpansionOptions: " + why);
}

OptimizerResult AlphaExpansion::minimize(const MrfProblem& problem) const {
  std::vector<int> start = options_.start_from_wta
                               ? winner_takes_all(problem.unary)
                               : std::vector<int>(static_cast<size_t>(problem.unary.pixels()), 0);
  return minimize_from(problem, std::move(start));
}

namespace {

/// One expansion move: returns the labels with the optimal (or, for non-submodular terms, a
/// truncated) binary choice between keeping and switching to alpha.
void expand(const MrfProblem& pr, int alpha, const std::vector<int>& labels, MaxFlow& graph,
            std::vector<int64_t>& u0, std::vector<int64_t>& u1, std::vector<int>& out) {
  const int w = pr.width(), h = pr.height(), L = pr.labels();
  const size_t n = static_cast<size_t>(w) * h;
  graph.reset(static_cast<int>(n));
  for (size_t p = 0; p < n; ++p) {
    u0[p] = pr.unary.cost[p * L + static_cast<size_t>(labels[p])];
    u1[p] = pr.unary.cost[p * L + static_cast<size_t>(alpha)];
  }
  auto pair = [&](size_t p, size_t q, int slope, int trunc) {
    const int fp = labels[p], fq = labels[q];
    const bool p_fixed = fp == alpha, q_fixed = fq == alpha;
    if (p_fixed && q_fixed) return;
    const int64_t B = pairwise_cost(pr.model, slope, trunc, fp, alpha);
    const int64_t C = pairwise_cost(pr.model, slope, trunc, alpha, fq);
    if (p_fixed) {  // x_p = 1: E(1, x_q) = (C, 0)
      u0[q] += C;
      return;
    }
    if (q_fixed) {  // E(x_p, 1) = (B, 0)
      u0[p] += B;
      return;
    }
    int64_t A = pairwise_cost(pr.model, slope, trunc, fp, fq);
    if (A > B + C) A = B + C;  // non-submodular (only the quadratic model): truncate
    // E = A + (C-A) x_p + (0-C) x_q + (B+C-A) (1-x_p) x_q, Kolmogorov & Zabih 2004.
    u0[p] += A;
    u1[p] += C;
    u1[q] -= C;
    const int64_t cap = B + C - A;
    if (cap > 0)
      graph.add_edge(static_cast<int>(p), static_cast<int>(q), static_cast<MaxFlow::Capacity>(cap),
                     0);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      if (x + 1 < w) pair(p, p + 1, pr.edges.right_slope[p], pr.edges.right_trunc[p]);
      if (y + 1 < h)
        pair(p, p + static_cast<size_t>(w), pr.edges.down_slope[p], pr.edges.down_trunc[p]);
    }
  }
  // x_p = 1 (alpha) ⇔ p on the sink side: cutting source→p pays E_p(1) - E_p(0) when positive.
  for (size_t p = 0; p < n; ++p) {
    const int64_t diff = u1[p] - u0[p];
    if (diff > 0)
      graph.add_terminal(static_cast<int>(p), static_cast<MaxFlow::Capacity>(diff), 0);
    else if (diff < 0)
      graph.add_terminal(static_cast<int>(p), 0, static_cast<MaxFlow::Capacity>(-diff));
  }
  graph.solve();
  out = labels;
  for (size_t p = 0; p < n; ++p) {
    if (!graph.source_side(static_cast<int>(p))) out[p] = alpha;
  }
}

/// E(to) - E(from) (3.49), exact, from the pixels that changed and the edges that touch them
/// (a move changes few pixels; the full energy costs a pass over the whole grid per label).
int64_t energy_change(const MrfProblem& pr, const std::vector<int>& from,
                      const std::vector<int>& to) {
  const int w = pr.width(), h = pr.height(), L = pr.labels();
  const auto& e = pr.edges;
  int64_t d = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      if (from[p] == to[p]) continue;
      d += pr.unary.cost[p * L + static_cast<size_t>(to[p])] -
           pr.unary.cost[p * L + static_cast<size_t>(from[p])];
      auto edge = [&](size_t a, size_t b, int slope, int trunc) {  // edge a-b, once
        d += pairwise_cost(pr.model, slope, trunc, to[a], to[b]) -
             pairwise_cost(pr.model, slope, trunc, from[a], from[b]);
      };
      if (x + 1 < w) edge(p, p + 1, e.right_slope[p], e.right_trunc[p]);
      if (y + 1 < h) {
        const size_t q = p + static_cast<size_t>(w);
        edge(p, q, e.down_slope[p], e.down_trunc[p]);
      }
      // Edges to the left / up belong to that neighbour; counted here only if it did not change.
      if (x > 0 && from[p - 1] == to[p - 1])
        edge(p - 1, p, e.right_slope[p - 1], e.right_trunc[p - 1]);
      if (y > 0) {
        const size_t q = p - static_cast<size_t>(w);
        if (from[q] == to[q]) edge(q, p, e.down_slope[q], e.down_trunc[q]);
      }
    }
  }
  return d;
}

}  // namespace

OptimizerResult AlphaExpansion::minimize_from(const MrfProblem& problem,
                                              std::vector<int> labels) const {
  Stopwatch clock;
  OptimizerResult result;
  const size_t n = static_cast<size_t>(problem.unary.pixels());
  double e = energy(problem, labels);  // also validates the labelling
  MaxFlow graph(static_cast<int>(n));
  std::vector<int64_t> u0(n), u1(n);
  std::vector<int> candidate;
  result.status = OptimizerStatus::kIterationLimit;
  for (int cycle = 0; cycle < options_.max_cycles; ++cycle) {
    bool improved = false;
    for (int alpha = 0; alpha < problem.labels(); ++alpha) {
      expand(problem, alpha, labels, graph, u0, u1, candidate);
      const double ce = e + static_cast<double>(energy_change(problem, labels, candidate));
      if (ce < e) {
        e = ce;
        labels.swap(candidate);
        improved = true;
      }
    }
    ++result.iterations;
    if (options_.record_energies) result.iteration_energies.push_back(e);
    if (!improved) {
      result.status = OptimizerStatus::kConverged;
      break;
    }
  }
  result.labels = std::move(labels);
  result.energy = e;
  result.seconds = clock.seconds();
  return result;
}

}  // namespace onlinesurg::stereo

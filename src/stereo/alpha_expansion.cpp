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

/// The Kolmogorov–Zabih construction of the expansion move of `alpha` from `labels`, x_p = 1
/// meaning "switch to alpha": fills the unaries u0 (keep) / u1 (switch) and calls
/// pair(p, q, down, cap) for every edge term cap·(1-x_p)·x_q with cap > 0 (q = right or lower
/// neighbour of p). Exact for a metric; non-submodular terms (quadratic model) are truncated.
template <typename Pair>
void build_move(const MrfProblem& pr, int alpha, const std::vector<int>& labels,
                std::vector<int64_t>& u0, std::vector<int64_t>& u1, Pair&& add_pair) {
  const int w = pr.width(), h = pr.height(), L = pr.labels();
  const size_t n = static_cast<size_t>(w) * h;
  for (size_t p = 0; p < n; ++p) {
    u0[p] = pr.unary.cost[p * L + static_cast<size_t>(labels[p])];
    u1[p] = pr.unary.cost[p * L + static_cast<size_t>(alpha)];
  }
  auto pair = [&](size_t p, size_t q, bool down, int slope, int trunc) {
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
    if (cap > 0) add_pair(p, q, down, cap);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      if (x + 1 < w) pair(p, p + 1, false, pr.edges.right_slope[p], pr.edges.right_trunc[p]);
      if (y + 1 < h)
        pair(p, p + static_cast<size_t>(w), true, pr.edges.down_slope[p], pr.edges.down_trunc[p]);
    }
  }
}

/// x_p = 1 (alpha) ⇔ p on the sink side: cutting source→p pays E_p(1) - E_p(0) when positive.
template <typename Graph>
void add_terminals(const std::vector<int64_t>& u0, const std::vector<int64_t>& u1, Graph& graph) {
  using Cap = typename Graph::Capacity;
  for (size_t p = 0; p < u0.size(); ++p) {
    const int64_t diff = u1[p] - u0[p];
    if (diff > 0)
      graph.add_terminal(static_cast<int>(p), static_cast<Cap>(diff), 0);
    else if (diff < 0)
      graph.add_terminal(static_cast<int>(p), 0, static_cast<Cap>(-diff));
  }
}

template <typename Graph>
void read_cut(const Graph& graph, int alpha, const std::vector<int>& labels,
              std::vector<int>& out) {
  out = labels;
  for (size_t p = 0; p < out.size(); ++p) {
    if (!graph.source_side(static_cast<int>(p))) out[p] = alpha;
  }
}

/// Reference move: a generic MaxFlow graph rebuilt from its arc lists.
void expand(const MrfProblem& pr, int alpha, const std::vector<int>& labels, MaxFlow& graph,
            std::vector<int64_t>& u0, std::vector<int64_t>& u1, std::vector<int>& out) {
  graph.reset(pr.unary.pixels());
  build_move(pr, alpha, labels, u0, u1, [&](size_t p, size_t q, bool, int64_t cap) {
    graph.add_edge(static_cast<int>(p), static_cast<int>(q), static_cast<MaxFlow::Capacity>(cap),
                   0);
  });
  add_terminals(u0, u1, graph);
  graph.solve();
  read_cut(graph, alpha, labels, out);
}

/// Fast move: the same graph written in place into the grid max-flow allocated once.
void expand(const MrfProblem& pr, int alpha, const std::vector<int>& labels, GridMaxFlow& graph,
            std::vector<int64_t>& u0, std::vector<int64_t>& u1, std::vector<int>& out) {
  graph.clear();
  build_move(pr, alpha, labels, u0, u1, [&](size_t p, size_t, bool down, int64_t cap) {
    const auto c = static_cast<GridMaxFlow::Capacity>(cap);
    if (down)
      graph.set_down(static_cast<int>(p), c, 0);
    else
      graph.set_right(static_cast<int>(p), c, 0);
  });
  add_terminals(u0, u1, graph);
  graph.solve();
  read_cut(graph, alpha, labels, out);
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
  MaxFlow reference_graph;
  GridMaxFlow grid_graph;
  if (options_.reference_path)
    reference_graph.reset(static_cast<int>(n));
  else
    grid_graph.reset(problem.width(), problem.height());
  std::vector<int64_t> u0(n), u1(n);
  std::vector<int> candidate;
  // Moves accepted so far, and the count when each label was last tried: a label tried since the
  // last accepted move would build the same graph and get the same (rejected) cut again.
  int64_t accepted = 0;
  std::vector<int64_t> tried_at(static_cast<size_t>(problem.labels()), -1);
  result.status = OptimizerStatus::kIterationLimit;
  for (int cycle = 0; cycle < options_.max_cycles; ++cycle) {
    bool improved = false;
    for (int alpha = 0; alpha < problem.labels(); ++alpha) {
      if (options_.reference_path) {
        expand(problem, alpha, labels, reference_graph, u0, u1, candidate);
      } else {
        if (tried_at[static_cast<size_t>(alpha)] == accepted) continue;
        tried_at[static_cast<size_t>(alpha)] = accepted;
        expand(problem, alpha, labels, grid_graph, u0, u1, candidate);
      }
      const double ce = e + static_cast<double>(energy_change(problem, labels, candidate));
      if (ce < e) {
        e = ce;
        labels.swap(candidate);
        improved = true;
        ++accepted;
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

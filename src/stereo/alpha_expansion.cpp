#include "onlinesurg/stereo/alpha_expansion.hpp"

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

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
/// meaning "switch to alpha". `diff` holds E_p(1) - E_p(0) of the unary term on entry; the
/// pairwise terms' unary parts are added to it, and pair(p, down, cap) is called for every edge
/// term cap·(1-x_p)·x_q with cap > 0 (q = right or lower neighbour of p). Exact for a metric;
/// non-submodular terms (quadratic model) are truncated (Rother et al. 2005).
template <SmoothnessModel kModel, typename Pair>
void build_move_for(const MrfProblem& pr, int alpha, const std::vector<int>& labels,
                    std::vector<int32_t>& diff, Pair&& add_pair) {
  const int w = pr.width(), h = pr.height();
  auto pair = [&](size_t p, size_t q, bool down, int slope, int trunc) {
    const int fp = labels[p], fq = labels[q];
    const bool p_fixed = fp == alpha, q_fixed = fq == alpha;
    if (p_fixed && q_fixed) return;
    // Inside a region of one label (the common case) the three terms reduce to one.
    const int B = pairwise_cost(kModel, slope, trunc, fp, alpha);
    const int C = fq == fp ? B : pairwise_cost(kModel, slope, trunc, alpha, fq);
    if (p_fixed) {  // x_p = 1: E(1, x_q) = (C, 0)
      diff[q] -= C;
      return;
    }
    if (q_fixed) {  // E(x_p, 1) = (B, 0)
      diff[p] -= B;
      return;
    }
    int A = fp == fq ? 0 : pairwise_cost(kModel, slope, trunc, fp, fq);
    if (A > B + C) A = B + C;  // non-submodular (only the quadratic model): truncate
    // E = A + (C-A) x_p + (0-C) x_q + (B+C-A) (1-x_p) x_q, Kolmogorov & Zabih 2004.
    diff[p] += C - A;
    diff[q] -= C;
    if (B + C - A > 0) add_pair(p, down, B + C - A);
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

/// build_move_for with the model as a constant (the pairwise terms are the inner loop).
template <typename Pair>
void build_move(const MrfProblem& pr, int alpha, const std::vector<int>& labels,
                std::vector<int32_t>& diff, Pair&& add_pair) {
  if (pr.model == SmoothnessModel::kTruncatedLinear)
    build_move_for<SmoothnessModel::kTruncatedLinear>(pr, alpha, labels, diff, add_pair);
  else
    build_move_for<SmoothnessModel::kTruncatedQuadratic>(pr, alpha, labels, diff, add_pair);
}

/// x_p = 1 (alpha) ⇔ p on the sink side: cutting source→p pays diff_p when positive.
template <typename Graph>
void add_terminal(Graph& graph, size_t p, int32_t diff) {
  if (diff > 0)
    graph.add_terminal(static_cast<int>(p), diff, 0);
  else if (diff < 0)
    graph.add_terminal(static_cast<int>(p), 0, -diff);
}

/// Reference move (the construction before issue 16): a generic MaxFlow graph rebuilt from arc
/// lists.
/// Returns the pixels that switch to alpha.
void expand_reference(const MrfProblem& pr, int alpha, const std::vector<int>& labels,
                      MaxFlow& graph, std::vector<int32_t>& diff, std::vector<int>& changed) {
  const size_t n = static_cast<size_t>(pr.unary.pixels()), L = static_cast<size_t>(pr.labels());
  graph.reset(static_cast<int>(n));
  for (size_t p = 0; p < n; ++p)
    diff[p] = pr.unary.cost[p * L + static_cast<size_t>(alpha)] -
              pr.unary.cost[p * L + static_cast<size_t>(labels[p])];
  build_move(pr, alpha, labels, diff, [&](size_t p, bool down, int cap) {
    graph.add_edge(static_cast<int>(p), static_cast<int>(p + (down ? pr.width() : 1)), cap, 0);
  });
  for (size_t p = 0; p < n; ++p) add_terminal(graph, p, diff[p]);
  graph.solve();
  changed.clear();
  for (size_t p = 0; p < n; ++p)
    if (!graph.source_side(static_cast<int>(p)) && labels[p] != alpha)
      changed.push_back(static_cast<int>(p));
}

/// State of the fast path, allocated once per minimisation.
struct FastExpansion {
  GridMaxFlow graph;
  std::vector<int16_t> by_label;  ///< unary costs label-major: by_label[alpha·n + p]
  std::vector<int32_t> current;   ///< unary cost of each pixel's current label

  FastExpansion(const MrfProblem& pr, const std::vector<int>& labels) {
    const size_t n = labels.size(), L = static_cast<size_t>(pr.labels());
    graph.reset(pr.width(), pr.height());
    by_label.resize(n * L);
    for (size_t p = 0; p < n; ++p)
      for (size_t a = 0; a < L; ++a) by_label[a * n + p] = pr.unary.cost[p * L + a];
    current.resize(n);
    for (size_t p = 0; p < n; ++p)
      current[p] = pr.unary.cost[p * L + static_cast<size_t>(labels[p])];
  }
};

/// Fast move: the same graph written in place into the grid max-flow allocated once, the unary
/// costs read label-major. Returns the pixels that switch to alpha.
void expand_fast(const MrfProblem& pr, int alpha, const std::vector<int>& labels, FastExpansion& f,
                 bool fewest_switches, std::vector<int32_t>& diff, std::vector<int>& changed) {
  const size_t n = labels.size();
  const int16_t* u1 = f.by_label.data() + static_cast<size_t>(alpha) * n;
  for (size_t p = 0; p < n; ++p) diff[p] = u1[p] - f.current[p];
  f.graph.clear();
  build_move(pr, alpha, labels, diff, [&](size_t p, bool is_down, int cap) {
    if (is_down)
      f.graph.set_down(static_cast<int>(p), cap, 0);
    else
      f.graph.set_right(static_cast<int>(p), cap, 0);
  });
  for (size_t p = 0; p < n; ++p) add_terminal(f.graph, p, diff[p]);
  f.graph.solve(fewest_switches ? MinCutSide::kSinkReaching : MinCutSide::kSourceReachable);
  changed.clear();
  for (size_t p = 0; p < n; ++p)
    if (labels[p] != alpha && !f.graph.source_side(static_cast<int>(p)))
      changed.push_back(static_cast<int>(p));
}

/// E(to) - E(from) (3.49), exact, where `to` is `from` with the pixels `changed` set to alpha:
/// their unary terms and the edges that touch them, each edge once. `mark` (all zero, one per
/// pixel) is returned all zero.
int64_t energy_change(const MrfProblem& pr, const std::vector<int>& from,
                      const std::vector<int>& changed, int alpha, std::vector<uint8_t>& mark) {
  const int w = pr.width(), h = pr.height();
  const size_t L = static_cast<size_t>(pr.labels());
  const auto& e = pr.edges;
  for (int p : changed) mark[static_cast<size_t>(p)] = 1;
  int64_t d = 0;
  // Edge a–b where a (changed) goes to alpha; b keeps its label unless marked.
  auto edge = [&](size_t a, size_t b, int slope, int trunc) {
    const int to_b = mark[b] ? alpha : from[b];
    d += pairwise_cost(pr.model, slope, trunc, alpha, to_b) -
         pairwise_cost(pr.model, slope, trunc, from[a], from[b]);
  };
  for (int idx : changed) {
    const size_t p = static_cast<size_t>(idx), uw = static_cast<size_t>(w);
    const int x = idx % w, y = idx / w;
    d += pr.unary.cost[p * L + static_cast<size_t>(alpha)] -
         pr.unary.cost[p * L + static_cast<size_t>(from[p])];
    if (x + 1 < w) edge(p, p + 1, e.right_slope[p], e.right_trunc[p]);
    if (y + 1 < h) edge(p, p + uw, e.down_slope[p], e.down_trunc[p]);
    // Edges to the left / up: counted here only when that neighbour did not change (else there).
    if (x > 0 && !mark[p - 1]) edge(p, p - 1, e.right_slope[p - 1], e.right_trunc[p - 1]);
    if (y > 0 && !mark[p - uw]) edge(p, p - uw, e.down_slope[p - uw], e.down_trunc[p - uw]);
  }
  for (int p : changed) mark[static_cast<size_t>(p)] = 0;
  return d;
}

}  // namespace

OptimizerResult AlphaExpansion::minimize_from(const MrfProblem& problem,
                                              std::vector<int> labels) const {
  Stopwatch clock;
  OptimizerResult result;
  const size_t n = static_cast<size_t>(problem.unary.pixels());
  double e = energy(problem, labels);  // also validates the labelling
  const bool fast = !options_.reference_path;
  MaxFlow reference_graph;
  std::optional<FastExpansion> f;
  if (fast) f.emplace(problem, labels);
  std::vector<int32_t> diff(n);
  std::vector<int> changed;
  std::vector<uint8_t> mark(n, 0);
  // Moves accepted so far, and the count when each label was last tried: a label tried since the
  // last accepted move would build the same graph and get the same (rejected) cut again.
  int64_t accepted = 0;
  std::vector<int64_t> tried_at(static_cast<size_t>(problem.labels()), -1);
  result.status = OptimizerStatus::kMaxIterations;
  for (int cycle = 0; cycle < options_.max_cycles; ++cycle) {
    bool improved = false;
    for (int alpha = 0; alpha < problem.labels(); ++alpha) {
      if (fast) {
        if (tried_at[static_cast<size_t>(alpha)] == accepted) continue;
        tried_at[static_cast<size_t>(alpha)] = accepted;
        expand_fast(problem, alpha, labels, *f, options_.fewest_switches, diff, changed);
      } else {
        expand_reference(problem, alpha, labels, reference_graph, diff, changed);
      }
      const double ce =
          e + static_cast<double>(energy_change(problem, labels, changed, alpha, mark));
      if (ce >= e) continue;
      e = ce;
      for (int p : changed) labels[static_cast<size_t>(p)] = alpha;
      if (fast)
        for (int p : changed)
          f->current[static_cast<size_t>(p)] =
              f->by_label[static_cast<size_t>(alpha) * n + static_cast<size_t>(p)];
      improved = true;
      ++accepted;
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

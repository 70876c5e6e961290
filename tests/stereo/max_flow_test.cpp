#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <type_traits>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/stereo/max_flow.hpp"

namespace onlinesurg::stereo {
namespace {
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

/// A random w×h grid graph: terminal capacities and both arcs of every grid edge in [0, 9]
/// (some zero), as the capacity lists {source, sink} per node and {cap, reverse} per edge.
struct RandomGrid {
  int w, h;
  std::vector<int> src, snk, right, right_rev, down, down_rev;
};

RandomGrid random_grid(int w, int h, std::mt19937& rng) {
  std::uniform_int_distribution<int> cap(0, 9);
  const size_t n = static_cast<size_t>(w) * h;
  RandomGrid g{w, h, {}, {}, {}, {}, {}, {}};
  for (auto* v : {&g.src, &g.snk, &g.right, &g.right_rev, &g.down, &g.down_rev}) {
    v->resize(n);
    for (int& c : *v) c = cap(rng) < 3 ? 0 : cap(rng);
  }
  return g;
}

template <typename Graph>
void load(const RandomGrid& g, Graph& graph) {
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      const int i = y * g.w + x;
      const auto u = static_cast<size_t>(i);
      graph.add_terminal(i, g.src[u], g.snk[u]);
      if constexpr (std::is_same_v<Graph, GridMaxFlow>) {
        if (x + 1 < g.w) graph.set_right(i, g.right[u], g.right_rev[u]);
        if (y + 1 < g.h) graph.set_down(i, g.down[u], g.down_rev[u]);
      } else {
        if (x + 1 < g.w) graph.add_edge(i, i + 1, g.right[u], g.right_rev[u]);
        if (y + 1 < g.h) graph.add_edge(i, i + g.w, g.down[u], g.down_rev[u]);
      }
    }
  }
}

/// Capacity of the cut that puts the nodes with sink[i] on the sink side.
int64_t grid_cut(const RandomGrid& g, const std::vector<bool>& sink) {
  int64_t c = 0;
  auto arc = [&](size_t a, size_t b, int cap) { c += (!sink[a] && sink[b]) ? cap : 0; };
  for (int y = 0; y < g.h; ++y) {
    for (int x = 0; x < g.w; ++x) {
      const auto i = static_cast<size_t>(y * g.w + x), uw = static_cast<size_t>(g.w);
      c += sink[i] ? g.src[i] : g.snk[i];
      if (x + 1 < g.w) {
        arc(i, i + 1, g.right[i]);
        arc(i + 1, i, g.right_rev[i]);
      }
      if (y + 1 < g.h) {
        arc(i, i + uw, g.down[i]);
        arc(i + uw, i, g.down_rev[i]);
      }
    }
  }
  return c;
}

TEST(GridMaxFlow, EqualsBruteForceMinimumCutAndIsReusable) {
  std::mt19937 rng(11);
  GridMaxFlow graph;  // one instance for all trials: reset / clear must leave no state behind
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 1 + trial % 4, h = 1 + (trial / 4) % 4;
    const RandomGrid g = random_grid(w, h, rng);
    const int n = w * h;
    if (trial % 2 == 0) {
      graph.reset(w, h);
    } else {  // same size again after a solve: clear() must suffice
      graph.reset(w, h);
      load(random_grid(w, h, rng), graph);
      (void)graph.solve();
      graph.clear();
    }
    load(g, graph);
    const int64_t flow = graph.solve();
    int64_t best = INT64_MAX;
    std::vector<bool> sink(static_cast<size_t>(n));
    for (unsigned m = 0; m < (1u << n); ++m) {
      for (int i = 0; i < n; ++i) sink[static_cast<size_t>(i)] = m >> i & 1;
      best = std::min(best, grid_cut(g, sink));
    }
    ASSERT_EQ(flow, best) << "trial " << trial << " (" << w << "x" << h << ")";
    for (int i = 0; i < n; ++i) sink[static_cast<size_t>(i)] = !graph.source_side(i);
    ASSERT_EQ(grid_cut(g, sink), best) << "the reported cut is a minimum cut, trial " << trial;
  }
}

/// Six random grids growing from w0 x h0 by (dw, dh): the grid solver's flow with `side` equals the
/// generic solver's, and the cut it reports has that capacity.
void expect_grid_flow_equals_generic(unsigned seed, int w0, int dw, int h0, int dh,
                                     MinCutSide side) {
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 6; ++trial) {
    const int w = w0 + dw * trial, h = h0 + dh * trial;
    const RandomGrid g = random_grid(w, h, rng);
    GridMaxFlow grid(w, h);
    MaxFlow generic(w * h);
    load(g, grid);
    load(g, generic);
    const int64_t flow = generic.solve();
    ASSERT_EQ(grid.solve(side), flow) << "trial " << trial;
    std::vector<bool> sink(static_cast<size_t>(w) * h);
    for (int i = 0; i < w * h; ++i) sink[static_cast<size_t>(i)] = !grid.source_side(i);
    EXPECT_EQ(grid_cut(g, sink), flow) << "trial " << trial;
  }
}

TEST(GridMaxFlow, EqualsGenericMaxFlowOnLargerGrids) {
  expect_grid_flow_equals_generic(12, 37, 11, 23, 5, MinCutSide::kSourceReachable);
}

TEST(GridMaxFlow, BothCutSidesAreTheExtremeMinimumCutsOfBruteForce) {
  // Minimum cuts form a lattice: the sink sides of all of them have a smallest member (their
  // intersection: the nodes that can reach the sink) and a largest (their union: the nodes the
  // source cannot reach). kSinkReaching must report the first, kSourceReachable the second.
  std::mt19937 rng(21);
  GridMaxFlow graph;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 1 + trial % 4, h = 1 + (trial / 4) % 4, n = w * h;
    const RandomGrid g = random_grid(w, h, rng);
    int64_t best = INT64_MAX;
    std::vector<bool> sink(static_cast<size_t>(n));
    std::vector<unsigned> minimal;
    for (unsigned m = 0; m < (1u << n); ++m) {
      for (int i = 0; i < n; ++i) sink[static_cast<size_t>(i)] = m >> i & 1;
      const int64_t c = grid_cut(g, sink);
      if (c < best) minimal.clear();
      if (c <= best) minimal.push_back(m);
      best = std::min(best, c);
    }
    unsigned smallest = (1u << n) - 1, largest = 0;
    for (unsigned m : minimal) {
      smallest &= m;
      largest |= m;
    }
    for (const MinCutSide side : {MinCutSide::kSinkReaching, MinCutSide::kSourceReachable}) {
      graph.reset(w, h);
      load(g, graph);
      ASSERT_EQ(graph.solve(side), best) << "trial " << trial;
      unsigned reported = 0;
      for (int i = 0; i < n; ++i) reported |= graph.source_side(i) ? 0u : 1u << i;
      EXPECT_EQ(reported, side == MinCutSide::kSinkReaching ? smallest : largest)
          << "trial " << trial;
    }
  }
}

TEST(GridMaxFlow, SinkTreeOnlySolveEqualsTheGenericFlowOnLargerGrids) {
  expect_grid_flow_equals_generic(22, 41, 9, 29, 7, MinCutSide::kSinkReaching);
}

TEST(GridMaxFlow, RejectsArcsOffTheGrid) {
  GridMaxFlow g(3, 2);
  EXPECT_THROW(g.set_right(2, 1, 1), InvalidArgument);  // last column
  EXPECT_THROW(g.set_down(3, 1, 1), InvalidArgument);   // last row
  EXPECT_THROW(g.set_right(0, -1, 0), InvalidArgument);
  EXPECT_THROW(g.add_terminal(6, 1, 0), InvalidArgument);
  EXPECT_THROW(g.reset(-1, 2), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::stereo

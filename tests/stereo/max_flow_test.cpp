#include <gtest/gtest.h>

#include <random>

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

}  // namespace
}  // namespace onlinesurg::stereo

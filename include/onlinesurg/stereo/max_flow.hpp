#pragma once
/// Boykov–Kolmogorov max-flow / min-cut (IEEE PAMI 26(9), 2004): two search trees, augmentation,
/// adoption of orphans. Our own implementation (the Debian libmaxflow is GPL and is not used).

#include <cstdint>
#include <vector>

namespace onlinesurg::stereo {

/// Max-flow on a graph with terminal (t-) links and directed pairs of arcs between nodes.
/// Not thread-safe; reuse one instance with reset() to keep its storage.
class MaxFlow {
 public:
  using Capacity = int32_t;

  explicit MaxFlow(int nodes = 0) { reset(nodes); }
  /// Clears the graph and sizes it for `nodes` nodes (arcs are kept allocated).
  void reset(int nodes);
  /// Adds capacities source→i and i→sink (both >= 0; accumulated).
  void add_terminal(int i, Capacity to_source_side, Capacity to_sink_side);
  /// Adds arcs i→j with capacity `cap` and j→i with `reverse_cap` (>= 0).
  void add_edge(int i, int j, Capacity cap, Capacity reverse_cap);
  /// Computes the maximum flow (= capacity of the minimum cut).
  int64_t solve();
  /// After solve(): true when i is on the source side of the minimum cut (reachable from it).
  [[nodiscard]] bool source_side(int i) const;
  [[nodiscard]] int nodes() const { return static_cast<int>(nodes_.size()); }

 private:
  static constexpr int kNone = -1, kTerminal = -2, kOrphan = -3;
  struct Node {
    int first = -1;
    int parent = kNone;
    int ts = 0;
    int dist = 0;
    Capacity tr_cap = 0;  // > 0: residual source→node; < 0: residual node→sink
    bool is_sink = false;
    bool active = false;
  };
  struct Arc {
    int head;
    int next;
    Capacity r_cap;
  };
  [[nodiscard]] int sister(int a) const { return a ^ 1; }
  void activate(int i);
  void make_orphan(int i);
  void augment(int middle);
  void adopt(int i);

  std::vector<Node> nodes_;
  std::vector<Arc> arcs_;
  std::vector<int> queue_;
  std::size_t queue_head_ = 0;
  std::vector<int> orphans_;
  int time_ = 0;
  int64_t flow_ = 0;
};

}  // namespace onlinesurg::stereo

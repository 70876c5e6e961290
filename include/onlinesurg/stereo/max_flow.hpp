#pragma once
/// Boykov–Kolmogorov max-flow / min-cut (IEEE PAMI 26(9), 2004): two search trees, augmentation,
/// adoption of orphans. Our own implementation (the Debian libmaxflow is GPL and is not used).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "onlinesurg/core/error.hpp"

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

/// The same Boykov–Kolmogorov algorithm specialised to a 4-connected width×height grid (the graph
/// of every α-expansion move): the four arcs of a node sit at fixed slots 4i+d (d: right, left,
/// down, up), so no arc lists are built and a node's arcs are contiguous in memory. The graph is
/// allocated once; clear() zeroes the capacities for the next problem of the same size.
/// Not thread-safe.
class GridMaxFlow {
 public:
  using Capacity = int32_t;

  explicit GridMaxFlow(int width = 0, int height = 0) { reset(width, height); }
  /// Sizes the grid (all capacities zero).
  void reset(int width, int height);
  /// Zeroes every capacity and the flow, keeping the storage.
  void clear();
  /// Adds capacities source→i and i→sink (both >= 0; accumulated).
  void add_terminal(int i, Capacity to_source_side, Capacity to_sink_side);
  /// Sets the arcs i→(x+1, y) to `cap` and back to `reverse_cap` (>= 0); i not in the last column.
  void set_right(int i, Capacity cap, Capacity reverse_cap);
  /// Sets the arcs i→(x, y+1) to `cap` and back to `reverse_cap` (>= 0); i not in the last row.
  void set_down(int i, Capacity cap, Capacity reverse_cap);
  /// Computes the maximum flow (= capacity of the minimum cut).
  int64_t solve();
  /// After solve(): true when i is on the source side of the minimum cut (reachable from it).
  [[nodiscard]] bool source_side(int i) const;
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] int nodes() const { return static_cast<int>(nodes_.size()); }

 private:
  static constexpr int kNone = -1, kTerminal = -2, kOrphan = -3;
  struct Node {
    int parent = kNone;  // arc 4i+d towards the parent, or kNone / kTerminal / kOrphan
    int ts = 0;
    int dist = 0;
    Capacity tr_cap = 0;  // > 0: residual source→node; < 0: residual node→sink
    uint8_t arcs = 0;     // bit d: the neighbour in direction d exists
    bool is_sink = false;
    bool active = false;
  };
  [[nodiscard]] int head(int a) const { return (a >> 2) + offset_[a & 3]; }
  [[nodiscard]] int sister(int a) const { return (head(a) << 2) | ((a & 3) ^ 1); }
  void activate(int i);
  void make_orphan(int i);
  void augment(int middle);
  [[nodiscard]] Capacity bottleneck(int middle) const;
  void adopt(int i);
  /// Saturates the paths source→i→j→sink first (no trees needed): much of a vision graph's flow
  /// goes through them, and BK then starts from the residual graph.
  void push_short_paths();
  [[nodiscard]] int next_active();
  void grow_and_augment();

  int width_ = 0, height_ = 0;
  int offset_[4] = {1, -1, 0, 0};
  std::vector<Node> nodes_;
  std::vector<Capacity> cap_;  // residual capacity of arc 4i+d
  std::vector<int> queue_;
  std::size_t queue_head_ = 0;
  std::vector<int> orphans_;
  int time_ = 0;
  int64_t flow_ = 0;
};

// The per-node setters and the cut query are the inner loop of every expansion move: inline.
inline void GridMaxFlow::add_terminal(int i, Capacity to_source_side, Capacity to_sink_side) {
  check_argument(i >= 0 && i < nodes(), "GridMaxFlow: node ", i, " out of range");
  check_argument(to_source_side >= 0 && to_sink_side >= 0,
                 "GridMaxFlow: terminal capacities must be >= 0");
  Node& n = nodes_[static_cast<size_t>(i)];
  int64_t cs = to_source_side, ct = to_sink_side;
  if (n.tr_cap > 0)
    cs += n.tr_cap;
  else
    ct -= n.tr_cap;
  flow_ += std::min(cs, ct);
  n.tr_cap = static_cast<Capacity>(cs - ct);
}

inline void GridMaxFlow::set_right(int i, Capacity cap, Capacity reverse_cap) {
  check_argument(i >= 0 && i < nodes() && (nodes_[static_cast<size_t>(i)].arcs & 1),
                 "GridMaxFlow: no right neighbour of node ", i);
  check_argument(cap >= 0 && reverse_cap >= 0, "GridMaxFlow: edge capacities must be >= 0");
  cap_[4 * static_cast<size_t>(i)] = cap;
  cap_[4 * static_cast<size_t>(i + 1) + 1] = reverse_cap;
}

inline void GridMaxFlow::set_down(int i, Capacity cap, Capacity reverse_cap) {
  check_argument(i >= 0 && i < nodes() && (nodes_[static_cast<size_t>(i)].arcs & 4),
                 "GridMaxFlow: no lower neighbour of node ", i);
  check_argument(cap >= 0 && reverse_cap >= 0, "GridMaxFlow: edge capacities must be >= 0");
  cap_[4 * static_cast<size_t>(i) + 2] = cap;
  cap_[4 * static_cast<size_t>(i + width_) + 3] = reverse_cap;
}

inline bool GridMaxFlow::source_side(int i) const {
  check_argument(i >= 0 && i < nodes(), "GridMaxFlow: node ", i, " out of range");
  const Node& n = nodes_[static_cast<size_t>(i)];
  return n.parent != kNone && !n.is_sink;
}

}  // namespace onlinesurg::stereo

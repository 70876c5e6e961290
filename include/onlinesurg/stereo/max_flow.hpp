#pragma once
/// Boykov–Kolmogorov max-flow / min-cut (IEEE PAMI 26(9), 2004): two search trees, augmentation,
/// adoption of orphans. Our own implementation (the Debian libmaxflow is GPL and is not used).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {

namespace detail {
/// One node of the Boykov–Kolmogorov search trees. Shared by MaxFlow and GridMaxFlow: the search,
/// augmentation and adoption are one implementation (max_flow.cpp) over either graph layout.
struct BkNode {
  static constexpr int kNone = -1, kTerminal = -2, kOrphan = -3;
  int parent = kNone;  // arc towards the parent, or kNone (free) / kTerminal / kOrphan
  int ts = 0;
  int dist = 0;
  int32_t tr_cap = 0;  // > 0: residual source→node; < 0: residual node→sink
  uint8_t arcs = 0;    // GridMaxFlow: bit d set when the neighbour in direction d exists
  bool is_sink = false;
  bool active = false;
};

/// The trees, the active FIFO, the orphans and the flow of one max-flow instance.
struct BkTrees {
  std::vector<BkNode> nodes;
  std::vector<int> queue;
  std::size_t queue_head = 0;
  std::vector<int> orphans;
  int time = 0;
  int64_t flow = 0;
  bool sink_reaching_cut = false;  ///< the last solve grew only the sink tree

  /// Adds capacities source→i and i→sink: the common part is flow already, the residual is
  /// one-sided.
  void add_terminal(int i, int32_t to_source_side, int32_t to_sink_side) {
    BkNode& n = nodes[static_cast<size_t>(i)];
    int64_t cs = to_source_side, ct = to_sink_side;
    if (n.tr_cap > 0)
      cs += n.tr_cap;
    else
      ct -= n.tr_cap;
    flow += std::min(cs, ct);
    n.tr_cap = static_cast<int32_t>(cs - ct);
  }
  /// After a solve: source side = in the source tree (the nodes reachable from the source in the
  /// residual graph, the same set for every maximum flow), or with sink_reaching_cut every node
  /// outside the sink tree (those that cannot reach the sink: also the same for every maximum
  /// flow).
  [[nodiscard]] bool source_side(int i) const {
    const BkNode& n = nodes[static_cast<size_t>(i)];
    if (sink_reaching_cut) return n.parent == BkNode::kNone || !n.is_sink;  // not in the sink tree
    return n.parent != BkNode::kNone && !n.is_sink;
  }
};
}  // namespace detail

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
  [[nodiscard]] int nodes() const { return static_cast<int>(bk_.nodes.size()); }

 private:
  struct Arc {
    int head;
    int next;
    Capacity r_cap;
  };
  friend struct ListTopology;

  detail::BkTrees bk_;
  std::vector<int> first_;  // first arc out of each node (-1: none); arcs 2k, 2k+1 are sisters
  std::vector<Arc> arcs_;
};

/// Which of the minimum cuts source_side() reports when several have the same capacity.
enum class MinCutSide {
  kSourceReachable,  ///< source side = nodes reachable from the source (the largest source side)
  kSinkReaching,     ///< sink side = nodes that can reach the sink (the smallest sink side)
};

/// The same Boykov–Kolmogorov algorithm on a 4-connected width×height grid (the graph of every
/// α-expansion move): the four arcs of a node sit at fixed slots 4i+d (d: right, left, down, up),
/// so no arc lists are built and a node's arcs are contiguous in memory. The graph is allocated
/// once; clear() zeroes the capacities for the next problem of the same size. Not thread-safe.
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
  /// Computes the maximum flow (= capacity of the minimum cut). kSinkReaching grows only the
  /// sink tree: much less work when few nodes are linked to the sink (an expansion move).
  int64_t solve(MinCutSide side = MinCutSide::kSourceReachable);
  /// After solve(): true when i is on the source side of the minimum cut chosen by `side`.
  [[nodiscard]] bool source_side(int i) const;
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] int nodes() const { return static_cast<int>(bk_.nodes.size()); }

 private:
  friend struct GridTopology;

  int width_ = 0, height_ = 0;
  detail::BkTrees bk_;
  std::vector<Capacity> cap_;  // residual capacity of arc 4i+d
};

// The per-node setters and the cut query are the inner loop of every expansion move: inline, and
// the checks test their condition here so that only a failure calls the (not inlined) thrower.
inline void GridMaxFlow::add_terminal(int i, Capacity to_source_side, Capacity to_sink_side) {
  if (!(i >= 0 && i < nodes())) [[unlikely]]
    check_argument(false, "GridMaxFlow: node ", i, " out of range");
  if (!(to_source_side >= 0 && to_sink_side >= 0)) [[unlikely]]
    check_argument(false, "GridMaxFlow: terminal capacities must be >= 0");
  bk_.add_terminal(i, to_source_side, to_sink_side);
}

inline void GridMaxFlow::set_right(int i, Capacity cap, Capacity reverse_cap) {
  if (!(i >= 0 && i < nodes() && (bk_.nodes[static_cast<size_t>(i)].arcs & 1))) [[unlikely]]
    check_argument(false, "GridMaxFlow: no right neighbour of node ", i);
  if (!(cap >= 0 && reverse_cap >= 0)) [[unlikely]]
    check_argument(false, "GridMaxFlow: edge capacities must be >= 0");
  cap_[4 * static_cast<size_t>(i)] = cap;
  cap_[4 * static_cast<size_t>(i + 1) + 1] = reverse_cap;
}

inline void GridMaxFlow::set_down(int i, Capacity cap, Capacity reverse_cap) {
  if (!(i >= 0 && i < nodes() && (bk_.nodes[static_cast<size_t>(i)].arcs & 4))) [[unlikely]]
    check_argument(false, "GridMaxFlow: no lower neighbour of node ", i);
  if (!(cap >= 0 && reverse_cap >= 0)) [[unlikely]]
    check_argument(false, "GridMaxFlow: edge capacities must be >= 0");
  cap_[4 * static_cast<size_t>(i) + 2] = cap;
  cap_[4 * static_cast<size_t>(i + width_) + 3] = reverse_cap;
}

inline bool GridMaxFlow::source_side(int i) const {
  if (!(i >= 0 && i < nodes())) [[unlikely]]
    check_argument(false, "GridMaxFlow: node ", i, " out of range");
  return bk_.source_side(i);
}

}  // namespace onlinesurg::stereo

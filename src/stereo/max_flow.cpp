#include "onlinesurg/stereo/max_flow.hpp"

#include <algorithm>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {

/// MaxFlow's layout for the shared solver: arc lists, sisters 2k and 2k+1.
struct ListTopology {
  MaxFlow& g;
  [[nodiscard]] int head(int a) const { return g.arcs_[static_cast<size_t>(a)].head; }
  [[nodiscard]] static int sister(int a) { return a ^ 1; }
  [[nodiscard]] MaxFlow::Capacity& cap(int a) { return g.arcs_[static_cast<size_t>(a)].r_cap; }
  /// Calls visit(a) for the arcs out of i until it returns true; returns whether it did.
  template <typename Visit>
  bool for_each_arc(int i, const detail::BkNode&, Visit&& visit) const {
    for (int a = g.first_[static_cast<size_t>(i)]; a >= 0; a = g.arcs_[static_cast<size_t>(a)].next)
      if (visit(a)) return true;
    return false;
  }
};

/// GridMaxFlow's layout: arc 4i+d to the neighbour in direction d (right, left, down, up).
struct GridTopology {
  GridMaxFlow& g;
  int offset[4];
  explicit GridTopology(GridMaxFlow& grid) : g(grid), offset{1, -1, grid.width_, -grid.width_} {}
  [[nodiscard]] int head(int a) const { return (a >> 2) + offset[a & 3]; }
  [[nodiscard]] int sister(int a) const { return (head(a) << 2) | ((a & 3) ^ 1); }
  [[nodiscard]] GridMaxFlow::Capacity& cap(int a) { return g.cap_[static_cast<size_t>(a)]; }
  template <typename Visit>
  bool for_each_arc(int i, const detail::BkNode& n, Visit&& visit) const {
    for (int d = 0; d < 4; ++d)
      if ((n.arcs >> d & 1) && visit(4 * i + d)) return true;
    return false;
  }
};

namespace {

using detail::BkNode;
using Capacity = int32_t;

/// Boykov–Kolmogorov on any Topology (head, sister, cap, for_each_arc): the one implementation
/// of the tree growth, augmentation and adoption behind MaxFlow and GridMaxFlow.
/// kSinkOnly: only the sink tree grows (the source tree stays the nodes with source capacity and
/// the orphans they adopt). Still a maximum flow: a sink-tree node with residual capacity from a
/// source-tree node is a path found when it grows, and at the end the sink tree is every node that
/// can reach the sink. Much cheaper when most nodes are linked to the source, as in an expansion
/// move far from the current labels; the cut it gives is the smallest sink side.
template <typename Topology, bool kSinkOnly = false>
class BkSolver {
 public:
  BkSolver(detail::BkTrees& trees, Topology topology) : t_(trees), g_(topology) {}

  int64_t solve() {
    push_short_paths();
    t_.queue.clear();
    t_.queue_head = 0;
    t_.orphans.clear();
    t_.time = 0;
    for (int i = 0; i < nodes(); ++i) {
      BkNode& n = node(i);
      n.active = false;
      n.ts = 0;
      n.dist = 1;
      if (n.tr_cap != 0) {
        n.is_sink = n.tr_cap < 0;
        n.parent = BkNode::kTerminal;
        if (!kSinkOnly || n.is_sink) activate(i);
      } else {
        n.parent = BkNode::kNone;
      }
    }
    grow_and_augment();
    return t_.flow;
  }

 private:
  [[nodiscard]] int nodes() const { return static_cast<int>(t_.nodes.size()); }
  BkNode& node(int i) { return t_.nodes[static_cast<size_t>(i)]; }

  void activate(int i) {
    BkNode& n = node(i);
    if (n.active) return;
    n.active = true;
    t_.queue.push_back(i);
  }

  void make_orphan(int i) {
    node(i).parent = BkNode::kOrphan;
    t_.orphans.push_back(i);
  }

  /// Saturates the paths source→i→j→sink first (no trees needed): much of a vision graph's flow
  /// goes through them, and the search then starts from the residual graph.
  void push_short_paths() {
    for (int i = 0; i < nodes(); ++i) {
      BkNode& ni = node(i);
      if (ni.tr_cap <= 0) continue;
      g_.for_each_arc(i, ni, [&](int a) {
        Capacity& c = g_.cap(a);
        BkNode& nj = node(g_.head(a));
        if (c == 0 || nj.tr_cap >= 0) return false;
        const Capacity f = std::min({ni.tr_cap, -nj.tr_cap, c});
        ni.tr_cap -= f;
        nj.tr_cap += f;
        c -= f;
        g_.cap(g_.sister(a)) += f;
        t_.flow += f;
        return ni.tr_cap == 0;
      });
    }
  }

  /// Pushes the bottleneck capacity along source → tail(middle) → head(middle) → sink.
  void augment(int middle) {
    Capacity b = g_.cap(middle);
    for (int i = g_.head(g_.sister(middle));;) {  // source side, towards the source
      const BkNode& n = node(i);
      if (n.parent == BkNode::kTerminal) {
        b = std::min(b, n.tr_cap);
        break;
      }
      b = std::min(b, g_.cap(g_.sister(n.parent)));
      i = g_.head(n.parent);
    }
    for (int i = g_.head(middle);;) {  // sink side, towards the sink
      const BkNode& n = node(i);
      if (n.parent == BkNode::kTerminal) {
        b = std::min(b, static_cast<Capacity>(-n.tr_cap));
        break;
      }
      b = std::min(b, g_.cap(n.parent));
      i = g_.head(n.parent);
    }
    g_.cap(g_.sister(middle)) += b;
    g_.cap(middle) -= b;
    for (int i = g_.head(g_.sister(middle));;) {
      BkNode& n = node(i);
      if (n.parent == BkNode::kTerminal) {
        n.tr_cap -= b;
        if (n.tr_cap == 0) make_orphan(i);
        break;
      }
      const int a = n.parent;
      g_.cap(a) += b;
      g_.cap(g_.sister(a)) -= b;
      const int next = g_.head(a);
      if (g_.cap(g_.sister(a)) == 0) make_orphan(i);
      i = next;
    }
    for (int i = g_.head(middle);;) {
      BkNode& n = node(i);
      if (n.parent == BkNode::kTerminal) {
        n.tr_cap += b;
        if (n.tr_cap == 0) make_orphan(i);
        break;
      }
      const int a = n.parent;
      g_.cap(g_.sister(a)) += b;
      g_.cap(a) -= b;
      const int next = g_.head(a);
      if (g_.cap(a) == 0) make_orphan(i);
      i = next;
    }
    t_.flow += b;
  }

  /// Distance of j to its terminal through valid parents, or -1 when its path ends at an orphan;
  /// marks the nodes visited with the current time (and their distances) as BK does.
  int rooted_distance(int j) {
    int d = 0;
    for (int k = j;;) {
      BkNode& nk = node(k);
      if (nk.ts == t_.time) {
        d += nk.dist;
        break;
      }
      ++d;
      if (nk.parent == BkNode::kTerminal) {
        nk.ts = t_.time;
        nk.dist = 1;
        break;
      }
      if (nk.parent == BkNode::kOrphan) return -1;
      k = g_.head(nk.parent);
    }
    for (int k = j, dk = d; node(k).ts != t_.time; k = g_.head(node(k).parent)) {
      node(k).ts = t_.time;
      node(k).dist = dk--;
    }
    return d;
  }

  /// Finds orphan i a new parent in its tree, or frees it (its children become orphans).
  void adopt(int i) {
    BkNode& orphan = node(i);
    const bool sink = orphan.is_sink;
    int best = BkNode::kNone;
    int dmin = std::numeric_limits<int>::max();
    g_.for_each_arc(i, orphan, [&](int a0) {
      // A parent j needs residual capacity towards i (source tree) or from i (sink tree).
      if ((sink ? g_.cap(a0) : g_.cap(g_.sister(a0))) == 0) return false;
      const int j = g_.head(a0);
      const BkNode& nj = node(j);
      if (nj.is_sink != sink || nj.parent == BkNode::kNone) return false;
      const int d = rooted_distance(j);
      if (d >= 0 && d < dmin) {
        best = a0;
        dmin = d;
      }
      return false;
    });
    if (best != BkNode::kNone) {
      orphan.parent = best;
      orphan.ts = t_.time;
      orphan.dist = dmin + 1;
      return;
    }
    orphan.parent = BkNode::kNone;
    g_.for_each_arc(i, orphan, [&](int a0) {
      const int j = g_.head(a0);
      BkNode& nj = node(j);
      if (nj.is_sink != sink || nj.parent == BkNode::kNone) return false;
      if ((!kSinkOnly || sink) && (sink ? g_.cap(a0) : g_.cap(g_.sister(a0))) > 0) activate(j);
      if (nj.parent >= 0 && g_.head(nj.parent) == i) make_orphan(j);
      return false;
    });
  }

  int next_active() {
    while (t_.queue_head < t_.queue.size()) {
      const int i = t_.queue[t_.queue_head++];
      if (t_.queue_head > 4096 && t_.queue_head * 2 > t_.queue.size()) {  // compact the FIFO
        t_.queue.erase(t_.queue.begin(),
                       t_.queue.begin() + static_cast<std::ptrdiff_t>(t_.queue_head));
        t_.queue_head = 0;
      }
      BkNode& n = node(i);
      n.active = false;
      if (n.parent != BkNode::kNone) return i;
    }
    return BkNode::kNone;
  }

  /// Grows active node i's tree by its free neighbours; returns an arc source tree → sink tree
  /// (oriented from the source side) when the trees touch, else kNone.
  int grow(int i) {
    BkNode& ni = node(i);
    int middle = BkNode::kNone;
    g_.for_each_arc(i, ni, [&](int a) {
      if ((ni.is_sink ? g_.cap(g_.sister(a)) : g_.cap(a)) == 0) return false;
      BkNode& nj = node(g_.head(a));
      if (nj.parent == BkNode::kNone) {
        nj.is_sink = ni.is_sink;
        nj.parent = g_.sister(a);
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
        activate(g_.head(a));
      } else if (nj.is_sink != ni.is_sink) {
        middle = ni.is_sink ? g_.sister(a) : a;
        return true;
      } else if (nj.ts <= ni.ts && nj.dist > ni.dist) {
        nj.parent = g_.sister(a);
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
      }
      return false;
    });
    return middle;
  }

  void grow_and_augment() {
    // As Kolmogorov's maxflow: after an augmentation the same node is grown again at once (it is
    // flagged active but held as `current`, not queued), which finds its next paths cheaply.
    int current = BkNode::kNone;
    while (true) {
      int i = BkNode::kNone;
      if (current != BkNode::kNone) {
        BkNode& c = node(current);
        c.active = false;
        if (c.parent != BkNode::kNone) i = current;
        current = BkNode::kNone;
      }
      if (i == BkNode::kNone) i = next_active();
      if (i == BkNode::kNone) break;
      const int middle = grow(i);
      ++t_.time;
      if (middle == BkNode::kNone) continue;
      node(i).active = true;  // i may have more paths
      current = i;
      augment(middle);
      while (!t_.orphans.empty()) {
        const int o = t_.orphans.back();
        t_.orphans.pop_back();
        adopt(o);
      }
    }
  }

  detail::BkTrees& t_;
  Topology g_;
};

}  // namespace

void MaxFlow::reset(int nodes) {
  check_argument(nodes >= 0, "MaxFlow: node count must be >= 0, got ", nodes);
  bk_.nodes.assign(static_cast<size_t>(nodes), detail::BkNode{});
  first_.assign(static_cast<size_t>(nodes), -1);
  arcs_.clear();
  bk_.queue.clear();
  bk_.queue_head = 0;
  bk_.orphans.clear();
  bk_.time = 0;
  bk_.flow = 0;
}

void MaxFlow::add_terminal(int i, Capacity to_source_side, Capacity to_sink_side) {
  check_argument(i >= 0 && i < nodes(), "MaxFlow: node ", i, " out of range");
  check_argument(to_source_side >= 0 && to_sink_side >= 0,
                 "MaxFlow: terminal capacities must be >= 0");
  bk_.add_terminal(i, to_source_side, to_sink_side);
}

void MaxFlow::add_edge(int i, int j, Capacity cap, Capacity reverse_cap) {
  check_argument(i >= 0 && i < nodes() && j >= 0 && j < nodes() && i != j, "MaxFlow: bad edge ", i,
                 "-", j);
  check_argument(cap >= 0 && reverse_cap >= 0, "MaxFlow: edge capacities must be >= 0");
  const int a = static_cast<int>(arcs_.size());
  arcs_.push_back({j, first_[static_cast<size_t>(i)], cap});
  arcs_.push_back({i, first_[static_cast<size_t>(j)], reverse_cap});
  first_[static_cast<size_t>(i)] = a;
  first_[static_cast<size_t>(j)] = a + 1;
}

int64_t MaxFlow::solve() { return BkSolver<ListTopology>(bk_, ListTopology{*this}).solve(); }

bool MaxFlow::source_side(int i) const {
  check_argument(i >= 0 && i < nodes(), "MaxFlow: node ", i, " out of range");
  return bk_.source_side(i);
}

void GridMaxFlow::reset(int width, int height) {
  check_argument(width >= 0 && height >= 0, "GridMaxFlow: bad size ", width, "x", height);
  width_ = width;
  height_ = height;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  bk_.nodes.assign(n, detail::BkNode{});
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      detail::BkNode& nd = bk_.nodes[static_cast<size_t>(y) * static_cast<size_t>(width) + x];
      nd.arcs = static_cast<uint8_t>((x + 1 < width ? 1 : 0) | (x > 0 ? 2 : 0) |
                                     (y + 1 < height ? 4 : 0) | (y > 0 ? 8 : 0));
    }
  }
  cap_.assign(4 * n, 0);
  bk_.queue.clear();
  bk_.queue_head = 0;
  bk_.orphans.clear();
  bk_.flow = 0;
}

void GridMaxFlow::clear() {
  for (detail::BkNode& nd : bk_.nodes) nd.tr_cap = 0;
  std::fill(cap_.begin(), cap_.end(), 0);
  bk_.flow = 0;
}

int64_t GridMaxFlow::solve(MinCutSide side) {
  bk_.sink_reaching_cut = side == MinCutSide::kSinkReaching;
  if (bk_.sink_reaching_cut) return BkSolver<GridTopology, true>(bk_, GridTopology(*this)).solve();
  return BkSolver<GridTopology>(bk_, GridTopology(*this)).solve();
}

}  // namespace onlinesurg::stereo

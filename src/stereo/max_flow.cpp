#include "onlinesurg/stereo/max_flow.hpp"

#include <algorithm>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {

void MaxFlow::reset(int nodes) {
  check_argument(nodes >= 0, "MaxFlow: node count must be >= 0, got ", nodes);
  nodes_.assign(static_cast<size_t>(nodes), Node{});
  arcs_.clear();
  queue_.clear();
  queue_head_ = 0;
  orphans_.clear();
  time_ = 0;
  flow_ = 0;
}

void MaxFlow::add_terminal(int i, Capacity to_source_side, Capacity to_sink_side) {
  check_argument(i >= 0 && i < nodes(), "MaxFlow: node ", i, " out of range");
  check_argument(to_source_side >= 0 && to_sink_side >= 0,
                 "MaxFlow: terminal capacities must be >= 0");
  Node& n = nodes_[static_cast<size_t>(i)];
  // The common part of both capacities is flow already; the residual is one-sided.
  int64_t cs = to_source_side, ct = to_sink_side;
  if (n.tr_cap > 0)
    cs += n.tr_cap;
  else
    ct -= n.tr_cap;
  flow_ += std::min(cs, ct);
  n.tr_cap = static_cast<Capacity>(cs - ct);
}

void MaxFlow::add_edge(int i, int j, Capacity cap, Capacity reverse_cap) {
  check_argument(i >= 0 && i < nodes() && j >= 0 && j < nodes() && i != j, "MaxFlow: bad edge ", i,
                 "-", j);
  check_argument(cap >= 0 && reverse_cap >= 0, "MaxFlow: edge capacities must be >= 0");
  const int a = static_cast<int>(arcs_.size());
  arcs_.push_back({j, nodes_[static_cast<size_t>(i)].first, cap});
  arcs_.push_back({i, nodes_[static_cast<size_t>(j)].first, reverse_cap});
  nodes_[static_cast<size_t>(i)].first = a;
  nodes_[static_cast<size_t>(j)].first = a + 1;
}

void MaxFlow::activate(int i) {
  Node& n = nodes_[static_cast<size_t>(i)];
  if (n.active) return;
  n.active = true;
  queue_.push_back(i);
}

void MaxFlow::make_orphan(int i) {
  nodes_[static_cast<size_t>(i)].parent = kOrphan;
  orphans_.push_back(i);
}

void MaxFlow::augment(int middle) {
  Capacity b = arcs_[static_cast<size_t>(middle)].r_cap;
  // Bottleneck on the source side (walking from the middle arc's tail to the source).
  for (int i = arcs_[static_cast<size_t>(sister(middle))].head;;) {
    const Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) {
      b = std::min(b, n.tr_cap);
      break;
    }
    b = std::min(b, arcs_[static_cast<size_t>(sister(n.parent))].r_cap);
    i = arcs_[static_cast<size_t>(n.parent)].head;
  }
  for (int i = arcs_[static_cast<size_t>(middle)].head;;) {
    const Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) {
      b = std::min(b, static_cast<Capacity>(-n.tr_cap));
      break;
    }
    b = std::min(b, arcs_[static_cast<size_t>(n.parent)].r_cap);
    i = arcs_[static_cast<size_t>(n.parent)].head;
  }
  arcs_[static_cast<size_t>(sister(middle))].r_cap += b;
  arcs_[static_cast<size_t>(middle)].r_cap -= b;
  for (int i = arcs_[static_cast<size_t>(sister(middle))].head;;) {
    Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) {
      n.tr_cap -= b;
      if (n.tr_cap == 0) make_orphan(i);
      break;
    }
    const int a = n.parent;
    arcs_[static_cast<size_t>(a)].r_cap += b;
    arcs_[static_cast<size_t>(sister(a))].r_cap -= b;
    const int next = arcs_[static_cast<size_t>(a)].head;
    if (arcs_[static_cast<size_t>(sister(a))].r_cap == 0) make_orphan(i);
    i = next;
  }
  for (int i = arcs_[static_cast<size_t>(middle)].head;;) {
    Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) {
      n.tr_cap += b;
      if (n.tr_cap == 0) make_orphan(i);
      break;
    }
    const int a = n.parent;
    arcs_[static_cast<size_t>(sister(a))].r_cap += b;
    arcs_[static_cast<size_t>(a)].r_cap -= b;
    const int next = arcs_[static_cast<size_t>(a)].head;
    if (arcs_[static_cast<size_t>(a)].r_cap == 0) make_orphan(i);
    i = next;
  }
  flow_ += b;
}

void MaxFlow::adopt(int i) {
  Node& orphan = nodes_[static_cast<size_t>(i)];
  const bool sink = orphan.is_sink;
  int best = kNone;
  int dmin = std::numeric_limits<int>::max();
  for (int a0 = orphan.first; a0 >= 0; a0 = arcs_[static_cast<size_t>(a0)].next) {
    // A parent j needs residual capacity towards i (source tree) or from i (sink tree).
    const Capacity cap =
        sink ? arcs_[static_cast<size_t>(a0)].r_cap : arcs_[static_cast<size_t>(sister(a0))].r_cap;
    if (cap == 0) continue;
    const int j = arcs_[static_cast<size_t>(a0)].head;
    const Node& nj = nodes_[static_cast<size_t>(j)];
    if (nj.is_sink != sink || nj.parent == kNone) continue;
    int d = 0;
    int k = j;
    bool rooted = true;
    while (true) {
      Node& nk = nodes_[static_cast<size_t>(k)];
      if (nk.ts == time_) {
        d += nk.dist;
        break;
      }
      ++d;
      if (nk.parent == kTerminal) {
        nk.ts = time_;
        nk.dist = 1;
        break;
      }
      if (nk.parent == kOrphan) {
        rooted = false;
        break;
      }
      k = arcs_[static_cast<size_t>(nk.parent)].head;
    }
    if (!rooted) continue;
    if (d < dmin) {
      best = a0;
      dmin = d;
    }
    for (k = j; nodes_[static_cast<size_t>(k)].ts != time_;
         k = arcs_[static_cast<size_t>(nodes_[static_cast<size_t>(k)].parent)].head) {
      nodes_[static_cast<size_t>(k)].ts = time_;
      nodes_[static_cast<size_t>(k)].dist = d--;
    }
  }
  if (best != kNone) {
    orphan.parent = best;
    orphan.ts = time_;
    orphan.dist = dmin + 1;
    return;
  }
  orphan.parent = kNone;
  for (int a0 = orphan.first; a0 >= 0; a0 = arcs_[static_cast<size_t>(a0)].next) {
    const int j = arcs_[static_cast<size_t>(a0)].head;
    Node& nj = nodes_[static_cast<size_t>(j)];
    if (nj.is_sink != sink || nj.parent == kNone) continue;
    const Capacity cap =
        sink ? arcs_[static_cast<size_t>(a0)].r_cap : arcs_[static_cast<size_t>(sister(a0))].r_cap;
    if (cap > 0) activate(j);
    if (nj.parent >= 0 && arcs_[static_cast<size_t>(nj.parent)].head == i) make_orphan(j);
  }
}

int64_t MaxFlow::solve() {
  queue_.clear();
  queue_head_ = 0;
  orphans_.clear();
  time_ = 0;
  for (int i = 0; i < nodes(); ++i) {
    Node& n = nodes_[static_cast<size_t>(i)];
    n.active = false;
    n.ts = 0;
    n.dist = 1;
    if (n.tr_cap != 0) {
      n.is_sink = n.tr_cap < 0;
      n.parent = kTerminal;
      activate(i);
    } else {
      n.parent = kNone;
    }
  }
  while (queue_head_ < queue_.size()) {
    const int i = queue_[queue_head_++];
    if (queue_head_ > 4096 && queue_head_ * 2 > queue_.size()) {  // compact the FIFO
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(queue_head_));
      queue_head_ = 0;
    }
    Node& ni = nodes_[static_cast<size_t>(i)];
    ni.active = false;
    if (ni.parent == kNone) continue;
    int middle = kNone;
    for (int a = ni.first; a >= 0; a = arcs_[static_cast<size_t>(a)].next) {
      const Capacity cap = ni.is_sink ? arcs_[static_cast<size_t>(sister(a))].r_cap
                                      : arcs_[static_cast<size_t>(a)].r_cap;
      if (cap == 0) continue;
      const int j = arcs_[static_cast<size_t>(a)].head;
      Node& nj = nodes_[static_cast<size_t>(j)];
      if (nj.parent == kNone) {
        nj.is_sink = ni.is_sink;
        nj.parent = sister(a);
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
        activate(j);
      } else if (nj.is_sink != ni.is_sink) {
        middle = ni.is_sink ? sister(a) : a;
        break;
      } else if (nj.ts <= ni.ts && nj.dist > ni.dist) {
        nj.parent = sister(a);
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
      }
    }
    ++time_;
    if (middle == kNone) continue;
    activate(i);  // i may have more paths
    augment(middle);
    while (!orphans_.empty()) {
      const int o = orphans_.back();
      orphans_.pop_back();
      adopt(o);
    }
  }
  return flow_;
}

bool MaxFlow::source_side(int i) const {
  check_argument(i >= 0 && i < nodes(), "MaxFlow: node ", i, " out of range");
  const Node& n = nodes_[static_cast<size_t>(i)];
  return n.parent != kNone && !n.is_sink;
}

void GridMaxFlow::reset(int width, int height) {
  check_argument(width >= 0 && height >= 0, "GridMaxFlow: bad size ", width, "x", height);
  width_ = width;
  height_ = height;
  offset_[2] = width;
  offset_[3] = -width;
  const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
  nodes_.assign(n, Node{});
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      Node& nd = nodes_[static_cast<size_t>(y) * static_cast<size_t>(width) + x];
      nd.arcs = static_cast<uint8_t>((x + 1 < width ? 1 : 0) | (x > 0 ? 2 : 0) |
                                     (y + 1 < height ? 4 : 0) | (y > 0 ? 8 : 0));
    }
  }
  cap_.assign(4 * n, 0);
  queue_.clear();
  orphans_.clear();
  flow_ = 0;
}

void GridMaxFlow::clear() {
  for (Node& nd : nodes_) nd.tr_cap = 0;
  std::fill(cap_.begin(), cap_.end(), 0);
  flow_ = 0;
}

void GridMaxFlow::activate(int i) {
  Node& n = nodes_[static_cast<size_t>(i)];
  if (n.active) return;
  n.active = true;
  queue_.push_back(i);
}

void GridMaxFlow::make_orphan(int i) {
  nodes_[static_cast<size_t>(i)].parent = kOrphan;
  orphans_.push_back(i);
}

GridMaxFlow::Capacity GridMaxFlow::bottleneck(int middle) const {
  Capacity b = cap_[static_cast<size_t>(middle)];
  for (int i = middle >> 2;;) {  // source side: from the middle arc's tail to the source
    const Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) return std::min(b, n.tr_cap);
    b = std::min(b, cap_[static_cast<size_t>(sister(n.parent))]);
    i = head(n.parent);
  }
}

void GridMaxFlow::augment(int middle) {
  Capacity b = bottleneck(middle);
  for (int i = head(middle);;) {  // sink side
    const Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) {
      b = std::min(b, static_cast<Capacity>(-n.tr_cap));
      break;
    }
    b = std::min(b, cap_[static_cast<size_t>(n.parent)]);
    i = head(n.parent);
  }
  cap_[static_cast<size_t>(sister(middle))] += b;
  cap_[static_cast<size_t>(middle)] -= b;
  for (int i = middle >> 2;;) {
    Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) {
      n.tr_cap -= b;
      if (n.tr_cap == 0) make_orphan(i);
      break;
    }
    const int a = n.parent;
    cap_[static_cast<size_t>(a)] += b;
    cap_[static_cast<size_t>(sister(a))] -= b;
    const int next = head(a);
    if (cap_[static_cast<size_t>(sister(a))] == 0) make_orphan(i);
    i = next;
  }
  for (int i = head(middle);;) {
    Node& n = nodes_[static_cast<size_t>(i)];
    if (n.parent == kTerminal) {
      n.tr_cap += b;
      if (n.tr_cap == 0) make_orphan(i);
      break;
    }
    const int a = n.parent;
    cap_[static_cast<size_t>(sister(a))] += b;
    cap_[static_cast<size_t>(a)] -= b;
    const int next = head(a);
    if (cap_[static_cast<size_t>(a)] == 0) make_orphan(i);
    i = next;
  }
  flow_ += b;
}

void GridMaxFlow::adopt(int i) {
  Node& orphan = nodes_[static_cast<size_t>(i)];
  const bool sink = orphan.is_sink;
  int best = kNone;
  int dmin = std::numeric_limits<int>::max();
  for (int d = 0; d < 4; ++d) {
    if (!(orphan.arcs >> d & 1)) continue;
    const int a0 = 4 * i + d;
    // A parent j needs residual capacity towards i (source tree) or from i (sink tree).
    const Capacity cap =
        sink ? cap_[static_cast<size_t>(a0)] : cap_[static_cast<size_t>(sister(a0))];
    if (cap == 0) continue;
    const int j = head(a0);
    const Node& nj = nodes_[static_cast<size_t>(j)];
    if (nj.is_sink != sink || nj.parent == kNone) continue;
    int dist = 0;
    bool rooted = true;
    for (int k = j;;) {
      Node& nk = nodes_[static_cast<size_t>(k)];
      if (nk.ts == time_) {
        dist += nk.dist;
        break;
      }
      ++dist;
      if (nk.parent == kTerminal) {
        nk.ts = time_;
        nk.dist = 1;
        break;
      }
      if (nk.parent == kOrphan) {
        rooted = false;
        break;
      }
      k = head(nk.parent);
    }
    if (!rooted) continue;
    if (dist < dmin) {
      best = a0;
      dmin = dist;
    }
    for (int k = j, dk = dist; nodes_[static_cast<size_t>(k)].ts != time_;
         k = head(nodes_[static_cast<size_t>(k)].parent)) {
      nodes_[static_cast<size_t>(k)].ts = time_;
      nodes_[static_cast<size_t>(k)].dist = dk--;
    }
  }
  if (best != kNone) {
    orphan.parent = best;
    orphan.ts = time_;
    orphan.dist = dmin + 1;
    return;
  }
  orphan.parent = kNone;
  for (int d = 0; d < 4; ++d) {
    if (!(orphan.arcs >> d & 1)) continue;
    const int a0 = 4 * i + d;
    const int j = head(a0);
    Node& nj = nodes_[static_cast<size_t>(j)];
    if (nj.is_sink != sink || nj.parent == kNone) continue;
    const Capacity cap =
        sink ? cap_[static_cast<size_t>(a0)] : cap_[static_cast<size_t>(sister(a0))];
    if (cap > 0) activate(j);
    if (nj.parent >= 0 && head(nj.parent) == i) make_orphan(j);
  }
}

int GridMaxFlow::next_active() {
  while (queue_head_ < queue_.size()) {
    const int i = queue_[queue_head_++];
    if (queue_head_ > 4096 && queue_head_ * 2 > queue_.size()) {  // compact the FIFO
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(queue_head_));
      queue_head_ = 0;
    }
    Node& n = nodes_[static_cast<size_t>(i)];
    n.active = false;
    if (n.parent != kNone) return i;
  }
  return kNone;
}

void GridMaxFlow::grow_and_augment() {
  // As Kolmogorov's maxflow: after an augmentation the same node is grown again at once (it is
  // flagged active but held as `current`, not queued), which finds its next paths cheaply.
  int current = kNone;
  while (true) {
    int i = kNone;
    if (current != kNone) {
      Node& c = nodes_[static_cast<size_t>(current)];
      c.active = false;
      if (c.parent != kNone) i = current;
      current = kNone;
    }
    if (i == kNone) i = next_active();
    if (i == kNone) break;
    Node& ni = nodes_[static_cast<size_t>(i)];
    int middle = kNone;
    for (int d = 0; d < 4; ++d) {
      if (!(ni.arcs >> d & 1)) continue;
      const int a = 4 * i + d;
      const Capacity cap =
          ni.is_sink ? cap_[static_cast<size_t>(sister(a))] : cap_[static_cast<size_t>(a)];
      if (cap == 0) continue;
      const int j = head(a);
      Node& nj = nodes_[static_cast<size_t>(j)];
      if (nj.parent == kNone) {
        nj.is_sink = ni.is_sink;
        nj.parent = sister(a);
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
        activate(j);
      } else if (nj.is_sink != ni.is_sink) {
        middle = ni.is_sink ? sister(a) : a;
        break;
      } else if (nj.ts <= ni.ts && nj.dist > ni.dist) {
        nj.parent = sister(a);
        nj.ts = ni.ts;
        nj.dist = ni.dist + 1;
      }
    }
    ++time_;
    if (middle == kNone) continue;
    ni.active = true;  // i may have more paths
    current = i;
    augment(middle);
    while (!orphans_.empty()) {
      const int o = orphans_.back();
      orphans_.pop_back();
      adopt(o);
    }
  }
}

void GridMaxFlow::push_short_paths() {
  const int n = nodes();
  for (int i = 0; i < n; ++i) {
    Node& ni = nodes_[static_cast<size_t>(i)];
    for (int d = 0; d < 4 && ni.tr_cap > 0; ++d) {
      const int a = 4 * i + d;
      if (!(ni.arcs >> d & 1) || cap_[static_cast<size_t>(a)] == 0) continue;
      Node& nj = nodes_[static_cast<size_t>(head(a))];
      if (nj.tr_cap >= 0) continue;
      const Capacity f = std::min({ni.tr_cap, -nj.tr_cap, cap_[static_cast<size_t>(a)]});
      ni.tr_cap -= f;
      nj.tr_cap += f;
      cap_[static_cast<size_t>(a)] -= f;
      cap_[static_cast<size_t>(sister(a))] += f;
      flow_ += f;
    }
  }
}

int64_t GridMaxFlow::solve() {
  push_short_paths();
  queue_.clear();
  queue_head_ = 0;
  orphans_.clear();
  time_ = 0;
  for (int i = 0; i < nodes(); ++i) {
    Node& n = nodes_[static_cast<size_t>(i)];
    n.active = false;
    n.ts = 0;
    n.dist = 1;
    if (n.tr_cap != 0) {
      n.is_sink = n.tr_cap < 0;
      n.parent = kTerminal;
      activate(i);
    } else {
      n.parent = kNone;
    }
  }
  grow_and_augment();
  return flow_;
}

}  // namespace onlinesurg::stereo

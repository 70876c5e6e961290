#include "onlinesurg/stereo/belief_propagation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "bp_fast.hpp"
#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"
#include "simd.hpp"

namespace onlinesurg::stereo {

bool BeliefPropagationOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (iterations < 1 || iterations > 1000)
    return fail(onlinesurg::detail::concat("iterations must be in [1, 1000], got ", iterations));
  if (levels < 1 || levels > 10)
    return fail(onlinesurg::detail::concat("levels must be in [1, 10], got ", levels));
  return true;
}

std::string to_string(BpKernel kernel) {
  return enum_name(kernel, {"auto", "reference", "sse2", "avx2", "avx512"});
}

bool bp_kernel_supported(BpKernel kernel) {
  switch (kernel) {
    case BpKernel::kAuto:
    case BpKernel::kReference:
      return true;
#if defined(__x86_64__) && defined(__GNUC__)
    case BpKernel::kSse2:
      return true;
    case BpKernel::kAvx2:
      return __builtin_cpu_supports("avx2");
    case BpKernel::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw");
#endif
    default:
      return false;
  }
}

bool bp_fast_kernels_exact(const MrfProblem& problem) {
  if (problem.labels() < 1 || problem.labels() > 256) return false;
  const auto within = [](const std::vector<int16_t>& v) {
    int16_t m = 0;
    for (int16_t t : v) m = std::max(m, t);
    return m <= 63;
  };
  return within(problem.edges.right_trunc) && within(problem.edges.down_trunc);
}

BeliefPropagation::BeliefPropagation(BeliefPropagationOptions options) : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InvalidArgument("BeliefPropagationOptions: " + why);
}

namespace detail {
namespace {

constexpr int kMaxShift =
    12;  // window of the shift form of the transform; larger windows use passes

// Lower envelope of parabolas, F&H (2004) 1-D squared distance transform, on g in [0, t].
void quadratic_envelope(int slope, int labels, const int16_t* g, int16_t* out) {
  std::vector<int> v(static_cast<size_t>(labels));
  std::vector<double> z(static_cast<size_t>(labels) + 1);
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto cross = [&](int q, int r) {
    return ((g[q] + 1.0 * slope * q * q) - (g[r] + 1.0 * slope * r * r)) / (2.0 * slope * (q - r));
  };
  for (int q = 1; q < labels; ++q) {
    double s = cross(q, v[static_cast<size_t>(k)]);
    while (s <= z[static_cast<size_t>(k)]) {  // terminates: z[0] = -inf
      --k;
      s = cross(q, v[static_cast<size_t>(k)]);
    }
    ++k;
    v[static_cast<size_t>(k)] = q;
    z[static_cast<size_t>(k)] = s;
    z[static_cast<size_t>(k) + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < labels; ++q) {
    while (z[static_cast<size_t>(k) + 1] < q) ++k;
    const long long r = v[static_cast<size_t>(k)];
    const long long val = 1LL * slope * (q - r) * (q - r) + g[r];
    out[q] = static_cast<int16_t>(std::min<long long>(val, out[q]));
  }
}

}  // namespace

inline __attribute__((always_inline)) void distance_transform_impl(SmoothnessModel model, int slope,
                                                                   int trunc, int labels,
                                                                   int16_t* __restrict h,
                                                                   int16_t* __restrict out) {
  int16_t minh = std::numeric_limits<int16_t>::max();
  for (int d = 0; d < labels; ++d) minh = std::min(minh, h[d]);
  const auto t = static_cast<int16_t>(trunc);
  // g = min(h - min h, t) ∈ [0, t]: values above the truncation never win.
  for (int d = 0; d < labels; ++d) {
    const int16_t g = static_cast<int16_t>(h[d] - minh);
    h[d] = g < t ? g : t;
    out[d] = h[d];
  }
  if (slope == 0 || trunc == 0) {
    for (int d = 0; d < labels; ++d) out[d] = 0;
    return;
  }
  const bool linear = model == SmoothnessModel::kTruncatedLinear;
  // Labels further than `reach` cannot beat the truncation.
  const int reach =
      linear ? trunc / slope : static_cast<int>(std::sqrt(static_cast<double>(trunc) / slope));
  const int window = std::min(reach, labels - 1);
  if (window <= kMaxShift) {
    for (int k = 1; k <= window; ++k) {
      const auto add = static_cast<int16_t>(linear ? slope * k : slope * k * k);
      for (int d = k; d < labels; ++d) {
        const int16_t a = static_cast<int16_t>(h[d - k] + add);
        out[d] = a < out[d] ? a : out[d];
      }
      for (int d = 0; d + k < labels; ++d) {
        const int16_t a = static_cast<int16_t>(h[d + k] + add);
        out[d] = a < out[d] ? a : out[d];
      }
    }
    return;
  }
  if (linear) {
    const auto s = static_cast<int16_t>(slope);
    for (int d = 1; d < labels; ++d)
      out[d] = std::min<int16_t>(out[d], static_cast<int16_t>(std::min(out[d - 1] + s, 30000)));
    for (int d = labels - 2; d >= 0; --d)
      out[d] = std::min<int16_t>(out[d], static_cast<int16_t>(std::min(out[d + 1] + s, 30000)));
    return;
  }
  quadratic_envelope(slope, labels, h, out);
}

void distance_transform(SmoothnessModel model, int slope, int trunc, int labels, int16_t* h,
                        int16_t* out) {
  distance_transform_impl(model, slope, trunc, labels, h, out);
}

}  // namespace detail

namespace {

struct Level {
  int w = 0, h = 0, labels = 0;
  std::vector<int16_t> own_data;  // coarse levels; level 0 points into the problem
  const int16_t* data = nullptr;
  std::vector<int16_t> own_edges[4];
  const int16_t* right_slope = nullptr;
  const int16_t* right_trunc = nullptr;
  const int16_t* down_slope = nullptr;
  const int16_t* down_trunc = nullptr;
  // Messages received by each pixel from its left/right/up/down neighbour.
  std::vector<int16_t> from_left, from_right, from_up, from_down;

  // Sizes the message buffers without clearing them (they are reused across calls: no page faults).
  void allocate_messages() {
    const size_t n = static_cast<size_t>(w) * h * labels;
    from_left.resize(n);
    from_right.resize(n);
    from_up.resize(n);
    from_down.resize(n);
  }
  void clear_messages() {
    for (auto* m : {&from_left, &from_right, &from_up, &from_down})
      std::fill(m->begin(), m->end(), int16_t{0});
  }
};

void make_coarser(const Level& f, Level& c) {
  c.w = (f.w + 1) / 2;
  c.h = (f.h + 1) / 2;
  c.labels = f.labels;
  const int L = f.labels;
  std::vector<int> acc(static_cast<size_t>(c.w) * c.h * L, 0);
  for (int y = 0; y < f.h; ++y) {
    for (int x = 0; x < f.w; ++x) {
      const int16_t* src = f.data + (static_cast<size_t>(y) * f.w + x) * L;
      int* dst = acc.data() + (static_cast<size_t>(y / 2) * c.w + x / 2) * L;
      for (int d = 0; d < L; ++d) dst[d] += src[d];
    }
  }
  c.own_data.resize(acc.size());
  for (size_t i = 0; i < acc.size(); ++i)
    c.own_data[i] = static_cast<int16_t>(std::min(acc[i], kMaxUnaryCost));
  c.data = c.own_data.data();
  const size_t n = static_cast<size_t>(c.w) * c.h;
  for (auto& e : c.own_edges) e.assign(n, 0);
  int16_t* rs = c.own_edges[0].data();
  int16_t* rt = c.own_edges[1].data();
  int16_t* ds = c.own_edges[2].data();
  int16_t* dt = c.own_edges[3].data();
  c.right_slope = rs;
  c.right_trunc = rt;
  c.down_slope = ds;
  c.down_trunc = dt;
  for (int y = 0; y < c.h; ++y) {
    for (int x = 0; x < c.w; ++x) {
      const size_t p = static_cast<size_t>(y) * c.w + x;
      // The fine edge that crosses the block boundary on the block's first row / column.
      const int fx = std::min(2 * x + 1, f.w - 1), fy = 2 * y;
      const size_t fr = static_cast<size_t>(fy) * f.w + fx;
      rs[p] = f.right_slope[fr];
      rt[p] = f.right_trunc[fr];
      const int gx = 2 * x, gy = std::min(2 * y + 1, f.h - 1);
      const size_t fd = static_cast<size_t>(gy) * f.w + gx;
      ds[p] = f.down_slope[fd];
      dt[p] = f.down_trunc[fd];
    }
  }
}

void init_from_coarser(Level& f, const Level& c) {
  f.allocate_messages();
  const int L = f.labels;
  for (int y = 0; y < f.h; ++y) {
    for (int x = 0; x < f.w; ++x) {
      const size_t dst = (static_cast<size_t>(y) * f.w + x) * L;
      const size_t src = (static_cast<size_t>(y / 2) * c.w + x / 2) * L;
      std::copy_n(c.from_left.begin() + static_cast<std::ptrdiff_t>(src), L,
                  f.from_left.begin() + static_cast<std::ptrdiff_t>(dst));
      std::copy_n(c.from_right.begin() + static_cast<std::ptrdiff_t>(src), L,
                  f.from_right.begin() + static_cast<std::ptrdiff_t>(dst));
      std::copy_n(c.from_up.begin() + static_cast<std::ptrdiff_t>(src), L,
                  f.from_up.begin() + static_cast<std::ptrdiff_t>(dst));
      std::copy_n(c.from_down.begin() + static_cast<std::ptrdiff_t>(src), L,
                  f.from_down.begin() + static_cast<std::ptrdiff_t>(dst));
    }
  }
  // Messages from outside the grid stay zero.
  for (int y = 0; y < f.h; ++y) {
    std::fill_n(f.from_left.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(y) * f.w * L),
                L, 0);
    std::fill_n(f.from_right.begin() +
                    static_cast<std::ptrdiff_t>((static_cast<size_t>(y) * f.w + f.w - 1) * L),
                L, 0);
  }
  std::fill_n(f.from_up.begin(), static_cast<size_t>(f.w) * L, 0);
  std::fill_n(
      f.from_down.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(f.h - 1) * f.w * L),
      static_cast<size_t>(f.w) * L, 0);
}

inline __attribute__((always_inline)) void belief(
    int L, const int16_t* __restrict d, const int16_t* __restrict a, const int16_t* __restrict b,
    const int16_t* __restrict c, const int16_t* __restrict e, int16_t* __restrict tot) {
  for (int k = 0; k < L; ++k) tot[k] = static_cast<int16_t>(d[k] + a[k] + b[k] + c[k] + e[k]);
}

inline __attribute__((always_inline)) void subtract(int L, const int16_t* __restrict tot,
                                                    const int16_t* __restrict m,
                                                    int16_t* __restrict h) {
  for (int k = 0; k < L; ++k) h[k] = static_cast<int16_t>(tot[k] - m[k]);
}

ONLINESURG_STEREO_CLONES
void sweep(Level& lv, SmoothnessModel model, int colour) {
  const int L = lv.labels, w = lv.w;
  std::vector<int16_t> tot(static_cast<size_t>(L)), h(static_cast<size_t>(L));
  for (int y = 0; y < lv.h; ++y) {
    for (int x = (y + colour) & 1; x < w; x += 2) {
      const size_t p = static_cast<size_t>(y) * w + x;
      const size_t o = p * L;
      const int16_t* ml = lv.from_left.data() + o;
      const int16_t* mr = lv.from_right.data() + o;
      const int16_t* mu = lv.from_up.data() + o;
      const int16_t* md = lv.from_down.data() + o;
      belief(L, lv.data + o, ml, mr, mu, md, tot.data());
      if (x + 1 < w) {
        subtract(L, tot.data(), mr, h.data());
        detail::distance_transform_impl(model, lv.right_slope[p], lv.right_trunc[p], L, h.data(),
                                        lv.from_left.data() + o + L);
      }
      if (x > 0) {
        subtract(L, tot.data(), ml, h.data());
        detail::distance_transform_impl(model, lv.right_slope[p - 1], lv.right_trunc[p - 1], L,
                                        h.data(), lv.from_right.data() + o - L);
      }
      if (y + 1 < lv.h) {
        subtract(L, tot.data(), md, h.data());
        detail::distance_transform_impl(model, lv.down_slope[p], lv.down_trunc[p], L, h.data(),
                                        lv.from_up.data() + o + static_cast<size_t>(w) * L);
      }
      if (y > 0) {
        subtract(L, tot.data(), mu, h.data());
        detail::distance_transform_impl(model, lv.down_slope[p - w], lv.down_trunc[p - w], L,
                                        h.data(),
                                        lv.from_down.data() + o - static_cast<size_t>(w) * L);
      }
    }
  }
}

void decode(const Level& lv, std::vector<int>& labels) {
  const int L = lv.labels;
  std::vector<int16_t> tot(static_cast<size_t>(L));
  labels.resize(static_cast<size_t>(lv.w) * lv.h);
  for (size_t p = 0; p < labels.size(); ++p) {
    const size_t o = p * L;
    belief(L, lv.data + o, lv.from_left.data() + o, lv.from_right.data() + o, lv.from_up.data() + o,
           lv.from_down.data() + o, tot.data());
    labels[p] = static_cast<int>(std::min_element(tot.begin(), tot.end()) - tot.begin());
  }
}

}  // namespace

BpKernel BeliefPropagation::kernel_for(const MrfProblem& problem) const {
  const BpKernel k = options_.kernel;
  if (k == BpKernel::kReference) return k;
  if (k != BpKernel::kAuto) {
    check_argument(bp_kernel_supported(k), "BP kernel ", to_string(k), " is not supported here");
    check_argument(bp_fast_kernels_exact(problem), "BP kernel ", to_string(k),
                   " needs <= 256 labels and truncations <= 63");
    return k;
  }
  if (!bp_fast_kernels_exact(problem)) return BpKernel::kReference;
  for (BpKernel c : {BpKernel::kAvx512, BpKernel::kAvx2, BpKernel::kSse2})
    if (bp_kernel_supported(c)) return c;
  return BpKernel::kReference;
}

struct BpWorkspace::Impl {
  std::vector<Level> levels;  // the reference implementation's pyramid
  detail::FastWorkspacePtr fast = detail::make_fast_workspace();
};

BpWorkspace::BpWorkspace() : impl_(std::make_unique<Impl>()) {}
BpWorkspace::~BpWorkspace() = default;
BpWorkspace::BpWorkspace(BpWorkspace&&) noexcept = default;
BpWorkspace& BpWorkspace::operator=(BpWorkspace&&) noexcept = default;

std::size_t BpWorkspace::reserved_bytes() const {
  if (!impl_) return 0;
  std::size_t n = detail::fast_workspace_bytes(*impl_->fast);
  for (const Level& lv : impl_->levels) {
    n += lv.own_data.capacity() * sizeof(int16_t);
    for (const auto& e : lv.own_edges) n += e.capacity() * sizeof(int16_t);
    for (const auto* m : {&lv.from_left, &lv.from_right, &lv.from_up, &lv.from_down})
      n += m->capacity() * sizeof(int16_t);
  }
  return n;
}

OptimizerResult BeliefPropagation::minimize(const MrfProblem& problem) const {
  // Per-thread workspace: the buffers survive between calls (a video stream allocates once).
  thread_local BpWorkspace workspace;
  return minimize(problem, workspace, 1);
}

OptimizerResult BeliefPropagation::minimize(const MrfProblem& problem, BpWorkspace& workspace,
                                            int threads) const {
  Stopwatch clock;
  check_argument(problem.unary.pixels() > 0, "BP needs a non-empty problem");
  if (!workspace.impl_) workspace.impl_ = std::make_unique<BpWorkspace::Impl>();  // moved-from
  const BpKernel kernel = kernel_for(problem);
  if (kernel != BpKernel::kReference) {
    OptimizerResult result;
    detail::fast_belief_propagation(problem, options_, kernel, *workspace.impl_->fast, threads,
                                    result);
    result.energy = energy(problem, result.labels);
    result.iterations = options_.iterations;
    result.status = OptimizerStatus::kMaxIterations;
    result.seconds = clock.seconds();
    return result;
  }
  std::vector<Level>& levels = workspace.impl_->levels;
  if (levels.empty()) levels.resize(1);
  Level& base = levels[0];
  base.w = problem.width();
  base.h = problem.height();
  base.labels = problem.labels();
  base.data = problem.unary.cost.data();
  base.right_slope = problem.edges.right_slope.data();
  base.right_trunc = problem.edges.right_trunc.data();
  base.down_slope = problem.edges.down_slope.data();
  base.down_trunc = problem.edges.down_trunc.data();
  int count = 1;
  for (int k = 1; k < options_.levels && (levels[static_cast<size_t>(k) - 1].w > 1 ||
                                          levels[static_cast<size_t>(k) - 1].h > 1);
       ++k) {
    if (levels.size() <= static_cast<size_t>(k)) levels.emplace_back();
    make_coarser(levels[static_cast<size_t>(k) - 1], levels[static_cast<size_t>(k)]);
    ++count;
  }
  OptimizerResult result;
  levels[static_cast<size_t>(count) - 1].allocate_messages();
  levels[static_cast<size_t>(count) - 1].clear_messages();
  for (int k = count - 1; k >= 0; --k) {
    Level& lv = levels[static_cast<size_t>(k)];
    if (k < count - 1) init_from_coarser(lv, levels[static_cast<size_t>(k) + 1]);
    for (int it = 0; it < options_.iterations; ++it) {
      sweep(lv, problem.model, it & 1);
      if (k == 0 && options_.record_energies) {
        decode(lv, result.labels);
        result.iteration_energies.push_back(energy(problem, result.labels));
      }
    }
  }
  decode(levels[0], result.labels);
  result.energy = energy(problem, result.labels);
  result.iterations = options_.iterations;
  result.status = OptimizerStatus::kMaxIterations;
  result.seconds = clock.seconds();
  return result;
}

}  // namespace onlinesurg::stereo

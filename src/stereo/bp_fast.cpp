#include "bp_fast.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <thread>
#include <vector>

#include "huge_pages.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/parallel.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#define ONLINESURG_STEREO_X86 1
#include <immintrin.h>
#endif

namespace onlinesurg::stereo {
namespace detail {
namespace {

/// Pointers of one (row, colour) block of a level: lanes = pixels of that colour in the row.
struct RowView {
  const uint8_t* data;
  const uint8_t* from_left;
  const uint8_t* from_right;
  const uint8_t* from_up;
  const uint8_t* from_down;
  const uint8_t* edges;  // slope/trunc of the edges to the right, left, down, up neighbour
  uint8_t* out_right;
  uint8_t* out_left;
  uint8_t* out_down;
  uint8_t* out_up;
};

#ifdef ONLINESURG_STEREO_X86
namespace sse2 {
struct V {
  using T = __m128i;
  static constexpr int kLanes = 16;
  static T load(const uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const T*>(p)); }
  static void store(uint8_t* p, T v) { _mm_storeu_si128(reinterpret_cast<T*>(p), v); }
  static T ones() { return _mm_set1_epi8(-1); }
  static T zero() { return _mm_setzero_si128(); }
  static T set1(int v) { return _mm_set1_epi8(static_cast<char>(v)); }
  static T adds(T a, T b) { return _mm_adds_epu8(a, b); }
  static T subs(T a, T b) { return _mm_subs_epu8(a, b); }
  static T min(T a, T b) { return _mm_min_epu8(a, b); }
  static T add(T a, T b) { return _mm_add_epi8(a, b); }
  static T select_less(T b, T best, T dv, T idx) {
    const T not_less = _mm_cmpeq_epi8(_mm_subs_epu8(best, b), _mm_setzero_si128());
    return _mm_or_si128(_mm_and_si128(not_less, idx), _mm_andnot_si128(not_less, dv));
  }
};
#include "bp_kernel.inc"
}  // namespace sse2

// Each instruction-set namespace below is compiled for its target while the rest of the file stays
// portable: GCC by a target pragma, clang (which ignores it and then refuses the always_inline
// intrinsics) by a target attribute applied to every function of the block.
namespace avx2 {
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
struct V {
  using T = __m256i;
  static constexpr int kLanes = 32;
  static T load(const uint8_t* p) { return _mm256_loadu_si256(reinterpret_cast<const T*>(p)); }
  static void store(uint8_t* p, T v) { _mm256_storeu_si256(reinterpret_cast<T*>(p), v); }
  static T ones() { return _mm256_set1_epi8(-1); }
  static T zero() { return _mm256_setzero_si256(); }
  static T set1(int v) { return _mm256_set1_epi8(static_cast<char>(v)); }
  static T adds(T a, T b) { return _mm256_adds_epu8(a, b); }
  static T subs(T a, T b) { return _mm256_subs_epu8(a, b); }
  static T min(T a, T b) { return _mm256_min_epu8(a, b); }
  static T add(T a, T b) { return _mm256_add_epi8(a, b); }
  static T select_less(T b, T best, T dv, T idx) {
    const T not_less = _mm256_cmpeq_epi8(_mm256_subs_epu8(best, b), _mm256_setzero_si256());
    return _mm256_blendv_epi8(dv, idx, not_less);
  }
};
#include "bp_kernel.inc"
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
}  // namespace avx2

namespace avx512 {
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512bw"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw")
#endif
struct V {
  using T = __m512i;
  static constexpr int kLanes = 64;
  static T load(const uint8_t* p) { return _mm512_loadu_si512(p); }
  static void store(uint8_t* p, T v) { _mm512_storeu_si512(p, v); }
  static T ones() { return _mm512_set1_epi8(-1); }
  static T zero() { return _mm512_setzero_si512(); }
  static T set1(int v) { return _mm512_set1_epi8(static_cast<char>(v)); }
  static T adds(T a, T b) { return _mm512_adds_epu8(a, b); }
  static T subs(T a, T b) { return _mm512_subs_epu8(a, b); }
  static T min(T a, T b) { return _mm512_min_epu8(a, b); }
  static T add(T a, T b) { return _mm512_add_epi8(a, b); }
  static T select_less(T b, T best, T dv, T idx) {
    return _mm512_mask_blend_epi8(_mm512_cmplt_epu8_mask(b, best), idx, dv);
  }
};
#include "bp_kernel.inc"
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
}  // namespace avx512
#endif

using UpdateFn = void (*)(const RowView&, int, size_t, uint8_t*);
struct Kernels {
  UpdateFn update[8];  // [0] truncated linear, [k] truncated quadratic with reach k
  void (*decode)(const RowView&, int, size_t, uint8_t*);
  int lanes;
};

#ifdef ONLINESURG_STEREO_X86
#define ONLINESURG_BP_KERNELS(ns, n)                                                  \
  Kernels {                                                                           \
    {&ns::update_row<ns::V, 0>, &ns::update_row<ns::V, 1>, &ns::update_row<ns::V, 2>, \
     &ns::update_row<ns::V, 3>, &ns::update_row<ns::V, 4>, &ns::update_row<ns::V, 5>, \
     &ns::update_row<ns::V, 6>, &ns::update_row<ns::V, 7>},                           \
        &ns::decode_row<ns::V>, n                                                     \
  }
#endif

Kernels kernels_for(BpKernel k) {
#ifdef ONLINESURG_STEREO_X86
  switch (k) {
    case BpKernel::kSse2:
      return ONLINESURG_BP_KERNELS(sse2, 16);
    case BpKernel::kAvx2:
      return ONLINESURG_BP_KERNELS(avx2, 32);
    case BpKernel::kAvx512:
      return ONLINESURG_BP_KERNELS(avx512, 64);
    default:
      break;
  }
#endif
  throw InvalidArgument("BP kernel " + to_string(k) + " is not an 8-bit kernel of this build");
}

/// Largest label distance at which the truncated quadratic can still beat the truncation:
/// max over edges of floor(sqrt(t / s)) (slopes clamped to t as the kernels do), <= 7 for t <= 63.
int quadratic_reach(const EdgeWeights& e, int labels) {
  int reach = 1;
  auto scan = [&](const std::vector<int16_t>& slope, const std::vector<int16_t>& trunc) {
    for (size_t i = 0; i < slope.size(); ++i) {
      const int t = trunc[i], s = std::min<int>(slope[i], t);
      if (s <= 0) continue;
      int k = reach;
      while ((k + 1) * (k + 1) * s <= t) ++k;
      reach = k;
    }
  };
  scan(e.right_slope, e.right_trunc);
  scan(e.down_slope, e.down_trunc);
  return std::min({reach, 7, std::max(labels - 1, 0)});
}

/// A byte buffer with >= 64 zero bytes before and after the used range (the kernels read one
/// lane before / after a block; those bytes belong to padding lanes that hold zero messages).
/// The used range is written completely by each level before it is read (init, fill, updates),
/// so only the padding is zeroed here. Bytes past the used range left from a larger frame feed
/// only padding lanes, whose zero edges make their messages zero whatever they read.
struct Buffer {
  std::vector<uint8_t, DefaultInitAllocator<uint8_t>> raw;
  uint8_t* base = nullptr;
  void resize(size_t n) {
    if (raw.size() < n + 192) resize_huge(raw, n + 192);
    const auto a = reinterpret_cast<uintptr_t>(raw.data()) + 64;
    base = reinterpret_cast<uint8_t*>((a + 63) & ~uintptr_t{63});
    std::fill(raw.data(), base, uint8_t{0});  // lane 0 of the first block reads base[-1]
    std::fill(base + n, base + n + 64, uint8_t{0});
  }
};

enum Dir { kRight = 0, kLeft = 1, kDown = 2, kUp = 3 };

/// One pyramid level in split-checkerboard layout: block (y, c) holds the pixels x = 2i + p,
/// p = (y + c) & 1, as lanes i of [labels][lanes] bytes; lanes >= n_p (at least one per block)
/// are padding with zero data, zero edges and therefore zero messages.
struct Level {
  int w = 0, h = 0, labels = 0;
  size_t lanes = 0, block = 0;
  int n[2] = {0, 0};
  std::vector<int16_t> cost;  // levels >= 1: int16 unary costs, [pixel][label] as the problem
  EdgeWeights edges16;        // levels >= 1
  const int16_t* cost_ptr = nullptr;
  const EdgeWeights* edges_ptr = nullptr;
  Buffer data, msg[4], edges;

  void shape(int width, int height, int nlabels, int vec) {
    w = width;
    h = height;
    labels = nlabels;
    n[0] = (w + 1) / 2;
    n[1] = w / 2;
    lanes = static_cast<size_t>((n[0] + 1 + vec - 1) / vec * vec);
    block = lanes * static_cast<size_t>(labels);
  }
  [[nodiscard]] size_t offset(int y, int c) const {
    return (static_cast<size_t>(y) * 2 + static_cast<size_t>(c)) * block;
  }
  [[nodiscard]] size_t edge_offset(int y, int c) const {
    return (static_cast<size_t>(y) * 2 + static_cast<size_t>(c)) * 8 * lanes;
  }
};

/// Scratch of one row band (one thread at a time).
struct BandScratch {
  std::vector<uint8_t> tmp;  // the kernels' per-label sums, 64-byte aligned inside
  std::vector<uint8_t> nat[4];
  std::vector<uint8_t> argmin;
  std::vector<int16_t> mins;
  std::vector<int> acc;
  [[nodiscard]] uint8_t* aligned_tmp() {
    return tmp.data() + (64 - reinterpret_cast<uintptr_t>(tmp.data()) % 64) % 64;
  }
};

constexpr int kMaxBands = 64;

}  // namespace

struct FastWorkspace {
  std::vector<Level> levels;
  std::vector<uint8_t> zero;  // a block of zero messages (rows outside the grid)
  std::vector<BandScratch> bands;
  std::vector<uint8_t> iteration_labels;  // labels after each finest iteration, [iteration][pixel]
  /// Iterations finished on the first / last row of each band (the wavefront's hand-over).
  std::array<std::atomic<int>, kMaxBands> top{}, bottom{};
};

namespace {

using Workspace = FastWorkspace;

/// Rows [first, last) of band k of nb over `rows` rows.
struct Band {
  int first, last;
};
Band band_of(int k, int nb, int rows) {
  return {static_cast<int>(static_cast<long long>(k) * rows / nb),
          static_cast<int>(static_cast<long long>(k + 1) * rows / nb)};
}

/// Bands of a level (<= threads, >= 4 rows each): every band is one task, so the bands of a
/// wavefront all run at once (parallel_for gives each chunk its own thread when chunks <= threads).
int band_count(int rows, int threads) {
  return std::clamp(std::min(threads, rows / 4), 1, kMaxBands);
}

template <class F>
void for_bands(int nb, int rows, const F& f) {
  parallel_for(0, static_cast<size_t>(nb), nb, [&](size_t k) {
    const Band b = band_of(static_cast<int>(k), nb, rows);
    f(static_cast<int>(k), b.first, b.last);
  });
}

/// The next coarser level's int16 costs and edges, as the reference makes them.
void make_coarser(const Level& f, Level& c, Workspace& ws, int threads) {
  const int L = f.labels, cw = (f.w + 1) / 2, ch = (f.h + 1) / 2;
  resize_huge(c.cost, static_cast<size_t>(cw) * ch * L);  // every entry is written below
  for_bands(band_count(ch, threads), ch, [&](int k, int first, int last) {
    std::vector<int>& acc = ws.bands[static_cast<size_t>(k)].acc;
    acc.resize(static_cast<size_t>(cw) * L);
    for (int y = first; y < last; ++y) {
      std::fill(acc.begin(), acc.end(), 0);
      for (int fy = 2 * y; fy < std::min(2 * y + 2, f.h); ++fy) {
        for (int x = 0; x < f.w; ++x) {
          const int16_t* src = f.cost_ptr + (static_cast<size_t>(fy) * f.w + x) * L;
          int* dst = acc.data() + static_cast<size_t>(x / 2) * L;
          for (int d = 0; d < L; ++d) dst[d] += src[d];
        }
      }
      int16_t* out = c.cost.data() + static_cast<size_t>(y) * cw * L;
      for (size_t i = 0; i < acc.size(); ++i)
        out[i] = static_cast<int16_t>(std::min(acc[i], kMaxUnaryCost));
    }
  });
  c.cost_ptr = c.cost.data();
  const size_t n = static_cast<size_t>(cw) * ch;
  EdgeWeights& e = c.edges16;
  for (auto* v : {&e.right_slope, &e.right_trunc, &e.down_slope, &e.down_trunc}) v->assign(n, 0);
  const EdgeWeights& fe = *f.edges_ptr;
  for (int y = 0; y < ch; ++y) {
    for (int x = 0; x < cw; ++x) {
      const size_t p = static_cast<size_t>(y) * cw + x;
      const int fx = std::min(2 * x + 1, f.w - 1), fy = 2 * y;
      const size_t fr = static_cast<size_t>(fy) * f.w + fx;
      e.right_slope[p] = fe.right_slope[fr];
      e.right_trunc[p] = fe.right_trunc[fr];
      const int gx = 2 * x, gy = std::min(2 * y + 1, f.h - 1);
      const size_t fd = static_cast<size_t>(gy) * f.w + gx;
      e.down_slope[p] = fe.down_slope[fd];
      e.down_trunc[p] = fe.down_trunc[fd];
    }
  }
  c.edges_ptr = &c.edges16;
}

#ifdef ONLINESURG_STEREO_X86
/// 16x16 byte transpose (SSE2): rows r[0..15] in, columns out (in place).
inline void transpose16(__m128i* r) {
  __m128i a[16], b[16];
  for (int i = 0; i < 8; ++i) {
    a[2 * i] = _mm_unpacklo_epi8(r[2 * i], r[2 * i + 1]);
    a[2 * i + 1] = _mm_unpackhi_epi8(r[2 * i], r[2 * i + 1]);
  }
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 2; ++j) {
      b[4 * i + j] = _mm_unpacklo_epi16(a[4 * i + j], a[4 * i + j + 2]);
      b[4 * i + j + 2] = _mm_unpackhi_epi16(a[4 * i + j], a[4 * i + j + 2]);
    }
  }
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 4; ++j) {
      a[8 * i + j] = _mm_unpacklo_epi32(b[8 * i + j], b[8 * i + j + 4]);
      a[8 * i + j + 4] = _mm_unpackhi_epi32(b[8 * i + j], b[8 * i + j + 4]);
    }
  }
  for (int j = 0; j < 8; ++j) {
    b[j] = _mm_unpacklo_epi64(a[j], a[j + 8]);
    b[j + 8] = _mm_unpackhi_epi64(a[j], a[j + 8]);
  }
  // b[k] now holds column c(k) with c = bit-reversed order of the unpack stages.
  static constexpr int kOrder[16] = {0, 8, 4, 12, 2, 10, 6, 14, 1, 9, 5, 13, 3, 11, 7, 15};
  for (int k = 0; k < 16; ++k) r[kOrder[k]] = b[k];
}
#endif

/// Unary costs normalised per pixel (minus their minimum; messages and argmin do not change) and
/// saturated at 255, plus the per-lane edges; padding lanes zero.
void fill_data_and_edges_row(Level& lv, int y, std::vector<int16_t>& mins);

void fill_data_and_edges(Level& lv, Workspace& ws, int threads) {
  lv.data.resize(lv.offset(lv.h, 0));
  lv.edges.resize(lv.edge_offset(lv.h, 0));
  for_bands(band_count(lv.h, threads), lv.h, [&](int k, int first, int last) {
    std::vector<int16_t>& mins = ws.bands[static_cast<size_t>(k)].mins;
    mins.resize(lv.lanes);
    for (int y = first; y < last; ++y) fill_data_and_edges_row(lv, y, mins);
  });
}

void fill_data_and_edges_row(Level& lv, int y, std::vector<int16_t>& mins) {
  const int L = lv.labels, w = lv.w;
  const EdgeWeights& e = *lv.edges_ptr;
  {
    for (int c = 0; c < 2; ++c) {
      const int p = (y + c) & 1;
      uint8_t* blk = lv.data.base + lv.offset(y, c);
      uint8_t* eb = lv.edges.base + lv.edge_offset(y, c);
      const size_t np = static_cast<size_t>(lv.n[p]);
      const int16_t* row = lv.cost_ptr + static_cast<size_t>(y) * w * L;
      for (size_t i = 0; i < np; ++i) {
        const int16_t* src = row + (2 * i + static_cast<size_t>(p)) * L;
        int16_t mn = src[0];
        for (int d = 1; d < L; ++d) mn = std::min(mn, src[d]);
        mins[i] = mn;
      }
      int d0 = 0;
#ifdef ONLINESURG_STEREO_X86
      // Blocks of 16 pixels x 16 labels: subtract, saturate to 8 bits, transpose.
      for (; d0 + 16 <= L; d0 += 16) {
        for (size_t i0 = 0; i0 < lv.lanes; i0 += 16) {
          __m128i r[16];
          for (size_t j = 0; j < 16; ++j) {
            const size_t i = i0 + j;
            if (i >= np) {
              r[j] = _mm_setzero_si128();
              continue;
            }
            const int16_t* src = row + (2 * i + static_cast<size_t>(p)) * L + d0;
            const __m128i m = _mm_set1_epi16(mins[i]);
            const __m128i lo =
                _mm_sub_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src)), m);
            const __m128i hi =
                _mm_sub_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 8)), m);
            r[j] = _mm_packus_epi16(lo, hi);
          }
          transpose16(r);
          for (int k = 0; k < 16; ++k)
            _mm_storeu_si128(
                reinterpret_cast<__m128i*>(blk + static_cast<size_t>(d0 + k) * lv.lanes + i0),
                r[k]);
        }
      }
#endif
      for (int d = d0; d < L; ++d) {
        uint8_t* t = blk + static_cast<size_t>(d) * lv.lanes;
        for (size_t i = 0; i < np; ++i)
          t[i] = static_cast<uint8_t>(std::min(
              row[(2 * i + static_cast<size_t>(p)) * L + static_cast<size_t>(d)] - mins[i], 255));
        std::fill(t + np, t + lv.lanes, uint8_t{0});
      }
      std::fill(eb, eb + 8 * lv.lanes, uint8_t{0});
      for (size_t i = 0; i < np; ++i) {
        const int x = 2 * static_cast<int>(i) + p;
        auto put = [&](int dir, bool exists, size_t q, bool right) {
          if (!exists) return;
          int s = right ? e.right_slope[q] : e.down_slope[q];
          int t = right ? e.right_trunc[q] : e.down_trunc[q];
          if (s == 0) t = 0;   // zero slope: the penalty is 0 for every pair, the message 0
          s = std::min(s, t);  // min(s |Δ|, t) = min(t |Δ|, t) for s > t
          eb[(2 * dir) * lv.lanes + i] = static_cast<uint8_t>(s);
          eb[(2 * dir + 1) * lv.lanes + i] = static_cast<uint8_t>(t);
        };
        const size_t q = static_cast<size_t>(y) * w + x;
        put(kRight, x + 1 < w, q, true);
        put(kLeft, x > 0, q - 1, true);
        put(kDown, y + 1 < lv.h, q, false);
        put(kUp, y > 0, q - static_cast<size_t>(w), false);
      }
    }
  }
}

/// The coarser level's outgoing messages of row Y for one direction in natural pixel order,
/// nat[1 + X] (nat[0] and everything past the row are zero).
void natural_row(const Level& c, const Buffer& m, int Y, std::vector<uint8_t>& nat, size_t width) {
  const int L = c.labels;
  nat.resize(static_cast<size_t>(L) * width);
  const uint8_t* b0 = m.base + c.offset(Y, Y & 1);        // pixels X = 2I
  const uint8_t* b1 = m.base + c.offset(Y, (Y + 1) & 1);  // pixels X = 2I + 1
  for (int d = 0; d < L; ++d) {
    const uint8_t* s0 = b0 + static_cast<size_t>(d) * c.lanes;
    const uint8_t* s1 = b1 + static_cast<size_t>(d) * c.lanes;
    uint8_t* t = nat.data() + static_cast<size_t>(d) * width;
    t[0] = 0;
    size_t i = 0;
#ifdef ONLINESURG_STEREO_X86
    for (; i + 16 <= c.lanes; i += 16) {
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s0 + i));
      const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s1 + i));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(t + 1 + 2 * i), _mm_unpacklo_epi8(a, b));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(t + 17 + 2 * i), _mm_unpackhi_epi8(a, b));
    }
#endif
    for (; i < c.lanes; ++i) {
      t[1 + 2 * i] = s0[i];
      t[2 + 2 * i] = s1[i];
    }
    std::fill(t + 1 + 2 * c.lanes, t + width, uint8_t{0});
  }
}

/// t[0, np) = s[0, np), t[np, lanes) = 0; lanes is a multiple of 16 and s readable up to lanes.
/// Inline (these are ~10^5 short rows per frame: library calls would dominate).
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-loop-distribute-patterns")))
#endif
inline void
copy_lanes(uint8_t* __restrict t, const uint8_t* __restrict s, size_t np, size_t lanes) {
#ifdef ONLINESURG_STEREO_X86
  for (size_t i = 0; i < lanes; i += 16)
    _mm_storeu_si128(reinterpret_cast<__m128i*>(t + i),
                     _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i)));
#else
  std::memcpy(t, s, lanes);
#endif
  for (size_t i = np; i < lanes; ++i) t[i] = 0;
}

/// Messages of level f initialised from the coarser level c as the reference does (each pixel
/// receives what its parent received), converted to sender storage.
void init_from_coarser_rows(Level& f, const Level& c, BandScratch& ws, int first, int last);

void init_from_coarser(Level& f, const Level& c, Workspace& ws, int threads) {
  for_bands(band_count(f.h, threads), f.h, [&](int k, int first, int last) {
    init_from_coarser_rows(f, c, ws.bands[static_cast<size_t>(k)], first, last);
  });
}

void init_from_coarser_rows(Level& f, const Level& c, BandScratch& ws, int first, int last) {
  const int L = f.labels;
  const size_t width = std::max(2 * c.lanes, f.lanes + 2) + 2;
  int cached[4] = {-1, -1, -1, -1};
  for (int y = first; y < last; ++y) {
    // Coarse source row of each direction (-1: none, the messages are zero) and the lane shift.
    const int src_row[4] = {y / 2, y / 2, (y + 1) / 2 - 1 < c.h ? (y + 1) / 2 - 1 : -1,
                            y >= 1 && (y - 1) / 2 + 1 < c.h ? (y - 1) / 2 + 1 : -1};
    for (int dir = 0; dir < 4; ++dir) {
      const int Y = src_row[dir];
      if (Y >= 0 && cached[dir] != Y) {
        natural_row(c, c.msg[dir], Y, ws.nat[dir], width);
        cached[dir] = Y;
      }
      for (int col = 0; col < 2; ++col) {
        const int p = (y + col) & 1;
        uint8_t* blk = f.msg[dir].base + f.offset(y, col);
        if (Y < 0) {
          std::fill(blk, blk + f.block, uint8_t{0});
          continue;
        }
        // nat index 1 + X of the coarse pixel whose message lane i (x = 2i + p) inherits:
        // right: X = i - 1 + p, left: X = i + p, down/up: X = i.
        const int shift = dir == kRight ? p - 1 : dir == kLeft ? p : 0;
        const size_t np = static_cast<size_t>(f.n[p]);
        for (int d = 0; d < L; ++d) {
          uint8_t* t = blk + static_cast<size_t>(d) * f.lanes;
          const uint8_t* s = ws.nat[dir].data() + static_cast<size_t>(d) * width + 1 + shift;
          copy_lanes(t, s, np, f.lanes);
        }
      }
    }
  }
}

RowView row_view(Level& lv, int y, int c, const uint8_t* zero) {
  const int p = (y + c) & 1, o = c ^ 1;
  RowView r{};
  r.data = lv.data.base + lv.offset(y, c);
  r.from_left = lv.msg[kRight].base + lv.offset(y, o) + p - 1;
  r.from_right = lv.msg[kLeft].base + lv.offset(y, o) + p;
  r.from_up = y > 0 ? lv.msg[kDown].base + lv.offset(y - 1, o) : zero;
  r.from_down = y + 1 < lv.h ? lv.msg[kUp].base + lv.offset(y + 1, o) : zero;
  r.edges = lv.edges.base + lv.edge_offset(y, c);
  r.out_right = lv.msg[kRight].base + lv.offset(y, c);
  r.out_left = lv.msg[kLeft].base + lv.offset(y, c);
  r.out_down = lv.msg[kDown].base + lv.offset(y, c);
  r.out_up = lv.msg[kUp].base + lv.offset(y, c);
  return r;
}

void decode(Level& lv, const Kernels& k, Workspace& ws, int threads, std::vector<int>& labels) {
  labels.resize(static_cast<size_t>(lv.w) * lv.h);
  for_bands(band_count(lv.h, threads), lv.h, [&](int b, int first, int last) {
    std::vector<uint8_t>& argmin = ws.bands[static_cast<size_t>(b)].argmin;
    argmin.resize(lv.lanes);
    for (int y = first; y < last; ++y) {
      for (int c = 0; c < 2; ++c) {
        const int p = (y + c) & 1;
        k.decode(row_view(lv, y, c, ws.zero.data()), lv.labels, lv.lanes, argmin.data());
        int* out = labels.data() + static_cast<size_t>(y) * lv.w;
        for (int i = 0; i < lv.n[p]; ++i) out[2 * i + p] = argmin[static_cast<size_t>(i)];
      }
    }
  });
}

/// All iterations of a level as one wavefront per band (iteration j on row t - j of the band, see
/// run_level). Band k runs downwards for even k and upwards for odd k, so two neighbouring bands
/// reach their shared boundary at about the same step; a boundary row waits for the neighbouring
/// band's boundary row to finish the previous iteration (the only cross-band dependency: update
/// (r, j) reads rows r - 1..r + 1 after iteration j - 1 and overwrites what they read). Every
/// update therefore sees the same inputs as in the serial schedule: identical messages for every
/// band count.
void wavefront(Level& lv, UpdateFn update, int iters, Workspace& ws, int threads) {
  const int nb = band_count(lv.h, threads), L = lv.labels;
  for (int b = 0; b < nb; ++b) {
    ws.top[static_cast<size_t>(b)].store(0, std::memory_order_relaxed);
    ws.bottom[static_cast<size_t>(b)].store(0, std::memory_order_relaxed);
  }
  const uint8_t* zero = ws.zero.data();
  const auto wait = [](const std::atomic<int>& done, int j) {
    while (done.load(std::memory_order_acquire) < j) std::this_thread::yield();
  };
  for_bands(nb, lv.h, [&](int b, int first, int last) {
    const auto ub = static_cast<size_t>(b);
    uint8_t* tmp = ws.bands[ub].aligned_tmp();
    const int n = last - first;
    for (int t = 0; t < n + iters - 1; ++t) {
      for (int j = 0; j < iters; ++j) {
        const int i = t - j;
        if (i < 0) break;
        if (i >= n) continue;
        const int r = b % 2 == 0 ? first + i : last - 1 - i;
        if (r == first && b > 0) wait(ws.bottom[ub - 1], j);
        if (r == last - 1 && b + 1 < nb) wait(ws.top[ub + 1], j);
        update(row_view(lv, r, j & 1, zero), L, lv.lanes, tmp);
        if (r == first) ws.top[ub].store(j + 1, std::memory_order_release);
        if (r == last - 1) ws.bottom[ub].store(j + 1, std::memory_order_release);
      }
    }
  });
}

/// The labels of row y (argmin of the beliefs) into out[0, w).
template <class T>
void decode_row_into(Level& lv, const Kernels& k, const uint8_t* zero, int y,
                     std::vector<uint8_t>& argmin, T* out) {
  argmin.resize(lv.lanes);
  for (int c = 0; c < 2; ++c) {
    const int p = (y + c) & 1;
    k.decode(row_view(lv, y, c, zero), lv.labels, lv.lanes, argmin.data());
    for (int i = 0; i < lv.n[p]; ++i)
      out[2 * i + p] = static_cast<T>(argmin[static_cast<size_t>(i)]);
  }
}

/// The finest level with every iteration's labels (record_energies) in one pass, on one thread
/// (bands would need each other's boundary rows at the decode instant; one stream beats eight
/// banded passes over a memory-bound level):
/// iteration j on row t - 2j (a lag of two rows instead of one keeps every dependency of
/// wavefront), and row r - 1 is decoded for iteration j right after update (r, j): then rows
/// r - 2..r hold iteration j and none of them iteration j + 1 yet (update (r - 2, j + 1) comes
/// later in the same step), exactly the messages an iteration-by-iteration run decodes. The
/// level streams through the cache once instead of once per iteration. Labels go to
/// ws.iteration_labels[j * w * h + pixel].
void wavefront_recording(Level& lv, UpdateFn update, const Kernels& k, int iters, Workspace& ws) {
  const size_t plane = static_cast<size_t>(lv.w) * lv.h;
  ws.iteration_labels.resize(plane * static_cast<size_t>(iters));
  BandScratch& b = ws.bands[0];
  uint8_t* tmp = b.aligned_tmp();
  const uint8_t* zero = ws.zero.data();
  const auto decode_at = [&](int y, int j) {
    decode_row_into(lv, k, zero, y, b.argmin,
                    ws.iteration_labels.data() + static_cast<size_t>(j) * plane +
                        static_cast<size_t>(y) * lv.w);
  };
  for (int t = 0; t < lv.h + 2 * (iters - 1); ++t) {
    for (int j = 0; j < iters; ++j) {
      const int r = t - 2 * j;
      if (r < 0) break;
      if (r >= lv.h) continue;
      update(row_view(lv, r, j & 1, zero), lv.labels, lv.lanes, tmp);
      if (r > 0) decode_at(r - 1, j);
      if (r == lv.h - 1) decode_at(r, j);
    }
  }
}

}  // namespace

FastWorkspacePtr make_fast_workspace() { return std::make_shared<FastWorkspace>(); }

size_t fast_workspace_bytes(const FastWorkspace& ws) {
  size_t n = ws.zero.capacity();
  for (const Level& lv : ws.levels) {
    n += lv.cost.capacity() * sizeof(int16_t) + lv.data.raw.capacity() + lv.edges.raw.capacity();
    for (const Buffer& m : lv.msg) n += m.raw.capacity();
    for (const auto* v : {&lv.edges16.right_slope, &lv.edges16.right_trunc, &lv.edges16.down_slope,
                          &lv.edges16.down_trunc})
      n += v->capacity() * sizeof(int16_t);
  }
  for (const BandScratch& b : ws.bands) {
    n += b.tmp.capacity() + b.argmin.capacity() + b.mins.capacity() * sizeof(int16_t) +
         b.acc.capacity() * sizeof(int);
    for (const auto& v : b.nat) n += v.capacity();
  }
  return n;
}

namespace {
/// Levels as the reference builds them, shaped and with their coarse costs and edges.
int prepare_levels(const MrfProblem& problem, const BeliefPropagationOptions& options,
                   const Kernels& k, Workspace& ws, int threads) {
  const int L = problem.labels();
  int count = 1;
  {
    int w = problem.width(), h = problem.height();
    while (count < options.levels && (w > 1 || h > 1)) {
      w = (w + 1) / 2;
      h = (h + 1) / 2;
      ++count;
    }
  }
  if (ws.levels.size() < static_cast<size_t>(count)) ws.levels.resize(static_cast<size_t>(count));
  if (ws.bands.size() < static_cast<size_t>(kMaxBands))
    ws.bands.resize(static_cast<size_t>(kMaxBands));
  Level& base = ws.levels[0];
  base.shape(problem.width(), problem.height(), L, k.lanes);
  base.cost_ptr = problem.unary.cost.data();
  base.edges_ptr = &problem.edges;
  for (int i = 1; i < count; ++i) {
    Level& f = ws.levels[static_cast<size_t>(i) - 1];
    Level& c = ws.levels[static_cast<size_t>(i)];
    c.shape((f.w + 1) / 2, (f.h + 1) / 2, L, k.lanes);
    make_coarser(f, c, ws, threads);
  }
  size_t max_block = 0;
  for (int i = 0; i < count; ++i)
    max_block = std::max(max_block, ws.levels[static_cast<size_t>(i)].block);
  ws.zero.resize(max_block + 128);
  std::fill(ws.zero.begin(), ws.zero.end(), uint8_t{0});
  for (int b = 0; b < std::min(threads, kMaxBands); ++b)
    ws.bands[static_cast<size_t>(b)].tmp.resize(4 * static_cast<size_t>(L) * 64 + 64);
  return count;
}
}  // namespace

void fast_belief_propagation(const MrfProblem& problem, const BeliefPropagationOptions& options,
                             BpKernel kernel, FastWorkspace& ws, int threads,
                             OptimizerResult& result) {
  const Kernels k = kernels_for(kernel);
  threads = std::clamp(threads, 1, kMaxBands);
  const int L = problem.labels();
  const UpdateFn update = problem.model == SmoothnessModel::kTruncatedLinear
                              ? k.update[0]
                              : k.update[quadratic_reach(problem.edges, L)];
  const int count = prepare_levels(problem, options, k, ws, threads);
  const int iters = options.iterations;
  for (int li = count - 1; li >= 0; --li) {
    Level& lv = ws.levels[static_cast<size_t>(li)];
    fill_data_and_edges(lv, ws, threads);
    for (auto& m : lv.msg) m.resize(lv.offset(lv.h, 0));
    if (li == count - 1) {
      for (auto& m : lv.msg) std::fill(m.base, m.base + lv.offset(lv.h, 0), uint8_t{0});
    } else {
      init_from_coarser(lv, ws.levels[static_cast<size_t>(li) + 1], ws, threads);
    }
    if (li == 0 && options.record_energies) {  // one thread: see wavefront_recording
      wavefront_recording(lv, update, k, iters, ws);
      const size_t plane = static_cast<size_t>(lv.w) * lv.h;
      for (int it = 0; it < iters; ++it) {
        const uint8_t* l = ws.iteration_labels.data() + static_cast<size_t>(it) * plane;
        result.labels.assign(l, l + plane);
        result.iteration_energies.push_back(energy(problem, result.labels));
      }
      continue;
    }
    // Wavefront: iteration j on row t - j. Iteration j on row r needs iteration j - 1 done on
    // rows r - 1..r + 1 (it reads their messages and overwrites what they read), which holds
    // when the iterations of one step run in increasing j: same results as iteration by
    // iteration, but the level streams through the cache once.
    wavefront(lv, update, iters, ws, threads);
  }
  // With record_energies, result.labels already hold the last iteration's (= the final) labels.
  if (!options.record_energies) decode(ws.levels[0], k, ws, threads, result.labels);
}

}  // namespace detail
}  // namespace onlinesurg::stereo

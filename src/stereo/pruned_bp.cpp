#include "onlinesurg/stereo/pruned_bp.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "huge_pages.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/parallel.hpp"
#include "simd.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#define ONLINESURG_PRUNED_X86 1
#include <immintrin.h>
#endif

namespace onlinesurg::stereo {

bool LabelPruningOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (mode != LabelPruningMode::kAuto && mode != LabelPruningMode::kOff &&
      mode != LabelPruningMode::kOn)
    return fail("mode must be auto, off or on");
  if (auto_min_labels < 32 || auto_min_labels > 1024)
    return fail(
        onlinesurg::detail::concat("auto_min_labels must be in [32, 1024], got ", auto_min_labels));
  if (fine_iterations < 1 || fine_iterations > 1000)
    return fail(
        onlinesurg::detail::concat("fine_iterations must be in [1, 1000], got ", fine_iterations));
  return true;
}

namespace {
/// The (slope, truncation) an edge of weight `factor` gets, clamped as the 8-bit kernels do.
bool edge_within_bounds(int slope, int trunc) {
  if (slope == 0 || trunc == 0) return true;  // the message is 0
  slope = std::min(slope, trunc);
  return trunc <= 63 && trunc <= 8 * slope;
}
}  // namespace

std::string pruning_unsupported_reason(const CostOptions& cost,
                                       const SmoothnessOptions& smoothness) {
#ifndef ONLINESURG_PRUNED_X86
  (void)cost;
  (void)smoothness;
  return "the pruned path needs an x86-64 build";
#else
  if (cost.type != CostType::kCensus) return "the pruned path needs the census cost";
  if (smoothness.model != SmoothnessModel::kTruncatedLinear)
    return "the pruned path needs the truncated linear smoothness";
  if (cost.num_disparities < 2 * kPrunedWindow)
    return onlinesurg::detail::concat("the pruned path needs >= ", 2 * kPrunedWindow,
                                      " labels, got ", cost.num_disparities);
  const int bits = cost.census_window * cost.census_window - 1;
  if (cost.outside_cost > 255 || (cost.truncation > 255 && bits > 255))
    return "the pruned path needs census costs <= 255";
  const int s = smoothness.lambda, t = smoothness.truncation;
  const int se = static_cast<int>(std::lround(s * smoothness.edge_factor));
  const int te = static_cast<int>(std::lround(t * smoothness.edge_factor));
  if (!edge_within_bounds(s, t) || (smoothness.edge_threshold > 0 && !edge_within_bounds(se, te)))
    return "the pruned path needs smoothness truncations <= 63 and <= 8x their slope";
  return {};
#endif
}

namespace detail {

struct PrunedWorkspace {
  cv::Mat gray_left, gray_right, half_left, half_right;
  MrfProblem coarse;  ///< the half-resolution problem (its vectors keep their capacity)
  std::vector<uint64_t> census_left, census_right;
  std::vector<int> base;   ///< first label of each pixel's window
  std::vector<int> guess;  ///< the label the initial messages assume (see prepare_fine_row)
  std::vector<uint8_t, DefaultInitAllocator<uint8_t>> data;  ///< [pixel][16] normalised costs
  /// Messages received from the left, right, upper, lower neighbour, [pixel][16] over the
  /// receiver's window.
  std::array<std::vector<uint8_t, DefaultInitAllocator<uint8_t>>, 4> msg;
  /// Per pixel: slope, truncation of the edge to the right, then of the edge down (clamped).
  std::vector<uint8_t> edges;
  EdgeWeights weights;                ///< image_edge_weights of the full-resolution reference
  std::vector<int16_t> cost5;         ///< [pixel][5] costs at label - 2 .. label + 2 (sub-pixel)
  std::vector<long long> row_energy;  ///< per row, summed in row order (any thread count)
};

PrunedWorkspacePtr make_pruned_workspace() { return std::make_shared<PrunedWorkspace>(); }

std::size_t pruned_workspace_bytes(const PrunedWorkspace& ws) {
  std::size_t n = ws.coarse.unary.cost.capacity() * sizeof(int16_t) +
                  (ws.census_left.capacity() + ws.census_right.capacity()) * sizeof(uint64_t) +
                  (ws.base.capacity() + ws.guess.capacity()) * sizeof(int) + ws.data.capacity() +
                  ws.edges.capacity() + ws.cost5.capacity() * sizeof(int16_t);
  for (const auto& m : ws.msg) n += m.capacity();
  for (const EdgeWeights* e : {&ws.weights, &ws.coarse.edges})
    for (const auto* v : {&e->right_slope, &e->right_trunc, &e->down_slope, &e->down_trunc})
      n += v->capacity() * sizeof(int16_t);
  return n;
}

#ifdef ONLINESURG_PRUNED_X86
namespace {

constexpr int K = kPrunedWindow;
constexpr int kPad = 24;  ///< positions past a window's end the shifted read may reach (>= 16 + 8)

/// Per slope s (0..63): the saturated penalties of the transform's doubling steps (forward: lanes
/// that a shift fills get 255) and the ramps of the linear extrapolation past the window.
struct SlopeTable {
  __m128i fwd[3], bwd[3];
  __m128i ramp_lo;  ///< bytes 0..7: 8s..1s (positions -8..-1)
  __m128i ramp_hi;  ///< bytes 0..7: 1s..8s (positions 16..23), bytes 8..15: 255
};

const std::array<SlopeTable, 64>& slope_tables() {
  static const std::array<SlopeTable, 64> tables = [] {
    std::array<SlopeTable, 64> t{};
    for (int s = 0; s < 64; ++s) {
      alignas(16) uint8_t b[16];
      for (int step = 0; step < 3; ++step) {
        const int k = 1 << step, pen = std::min(255, k * s);
        for (int i = 0; i < 16; ++i) b[i] = static_cast<uint8_t>(i < k ? 255 : pen);
        t[s].fwd[step] = _mm_load_si128(reinterpret_cast<const __m128i*>(b));
        for (int i = 0; i < 16; ++i) b[i] = static_cast<uint8_t>(i >= 16 - k ? 255 : pen);
        t[s].bwd[step] = _mm_load_si128(reinterpret_cast<const __m128i*>(b));
      }
      for (int i = 0; i < 16; ++i)
        b[i] = static_cast<uint8_t>(i < 8 ? std::min(255, (8 - i) * s) : 255);
      t[s].ramp_lo = _mm_load_si128(reinterpret_cast<const __m128i*>(b));
      for (int i = 0; i < 16; ++i)
        b[i] = static_cast<uint8_t>(i < 8 ? std::min(255, (i + 1) * s) : 255);
      t[s].ramp_hi = _mm_load_si128(reinterpret_cast<const __m128i*>(b));
    }
    return t;
  }();
  return tables;
}

inline int hmin(__m128i v) {
  v = _mm_min_epu8(v, _mm_srli_si128(v, 8));
  v = _mm_min_epu8(v, _mm_srli_si128(v, 4));
  v = _mm_min_epu8(v, _mm_srli_si128(v, 2));
  v = _mm_min_epu8(v, _mm_srli_si128(v, 1));
  return _mm_cvtsi128_si32(v) & 0xFF;
}

/// The message of h (the sender's window) over the receiver's window shifted by `delta` labels,
/// with slope s and truncation t (clamped, t <= 63, t <= 8 s); `buf` is 64 bytes whose first and
/// last 16 hold 255.
inline __m128i message(const SlopeTable* tables, __m128i h, int s, int t, int delta, uint8_t* buf) {
  if (s == 0) return _mm_setzero_si128();
  const SlopeTable& tb = tables[s];
  __m128i f = h;
  f = _mm_min_epu8(f, _mm_adds_epu8(_mm_slli_si128(f, 1), tb.fwd[0]));
  f = _mm_min_epu8(f, _mm_adds_epu8(_mm_slli_si128(f, 2), tb.fwd[1]));
  f = _mm_min_epu8(f, _mm_adds_epu8(_mm_slli_si128(f, 4), tb.fwd[2]));
  f = _mm_min_epu8(f, _mm_adds_epu8(_mm_srli_si128(f, 1), tb.bwd[0]));
  f = _mm_min_epu8(f, _mm_adds_epu8(_mm_srli_si128(f, 2), tb.bwd[1]));
  f = _mm_min_epu8(f, _mm_adds_epu8(_mm_srli_si128(f, 4), tb.bwd[2]));
  const __m128i mn = _mm_set1_epi8(static_cast<char>(hmin(f)));
  if (delta != 0) {
    const int f0 = _mm_cvtsi128_si32(f) & 0xFF;
    const int f15 = (_mm_extract_epi16(f, 7) >> 8) & 0xFF;
    _mm_storeu_si128(reinterpret_cast<__m128i*>(buf + 16),
                     _mm_adds_epu8(_mm_set1_epi8(static_cast<char>(f0)), tb.ramp_lo));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(buf + kPad), f);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(buf + kPad + K),
                     _mm_adds_epu8(_mm_set1_epi8(static_cast<char>(f15)), tb.ramp_hi));
    f = _mm_loadu_si128(
        reinterpret_cast<const __m128i*>(buf + kPad + std::clamp(delta, -kPad, kPad)));
  }
  return _mm_min_epu8(_mm_subs_epu8(f, mn), _mm_set1_epi8(static_cast<char>(t)));
}

inline __m128i load16(const uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}
inline void store16(uint8_t* p, __m128i v) { _mm_storeu_si128(reinterpret_cast<__m128i*>(p), v); }

struct Fine {
  int w = 0, h = 0;
  const int* base = nullptr;
  const uint8_t* data = nullptr;
  uint8_t* msg[4] = {};  // from left, right, up, down
  const uint8_t* edges = nullptr;
  const SlopeTable* tables = slope_tables().data();
};

/// One checkerboard half-update of row y (pixels of colour c): the four outgoing messages of each.
void update_row(const Fine& f, int y, int c) {
  alignas(16) uint8_t buf[64];
  std::memset(buf, 255, sizeof buf);
  const int w = f.w;
  for (int x = (y + c) & 1; x < w; x += 2) {
    const size_t p = static_cast<size_t>(y) * w + x;
    const size_t o = p * K;
    const __m128i d = load16(f.data + o);
    const __m128i ml = load16(f.msg[0] + o), mr = load16(f.msg[1] + o);
    const __m128i mu = load16(f.msg[2] + o), md = load16(f.msg[3] + o);
    const __m128i t1 = _mm_adds_epu8(d, _mm_adds_epu8(mu, md));
    const __m128i t2 = _mm_adds_epu8(d, _mm_adds_epu8(ml, mr));
    const uint8_t* e = f.edges + p * 4;
    const int b = f.base[p];
    if (x + 1 < w)
      store16(f.msg[0] + o + K,
              message(f.tables, _mm_adds_epu8(t1, ml), e[0], e[1], f.base[p + 1] - b, buf));
    if (x > 0) {
      const uint8_t* el = e - 4;
      store16(f.msg[1] + o - K,
              message(f.tables, _mm_adds_epu8(t1, mr), el[0], el[1], f.base[p - 1] - b, buf));
    }
    if (y + 1 < f.h)
      store16(f.msg[2] + o + static_cast<size_t>(w) * K,
              message(f.tables, _mm_adds_epu8(t2, mu), e[2], e[3], f.base[p + w] - b, buf));
    if (y > 0) {
      const uint8_t* eu = e - static_cast<size_t>(w) * 4;
      store16(f.msg[3] + o - static_cast<size_t>(w) * K,
              message(f.tables, _mm_adds_epu8(t2, md), eu[2], eu[3], f.base[p - w] - b, buf));
    }
  }
}

/// Labels of row y: argmin of data + the four incoming messages, lowest label on ties.
void decode_row(const Fine& f, int y, int* out) {
  for (int x = 0; x < f.w; ++x) {
    const size_t p = static_cast<size_t>(y) * f.w + x;
    const size_t o = p * K;
    const __m128i b =
        _mm_adds_epu8(load16(f.data + o),
                      _mm_adds_epu8(_mm_adds_epu8(load16(f.msg[0] + o), load16(f.msg[1] + o)),
                                    _mm_adds_epu8(load16(f.msg[2] + o), load16(f.msg[3] + o))));
    const int m = hmin(b);
    const int mask = _mm_movemask_epi8(_mm_cmpeq_epi8(b, _mm_set1_epi8(static_cast<char>(m))));
    out[x] = f.base[p] + std::countr_zero(static_cast<unsigned>(mask));
  }
}

/// Census cost of pixel x (row descriptors cl, cr) at label d, as compute_cost_volume makes it.
inline int census_cost(const uint64_t* cl, const uint64_t* cr, int x, int d, int trunc,
                       int outside) {
  if (d > x) return outside;
  return std::min(std::popcount(cl[x] ^ cr[x - d]), trunc);
}

struct CostParams {
  int trunc = 0, outside = 0, labels = 0;
};

CostParams cost_params(const CostOptions& o) {
  const int max_cost = o.census_window * o.census_window - 1;
  const int t = effective_truncation(o);
  CostParams c;
  c.trunc = t > 0 ? std::min(t, max_cost) : max_cost;
  c.outside = o.outside_cost >= 0 ? o.outside_cost : c.trunc;
  c.labels = o.num_disparities;
  return c;
}

/// The half-resolution problem and its BP labels (the full label range, halved).
void solve_coarse(const CostOptions& cost, const SmoothnessOptions& smoothness,
                  const BeliefPropagationOptions& bp, int threads, BpWorkspace& bp_ws,
                  PrunedWorkspace& ws, std::vector<int>& labels) {
  const int hw = (ws.gray_left.cols + 1) / 2, hh = (ws.gray_left.rows + 1) / 2;
  cv::resize(ws.gray_left, ws.half_left, cv::Size(hw, hh), 0, 0, cv::INTER_AREA);
  cv::resize(ws.gray_right, ws.half_right, cv::Size(hw, hh), 0, 0, cv::INTER_AREA);
  CostOptions co = cost;
  co.num_disparities = std::min((cost.num_disparities + 1) / 2, hw - 1);
  CostVolume& vol = ws.coarse.unary;
  compute_cost_volume(ws.half_left, ws.half_right, co, vol, threads);
  ws.coarse =
      make_problem(std::move(vol), smoothness.model, image_edge_weights(ws.half_left, smoothness));
  BeliefPropagationOptions o = bp;
  o.record_energies = false;
  labels = BeliefPropagation(o).minimize(ws.coarse, bp_ws, threads).labels;
}

/// Clamped 8-bit (slope, truncation) of an edge, as the fast kernels take them.
inline std::pair<int, int> clamp_edge(int s, int t) {
  if (s == 0) t = 0;
  return {std::min(s, t), t};
}

/// Row y of the fine problem: each pixel's window (16 labels around twice its coarse parent's
/// label), normalised costs, clamped edges, and its guess: of 2c - 1, 2c, 2c + 1 the one with the
/// lowest fine cost (2c on ties), the upsampled coarse label with the parity the coarse level
/// cannot see.
ONLINESURG_STEREO_CLONES
void prepare_fine_row(PrunedWorkspace& ws, const std::vector<int>& coarse, const CostParams& cp,
                      int y) {
  const int w = ws.gray_left.cols, cw = (w + 1) / 2;
  const uint64_t* cl = ws.census_left.data() + static_cast<size_t>(y) * w;
  const uint64_t* cr = ws.census_right.data() + static_cast<size_t>(y) * w;
  const EdgeWeights& e = ws.weights;
  for (int x = 0; x < w; ++x) {
    const size_t p = static_cast<size_t>(y) * w + x;
    const int c2 = 2 * coarse[static_cast<size_t>(y / 2) * cw + x / 2];
    const int b = std::clamp(c2 - (K / 2 - 1), 0, cp.labels - K);
    ws.base[p] = b;
    int cost[K], mn = 1 << 30;
    for (int j = 0; j < K; ++j) {
      cost[j] = census_cost(cl, cr, x, b + j, cp.trunc, cp.outside);
      mn = std::min(mn, cost[j]);
    }
    for (int j = 0; j < K; ++j)
      ws.data[p * K + static_cast<size_t>(j)] = static_cast<uint8_t>(std::min(cost[j] - mn, 255));
    int g = std::clamp(c2, b, b + K - 1);
    for (const int cand : {c2 - 1, c2 + 1})
      if (cand >= b && cand < b + K && cost[cand - b] < cost[g - b]) g = cand;
    ws.guess[p] = g;
    const auto [rs, rt] = clamp_edge(e.right_slope[p], e.right_trunc[p]);
    const auto [ds, dt] = clamp_edge(e.down_slope[p], e.down_trunc[p]);
    uint8_t* ed = ws.edges.data() + p * 4;
    ed[0] = static_cast<uint8_t>(rs);
    ed[1] = static_cast<uint8_t>(rt);
    ed[2] = static_cast<uint8_t>(ds);
    ed[3] = static_cast<uint8_t>(dt);
  }
}

/// min(s |a + j|, t) for j = 0..15 minus its minimum (t <= 63, so distances past 64 are t).
inline __m128i initial_message(int a, int s, int t) {
  if (s == 0) return _mm_setzero_si128();
  const __m128i av = _mm_set1_epi16(static_cast<int16_t>(std::clamp(a, -128, 128)));
  const __m128i sv = _mm_set1_epi16(static_cast<int16_t>(s));
  const __m128i tv = _mm_set1_epi16(static_cast<int16_t>(t)), cap = _mm_set1_epi16(64);
  const auto half = [&](__m128i j) {
    const __m128i x = _mm_add_epi16(av, j);
    const __m128i d = _mm_min_epi16(_mm_max_epi16(x, _mm_sub_epi16(_mm_setzero_si128(), x)), cap);
    return _mm_min_epi16(_mm_mullo_epi16(d, sv), tv);
  };
  const __m128i v = _mm_packus_epi16(half(_mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7)),
                                     half(_mm_setr_epi16(8, 9, 10, 11, 12, 13, 14, 15)));
  return _mm_subs_epu8(v, _mm_set1_epi8(static_cast<char>(hmin(v))));
}

/// Row y's incoming messages initialised from the neighbours' guesses: neighbour p sends
/// min(s |l - g_p|, t) (minus its minimum), the penalty of label l against p's guess, as if p were
/// certain of it. Zero messages instead leave textureless regions to the few fine sweeps (2x
/// venus: 4.6 % bad > 2 px vs 1.2 % for the full path; with the guesses 0.9 %).
void init_messages_row(PrunedWorkspace& ws, int y) {
  const int w = ws.gray_left.cols, h = ws.gray_left.rows;
  const EdgeWeights& e = ws.weights;
  for (int x = 0; x < w; ++x) {
    const size_t p = static_cast<size_t>(y) * w + x;
    const int b = ws.base[p];
    const bool has[4] = {x > 0, x + 1 < w, y > 0, y + 1 < h};
    for (int k = 0; k < 4; ++k) {
      uint8_t* m = ws.msg[static_cast<size_t>(k)].data() + p * K;
      if (!has[k]) {
        std::fill(m, m + K, uint8_t{0});
        continue;
      }
      const size_t wz = static_cast<size_t>(w);
      const size_t q = k == 0 ? p - 1 : k == 1 ? p + 1 : k == 2 ? p - wz : p + wz;  // sender
      const size_t edge = k == 0 ? p - 1 : k == 1 ? p : k == 2 ? p - wz : p;
      const auto [s, t] = k < 2 ? clamp_edge(e.right_slope[edge], e.right_trunc[edge])
                                : clamp_edge(e.down_slope[edge], e.down_trunc[edge]);
      store16(m, initial_message(b - ws.guess[q], s, t));
    }
  }
}

void prepare_fine(const std::vector<int>& coarse, const CostParams& cp, int threads,
                  PrunedWorkspace& ws) {
  const int w = ws.gray_left.cols, h = ws.gray_left.rows;
  const size_t n = static_cast<size_t>(w) * h;
  ws.base.resize(n);
  resize_huge(ws.data, n * K);
  for (auto& m : ws.msg) resize_huge(m, n * K);
  ws.edges.resize(n * 4);
  ws.guess.resize(n);
  parallel_for(
      0, static_cast<size_t>(h), threads,
      [&](size_t y) { prepare_fine_row(ws, coarse, cp, static_cast<int>(y)); }, 16);
  parallel_for(
      0, static_cast<size_t>(h), threads,
      [&](size_t y) { init_messages_row(ws, static_cast<int>(y)); }, 16);
}

/// Row y's part of the energy (3.49): its unary costs and the edges to the right and down.
ONLINESURG_STEREO_CLONES
long long energy_row(const PrunedWorkspace& ws, const CostParams& cp,
                     const std::vector<int>& labels, int y) {
  const int w = ws.gray_left.cols, h = ws.gray_left.rows;
  const EdgeWeights& e = ws.weights;
  const uint64_t* cl = ws.census_left.data() + static_cast<size_t>(y) * w;
  const uint64_t* cr = ws.census_right.data() + static_cast<size_t>(y) * w;
  long long sum = 0;
  for (int x = 0; x < w; ++x) {
    const size_t p = static_cast<size_t>(y) * w + x;
    const int d = labels[p];
    sum += census_cost(cl, cr, x, d, cp.trunc, cp.outside);
    if (x + 1 < w)
      sum += pairwise_cost(SmoothnessModel::kTruncatedLinear, e.right_slope[p], e.right_trunc[p], d,
                           labels[p + 1]);
    if (y + 1 < h)
      sum += pairwise_cost(SmoothnessModel::kTruncatedLinear, e.down_slope[p], e.down_trunc[p], d,
                           labels[p + w]);
  }
  return sum;
}

/// Energy (3.49) of the full-resolution problem at `labels`, costs from the descriptors; rows on
/// `threads`, summed in row order.
double fine_energy(PrunedWorkspace& ws, const CostParams& cp, const std::vector<int>& labels,
                   int threads) {
  const int h = ws.gray_left.rows;
  ws.row_energy.resize(static_cast<size_t>(h));
  parallel_for(
      0, static_cast<size_t>(h), threads,
      [&](size_t y) { ws.row_energy[y] = energy_row(ws, cp, labels, static_cast<int>(y)); }, 16);
  long long sum = 0;
  for (const long long e : ws.row_energy) sum += e;
  return static_cast<double>(sum);
}

/// Costs of row y at each pixel's label - 2 .. label + 2 (0 outside [0, L)).
ONLINESURG_STEREO_CLONES
void cost5_row(PrunedWorkspace& ws, const CostParams& cp, const std::vector<int>& labels, int y) {
  const int w = ws.gray_left.cols, L = cp.labels;
  const uint64_t* cl = ws.census_left.data() + static_cast<size_t>(y) * w;
  const uint64_t* cr = ws.census_right.data() + static_cast<size_t>(y) * w;
  for (int x = 0; x < w; ++x) {
    const size_t p = static_cast<size_t>(y) * w + x;
    for (int k = 0; k < 5; ++k) {
      const int d = labels[p] + k - 2;
      ws.cost5[p * 5 + static_cast<size_t>(k)] = static_cast<int16_t>(
          d < 0 || d >= L ? 0 : census_cost(cl, cr, x, d, cp.trunc, cp.outside));
    }
  }
}

/// Window sums of one column for centre label d: the costs at d - 1, d, d + 1 of the column's
/// pixels in rows [y0, y1] whose label is within 1 of d.
struct Sums {
  std::int64_t m = 0, z = 0, p = 0;
};
inline Sums column_sums(const PrunedWorkspace& ws, const std::vector<int>& labels, int w, int x,
                        int y0, int y1, int d) {
  Sums s;
  for (int qy = y0; qy <= y1; ++qy) {
    const size_t q = static_cast<size_t>(qy) * w + x;
    const int e = d - labels[q];
    if (e < -1 || e > 1) continue;
    const int16_t* c = ws.cost5.data() + q * 5 + 2 + e;
    s.m += c[-1];
    s.z += c[0];
    s.p += c[1];
  }
  return s;
}

/// One row of the sub-pixel map. The window sum slides along the row while the centre label stays
/// the same (one column in, one out) and is rebuilt where it changes: integer sums, so the result
/// equals the direct (2r+1)² sum of subpixel_disparity().
void subpixel_row(const PrunedWorkspace& ws, const std::vector<int>& labels, int L,
                  const SubpixelOptions& so, int y, float* o) {
  const int w = ws.gray_left.cols, h = ws.gray_left.rows, r = so.window_radius;
  const int y0 = std::max(0, y - r), y1 = std::min(h - 1, y + r);
  Sums acc;
  int cur = -1;  // label the running sum belongs to (-1: none)
  for (int x = 0; x < w; ++x) {
    const int d = labels[static_cast<size_t>(y) * w + x];
    o[x] = static_cast<float>(d);
    if (so.fit == SubpixelFit::kNone || d == 0 || d == L - 1) {
      cur = -1;
      continue;
    }
    if (d == cur) {
      if (x - r - 1 >= 0) {
        const Sums out = column_sums(ws, labels, w, x - r - 1, y0, y1, d);
        acc.m -= out.m;
        acc.z -= out.z;
        acc.p -= out.p;
      }
      if (x + r < w) {
        const Sums in = column_sums(ws, labels, w, x + r, y0, y1, d);
        acc.m += in.m;
        acc.z += in.z;
        acc.p += in.p;
      }
    } else {
      acc = {};
      for (int qx = std::max(0, x - r); qx <= std::min(w - 1, x + r); ++qx) {
        const Sums c = column_sums(ws, labels, w, qx, y0, y1, d);
        acc.m += c.m;
        acc.z += c.z;
        acc.p += c.p;
      }
      cur = d;
    }
    o[x] +=
        static_cast<float>(subpixel_offset(so.fit, static_cast<double>(acc.m),
                                           static_cast<double>(acc.z), static_cast<double>(acc.p)));
  }
}

/// subpixel_disparity() without the volume: each window pixel q contributes its costs at labels
/// within 1 of the centre's, which lie within 2 of its own (ws.cost5).
cv::Mat fine_subpixel(PrunedWorkspace& ws, const CostParams& cp, const std::vector<int>& labels,
                      const SubpixelOptions& so, int threads) {
  const int w = ws.gray_left.cols, h = ws.gray_left.rows, L = cp.labels;
  ws.cost5.resize(static_cast<size_t>(w) * h * 5);
  parallel_for(
      0, static_cast<size_t>(h), threads,
      [&](size_t y) { cost5_row(ws, cp, labels, static_cast<int>(y)); }, 16);
  cv::Mat out(h, w, CV_32FC1);
  parallel_for(
      0, static_cast<size_t>(h), threads,
      [&](size_t yy) { subpixel_row(ws, labels, L, so, static_cast<int>(yy), out.ptr<float>(yy)); },
      8);
  return out;
}

/// The fine BP iterations (one colour each, rows in parallel: a half-update reads only the other
/// colour's messages) and the labels; with `energies` the labels and energy after each.
void run_fine(PrunedWorkspace& ws, const CostParams& cp, int iterations, int threads,
              std::vector<double>* energies, std::vector<int>& labels) {
  const int w = ws.gray_left.cols, h = ws.gray_left.rows;
  const size_t n = static_cast<size_t>(w) * h;
  Fine f;
  f.w = w;
  f.h = h;
  f.base = ws.base.data();
  f.data = ws.data.data();
  f.edges = ws.edges.data();
  for (int k = 0; k < 4; ++k) f.msg[k] = ws.msg[static_cast<size_t>(k)].data();
  labels.resize(n);
  const auto decode = [&] {
    parallel_for(
        0, static_cast<size_t>(h), threads,
        [&](size_t y) { decode_row(f, static_cast<int>(y), labels.data() + y * w); }, 16);
  };
  for (int it = 0; it < iterations; ++it) {
    parallel_for(
        0, static_cast<size_t>(h), threads,
        [&](size_t y) { update_row(f, static_cast<int>(y), it & 1); }, 8);
    if (energies) {
      decode();
      energies->push_back(fine_energy(ws, cp, labels, threads));
    }
  }
  if (!energies) decode();
}

}  // namespace
#endif

cv::Mat pruned_view(const cv::Mat& left, const cv::Mat& right, const CostOptions& cost,
                    const SmoothnessOptions& smoothness, const BeliefPropagationOptions& bp,
                    const LabelPruningOptions& pruning, const SubpixelOptions& subpixel,
                    int threads, BpWorkspace& bp_ws, PrunedWorkspace& ws, OptimizerResult& result) {
  const std::string why = pruning_unsupported_reason(cost, smoothness);
  check_argument(why.empty(), why);
#ifndef ONLINESURG_PRUNED_X86
  (void)left, (void)right, (void)bp, (void)pruning, (void)subpixel, (void)threads, (void)bp_ws,
      (void)ws, (void)result;
  return {};
#else
  check_argument(!left.empty() && !right.empty() && left.size() == right.size(),
                 "stereo images must be non-empty and of equal size");
  check_argument(cost.num_disparities < left.cols, "num_disparities (", cost.num_disparities,
                 ") must be < image width (", left.cols, ")");
  ws.gray_left = to_gray8(left, "left");
  ws.gray_right = to_gray8(right, "right");
  std::vector<int> coarse;
  solve_coarse(cost, smoothness, bp, threads, bp_ws, ws, coarse);
  census_transform(ws.gray_left, cost.census_window, ws.census_left);
  census_transform(ws.gray_right, cost.census_window, ws.census_right);
  ws.weights = image_edge_weights(ws.gray_left, smoothness);
  const CostParams cp = cost_params(cost);
  prepare_fine(coarse, cp, threads, ws);
  result.iteration_energies.clear();
  run_fine(ws, cp, pruning.fine_iterations, threads,
           bp.record_energies ? &result.iteration_energies : nullptr, result.labels);
  result.energy = result.iteration_energies.empty() ? fine_energy(ws, cp, result.labels, threads)
                                                    : result.iteration_energies.back();
  result.iterations = pruning.fine_iterations;
  result.status = OptimizerStatus::kMaxIterations;
  return fine_subpixel(ws, cp, result.labels, subpixel, threads);
#endif
}

}  // namespace detail
}  // namespace onlinesurg::stereo

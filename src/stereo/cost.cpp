#include "onlinesurg/stereo/cost.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <opencv2/imgproc.hpp>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "huge_pages.hpp"
#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/parallel.hpp"
#include "simd.hpp"

namespace onlinesurg::stereo {

CostType parse_cost_type(const std::string& name) {
  if (name == "census") return CostType::kCensus;
  if (name == "ad") return CostType::kAbsoluteDifference;
  if (name == "sad") return CostType::kSumAbsoluteDifferences;
  throw InvalidArgument("cost must be census, ad or sad, got '" + name + "'");
}

std::string to_string(CostType type) { return enum_name(type, {"census", "ad", "sad"}); }

bool CostOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (num_disparities < 2 || num_disparities > 1024)
    return fail(
        onlinesurg::detail::concat("num_disparities must be in [2, 1024], got ", num_disparities));
  if (census_window < 3 || census_window > 7 || census_window % 2 == 0)
    return fail(
        onlinesurg::detail::concat("census_window must be odd in [3, 7], got ", census_window));
  if (sad_window < 1 || sad_window > 15 || sad_window % 2 == 0)
    return fail(onlinesurg::detail::concat("sad_window must be odd in [1, 15], got ", sad_window));
  if (truncation < -1 || truncation > kMaxUnaryCost)
    return fail(onlinesurg::detail::concat("truncation must be in [-1, ", kMaxUnaryCost, "], got ",
                                           truncation));
  if (outside_cost > kMaxUnaryCost)
    return fail(onlinesurg::detail::concat("outside_cost must be <= ", kMaxUnaryCost, ", got ",
                                           outside_cost));
  return true;
}

cv::Mat to_gray8(const cv::Mat& image, const char* name) {
  check_argument(!image.empty(), name, " image is empty");
  check_argument(image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3), name,
                 " image must be CV_8UC1 or CV_8UC3, got type ", image.type());
  if (image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  return gray;
}

namespace {

/// One row of the census transform in byte planes: plane j collects the comparisons of neighbours
/// 8j..8j+7 (first neighbour in the high bit), then the planes are joined high plane first, which
/// is the bit order of (3.52)-(3.53) as documented (first neighbour in the highest used bit).
ONLINESURG_STEREO_CLONES
void census_transform_row(const uint8_t* const* rows, int r, int w, uint8_t* __restrict planes,
                          uint64_t* __restrict out) {
  const int side = 2 * r + 1, count = side * side - 1, nplanes = count / 8;
  const uint8_t* centre = rows[r] + r;
  int k = 0;
  for (int dy = 0; dy < side; ++dy) {
    for (int dx = 0; dx < side; ++dx) {
      if (dy == r && dx == r) continue;
      const uint8_t* __restrict n = rows[dy] + dx;
      uint8_t* __restrict a = planes + static_cast<size_t>(k / 8) * w;
      if (k % 8 == 0) {
        for (int x = 0; x < w; ++x) a[x] = static_cast<uint8_t>(centre[x] > n[x]);
      } else {
        for (int x = 0; x < w; ++x)
          a[x] = static_cast<uint8_t>((a[x] << 1) | static_cast<uint8_t>(centre[x] > n[x]));
      }
      ++k;
    }
  }
  for (int x = 0; x < w; ++x) {
    uint64_t bits = 0;
    for (int j = 0; j < nplanes; ++j) bits = (bits << 8) | planes[static_cast<size_t>(j) * w + x];
    out[x] = bits;
  }
}

}  // namespace

std::vector<uint64_t> census_transform(const cv::Mat& gray_in, int window) {
  std::vector<uint64_t> out;
  census_transform(gray_in, window, out);
  return out;
}

void census_transform(const cv::Mat& gray_in, int window, std::vector<uint64_t>& out) {
  check_argument(window >= 3 && window <= 7 && window % 2 == 1,
                 "census window must be odd in [3, 7], got ", window);
  const cv::Mat gray = to_gray8(gray_in, "census");
  const int r = window / 2;
  cv::Mat padded;
  cv::copyMakeBorder(gray, padded, r, r, r, r, cv::BORDER_REPLICATE);
  const int w = gray.cols, h = gray.rows;
  out.resize(static_cast<size_t>(w) * h);  // every entry is written below
  std::vector<uint8_t> planes(static_cast<size_t>(6) * w);
  const uint8_t* rows[7];
  for (int y = 0; y < h; ++y) {
    for (int dy = 0; dy < window; ++dy) rows[dy] = padded.ptr<uint8_t>(y + dy);
    census_transform_row(rows, r, w, planes.data(), out.data() + static_cast<size_t>(y) * w);
  }
}

namespace {

ONLINESURG_STEREO_CLONES
void census_row(const uint64_t* __restrict cl, const uint64_t* __restrict cr, int w, int labels,
                int trunc, int outside, int16_t* __restrict out) {
  for (int x = 0; x < w; ++x) {
    int16_t* c = out + static_cast<size_t>(x) * labels;
    const int valid = std::min(labels, x + 1);
    for (int d = 0; d < valid; ++d) {
      const int v = std::popcount(cl[x] ^ cr[x - d]);
      c[d] = static_cast<int16_t>(std::min(v, trunc));
    }
    for (int d = valid; d < labels; ++d) c[d] = static_cast<int16_t>(outside);
  }
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define ONLINESURG_STEREO_VPOPCNT 1
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512vl,avx512vpopcntdq")
/// census_row with AVX-512 VPOPCNTQ, 8 labels per step; `rev` is the right row reversed
/// (rev[k] = cr[w - 1 - k]) so the labels of one pixel read contiguously.
void census_row_vpopcnt(const uint64_t* __restrict cl, const uint64_t* __restrict rev, int w,
                        int labels, int trunc, int outside, int16_t* __restrict out) {
  const __m128i t = _mm_set1_epi16(static_cast<int16_t>(trunc));
  for (int x = 0; x < w; ++x) {
    int16_t* c = out + static_cast<size_t>(x) * labels;
    const int valid = std::min(labels, x + 1);
    const __m512i l = _mm512_set1_epi64(static_cast<long long>(cl[x]));
    const uint64_t* rr = rev + (w - 1 - x);  // rr[d] = cr[x - d]
    int d = 0;
    for (; d + 8 <= valid; d += 8) {
      const __m512i v = _mm512_popcnt_epi64(_mm512_xor_si512(l, _mm512_loadu_si512(rr + d)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(c + d),
                       _mm_min_epi16(_mm512_maskz_cvtepi64_epi16(0xFF, v), t));
    }
    if (d < valid) {
      const auto m = static_cast<__mmask8>((1u << (valid - d)) - 1);
      const __m512i v =
          _mm512_popcnt_epi64(_mm512_xor_si512(l, _mm512_maskz_loadu_epi64(m, rr + d)));
      _mm_mask_storeu_epi16(c + d, m, _mm_min_epi16(_mm512_maskz_cvtepi64_epi16(0xFF, v), t));
    }
    for (d = valid; d < labels; ++d) c[d] = static_cast<int16_t>(outside);
  }
}
#pragma GCC pop_options
#endif

bool have_vpopcnt() {
#ifdef ONLINESURG_STEREO_VPOPCNT
  static const bool yes = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                          __builtin_cpu_supports("avx512vl") &&
                          __builtin_cpu_supports("avx512vpopcntdq");
  return yes;
#else
  return false;
#endif
}

}  // namespace

namespace detail {

bool census_simd_available() { return have_vpopcnt(); }

void census_cost_row(const uint64_t* left, const uint64_t* right, int width, int labels, int trunc,
                     int outside, bool simd, int16_t* out) {
#ifdef ONLINESURG_STEREO_VPOPCNT
  if (simd && have_vpopcnt()) {
    thread_local std::vector<uint64_t> rev;
    rev.resize(static_cast<size_t>(width));
    std::reverse_copy(right, right + width, rev.begin());
    census_row_vpopcnt(left, rev.data(), width, labels, trunc, outside, out);
    return;
  }
#else
  (void)simd;
#endif
  census_row(left, right, width, labels, trunc, outside, out);
}

}  // namespace detail

CostVolume compute_cost_volume(const cv::Mat& left, const cv::Mat& right,
                               const CostOptions& options) {
  CostVolume vol;
  compute_cost_volume(left, right, options, vol, 1);
  return vol;
}

void compute_cost_volume(const cv::Mat& left, const cv::Mat& right, const CostOptions& options,
                         CostVolume& vol, int threads) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("CostOptions: " + why);
  check_argument(!left.empty() && !right.empty(), "stereo images must not be empty");
  check_argument(left.size() == right.size(), "left and right images differ in size: ", left.cols,
                 "x", left.rows, " vs ", right.cols, "x", right.rows);
  check_argument(options.num_disparities < left.cols, "num_disparities (", options.num_disparities,
                 ") must be < image width (", left.cols, ")");
  const cv::Mat gl = to_gray8(left, "left");
  const cv::Mat gr = to_gray8(right, "right");
  const int w = gl.cols, h = gl.rows, labels = options.num_disparities;
  int max_cost = 255;
  if (options.type == CostType::kCensus)
    max_cost = options.census_window * options.census_window - 1;
  if (options.type == CostType::kSumAbsoluteDifferences)
    max_cost = std::min(kMaxUnaryCost, 255 * options.sad_window * options.sad_window);
  const int t = effective_truncation(options);
  const int trunc = t > 0 ? std::min(t, max_cost) : max_cost;
  const int outside = options.outside_cost >= 0 ? options.outside_cost : trunc;
  vol.width = w;
  vol.height = h;
  vol.labels = labels;
  // Every entry is written below: the buffer is reused without clearing (no page faults).
  detail::resize_huge(vol.cost, static_cast<size_t>(w) * h * labels);

  if (options.type == CostType::kCensus) {
    const auto cl = census_transform(gl, options.census_window);
    const auto cr = census_transform(gr, options.census_window);
    const bool simd = detail::census_simd_available();
    // Rows are independent: the same volume for every thread count.
    parallel_for(
        0, static_cast<size_t>(h), threads,
        [&](size_t y) {
          const size_t row = y * static_cast<size_t>(w);
          detail::census_cost_row(cl.data() + row, cr.data() + row, w, labels, trunc, outside, simd,
                                  vol.cost.data() + row * labels);
        },
        16);
    return;
  }
  if (options.type == CostType::kAbsoluteDifference) {
    for (int y = 0; y < h; ++y) {
      const uint8_t* l = gl.ptr<uint8_t>(y);
      const uint8_t* r = gr.ptr<uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        int16_t* c = &vol.at(x, y, 0);
        for (int d = 0; d < labels; ++d) {
          c[d] = static_cast<int16_t>(d <= x ? std::min(std::abs(int(l[x]) - int(r[x - d])), trunc)
                                             : outside);
        }
      }
    }
    return;
  }
  // SAD: per disparity, the AD image box-summed over the window (borders replicated); the window
  // sum is taken over matches inside the image, out-of-image matches get `outside`.
  const int rad = options.sad_window / 2;
  cv::Mat ad(h, w, CV_32F), sum;  // float sums are exact below 2^24
  for (int d = 0; d < labels; ++d) {
    for (int y = 0; y < h; ++y) {
      const uint8_t* l = gl.ptr<uint8_t>(y);
      const uint8_t* r = gr.ptr<uint8_t>(y);
      float* a = ad.ptr<float>(y);
      for (int x = 0; x < w; ++x)
        a[x] = static_cast<float>(std::abs(int(l[x]) - int(r[std::max(x - d, 0)])));
    }
    cv::boxFilter(ad, sum, CV_32F, cv::Size(2 * rad + 1, 2 * rad + 1), cv::Point(-1, -1), false,
                  cv::BORDER_REPLICATE);
    for (int y = 0; y < h; ++y) {
      const float* s = sum.ptr<float>(y);
      for (int x = 0; x < w; ++x)
        vol.at(x, y, d) =
            static_cast<int16_t>(d <= x ? std::min(static_cast<int>(s[x] + 0.5f), trunc) : outside);
    }
  }
}

int effective_truncation(const CostOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("CostOptions: " + why);
  if (options.truncation >= 0) return options.truncation;
  if (options.type == CostType::kCensus)
    return (options.census_window * options.census_window - 1) / 3;
  return 0;
}

std::vector<int> winner_takes_all(const CostVolume& volume) {
  std::vector<int> labels(static_cast<size_t>(volume.pixels()));
  for (int p = 0; p < volume.pixels(); ++p) {
    const int16_t* c = volume.cost.data() + static_cast<size_t>(p) * volume.labels;
    labels[static_cast<size_t>(p)] = static_cast<int>(std::min_element(c, c + volume.labels) - c);
  }
  return labels;
}

}  // namespace onlinesurg::stereo

#pragma once
/// Matching costs (dissertation Sec. 3.3.5): census + Hamming (3.52)-(3.54), absolute difference
/// (AD) and sum of absolute differences (SAD, (3.40)), truncated at Δ_d (3.51), in a cost volume
/// with the disparity innermost (one contiguous, SIMD-friendly run of labels per pixel).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace onlinesurg::stereo {

/// Largest value a cost volume entry may hold; the optimisers' integer messages rely on it.
inline constexpr int kMaxUnaryCost = 16000;

enum class CostType {
  kCensus,                  ///< Hamming distance of census descriptors (3.52)-(3.54)
  kAbsoluteDifference,      ///< |I(x,y) - J(x-d,y)| of single grey values
  kSumAbsoluteDifferences,  ///< AD summed over a square window (3.40)
};

/// Parses "census", "ad", "sad"; throws InvalidArgument otherwise.
[[nodiscard]] CostType parse_cost_type(const std::string& name);
[[nodiscard]] std::string to_string(CostType type);

struct CostOptions {
  CostType type = CostType::kCensus;  ///< dissimilarity Φ
  int num_disparities = 64;           ///< labels d = 0..num_disparities-1 (px), in [2, width)
  int census_window = 7;  ///< odd side of the census window, 3..7 (7 → 48 bits, the pattern word)
  int sad_window = 5;     ///< odd side of the SAD window, 1..15
  /// Δ_d in cost units (3.51), in [-1, kMaxUnaryCost]; 0 = no truncation; -1 (default) = the
  /// measure's own: census a third of its descriptor bits ((window² - 1) / 3, 16 of the 48 at 7×7),
  /// AD and SAD none. Why census is truncated (issue 16, BP accuracy, the default pipeline, bad >
  /// 1 px / bad > 0.5 px over all pixels with GT): a pixel occluded in the other view, or whose
  /// window straddles a depth edge, has large Hamming costs at every label, and untruncated they
  /// outweigh the smoothness that would carry its neighbours' disparity in; at 16 tsukuba goes from
  /// 6.02 / 29.8 % to 5.86 / 29.7 %, venus from 1.30 / 2.60 % to 1.15 / 2.49 %, the simulated
  /// tissue at 8 mm from RMS 0.119 to 0.111 px (12 mm 0.104 → 0.100; with GCPs and with noise σ =
  /// 0.02 too). 12 is too tight (tsukuba 6.19 %), 20 and 24 give back most of the gain.
  int truncation = -1;
  /// Cost of a disparity whose match falls outside the right image; < 0 picks the truncation (or
  /// the largest cost of the measure without truncation).
  int outside_cost = -1;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Costs ψ_p(d) of every pixel and label, row-major pixels, labels innermost:
/// `cost[(y * width + x) * labels + d]`. Entries lie in [0, kMaxUnaryCost].
struct CostVolume {
  int width = 0;
  int height = 0;
  int labels = 0;
  std::vector<int16_t> cost;

  CostVolume() = default;
  CostVolume(int w, int h, int l)
      : width(w), height(h), labels(l), cost(static_cast<size_t>(w) * h * l, 0) {}
  [[nodiscard]] int16_t at(int x, int y, int d) const {
    return cost[(static_cast<size_t>(y) * width + x) * labels + d];
  }
  [[nodiscard]] int16_t& at(int x, int y, int d) {
    return cost[(static_cast<size_t>(y) * width + x) * labels + d];
  }
  [[nodiscard]] const int16_t* pixel(int x, int y) const {
    return cost.data() + (static_cast<size_t>(y) * width + x) * labels;
  }
  [[nodiscard]] int pixels() const { return width * height; }
};

/// Converts CV_8UC1 / CV_8UC3 (BGR) to one grey channel; throws InvalidArgument for other types or
/// an empty image.
[[nodiscard]] cv::Mat to_gray8(const cv::Mat& image, const char* name);

/// Census transform (3.52)-(3.53): bit n of pixel p is 1 iff I_p > I_n, neighbours n of the
/// window in row-major order without the centre; pixels outside the image are clamped to the
/// border. One 64-bit descriptor per pixel (low window²-1 bits used), row-major.
[[nodiscard]] std::vector<uint64_t> census_transform(const cv::Mat& gray, int window);
/// The same into `out`, reusing its buffer (a video loop keeps one).
void census_transform(const cv::Mat& gray, int window, std::vector<uint64_t>& out);

/// Δ_d that compute_cost_volume applies for `options` (CostOptions::truncation with -1 resolved;
/// 0 = none). Throws InvalidArgument for invalid options.
[[nodiscard]] int effective_truncation(const CostOptions& options);

/// Builds the cost volume of a rectified pair with the left image as reference: label d matches
/// left (x, y) with right (x - d, y). Images CV_8UC1 or CV_8UC3 of equal, non-empty size.
/// Throws InvalidArgument for mismatched sizes or invalid options.
[[nodiscard]] CostVolume compute_cost_volume(const cv::Mat& left, const cv::Mat& right,
                                             const CostOptions& options);
/// The same into `out`, reusing its buffer (no allocation when it is large enough: a video loop
/// keeps one volume), rows on up to `threads` threads (<= 1: the caller's thread only); the volume
/// is identical for every thread count.
void compute_cost_volume(const cv::Mat& left, const cv::Mat& right, const CostOptions& options,
                         CostVolume& out, int threads);

/// Winner-takes-all labels (argmin over d, lowest d on ties), row-major.
[[nodiscard]] std::vector<int> winner_takes_all(const CostVolume& volume);

namespace detail {
/// Hamming costs of one row as compute_cost_volume makes them: out[x * labels + d] =
/// min(popcount(left[x] ^ right[x - d]), trunc), `outside` where x - d < 0. With `simd` the
/// AVX-512 VPOPCNTQ path runs if the CPU has it, else (and with simd = false) the portable loop;
/// exposed so the tests compare the two.
void census_cost_row(const uint64_t* left, const uint64_t* right, int width, int labels, int trunc,
                     int outside, bool simd, int16_t* out);
/// True if census_cost_row(..., simd = true, ...) takes the AVX-512 path on this CPU.
[[nodiscard]] bool census_simd_available();
}  // namespace detail

}  // namespace onlinesurg::stereo

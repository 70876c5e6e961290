#pragma once
/// Independent brute-force checker of a pattern: packs every n×n window itself and compares all
/// q(q−1)/2 pairs (3.46) with XOR + popcount. It shares no search code with the generator.

#include <cstddef>
#include <opencv2/core.hpp>

#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::pattern {

struct CheckOptions {
  int word_size = 7;    ///< default 7; n in [1, 16]
  int count_below = 0;  ///< default 0 = off; also count the pairs with distance < count_below
  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct CheckResult {
  std::size_t windows = 0;          ///< (W−n+1)(H−n+1)
  std::size_t pairs = 0;            ///< pairs compared, windows·(windows−1)/2
  bool unique = false;              ///< no two windows are equal
  std::size_t duplicate_pairs = 0;  ///< pairs at distance 0
  std::size_t pairs_below = 0;      ///< pairs with distance < count_below (when asked)
  int min_distance = 0;             ///< exact minimum pairwise Hamming distance (N+1 when 1 window)
  cv::Point closest_a{-1, -1};      ///< top-left corners of one closest pair (first found)
  cv::Point closest_b{-1, -1};
  double seconds = 0.0;
};

/// Exact minimum distance and uniqueness over all windows of `cells` (CV_8UC1, non-zero = set).
/// Throws InvalidArgument for bad options, an empty or multi-channel image, or one smaller than n.
[[nodiscard]] CheckResult check_pattern(const cv::Mat& cells, const CheckOptions& options,
                                        const ProgressCallback& progress = {});

}  // namespace onlinesurg::pattern

#pragma once
/// The independent reference of the pattern tests: the minimum pairwise Hamming distance of all
/// n×n windows by the plainest possible means (window_codeword + hamming_distance, O(windows²)).
#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "onlinesurg/pattern/codeword.hpp"

namespace onlinesurg::pattern::test {

inline int reference_min_distance(const cv::Mat& cells, int n) {
  std::vector<Codeword> words;
  for (int y = 0; y + n <= cells.rows; ++y) {
    for (int x = 0; x + n <= cells.cols; ++x) words.push_back(window_codeword(cells, x, y, n));
  }
  int best = n * n + 1;
  for (std::size_t i = 0; i < words.size(); ++i) {
    for (std::size_t j = i + 1; j < words.size(); ++j)
      best = std::min(best, hamming_distance(words[i], words[j]));
  }
  return best;
}

}  // namespace onlinesurg::pattern::test

#include "onlinesurg/pattern/checker.hpp"

#include <bit>
#include <cstdint>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "popcount.hpp"

namespace onlinesurg::pattern {

bool CheckOptions::is_valid(std::string* why) const {
  if (word_size < 1 || word_size > 16) {
    return invalid(why, detail::concat("word_size must be in [1, 16], got ", word_size));
  }
  if (count_below < 0)
    return invalid(why, detail::concat("count_below must be >= 0, got ", count_below));
  return true;
}

namespace {

struct PairStats {
  int min_distance;
  std::size_t best_i = 0;
  std::size_t best_j = 0;
  std::size_t duplicates = 0;
  std::size_t below = 0;

  /// Windows i and j are d apart.
  void record(int d, std::size_t i, std::size_t j, int count_below) {
    if (d < min_distance) {
      min_distance = d;
      best_i = i;
      best_j = j;
    }
    duplicates += d == 0 ? 1U : 0U;
    below += d < count_below ? 1U : 0U;
  }
};

// Compares word i against all later words; `words` holds `stride` 64-bit blocks per window.
ONLINESURG_POPCNT_CLONES
void compare_row(const std::uint64_t* words, std::size_t count, std::size_t stride, std::size_t i,
                 int count_below, PairStats& s) {
  const std::uint64_t* a = words + i * stride;
  if (stride == 1) {
    const std::uint64_t wa = a[0];
    for (std::size_t j = i + 1; j < count; ++j)
      s.record(std::popcount(wa ^ words[j]), i, j, count_below);
    return;
  }
  for (std::size_t j = i + 1; j < count; ++j) {
    const std::uint64_t* b = words + j * stride;
    int d = 0;
    for (std::size_t k = 0; k < stride; ++k) d += std::popcount(a[k] ^ b[k]);
    s.record(d, i, j, count_below);
  }
}

}  // namespace

CheckResult check_pattern(const cv::Mat& cells, const CheckOptions& options,
                          const ProgressCallback& progress) {
  check_options(options, "CheckOptions");
  check_argument(!cells.empty() && cells.type() == CV_8UC1,
                 "check_pattern: cells must be a non-empty CV_8UC1 image");
  const int n = options.word_size;
  check_argument(cells.cols >= n && cells.rows >= n, "check_pattern: the ", cells.cols, "x",
                 cells.rows, " pattern is smaller than the ", n, "x", n, " word");
  Stopwatch clock;
  const int bits = n * n;
  const auto stride = static_cast<std::size_t>((bits + 63) / 64);
  const int cols = cells.cols - n + 1;
  const int rows = cells.rows - n + 1;
  const std::size_t count = static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
  // Pack every window independently of the Codeword class: bit j*n+i = cell (x+i, y+j).
  std::vector<std::uint64_t> words(count * stride, 0);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      std::uint64_t* w = &words[(static_cast<std::size_t>(y) * static_cast<std::size_t>(cols) +
                                 static_cast<std::size_t>(x)) *
                                stride];
      for (int j = 0; j < n; ++j) {
        const auto* row = cells.ptr<std::uint8_t>(y + j);
        for (int i = 0; i < n; ++i) {
          if (row[x + i] == 0) continue;
          const int b = j * n + i;
          w[b / 64] |= std::uint64_t{1} << (b % 64);
        }
      }
    }
  }
  PairStats s{.min_distance = bits + 1};
  const std::size_t report_every = std::max<std::size_t>(count / 100, 1);
  for (std::size_t i = 0; i + 1 < count; ++i) {
    compare_row(words.data(), count, stride, i, options.count_below, s);
    if (i % report_every == 0) report_progress(progress, i, count, "check");
  }
  report_progress(progress, count, count, "check");
  CheckResult r;
  r.windows = count;
  r.pairs = count * (count - 1) / 2;
  r.duplicate_pairs = s.duplicates;
  r.unique = s.duplicates == 0;
  r.pairs_below = options.count_below > 0 ? s.below : 0;
  r.min_distance = s.min_distance;
  if (count > 1) {
    const auto c = static_cast<std::size_t>(cols);
    r.closest_a = {static_cast<int>(s.best_i % c), static_cast<int>(s.best_i / c)};
    r.closest_b = {static_cast<int>(s.best_j % c), static_cast<int>(s.best_j / c)};
  }
  r.seconds = clock.seconds();
  return r;
}

}  // namespace onlinesurg::pattern

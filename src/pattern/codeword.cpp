#include "onlinesurg/pattern/codeword.hpp"

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::pattern {

Codeword::Codeword(int bits) : bits_(bits) {
  check_argument(bits >= 1 && bits <= kMaxBits, "codeword length must be in [1, ", kMaxBits,
                 "] bits, got ", bits);
}

Codeword Codeword::from_u64(std::uint64_t value, int bits) {
  check_argument(bits >= 1 && bits <= 64, "from_u64: bits must be in [1, 64], got ", bits);
  Codeword word(bits);
  word.blocks_[0] = bits == 64 ? value : (value & ((std::uint64_t{1} << bits) - 1));
  return word;
}

std::uint32_t Codeword::bits(int first, int count) const {
  ONLINESURG_ASSERT(count >= 0 && count <= 32 && first >= 0 && first + count <= bits_);
  if (count == 0) return 0;
  const int block = first >> 6;
  const int offset = first & 63;
  std::uint64_t value = blocks_[static_cast<std::size_t>(block)] >> offset;
  if (offset + count > 64) {
    value |= blocks_[static_cast<std::size_t>(block + 1)] << (64 - offset);
  }
  return static_cast<std::uint32_t>(value & ((std::uint64_t{1} << count) - 1));
}

void check_word_size(int n, const char* what) {
  check_argument(n >= 1 && n <= kMaxWordSize, what, " must be in [1, ", kMaxWordSize, "] (n² ≤ ",
                 Codeword::kMaxBits, " bits), got ", n);
}

Codeword window_codeword(const cv::Mat& cells, int x, int y, int n) {
  check_word_size(n);
  check_argument(cells.type() == CV_8UC1, "window_codeword: cells must be CV_8UC1");
  check_argument(x >= 0 && y >= 0 && x + n <= cells.cols && y + n <= cells.rows,
                 "window_codeword: window (", x, ", ", y, ") of size ", n, " leaves the ",
                 cells.cols, "x", cells.rows, " image");
  Codeword word(n * n);
  for (int j = 0; j < n; ++j) {
    const auto* row = cells.ptr<std::uint8_t>(y + j);
    for (int i = 0; i < n; ++i) {
      if (row[x + i] != 0) word.set(j * n + i, true);
    }
  }
  return word;
}

}  // namespace onlinesurg::pattern

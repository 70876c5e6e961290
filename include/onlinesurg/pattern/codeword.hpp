#pragma once
/// Binary codewords of n×n pattern windows (dissertation Sec. 3.3.4) and the Hamming distance
/// (3.38).
///
/// Bit k of a codeword is the cell (k mod n, k div n) of the window, row-major from its top-left
/// corner. Words of n ≤ 8 (N = n² ≤ 64 bits) live in one 64-bit block (the fast path); the general
/// path holds up to kMaxBits = 256 bits (n ≤ 16) in four blocks.

#include <array>
#include <bit>
#include <cstdint>
#include <opencv2/core.hpp>

namespace onlinesurg::pattern {

/// Largest supported window side n (N = n² ≤ Codeword::kMaxBits).
inline constexpr int kMaxWordSize = 16;

/// A fixed-capacity bit string of `size()` bits; unused high bits are always zero.
class Codeword {
 public:
  static constexpr int kMaxBits = 256;
  static constexpr int kMaxBlocks = kMaxBits / 64;

  Codeword() = default;
  /// All-zero word of `bits` bits; throws InvalidArgument unless 1 ≤ bits ≤ kMaxBits.
  explicit Codeword(int bits);
  /// The low `bits` bits of `value` (bits ≤ 64).
  [[nodiscard]] static Codeword from_u64(std::uint64_t value, int bits);

  [[nodiscard]] int size() const { return bits_; }
  /// Number of 64-bit blocks in use, ⌈size/64⌉.
  [[nodiscard]] int blocks() const { return (bits_ + 63) / 64; }
  [[nodiscard]] std::uint64_t block(int i) const { return blocks_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] bool bit(int k) const {
    return ((blocks_[static_cast<std::size_t>(k >> 6)] >> (k & 63)) & 1U) != 0;
  }
  void set(int k, bool value) {
    const std::uint64_t mask = std::uint64_t{1} << (k & 63);
    auto& b = blocks_[static_cast<std::size_t>(k >> 6)];
    b = value ? (b | mask) : (b & ~mask);
  }
  void flip(int k) { blocks_[static_cast<std::size_t>(k >> 6)] ^= std::uint64_t{1} << (k & 63); }
  /// The bits [first, first + count) as an integer, count ≤ 32.
  [[nodiscard]] std::uint32_t bits(int first, int count) const;
  /// Sets the bits [first, first + count) from the low bits of `value`, count ≤ 32.
  void set_bits(int first, int count, std::uint32_t value) {
    if (count <= 0) return;
    const std::uint64_t mask = (std::uint64_t{1} << count) - 1;
    const std::uint64_t v = value & mask;
    const int offset = first & 63;
    auto& lo = blocks_[static_cast<std::size_t>(first >> 6)];
    lo = (lo & ~(mask << offset)) | (v << offset);
    if (offset + count > 64) {
      auto& hi = blocks_[static_cast<std::size_t>((first >> 6) + 1)];
      const int shift = 64 - offset;
      hi = (hi & ~(mask >> shift)) | (v >> shift);
    }
  }

  /// Hamming distance (3.38) to a word of the same size.
  [[nodiscard]] int distance(const Codeword& other) const {
    int d = 0;
    for (std::size_t i = 0; i < static_cast<std::size_t>(kMaxBlocks); ++i) {
      d += std::popcount(blocks_[i] ^ other.blocks_[i]);
    }
    return d;
  }
  friend bool operator==(const Codeword& a, const Codeword& b) = default;

 private:
  std::array<std::uint64_t, kMaxBlocks> blocks_{};
  int bits_ = 0;
};

/// Hamming distance (3.38) of two codewords.
[[nodiscard]] inline int hamming_distance(const Codeword& a, const Codeword& b) {
  return a.distance(b);
}

/// The n×n window of `cells` (CV_8U, non-zero = set) with top-left corner (x, y) as a codeword.
/// Throws InvalidArgument when the window leaves the image or n is outside [1, kMaxWordSize].
[[nodiscard]] Codeword window_codeword(const cv::Mat& cells, int x, int y, int n);

/// Throws InvalidArgument unless 1 ≤ n ≤ kMaxWordSize (`what` names the field).
void check_word_size(int n, const char* what = "word size n");

}  // namespace onlinesurg::pattern

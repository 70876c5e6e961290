#include "onlinesurg/pattern/codeword.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/codeword_index.hpp"

namespace onlinesurg::pattern {
namespace {
TEST(Codeword, BitsAndDistance) {
  Codeword a(70);
  a.set(0, true);
  a.set(63, true);
  a.set(64, true);
  a.set(69, true);
  EXPECT_EQ(a.blocks(), 2);
  EXPECT_EQ(a.bits(62, 4), 0b0110U);
  EXPECT_EQ(a.bits(66, 4), 0b1000U);
  Codeword b(70);
  EXPECT_EQ(hamming_distance(a, b), 4);
  b.set_bits(60, 8, 0xFF);
  EXPECT_EQ(hamming_distance(a, b), 8);  // bits 0, 60..62, 65..67, 69 differ
  EXPECT_THROW(Codeword(0), InvalidArgument);
  EXPECT_THROW(static_cast<void>(Codeword::from_u64(1, 65)), InvalidArgument);
}

TEST(Codeword, WindowCodewordIsRowMajor) {
  cv::Mat cells = cv::Mat::zeros(4, 5, CV_8UC1);
  cells.at<std::uint8_t>(1, 2) = 255;  // (x 2, y 1)
  cells.at<std::uint8_t>(3, 4) = 255;
  const Codeword w = window_codeword(cells, 2, 1, 3);
  EXPECT_TRUE(w.bit(0));
  EXPECT_TRUE(w.bit(2 * 3 + 2));
  EXPECT_EQ(hamming_distance(w, Codeword(9)), 2);
  EXPECT_THROW(static_cast<void>(window_codeword(cells, 3, 1, 3)), InvalidArgument);
  EXPECT_THROW(static_cast<void>(window_codeword(cells, 0, 0, 17)), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::pattern

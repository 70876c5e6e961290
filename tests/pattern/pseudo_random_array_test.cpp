#include <gtest/gtest.h>

#include <bit>
#include <set>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/checker.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/pattern/pseudo_random_array.hpp"

namespace onlinesurg::pattern {
namespace {

// Period of the LFSR with feedback polynomial f from the state 0…01, by running it.
std::uint64_t lfsr_period(std::uint32_t f) {
  const int k = std::bit_width(f) - 1;
  const std::uint32_t taps = f & ((1U << k) - 1);
  std::uint32_t state = 1;
  for (std::uint64_t steps = 1; steps <= (std::uint64_t{1} << k); ++steps) {
    const auto next = static_cast<std::uint32_t>(std::popcount(state & taps) & 1);
    state = (state >> 1) | (next << (k - 1));
    if (state == 1) return steps;
  }
  return 0;
}

TEST(PseudoRandomArray, PrimitivePolynomialsHaveFullPeriodAndTheKnownCount) {
  // φ(2^k − 1) / k primitive polynomials: 6 of degree 6, 16 of degree 8, 60 of degree 10.
  for (const auto& [k, expected] : {std::pair{6, 6}, std::pair{8, 16}, std::pair{10, 60}}) {
    int count = 0;
    for (std::uint32_t f = 1U << k; f < (2U << k); ++f) {
      const bool primitive = is_primitive_polynomial(f);
      count += primitive ? 1 : 0;
      // Independent reference: the LFSR runs through all 2^k − 1 nonzero states.
      if ((f & 1U) != 0) {
        EXPECT_EQ(primitive, lfsr_period(f) == (std::uint64_t{1} << k) - 1) << f;
      } else {
        EXPECT_FALSE(primitive);
      }
    }
    EXPECT_EQ(count, expected) << "degree " << k;
  }
  // x^16 + x^14 + x^13 + x^11 + 1, the classic 16-bit maximal-length LFSR.
  EXPECT_TRUE(is_primitive_polynomial(0x16801));
  EXPECT_EQ(lfsr_period(0x16801), 65535U);
  EXPECT_FALSE(is_primitive_polynomial(0x10003));  // x^16 + x + 1 is not
  EXPECT_NE(lfsr_period(0x10003), 65535U);
}

TEST(PseudoRandomArray, FoldingOfTheReferenceDesignIs127By129) {
  const auto splits = folding_candidates(119, 119);
  ASSERT_EQ(splits.size(), 2U);
  EXPECT_EQ(splits[0].degree, 14);
  EXPECT_EQ(splits[0].rows, 127U);
  EXPECT_EQ(splits[0].columns, 129U);
  EXPECT_EQ(splits[1].rows, 129U);
  // 2^13 − 1 = 8191 is prime: 80×80 windows (6400) need degree 14 as well.
  EXPECT_EQ(folding_candidates(80, 80).front().degree, 14);
  EXPECT_EQ(folding_candidates(244, 244).front().rows, 255U);
  EXPECT_THROW(static_cast<void>(folding_candidates(0, 3)), InvalidArgument);
}

TEST(PseudoRandomArray, WindowsAreExactlyTheNonzeroCodewords) {
  // Degree 6, torus 7×9 = 63; a 9×11 pattern of 3×3 windows holds every torus position once.
  int full_rank_codes = 0;
  for (std::uint32_t f = 1U << 6; f < (2U << 6); ++f) {
    if (!is_primitive_polynomial(f)) continue;
    const FoldedSequence seq{6, f, 7, 9};
    const auto rows = window_code_rows(seq, 3);
    const cv::Mat cells = folded_sequence_cells(seq, 11, 9);
    std::set<std::uint64_t> windows;
    for (int y = 0; y + 3 <= cells.rows; ++y) {
      for (int x = 0; x + 3 <= cells.cols; ++x)
        windows.insert(window_codeword(cells, x, y, 3).block(0));
    }
    std::set<std::uint64_t> codewords;  // every combination z ≠ 0 of the generator rows
    for (std::uint32_t z = 1; z < 64; ++z) {
      std::uint64_t w = 0;
      for (int j = 0; j < 6; ++j) w ^= ((z >> j) & 1U) != 0 ? rows[static_cast<std::size_t>(j)] : 0;
      codewords.insert(w);
    }
    const bool full_rank = gf2_rank(rows) == 6;
    if (full_rank) {
      ++full_rank_codes;
      EXPECT_EQ(windows, codewords) << f;
      // All positions present: the minimum pairwise distance is the code's minimum weight.
      const CheckResult check = check_pattern(cells, {.word_size = 3});
      EXPECT_TRUE(check.unique);
      EXPECT_EQ(check.min_distance, code_min_weight(rows));
    } else {
      EXPECT_LT(windows.size(), 63U);
    }
  }
  EXPECT_GE(full_rank_codes, 1);
}

TEST(PseudoRandomArray, CodeMinWeightMatchesPlainEnumeration) {
  const std::vector<std::uint64_t> rows = {0b1011000, 0b0101100, 0b0010110, 0b0001011};  // Hamming
  EXPECT_EQ(code_min_weight(rows), 3);
  EXPECT_EQ(gf2_rank(rows), 4);
  EXPECT_EQ(code_min_weight({0b11, 0b11}), 0);  // dependent rows
  EXPECT_EQ(gf2_rank({0b11, 0b11, 0b01}), 2);
  EXPECT_LT(code_min_weight(rows, 4), 4);  // stops below 4
  EXPECT_THROW(static_cast<void>(code_min_weight({})), InvalidArgument);
}

TEST(PseudoRandomArray, GeneratorReachesDistance12On125x125WithSevenBySevenWords) {
  GeneratorOptions o{.width = 125, .height = 125, .word_size = 7, .min_distance = 12, .seed = 1};
  o.method = GeneratorMethod::kPseudoRandomArray;
  o.verify = true;
  const GeneratorResult r = generate_pattern(o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.placed, 14161U);
  EXPECT_EQ(r.sequence.degree, 14);
  const CheckResult check = check_pattern(r.pattern.cells, {.word_size = 7});
  EXPECT_TRUE(check.unique);
  EXPECT_GE(check.min_distance, 12);
  EXPECT_GE(check.min_distance, r.code_min_weight);  // the code's weight is a lower bound
  EXPECT_EQ(r.achieved_min_distance, check.min_distance);
  EXPECT_EQ(r.pattern.info.generator, kPseudoRandomArrayVersion);
}

TEST(PseudoRandomArray, GeneratorIsDeterministicAndReportsNoCode) {
  GeneratorOptions o{.width = 40, .height = 30, .word_size = 5, .min_distance = 5, .seed = 4};
  o.method = GeneratorMethod::kPseudoRandomArray;
  const GeneratorResult a = generate_pattern(o);
  const GeneratorResult b = generate_pattern(o);
  ASSERT_TRUE(a.ok()) << a.message;
  EXPECT_EQ(cv::countNonZero(a.pattern.cells != b.pattern.cells), 0);
  const CheckResult check = check_pattern(a.pattern.cells, {.word_size = 5});
  EXPECT_TRUE(check.unique);
  EXPECT_GE(check.min_distance, 5);
  // 26×26 windows need degree 10 ([25, 10] codes): none has minimum weight 9.
  o = {.width = 30, .height = 30, .word_size = 5, .min_distance = 9};
  o.method = GeneratorMethod::kPseudoRandomArray;
  const GeneratorResult none = generate_pattern(o);
  EXPECT_EQ(none.status, GeneratorStatus::kNoCode);
  EXPECT_FALSE(none.message.empty());
  o.word_size = 9;  // 81-bit words do not fit the method
  o.min_distance = 4;
  EXPECT_THROW(static_cast<void>(generate_pattern(o)), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::pattern

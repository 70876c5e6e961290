#include "onlinesurg/pattern/generator.hpp"

#include <gtest/gtest.h>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/checker.hpp"
#include "reference_distance.hpp"

namespace onlinesurg::pattern {
namespace {

using test::reference_min_distance;

struct Case {
  int width, height, n, d;
  std::uint64_t seed;
  IndexKind index;
};

class GeneratorCases : public ::testing::TestWithParam<Case> {};

INSTANTIATE_TEST_SUITE_P(
    Pattern, GeneratorCases,
    ::testing::Values(Case{20, 20, 3, 1, 1, IndexKind::kMultiIndexHash},  // 324 of 512 words
                      Case{40, 30, 5, 4, 2, IndexKind::kTrie},
                      Case{40, 40, 5, 5, 3, IndexKind::kBruteForce},  // needs backtracking
                      Case{64, 48, 7, 10, 4, IndexKind::kMultiIndexHash},
                      Case{125, 125, 7, 8, 1, IndexKind::kMultiIndexHash},  // the reference design
                      Case{30, 30, 9, 16, 5, IndexKind::kMultiIndexHash},   // 81-bit words
                      Case{24, 24, 4, 3, 6, IndexKind::kTrie}));

TEST_P(GeneratorCases, GeneratedPatternPassesIndependentChecker) {
  const Case c = GetParam();
  GeneratorOptions o{
      .width = c.width, .height = c.height, .word_size = c.n, .min_distance = c.d, .seed = c.seed};
  o.index = c.index;
  o.verify = true;
  const GeneratorResult r = generate_pattern(o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.placed, r.windows);
  EXPECT_EQ(r.windows, static_cast<std::size_t>(c.width - c.n + 1) *
                           static_cast<std::size_t>(c.height - c.n + 1));
  EXPECT_EQ(r.pattern.cells.cols, c.width);
  EXPECT_EQ(r.pattern.cells.rows, c.height);
  const CheckResult check = check_pattern(r.pattern.cells, {.word_size = c.n});
  EXPECT_TRUE(check.unique);
  EXPECT_GE(check.min_distance, c.d);
  EXPECT_EQ(r.achieved_min_distance, check.min_distance);
  EXPECT_EQ(r.pattern.info.achieved_min_distance, check.min_distance);
  if (r.windows <= 3000) {
    EXPECT_EQ(check.min_distance, reference_min_distance(r.pattern.cells, c.n));
  }
  // Binary 0/255 cells.
  for (int y = 0; y < r.pattern.cells.rows; ++y) {
    for (int x = 0; x < r.pattern.cells.cols; ++x) {
      const int v = r.pattern.cells.at<std::uint8_t>(y, x);
      ASSERT_TRUE(v == 0 || v == 255);
    }
  }
}

TEST(PatternGenerator, IsDeterministicForASeed) {
  GeneratorOptions o{.width = 40, .height = 40, .word_size = 5, .min_distance = 4};
  const GeneratorResult a = generate_pattern(o);
  const GeneratorResult b = generate_pattern(o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(cv::countNonZero(a.pattern.cells != b.pattern.cells), 0);
  EXPECT_EQ(a.tries, b.tries);
  o.seed = 2;
  const GeneratorResult c = generate_pattern(o);
  EXPECT_GT(cv::countNonZero(a.pattern.cells != c.pattern.cells), 0);
}

TEST(PatternGenerator, IndexesGiveTheSamePattern) {
  GeneratorOptions o{.width = 30, .height = 30, .word_size = 5, .min_distance = 5, .seed = 9};
  o.index = IndexKind::kTrie;
  const GeneratorResult trie = generate_pattern(o);
  o.index = IndexKind::kBruteForce;
  const GeneratorResult brute = generate_pattern(o);
  ASSERT_TRUE(trie.ok() && brute.ok());
  EXPECT_EQ(cv::countNonZero(trie.pattern.cells != brute.pattern.cells), 0);
  EXPECT_EQ(trie.backtracks, brute.backtracks);
}

TEST(PatternGenerator, ReportsGivingUpAtTheBacktrackLimit) {
  // 8×8 / 3×3 with d = 3: 36 windows but at most 51 words exist; the overlap makes it very hard.
  GeneratorOptions o{.width = 8, .height = 8, .word_size = 3, .min_distance = 3, .seed = 1};
  o.max_backtracks = 200;
  const GeneratorResult r = generate_pattern(o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status, GeneratorStatus::kBacktrackLimit);
  EXPECT_EQ(r.backtracks, 201U);
  EXPECT_LT(r.placed, r.windows);
  EXPECT_FALSE(r.message.empty());
}

TEST(PatternGenerator, RejectsImpossibleAndInvalidRequests) {
  EXPECT_THROW(static_cast<void>(generate_pattern(
                   {.width = 125, .height = 125, .word_size = 3, .min_distance = 1})),
               InvalidArgument);
  EXPECT_THROW(static_cast<void>(generate_pattern({.word_size = 17})), InvalidArgument);
  EXPECT_THROW(static_cast<void>(generate_pattern({.min_distance = 0})), InvalidArgument);
  EXPECT_THROW(static_cast<void>(generate_pattern({.width = 6})), InvalidArgument);
  GeneratorOptions o;
  o.time_limit_s = std::nan("");
  EXPECT_THROW(static_cast<void>(generate_pattern(o)), InvalidArgument);
  o = {};
  o.tries_per_step = 0;
  EXPECT_THROW(static_cast<void>(generate_pattern(o)), InvalidArgument);
}

TEST(PatternGenerator, ReportsProgressUpToTheTotal) {
  std::size_t last = 0;
  std::size_t total = 0;
  const GeneratorResult r =
      generate_pattern({.width = 30, .height = 30, .word_size = 5, .min_distance = 3},
                       [&](std::size_t done, std::size_t all, std::string_view) {
                         EXPECT_LE(done, all);
                         last = done;
                         total = all;
                       });
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(total, r.windows);
  EXPECT_EQ(last, r.windows);
}

}  // namespace
}  // namespace onlinesurg::pattern

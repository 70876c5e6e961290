#include "onlinesurg/pattern/checker.hpp"

#include <gtest/gtest.h>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "reference_distance.hpp"

namespace onlinesurg::pattern {
namespace {

using test::reference_min_distance;

TEST(PatternChecker, FindsPlantedDuplicateAndClosePair) {
  const GeneratorResult g =
      generate_pattern({.width = 40, .height = 40, .word_size = 5, .min_distance = 5, .seed = 3});
  ASSERT_TRUE(g.ok());
  cv::Mat cells = g.pattern.cells.clone();
  const CheckResult clean = check_pattern(cells, {.word_size = 5});
  ASSERT_TRUE(clean.unique);
  ASSERT_GE(clean.min_distance, 5);
  // Plant a duplicate: copy the window at (2, 3) onto (30, 31).
  cv::Mat dup = cells.clone();
  dup(cv::Rect(2, 3, 5, 5)).copyTo(dup(cv::Rect(30, 31, 5, 5)));
  const CheckResult d = check_pattern(dup, {.word_size = 5});
  EXPECT_FALSE(d.unique);
  EXPECT_GE(d.duplicate_pairs, 1U);
  EXPECT_EQ(d.min_distance, 0);
  EXPECT_EQ(d.min_distance, reference_min_distance(dup, 5));
  // Plant a close pair: a copy with two cells flipped.
  cv::Mat close = cells.clone();
  cells(cv::Rect(2, 3, 5, 5)).copyTo(close(cv::Rect(30, 31, 5, 5)));
  close.at<std::uint8_t>(31, 30) ^= 255;
  close.at<std::uint8_t>(33, 32) ^= 255;
  const CheckResult c = check_pattern(close, {.word_size = 5, .count_below = 3});
  EXPECT_TRUE(c.unique);
  EXPECT_LE(c.min_distance, 2);
  EXPECT_EQ(c.min_distance, reference_min_distance(close, 5));
  EXPECT_GE(c.pairs_below, 1U);
}

TEST(PatternChecker, CountsWindowsAndPairs) {
  cv::Mat cells = cv::Mat::zeros(10, 12, CV_8UC1);
  const CheckResult r = check_pattern(cells, {.word_size = 3});
  EXPECT_EQ(r.windows, 80U);
  EXPECT_EQ(r.pairs, 80U * 79U / 2U);
  EXPECT_EQ(r.duplicate_pairs, r.pairs);
  EXPECT_FALSE(r.unique);
  EXPECT_THROW(static_cast<void>(check_pattern(cells, {.word_size = 11})), InvalidArgument);
  EXPECT_THROW(static_cast<void>(check_pattern(cv::Mat(), {.word_size = 3})), InvalidArgument);
  EXPECT_THROW(static_cast<void>(check_pattern(cv::Mat::zeros(10, 10, CV_8UC3), {.word_size = 3})),
               InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::pattern

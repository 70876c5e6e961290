#include "onlinesurg/stereo/cost.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <random>

#include "onlinesurg/core/error.hpp"
#include "test_util.hpp"

namespace onlinesurg::stereo {
namespace {

uint8_t clamped(const cv::Mat& g, int x, int y) {
  return g.at<uint8_t>(std::clamp(y, 0, g.rows - 1), std::clamp(x, 0, g.cols - 1));
}

// Naive census: bit order row-major over the window without the centre, MSB first.
uint64_t naive_census(const cv::Mat& g, int x, int y, int window) {
  const int r = window / 2;
  std::vector<int> bits;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (dx != 0 || dy != 0) bits.push_back(clamped(g, x, y) > clamped(g, x + dx, y + dy) ? 1 : 0);
  uint64_t v = 0;
  for (int b : bits) v = v * 2 + static_cast<uint64_t>(b);
  return v;
}

TEST(Census, MatchesNaiveLoopForAllWindows) {
  const cv::Mat g = test::texture(17, 13, 3, 0.0);
  for (int window : {3, 5, 7}) {
    const auto c = census_transform(g, window);
    for (int y = 0; y < g.rows; ++y)
      for (int x = 0; x < g.cols; ++x)
        ASSERT_EQ(c[static_cast<size_t>(y) * g.cols + x], naive_census(g, x, y, window));
  }
}

TEST(Census, SevenBySevenUsesFortyEightBits) {
  cv::Mat g(9, 9, CV_8U, cv::Scalar(0));
  g.at<uint8_t>(4, 4) = 255;  // centre brighter than all 48 neighbours
  EXPECT_EQ(std::popcount(census_transform(g, 7)[4 * 9 + 4]), 48);
}

TEST(CostVolume, CensusHammingAgainstNaiveWithTruncation) {
  // Label counts that are and are not multiples of the 8-label SIMD step, all windows.
  const cv::Mat l = test::texture(41, 10, 1, 0.0), r = test::texture(41, 10, 2, 0.0);
  for (int window : {3, 5, 7}) {
    for (int labels : {8, 13, 29}) {
      CostOptions o;
      o.num_disparities = labels;
      o.census_window = window;
      o.truncation = window == 3 ? 6 : 20;
      const CostVolume v = compute_cost_volume(l, r, o);
      for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 41; ++x)
          for (int d = 0; d < labels; ++d) {
            const int want = x - d < 0 ? o.truncation
                                       : std::min(o.truncation,
                                                  std::popcount(naive_census(l, x, y, window) ^
                                                                naive_census(r, x - d, y, window)));
            ASSERT_EQ(v.at(x, y, d), want) << x << "," << y << "," << d << " w " << window;
          }
    }
  }
}

// The default truncation (-1) is the measure's own: census a third of its bits, (w² - 1) / 3
// (2, 8, 16 at windows 3, 5, 7), also for the cost of matches outside the right image; 0 keeps the
// plain Hamming distance (up to w² - 1).
TEST(CostVolume, DefaultCensusTruncationIsAThirdOfTheBits) {
  const cv::Mat l = test::texture(33, 8, 6, 0.0), r = test::texture(33, 8, 7, 0.0);
  for (int window : {3, 5, 7}) {
    CostOptions o;
    o.num_disparities = 9;
    o.census_window = window;
    ASSERT_EQ(o.truncation, -1);
    const int third = (window * window - 1) / 3;
    EXPECT_EQ(effective_truncation(o), third);
    const CostVolume v = compute_cost_volume(l, r, o);
    o.truncation = 0;
    EXPECT_EQ(effective_truncation(o), 0);
    const CostVolume plain = compute_cost_volume(l, r, o);
    int above = 0;  // plain costs the default truncates (the texture has them at every window)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 33; ++x)
        for (int d = 0; d < 9; ++d) {
          const int hamming =
              std::popcount(naive_census(l, x, y, window) ^ naive_census(r, x - d, y, window));
          ASSERT_EQ(v.at(x, y, d), x - d < 0 ? third : std::min(third, hamming));
          ASSERT_EQ(plain.at(x, y, d), x - d < 0 ? window * window - 1 : hamming);
          above += x - d >= 0 && hamming > third;
        }
    EXPECT_GT(above, 0) << window;
  }
}

TEST(CostVolume, TruncationRangeAndGreyLevelDefault) {
  CostOptions o;
  o.type = CostType::kAbsoluteDifference;
  EXPECT_EQ(effective_truncation(o), 0);  // AD and SAD: none by default
  o.type = CostType::kSumAbsoluteDifferences;
  EXPECT_EQ(effective_truncation(o), 0);
  o.truncation = 37;
  EXPECT_EQ(effective_truncation(o), 37);
  o.truncation = -2;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("truncation"), std::string::npos);
  EXPECT_THROW((void)effective_truncation(o), InvalidArgument);
}

TEST(CostVolume, CensusSimdRowEqualsScalarRow) {
  if (!detail::census_simd_available()) GTEST_SKIP() << "no AVX-512 VPOPCNTQ on this CPU";
  std::mt19937_64 rng(3);
  for (int labels : {1, 7, 8, 9, 64, 100}) {
    const int w = labels + 37;
    std::vector<uint64_t> l(static_cast<size_t>(w)), r(static_cast<size_t>(w));
    for (auto& v : l) v = rng() & ((uint64_t{1} << 48) - 1);
    for (auto& v : r) v = rng() & ((uint64_t{1} << 48) - 1);
    std::vector<int16_t> a(static_cast<size_t>(w) * labels), b(a.size());
    detail::census_cost_row(l.data(), r.data(), w, labels, 30, 99, false, a.data());
    detail::census_cost_row(l.data(), r.data(), w, labels, 30, 99, true, b.data());
    ASSERT_EQ(a, b) << labels << " labels";
    EXPECT_EQ(a[0 * labels + (labels - 1)],
              labels > 1 ? 99 : std::min(30, std::popcount(l[0] ^ r[0])));
  }
}

TEST(CostVolume, AbsoluteDifferenceAndSadAgainstNaive) {
  const cv::Mat l = test::texture(25, 9, 4, 0.0), r = test::texture(25, 9, 5, 0.0);
  CostOptions o;
  o.num_disparities = 6;
  o.type = CostType::kAbsoluteDifference;
  o.outside_cost = 77;
  const CostVolume ad = compute_cost_volume(l, r, o);
  o.type = CostType::kSumAbsoluteDifferences;
  o.sad_window = 3;
  o.truncation = 400;
  const CostVolume sad = compute_cost_volume(l, r, o);
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 25; ++x)
      for (int d = 0; d < 6; ++d) {
        ASSERT_EQ(ad.at(x, y, d),
                  x - d < 0 ? 77 : std::abs(l.at<uint8_t>(y, x) - r.at<uint8_t>(y, x - d)));
        if (x - d < 0) continue;
        int sum = 0;  // borders replicated, the right index clamped at 0 as in the implementation
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int yy = std::clamp(y + dy, 0, 8), xx = std::clamp(x + dx, 0, 24);
            sum += std::abs(l.at<uint8_t>(yy, xx) - r.at<uint8_t>(yy, std::max(xx - d, 0)));
          }
        ASSERT_EQ(sad.at(x, y, d), std::min(sum, 400)) << x << "," << y << "," << d;
      }
}

TEST(CostVolume, TrueDisparityIsCheapestOnShiftedTexture) {
  const cv::Mat l = test::texture(60, 20, 9);
  const cv::Mat r = test::warp_right(l, [](int, int) { return 5.0; });
  CostOptions o;
  o.num_disparities = 12;
  const auto wta = winner_takes_all(compute_cost_volume(l, r, o));
  int right = 0, total = 0;
  for (int y = 3; y < 17; ++y)
    for (int x = 15; x < 57; ++x, ++total) right += wta[static_cast<size_t>(y) * 60 + x] == 5;
  EXPECT_EQ(right, total);
}

TEST(CostVolume, RejectsBadInput) {
  const cv::Mat l = test::texture(20, 10, 1);
  CostOptions o;
  o.num_disparities = 8;
  EXPECT_THROW((void)compute_cost_volume(l, cv::Mat(), o), InvalidArgument);
  EXPECT_THROW((void)compute_cost_volume(l, test::texture(21, 10, 1), o), InvalidArgument);
  EXPECT_THROW((void)compute_cost_volume(l, cv::Mat(10, 20, CV_32F, cv::Scalar(0)), o),
               InvalidArgument);
  o.num_disparities = 20;  // >= width
  EXPECT_THROW((void)compute_cost_volume(l, l, o), InvalidArgument);
  o.num_disparities = 8;
  o.census_window = 4;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("census_window"), std::string::npos);
  EXPECT_THROW((void)compute_cost_volume(l, l, o), InvalidArgument);
  EXPECT_THROW((void)parse_cost_type("ncc"), InvalidArgument);
  EXPECT_EQ(parse_cost_type("sad"), CostType::kSumAbsoluteDifferences);
}

}  // namespace
}  // namespace onlinesurg::stereo

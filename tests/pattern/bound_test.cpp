#include <gtest/gtest.h>

#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/bound.hpp"

namespace onlinesurg::pattern {
namespace {

TEST(SpherePackingBound, BallOf49BitsRadius3Holds19650Words) {
  // ERRATA: 1 + 49 + 1176 + 18424 = 19,650; |C| ≤ 2^49 / 19,650 ≈ 2.86e10.
  EXPECT_DOUBLE_EQ(hamming_ball_volume(49, 3), 19650.0);
  EXPECT_NEAR(sphere_packing_bound(49, 8) / 2.86e10, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(sphere_packing_bound(49, 7), sphere_packing_bound(49, 8));  // same t = 3
}

TEST(SpherePackingBound, MatchesClosedFormsAndMaryAlphabet) {
  EXPECT_DOUBLE_EQ(sphere_packing_bound(9, 1), 512.0);          // t = 0: all 2^N words
  EXPECT_DOUBLE_EQ(sphere_packing_bound(7, 3), 16.0);           // the perfect Hamming(7,4) code
  EXPECT_DOUBLE_EQ(sphere_packing_bound(23, 7), 4096.0);        // the perfect binary Golay code
  EXPECT_DOUBLE_EQ(hamming_ball_volume(4, 1, 3), 1.0 + 4 * 2);  // (3.43) with m = 3
  EXPECT_DOUBLE_EQ(hamming_ball_volume(5, 9), 32.0);            // radius beyond N: everything
}

TEST(SpherePackingBound, RejectsImpossibleRequests) {
  EXPECT_EQ(window_count(125, 125, 7), 14161U);  // ERRATA: 119², not 118²
  try {
    check_pattern_request(125, 125, 3, 1);
    FAIL() << "3x3 words cannot give 15,129 codewords";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("512"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(check_pattern_request(125, 125, 7, 8));
  EXPECT_THROW(check_pattern_request(125, 125, 7, 50), InvalidArgument);
  EXPECT_THROW(check_pattern_request(125, 125, 7, 0), InvalidArgument);
  EXPECT_THROW(check_pattern_request(125, 125, 17, 8), InvalidArgument);  // n too large
  EXPECT_THROW(check_pattern_request(5, 125, 7, 8), InvalidArgument);     // smaller than a word
  EXPECT_THROW(check_pattern_request(125, 125, 7, 30), InvalidArgument);  // bound < 14,161
}

TEST(SpherePackingBound, TableIsMonotoneAndFlagsFeasibility) {
  const auto rows = bound_table(7, 14161);
  ASSERT_EQ(rows.size(), 49U);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_LE(rows[i].bound, rows[i - 1].bound);
  EXPECT_TRUE(rows[7].feasible);  // d = 8
  EXPECT_FALSE(rows.back().feasible);
  EXPECT_EQ(rows[7].radius, 3);
}

}  // namespace
}  // namespace onlinesurg::pattern

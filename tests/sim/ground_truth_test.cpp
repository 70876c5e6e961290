#include "onlinesurg/sim/ground_truth.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace onlinesurg::sim {
namespace {

// A 3x4 frame written by hand: NaN where nothing is hit, two cells seen by the left camera.
StereoFrame hand_frame() {
  StereoFrame f;
  f.disparity = (cv::Mat_<float>(3, 4) << NAN, 1.5F, 2.0F, 0.5F,  //
                 3.0F, 3.0F, NAN, 2.5F,                           //
                 0.0F, 4.0F, 1.0F, 1.0F);
  f.visible_right = (cv::Mat_<std::uint8_t>(3, 4) << 255, 255, 255, 0,  //
                     255, 255, 255, 255,                                //
                     255, 0, 255, 255);
  f.left.cells = (cv::Mat_<int>(2, 2) << -1, 7, 7, 3);
  return f;
}

TEST(GroundTruth, MaskIsFiniteVisibleAndMatchInsideTheImage) {
  const cv::Mat m = stereo_evaluation_mask(hand_frame());
  // Row 0: NaN; u − d = −0.5 < 0; 2 − 2 = 0 kept; not visible.
  // Row 1: 0 − 3 < 0; 1 − 3 < 0; NaN; 3 − 2.5 kept.
  // Row 2: 0 − 0 kept; not visible; kept; kept.
  const cv::Mat expected = (cv::Mat_<std::uint8_t>(3, 4) << 0, 0, 255, 0,  //
                            0, 0, 0, 255,                                  //
                            255, 0, 255, 255);
  EXPECT_EQ(cv::countNonZero(m != expected), 0);
}

TEST(GroundTruth, SummaryCountsFiniteDisparitiesAndDistinctCells) {
  const GroundTruthSummary s = summarize_ground_truth(hand_frame());
  EXPECT_EQ(s.pixels, 12U);
  EXPECT_EQ(s.disparity_valid, 10U);
  EXPECT_DOUBLE_EQ(s.disparity_valid_fraction(), 10.0 / 12.0);
  EXPECT_DOUBLE_EQ(s.disparity_min_px, 0.0);
  EXPECT_DOUBLE_EQ(s.disparity_max_px, 4.0);
  EXPECT_EQ(s.cells_visible_left, 2U);
}

TEST(GroundTruth, EmptyTruthGivesZeros) {
  StereoFrame f;
  f.disparity = cv::Mat(2, 2, CV_32FC1, cv::Scalar(NAN));
  f.left.cells = cv::Mat(2, 2, CV_32SC1, cv::Scalar(-1));
  const GroundTruthSummary s = summarize_ground_truth(f);
  EXPECT_EQ(s.disparity_valid, 0U);
  EXPECT_DOUBLE_EQ(s.disparity_min_px, 0.0);
  EXPECT_DOUBLE_EQ(s.disparity_max_px, 0.0);
  EXPECT_EQ(s.cells_visible_left, 0U);
}

}  // namespace
}  // namespace onlinesurg::sim

#include "onlinesurg/stereo/refinement.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "test_util.hpp"

namespace onlinesurg::stereo {
namespace {

using test::kNaN;
using test::row;

TEST(LeftRightCheck, MeanWhenConsistentNaNOtherwise) {
  // Left pixel x=3 with d=2 looks at right x=1 (d=2.5: consistent, mean 2.25); x=4 with d=1 looks
  // at right x=3 (d=5: inconsistent); x=0 with d=2 falls outside the right image.
  const cv::Mat left = row({2, 0, 0, 2, 1, 0});
  const cv::Mat right = row({0, 2.5f, 0, 5, 0, 0});
  const cv::Mat out = left_right_check(left, right, 1.0);
  EXPECT_FLOAT_EQ(out.at<float>(0, 3), 2.25f);  // ERRATA (3.63): mean, not |D_r - D_l| / 2
  EXPECT_TRUE(std::isnan(out.at<float>(0, 4)));
  EXPECT_TRUE(std::isnan(out.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(out.at<float>(0, 2), 0.0f);    // 0 is a legal disparity, kept
  EXPECT_TRUE(std::isnan(out.at<float>(0, 1)));  // d=0 meets the right's 2.5
  EXPECT_THROW((void)left_right_check(left, row({1, 2}), 1.0), InvalidArgument);
  EXPECT_THROW((void)left_right_check(left, right, -1.0), InvalidArgument);
}

TEST(Speckles, SmallSegmentsRemovedLargeKept) {
  cv::Mat d(6, 6, CV_32FC1, cv::Scalar(5.0f));
  d.at<float>(2, 2) = 20;  // a 2-pixel speckle
  d.at<float>(2, 3) = 20.5f;
  EXPECT_EQ(remove_speckles(d, 3, 1.0), 2);
  EXPECT_TRUE(std::isnan(d.at<float>(2, 2)) && std::isnan(d.at<float>(2, 3)));
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 5.0f);
  EXPECT_EQ(cv::countNonZero(d == d), 34);
}

TEST(FillGaps, RowRunsTakeTheBackgroundValue) {
  cv::Mat d = row({3, kNaN, kNaN, 7, kNaN, kNaN});
  fill_gaps(d);
  EXPECT_FLOAT_EQ(d.at<float>(0, 1), 3.0f);  // min of both ends
  EXPECT_FLOAT_EQ(d.at<float>(0, 2), 3.0f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 4), 7.0f);  // one end only
  cv::Mat two(2, 3, CV_32FC1, cv::Scalar(kNaN));
  two.at<float>(1, 1) = 4;
  fill_gaps(two);
  EXPECT_EQ(cv::countNonZero(two == 4.0f), 6);  // the empty row copies the filled one
}

TEST(Bilateral, KeepsConstantsAndStepsSmoothsNoise) {
  cv::Mat step(9, 12, CV_32FC1, cv::Scalar(2.0f));
  step.colRange(6, 12).setTo(10.0f);
  const cv::Mat f = bilateral_filter(step, 2, 2.0, 1.0);
  EXPECT_NEAR(f.at<float>(4, 5), 2.0, 1e-6);  // 8 px across the edge: weight e^-32
  EXPECT_NEAR(f.at<float>(4, 6), 10.0, 1e-6);
  cv::Mat noisy = step.clone();
  noisy.at<float>(4, 2) = 2.5f;
  const cv::Mat g = bilateral_filter(noisy, 2, 2.0, 1.0);
  EXPECT_LT(std::abs(g.at<float>(4, 2) - 2.0f), 0.5f);
  EXPECT_GT(g.at<float>(4, 2), 2.0f);
}

}  // namespace
}  // namespace onlinesurg::stereo

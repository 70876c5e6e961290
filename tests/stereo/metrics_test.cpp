#include "onlinesurg/stereo/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"
#include "test_util.hpp"

namespace onlinesurg::stereo {
namespace {

using test::kNaN;
using test::row;

TEST(Metrics, RmsAndBadPixelsOnHandMadeCase) {
  const cv::Mat gt = row({1, 2, 3, kNaN, 5});
  const cv::Mat est = row({1, 4, 3.5f, 9, kNaN});
  const DisparityMetrics m = evaluate_disparity(est, gt, 1.0);
  EXPECT_EQ(m.evaluated, 4);
  EXPECT_DOUBLE_EQ(m.bad_percent, 50.0);  // |2| > 1 and the invalid one
  EXPECT_DOUBLE_EQ(m.invalid_percent, 25.0);
  EXPECT_NEAR(m.rms, std::sqrt((0 + 4 + 0.25) / 3.0), 1e-12);
  cv::Mat mask(1, 5, CV_8UC1, cv::Scalar(255));
  mask.at<uint8_t>(0, 1) = 0;
  EXPECT_EQ(evaluate_disparity(est, gt, 1.0, mask).evaluated, 3);
  EXPECT_THROW((void)evaluate_disparity(est, row({1, 2}), 1.0), InvalidArgument);
  EXPECT_THROW((void)evaluate_disparity(est, gt, -1.0), InvalidArgument);
}

TEST(Metrics, ScaledGroundTruthDividesAndMarksUnknown) {
  cv::Mat raw(1, 3, CV_8UC1);
  raw.at<uint8_t>(0, 0) = 0;
  raw.at<uint8_t>(0, 1) = 80;
  raw.at<uint8_t>(0, 2) = 224;
  const cv::Mat gt = scaled_ground_truth(raw, 16);
  EXPECT_TRUE(std::isnan(gt.at<float>(0, 0)));
  EXPECT_FLOAT_EQ(gt.at<float>(0, 1), 5.0f);
  EXPECT_FLOAT_EQ(gt.at<float>(0, 2), 14.0f);
  EXPECT_THROW((void)scaled_ground_truth(raw, 0), InvalidArgument);
  EXPECT_THROW((void)scaled_ground_truth(cv::Mat(1, 1, CV_32F), 1), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::stereo

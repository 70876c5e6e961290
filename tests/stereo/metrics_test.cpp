#include "onlinesurg/stereo/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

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

TEST(Metrics, BadHalfPixelIndependentOfThreshold) {
  // Errors 0, 0.4, 0.6, 2 and one invalid: bad > 0.5 px = 0.6, 2, invalid = 3 of 5, at any δ_b.
  const cv::Mat gt = row({1, 2, 3, 4, 5});
  const cv::Mat est = row({1, 2.4f, 3.6f, 6, kNaN});
  for (const double threshold : {0.0, 1.0, 3.0}) {
    const DisparityMetrics m = evaluate_disparity(est, gt, threshold);
    EXPECT_DOUBLE_EQ(m.bad_half_px_percent, 60.0) << threshold;
  }
  EXPECT_DOUBLE_EQ(evaluate_disparity(est, gt, 1.0).bad_percent, 40.0);
  EXPECT_DOUBLE_EQ(evaluate_disparity(est, gt, 0.5).bad_percent, 60.0);  // the same at δ_b = 0.5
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

namespace onlinesurg::stereo {
namespace {

/// Pooling per-band metrics of one image must give the metrics of the whole image: each pixel
/// counts once (a pooled 50 % over 3 px and 0 % over 1 px is 37.5 %, not the 25 % average).
TEST(PoolMetrics, BandsOfAnImagePoolToTheWholeImage) {
  cv::RNG rng(12);
  cv::Mat gt(37, 41, CV_32FC1), est(37, 41, CV_32FC1);
  rng.fill(gt, cv::RNG::UNIFORM, 0.0, 30.0);
  rng.fill(est, cv::RNG::UNIFORM, 0.0, 30.0);
  est = 0.8 * gt + 0.2 * est;  // some within the threshold, some not
  for (int k = 0; k < 200; ++k) {
    gt.at<float>(rng.uniform(0, gt.rows), rng.uniform(0, gt.cols)) = kNaN;
    est.at<float>(rng.uniform(0, est.rows), rng.uniform(0, est.cols)) = kNaN;
  }
  const DisparityMetrics whole = evaluate_disparity(est, gt, 1.5);
  std::vector<DisparityMetrics> bands;
  for (const auto& [top, bottom] : {std::pair{0, 3}, std::pair{3, 20}, std::pair{20, 37}})
    bands.push_back(evaluate_disparity(est.rowRange(top, bottom), gt.rowRange(top, bottom), 1.5));
  bands.push_back(DisparityMetrics{.threshold = 1.5});  // an image without ground truth
  const PooledDisparityMetrics p = pool_metrics(bands);
  EXPECT_EQ(p.images, 3);
  EXPECT_EQ(p.evaluated, whole.evaluated);
  EXPECT_NEAR(p.bad_percent, whole.bad_percent, 1e-12);
  EXPECT_NEAR(p.invalid_percent, whole.invalid_percent, 1e-12);
  EXPECT_NEAR(p.rms, whole.rms, 1e-12);
  EXPECT_GT(whole.bad_percent, 5.0);  // the case is not trivial
  EXPECT_GT(whole.invalid_percent, 1.0);
}

TEST(PoolMetrics, HandComputedTwoImages) {
  // Image 1: 4 px, 2 bad of which 1 invalid, squared errors 0 + 4 + 0.25 over 3 valid px.
  const DisparityMetrics a = evaluate_disparity(row({1, 4, 3.5f, kNaN}), row({1, 2, 3, 5}), 1.0);
  // Image 2: 1 px, exact.
  const DisparityMetrics b = evaluate_disparity(row({7}), row({7}), 1.0);
  const PooledDisparityMetrics p = pool_metrics({a, b});
  EXPECT_EQ(p.evaluated, 5);
  EXPECT_DOUBLE_EQ(p.bad_percent, 40.0);      // 2 of 5, not (50 + 0) / 2
  EXPECT_DOUBLE_EQ(p.invalid_percent, 20.0);  // 1 of 5
  EXPECT_NEAR(p.rms, std::sqrt(4.25 / 4.0), 1e-12);
  // bad > 0.5 px: image 1 has 4 → 2 (2), 3.5 → 3 (0.5, not above) and the invalid one: 2 of 5.
  EXPECT_DOUBLE_EQ(a.bad_half_px_percent, 50.0);
  EXPECT_DOUBLE_EQ(p.bad_half_px_percent, 40.0);
  DisparityMetrics unknown = b;  // e.g. read from a result written before the field existed
  unknown.bad_half_px_percent = std::nan("");
  EXPECT_TRUE(std::isnan(pool_metrics({a, unknown}).bad_half_px_percent));
  EXPECT_DOUBLE_EQ(pool_metrics({a, unknown}).bad_percent, 40.0);
}

TEST(PoolMetrics, RefusesMixedThresholdsAndPoolsNothing) {
  const DisparityMetrics a = evaluate_disparity(row({1}), row({1}), 1.0);
  const DisparityMetrics b = evaluate_disparity(row({1}), row({1}), 2.0);
  EXPECT_THROW((void)pool_metrics({a, b}), InvalidArgument);
  DisparityMetrics broken = a;
  broken.bad_percent = 120;
  EXPECT_THROW((void)pool_metrics({broken}), InvalidArgument);
  const PooledDisparityMetrics none = pool_metrics({});
  EXPECT_EQ(none.evaluated, 0);
  EXPECT_TRUE(std::isnan(none.rms));
}

}  // namespace
}  // namespace onlinesurg::stereo

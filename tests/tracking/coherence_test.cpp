#include "onlinesurg/tracking/coherence.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "test_scenes.hpp"

namespace onlinesurg::tracking {
namespace {

TEST(Bhattacharyya, EqualsOpenCvCompareHist) {
  cv::RNG rng(3);
  for (const cv::Size size : {cv::Size(8, 12), cv::Size(16, 16), cv::Size(1, 30)}) {
    for (int trial = 0; trial < 20; ++trial) {
      cv::Mat a(size, CV_32F), b(size, CV_32F);
      rng.fill(a, cv::RNG::UNIFORM, 0.0, 10.0);
      rng.fill(b, cv::RNG::UNIFORM, 0.0, 10.0);
      if (trial % 3 == 0) a.setTo(0, a < 6.0);  // sparse histograms too
      const double ours = bhattacharyya_distance(a, b);
      const double cv_value = cv::compareHist(a, b, cv::HISTCMP_BHATTACHARYYA);
      EXPECT_NEAR(ours, cv_value, 1e-6) << size << " trial " << trial;
    }
  }
  cv::Mat h(4, 4, CV_32F, cv::Scalar(1));
  EXPECT_NEAR(bhattacharyya_distance(h, h), 0.0, 1e-7);
  cv::Mat disjoint_a = cv::Mat::zeros(4, 4, CV_32F), disjoint_b = cv::Mat::zeros(4, 4, CV_32F);
  disjoint_a.at<float>(0, 0) = 5;
  disjoint_b.at<float>(3, 3) = 5;
  EXPECT_NEAR(bhattacharyya_distance(disjoint_a, disjoint_b), 1.0, 1e-12);
  EXPECT_EQ(bhattacharyya_distance(cv::Mat::zeros(4, 4, CV_32F), h), 1.0);
  EXPECT_THROW((void)bhattacharyya_distance(h, cv::Mat(3, 4, CV_32F)), InvalidArgument);
  EXPECT_THROW((void)bhattacharyya_distance(h, cv::Mat(4, 4, CV_64F)), InvalidArgument);
}

TEST(ShaftHistogram, MatchesCalcHistOfTheSampledPixels) {
  const test::Scene scene = test::make_scene(ShaftColor::kBlue, 3, 0.08);
  HistogramOptions options;
  const cv::Mat ours = shaft_histogram(scene.image, scene.truth, options);
  // Reference: cv::calcHist over a mask of the same grid points.
  cv::Mat mask = cv::Mat::zeros(scene.image.size(), CV_8U);
  int points = 0;
  const double len = std::min(options.length_px, scene.truth.hy);
  for (int i = 0; i < options.samples_along; ++i) {
    for (int j = 0; j < options.samples_across; ++j) {
      const Eigen::Vector2d p =
          scene.truth.end() + len * (i + 0.5) / options.samples_along * scene.truth.axis() +
          options.width_fraction * scene.truth.hx *
              (2.0 * (j + 0.5) / options.samples_across - 1.0) * scene.truth.side();
      const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
      if (mask.at<uchar>(y, x) == 0) ++points;
      mask.at<uchar>(y, x) = 255;
    }
  }
  cv::Mat hsv;
  cv::cvtColor(scene.image, hsv, cv::COLOR_BGR2HSV);
  const int channels[] = {0, 1};
  const int bins[] = {options.hue_bins, options.saturation_bins};
  const float h_range[] = {0, 180}, s_range[] = {0, 256};
  const float* ranges[] = {h_range, s_range};
  cv::Mat reference;
  cv::calcHist(&hsv, 1, channels, mask, reference, 2, bins, ranges);
  // Grid points that round to the same pixel are counted once by the mask, so compare shapes.
  EXPECT_NEAR(cv::sum(ours)[0], options.samples_along * options.samples_across, 1e-9);
  EXPECT_NEAR(cv::sum(reference)[0], points, 1e-9);
  EXPECT_LT(bhattacharyya_distance(ours, reference), 0.05);
}

TEST(ShaftHistogram, ShaftAndTissueAreFarApart) {
  const test::Scene scene = test::make_scene(ShaftColor::kDarkGrey, 3, 0.08);
  const cv::Mat shaft = shaft_histogram(scene.image, scene.truth);
  ShaftState beside = scene.truth;
  beside.tx += 4.0 * scene.truth.hx * scene.truth.side().x();
  beside.ty += 4.0 * scene.truth.hx * scene.truth.side().y();
  const cv::Mat tissue = shaft_histogram(scene.image, beside);
  const test::Scene again = test::make_scene(ShaftColor::kDarkGrey, 9, 0.08);  // other noise
  EXPECT_GT(bhattacharyya_distance(shaft, tissue), 0.8);
  EXPECT_LT(bhattacharyya_distance(shaft, shaft_histogram(again.image, again.truth)), 0.3);
}

TEST(ShaftHistogram, ReusedBuffersGiveTheSameHistogram) {
  const test::Scene scene = test::make_scene(ShaftColor::kBlue);
  cv::Mat hist;
  HistogramWorkspace workspace;
  const uchar* data = nullptr;
  for (int k = 0; k < 4; ++k) {
    ShaftState s = scene.truth;
    s.tx += 3.0 * k;         // other pixels each time, fewer inside when shifted
    if (k == 3) s.tx = 1e4;  // entirely outside: an empty histogram
    shaft_histogram(scene.image, s, {}, hist, workspace);
    const cv::Mat fresh = shaft_histogram(scene.image, s);
    EXPECT_EQ(cv::norm(hist, fresh, cv::NORM_INF), 0.0) << k;
    if (k == 0) data = hist.data;
    EXPECT_EQ(hist.data, data);  // written in place
  }
}

}  // namespace
}  // namespace onlinesurg::tracking

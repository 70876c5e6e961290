#include "onlinesurg/tracking/shaft_end.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "test_scenes.hpp"

namespace onlinesurg::tracking {
namespace {

TEST(RansacLine, FindsLineWithFortyPercentOutliers) {
  Random rng(5);
  const Eigen::Vector2d p0(100, 50), dir = Eigen::Vector2d(0.8, 0.6);
  const Eigen::Vector2d normal(-0.6, 0.8);
  std::vector<Eigen::Vector2d> points;
  std::vector<bool> truth;
  for (int i = 0; i < 60; ++i) {
    if (i % 5 < 2) {  // 40 % gross outliers
      points.emplace_back(rng.uniform(0, 300), rng.uniform(0, 300));
      truth.push_back(false);
    } else {
      points.push_back(p0 + rng.uniform(-80, 80) * dir + rng.normal(0.0, 0.3) * normal);
      truth.push_back(true);
    }
  }
  const RansacLineResult r = fit_line_ransac(points);
  ASSERT_TRUE(r.found);
  // The fitted line matches the true one: normal parallel, offset equal.
  const Eigen::Vector2d n(r.line.theta[0], r.line.theta[1]);
  EXPECT_NEAR(std::abs(n.dot(normal)), 1.0, 1e-3);
  EXPECT_LT(r.line.distance(p0), 0.3);
  int agree = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool far_outlier = !truth[i] && std::abs((points[i] - p0).dot(normal)) > 3.0;
    if (truth[i]) agree += r.inlier[i] ? 1 : 0;
    if (far_outlier) {
      EXPECT_FALSE(r.inlier[i]);
    }
  }
  EXPECT_GE(agree, 35);  // all 36 true points but perhaps one beyond 1.5 px of noise
  // (3.29): the error is the summed distance of the inliers.
  double error = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i)
    error += r.inlier[i] ? r.line.distance(points[i]) : 0.0;
  EXPECT_NEAR(r.error, error, 1e-9);
}

TEST(RansacLine, DegenerateInputIsNoLine) {
  EXPECT_FALSE(fit_line_ransac(std::vector<Eigen::Vector2d>{}).found);
  EXPECT_FALSE(fit_line_ransac(std::vector<Eigen::Vector2d>{{1, 1}}).found);
  const double nan = std::nan("");
  const RansacLineResult r =
      fit_line_ransac(std::vector<Eigen::Vector2d>{{nan, 1}, {2, nan}, {nan, nan}});
  EXPECT_FALSE(r.found);
  RansacLineOptions bad;
  bad.confidence = 1.0;
  EXPECT_THROW((void)fit_line_ransac(std::vector<Eigen::Vector2d>{{0, 0}, {1, 1}}, bad),
               InvalidArgument);
}

class ShaftEndColors : public ::testing::TestWithParam<ShaftColor> {};

TEST_P(ShaftEndColors, FindsEndAlongAxisFromOffsets) {
  const test::Scene scene = test::make_scene(GetParam(), 3, 0.08);
  for (const double off : {-15.0, -6.0, 0.0, 6.0, 15.0}) {
    ShaftState s = scene.truth;
    s.tx += off * s.axis().x();
    s.ty += off * s.axis().y();
    const ShaftEndResult r = detect_shaft_end(scene.image, s);
    ASSERT_TRUE(r.found) << to_string(GetParam()) << " offset " << off;
    EXPECT_LT((r.end - scene.truth.end()).norm(), 1.5)
        << to_string(GetParam()) << " offset " << off;
    EXPECT_GE(r.inliers, 4);
  }
}

INSTANTIATE_TEST_SUITE_P(ShaftColors, ShaftEndColors, test::all_shaft_colors(),
                         test::shaft_color_name);

TEST(ShaftEnd, PlainTissueHasNoEnd) {
  const cv::Mat tissue = make_tissue_texture(720, 576, 0, 4);
  ShaftState s;
  s.tx = 360;
  s.ty = 288;
  s.hx = 18;
  s.hy = 200;
  s.theta = -2.2;
  const ShaftEndResult r = detect_shaft_end(tissue, s);
  // Vessels may give a few features, but never a consistent line across the shaft.
  if (r.found) {
    EXPECT_LT(r.inliers, 9);
  }
  EXPECT_FALSE(detect_shaft_end(cv::Mat(), s).found);
  EXPECT_THROW((void)detect_shaft_end(cv::Mat(20, 20, CV_8UC1), s), InvalidArgument);
}

TEST(ShaftEnd, BlurEqualsOpenCvGaussianBlur) {
  for (const auto& [rows, cols] : {std::pair{37, 53}, std::pair{9, 120}, std::pair{1, 5}}) {
    cv::Mat image(rows, cols, CV_32FC3);
    cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
    cv::Mat expected;
    cv::GaussianBlur(image, expected, cv::Size(0, 0), 1.0);
    cv::Mat scratch(image.size(), CV_32FC3);
    std::vector<float> kernel;
    double kernel_sigma = -1.0;
    cv::Mat ours = image.clone();
    gaussian_blur_reflect101(ours, scratch, 1.0, kernel, kernel_sigma);
    EXPECT_EQ(kernel.size(), 9U);
    EXPECT_LT(cv::norm(ours, expected, cv::NORM_INF), 1e-3) << rows << "x" << cols;
  }
  cv::Mat gray(8, 8, CV_32FC1), scratch(8, 8, CV_32FC3);
  std::vector<float> k;
  double ks = -1.0;
  EXPECT_THROW(gaussian_blur_reflect101(gray, scratch, 1.0, k, ks), InvalidArgument);
}

TEST(ShaftEnd, ReusedWorkspaceGivesTheFreshResultAndStopsGrowing) {
  ShaftEndWorkspace workspace;
  const uchar* buffer = nullptr;
  for (int round = 0; round < 2; ++round) {
    for (const double tilt : {0.1, 0.25, 0.45}) {
      const test::Scene scene = test::make_scene(ShaftColor::kDarkGrey, 3, tilt);
      ShaftState s = scene.truth;
      s.tx += 6.0 * scene.truth.axis().x();
      s.ty += 6.0 * scene.truth.axis().y();
      const ShaftEndResult fresh = detect_shaft_end(scene.image, s);
      const ShaftEndResult& reused = detect_shaft_end(scene.image, s, {}, workspace);
      ASSERT_EQ(fresh.found, reused.found);
      EXPECT_EQ(fresh.end, reused.end);
      EXPECT_EQ(fresh.features.size(), reused.features.size());
      EXPECT_EQ(fresh.inliers, reused.inliers);
    }
    // The second round over the same scenes reuses the buffers of the first.
    if (round == 0) buffer = workspace.colour.data;
  }
  EXPECT_EQ(workspace.colour.data, buffer);
}

}  // namespace
}  // namespace onlinesurg::tracking

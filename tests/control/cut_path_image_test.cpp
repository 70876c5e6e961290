#include "onlinesurg/control/cut_path_image.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {
namespace {
TEST(PSpline, ReproducesACubicExactlyWithoutPenalty) {
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 100; ++i) {
    const double x = i * 0.1;
    pts.emplace_back(x, 0.5 * x * x * x - 2 * x + 1);
  }
  const PSpline s = PSpline::fit(pts, {.segments = 8, .lambda = 0.0});
  for (double x : {0.0, 1.3, 5.5, 9.99}) {
    EXPECT_NEAR(s(x), 0.5 * x * x * x - 2 * x + 1, 1e-5) << x;  // up to the 1e-9 ridge
    EXPECT_NEAR(s.derivative(x), 1.5 * x * x - 2, 1e-4) << x;
  }
  // The second-difference penalty leaves straight lines untouched.
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(i, 3 * i + 2);
  const PSpline l = PSpline::fit(line, {.segments = 10, .lambda = 1e6});
  EXPECT_NEAR(l(17.5), 54.5, 1e-6);
}

TEST(PSpline, RejectsBadInput) {
  std::vector<Eigen::Vector2d> few = {{0, 0}, {1, 1}, {2, 2}};
  EXPECT_THROW((void)PSpline::fit(few), InvalidArgument);
  std::vector<Eigen::Vector2d> same = {{1, 0}, {1, 1}, {1, 2}, {1, 3}};
  EXPECT_THROW((void)PSpline::fit(same), InvalidArgument);
  std::vector<Eigen::Vector2d> nan = {
      {0, 0}, {1, std::numeric_limits<double>::quiet_NaN()}, {2, 2}, {3, 3}};
  EXPECT_THROW((void)PSpline::fit(nan), InvalidArgument);
}

TEST(CutPathImage, RecoversDrawnSineWithinHalfPixel) {
  // A 1.5 mm wide structure at 0.025 mm/px is 6 px wide; draw it dark on a light background.
  cv::Mat img(250, 250, CV_8UC1, cv::Scalar(200));
  std::vector<cv::Point> poly;
  auto truth = [](double x) { return 125 + 40 * std::sin(2 * std::numbers::pi * x / 250.0); };
  for (int x = 0; x < 250; ++x) poly.emplace_back(x, static_cast<int>(std::lround(truth(x))));
  cv::polylines(img, poly, false, cv::Scalar(40), 6, cv::LINE_AA);
  const CutPathResult r = extract_cut_path(img);
  ASSERT_EQ(r.status, CutPathStatus::kOk) << r.message;
  double sum = 0;
  int n = 0;
  for (int x = 10; x < 240; ++x) {
    sum += std::pow(r.spline(x) - truth(x), 2);
    ++n;
  }
  EXPECT_LT(std::sqrt(sum / n), 0.5);
  // Blade 3 px below the curve at x = 60 (image y down) → deviation ≈ +3 px along the normal.
  const double slope =
      40 * 2 * std::numbers::pi / 250.0 * std::cos(2 * std::numbers::pi * 60 / 250.0);
  EXPECT_NEAR(deviation_px(r.spline, {60, truth(60) + 3}), 3 / std::sqrt(1 + slope * slope), 0.5);
}

TEST(CutPathImage, UniformImageHasNoStructure) {
  const cv::Mat flat(100, 100, CV_8UC1, cv::Scalar(128));
  EXPECT_EQ(extract_cut_path(flat).status, CutPathStatus::kNoStructure);
  EXPECT_THROW((void)extract_cut_path(cv::Mat()), InvalidArgument);
  EXPECT_THROW((void)extract_cut_path(cv::Mat(10, 10, CV_32FC1)), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::control

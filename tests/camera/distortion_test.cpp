#include "onlinesurg/camera/distortion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "lenses.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::camera {
namespace {

using testing::test_cameras;

std::vector<Eigen::Vector2d> pixel_grid(const PinholeCamera& cam, int step) {
  std::vector<Eigen::Vector2d> pixels;
  for (int v = 0; v < cam.height(); v += step) {
    for (int u = 0; u < cam.width(); u += step) pixels.emplace_back(u, v);
  }
  for (const double u : {-0.5, cam.width() - 0.5}) {  // the outermost corners
    for (const double v : {-0.5, cam.height() - 0.5}) pixels.emplace_back(u, v);
  }
  return pixels;
}

TEST(Undistort, NewtonRoundTripsEveryPixelToBelow1e9Pixels) {
  for (const auto& [name, cam] : test_cameras()) {
    SCOPED_TRACE(name);
    std::string why;
    ASSERT_TRUE(cam.distortion_invertible_over_image(&why)) << why;
    double worst = 0.0;
    for (const Eigen::Vector2d& pixel : pixel_grid(cam, name == "mild_vga" ? 3 : 1)) {
      const UndistortResult r = cam.pixel_to_normalized(pixel);
      ASSERT_TRUE(r.converged()) << "pixel " << pixel.transpose() << " residual " << r.residual;
      worst = std::max(worst, (cam.normalized_to_pixel(r.point) - pixel).norm());
    }
    EXPECT_LE(worst, 1e-9);
  }
}

TEST(Undistort, BatchEqualsScalarSolver) {
  for (const auto& [name, cam] : test_cameras()) {
    SCOPED_TRACE(name);
    std::vector<Eigen::Vector2d> distorted;
    for (const auto& p : pixel_grid(cam, 2)) distorted.push_back(cam.pixel_to_distorted(p));
    std::vector<Eigen::Vector2d> batch(distorted.size());
    const UndistortSummary summary = undistort_points(cam.distortion(), distorted, batch);
    EXPECT_EQ(summary.converged, distorted.size());
    EXPECT_EQ(summary.failed, 0u);
    EXPECT_LE(summary.max_residual, UndistortOptions{}.tolerance);
    for (std::size_t i = 0; i < distorted.size(); ++i) {
      const UndistortResult scalar = undistort(cam.distortion(), distorted[i]);
      ASSERT_LT((scalar.point - batch[i]).norm(), 1e-12) << i;
    }
  }
}

TEST(Undistort, FixedPointOfTheTextStallsWhereNewtonConverges) {
  const PinholeCamera cam = test_cameras().back().camera;  // strong_wide
  const Eigen::Vector2d corner = cam.pixel_to_distorted({-0.5, -0.5});
  const UndistortOptions fixed{.method = UndistortMethod::kFixedPoint, .max_iterations = 50};
  const UndistortResult slow = undistort(cam.distortion(), corner, fixed);
  EXPECT_EQ(slow.status, UndistortStatus::kMaxIterations);
  EXPECT_GT(slow.residual, 1e-9);
  const UndistortResult fast = undistort(cam.distortion(), corner);
  EXPECT_TRUE(fast.converged());
  EXPECT_LE(fast.iterations, 12);
  // With the iterations to spare, the fixed point agrees where it does converge.
  const UndistortResult patient = undistort(
      cam.distortion(), corner, {.method = UndistortMethod::kFixedPoint, .max_iterations = 5000});
  EXPECT_TRUE(patient.converged());
  EXPECT_LT((patient.point - fast.point).norm(), 1e-12);
}

TEST(Undistort, PointsBeyondTheFoldAreReportedNotGuessed) {
  // r(1 − 0.3 r²) never exceeds 0.7027: a distorted radius of 0.8 has no preimage.
  const Distortion d{-0.3, 0, 0, 0, 0};
  const UndistortResult r = undistort(d, {0.8, 0.0});
  EXPECT_FALSE(r.converged());
  EXPECT_GT(r.residual, 1e-3);
  std::vector<Eigen::Vector2d> in{{0.8, 0.0}, {0.1, 0.1}};
  std::vector<Eigen::Vector2d> out(2);
  const UndistortSummary s = undistort_points(d, in, out);
  EXPECT_EQ(s.failed, 1u);
  EXPECT_EQ(s.converged, 1u);
  EXPECT_TRUE(std::isnan(out[0].x()) && std::isnan(out[0].y()));
  EXPECT_TRUE(out[1].allFinite());
}

TEST(Undistort, NonFiniteInputFails) {
  const Distortion d{-0.1, 0.01, 0, 0, 0};
  EXPECT_EQ(undistort(d, {std::nan(""), 0.0}).status, UndistortStatus::kFailed);
  EXPECT_EQ(undistort(d, {INFINITY, 0.0}).status, UndistortStatus::kFailed);
  std::vector<Eigen::Vector2d> in{{NAN, 1.0}};
  std::vector<Eigen::Vector2d> out(1);
  EXPECT_EQ(undistort_points(d, in, out).failed, 1u);
  std::vector<Eigen::Vector2d> wrong_size(2);
  EXPECT_THROW((void)undistort_points(d, in, wrong_size), InvalidArgument);
  EXPECT_THROW((void)undistort(d, {0, 0}, {.max_iterations = 0}), InvalidArgument);
}

TEST(Distort, JacobianMatchesFiniteDifferences) {
  Random rng(1);
  for (const auto& [name, cam] : test_cameras()) {
    for (int i = 0; i < 50; ++i) {
      const Eigen::Vector2d x(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8));
      const Eigen::Matrix2d J = distort_jacobian(cam.distortion(), x);
      const double h = 1e-6;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d e = Eigen::Vector2d::Unit(k) * h;
        const Eigen::Vector2d numeric = (distort(cam.distortion(), Eigen::Vector2d(x + e)) -
                                         distort(cam.distortion(), Eigen::Vector2d(x - e))) /
                                        (2 * h);
        EXPECT_LT((J.col(k) - numeric).norm(), 1e-8) << name;
      }
    }
  }
}

TEST(Distort, MonotonicRadiusMatchesClosedForm) {
  // d/dr [r (1 + k1 r²)] = 1 + 3 k1 r² vanishes at r = 1/sqrt(−3 k1).
  const Distortion barrel{.k1 = -0.3};
  EXPECT_NEAR(barrel.monotonic_radius(), 1.0 / std::sqrt(0.9), 1e-12);
  const Distortion pincushion{.k1 = 0.1};
  EXPECT_EQ(pincushion.monotonic_radius(5.0), 5.0);
}

TEST(Distort, AgreesWithOpenCVProjectPoints) {
  Random rng(2);
  for (const auto& [name, cam] : test_cameras()) {
    SCOPED_TRACE(name);
    std::vector<cv::Point3d> object;
    for (int i = 0; i < 200; ++i) {
      const double z = rng.uniform(3.0, 15.0);
      object.emplace_back(rng.uniform(-0.5, 0.5) * z, rng.uniform(-0.5, 0.5) * z, z);
    }
    cv::Mat K(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) K.at<double>(r, c) = cam.K()(r, c);
    }
    const auto coeffs = cam.distortion().coefficients();
    std::vector<cv::Point2d> projected;
    cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                      std::vector<double>(coeffs.begin(), coeffs.end()), projected);
    for (std::size_t i = 0; i < object.size(); ++i) {
      const auto ours = cam.project({object[i].x, object[i].y, object[i].z});
      ASSERT_TRUE(ours.has_value());
      EXPECT_LT((*ours - Eigen::Vector2d(projected[i].x, projected[i].y)).norm(), 1e-9);
    }
  }
}

TEST(Undistort, AgreesWithOpenCVUndistortPointsAtTightCriteria) {
  for (const auto& [name, cam] : test_cameras()) {
    if (name == "strong_wide")
      continue;  // OpenCV's fixed point would need thousands of steps there
    SCOPED_TRACE(name);
    std::vector<cv::Point2d> pixels;
    for (const auto& p : pixel_grid(cam, 7)) pixels.emplace_back(p.x(), p.y());
    cv::Mat K(3, 3, CV_64F);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) K.at<double>(r, c) = cam.K()(r, c);
    }
    const auto coeffs = cam.distortion().coefficients();
    std::vector<cv::Point2d> opencv;
    cv::undistortPoints(
        pixels, opencv, K, std::vector<double>(coeffs.begin(), coeffs.end()), cv::noArray(),
        cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 2000, 1e-14));
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      const UndistortResult ours = cam.pixel_to_normalized({pixels[i].x, pixels[i].y});
      ASSERT_TRUE(ours.converged());
      EXPECT_LT((ours.point - Eigen::Vector2d(opencv[i].x, opencv[i].y)).norm(), 1e-9) << pixels[i];
    }
  }
}

TEST(Distort, BatchReportsPointsBeyondTheFoldAndNonFiniteAsNaN) {
  const Distortion barrel{.k1 = -0.3};  // turns back at r = 1/sqrt(0.9) ≈ 1.054
  const std::vector<Eigen::Vector2d> xn = {
      {0.1, 0.2}, {2.0, 0.0}, {1e308, 1e308}, {NAN, 0.0}, {-0.5, 0.7}};
  std::vector<Eigen::Vector2d> xd(xn.size());
  const DistortSummary s = distort_points(barrel, xn, xd);
  EXPECT_EQ(s.points, 5u);
  EXPECT_EQ(s.failed, 3u);
  EXPECT_EQ(s.first_failure, 2u);
  EXPECT_EQ(xd[0], distort(barrel, xn[0]));
  EXPECT_EQ(xd[4], distort(barrel, xn[4]));
  for (const int i : {1, 2, 3}) EXPECT_TRUE(std::isnan(xd[i].x()) && std::isnan(xd[i].y())) << i;
  // Without distortion every finite point up to kMaxDistortRadius is its own image.
  std::vector<Eigen::Vector2d> far = {{50.0, -40.0}, {2e6, 0.0}};
  std::vector<Eigen::Vector2d> out(2);
  EXPECT_EQ(distort_points(Distortion{}, far, out).failed, 1u);
  EXPECT_EQ(out[0], far[0]);
}

}  // namespace
}  // namespace onlinesurg::camera

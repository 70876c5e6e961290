#include "onlinesurg/camera/pinhole_camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lenses.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::camera {
namespace {

TEST(PinholeCamera, ProjectsLikeThePinholeFormula) {
  const PinholeCamera cam(250, 250, {216, 210, 124.5, 120.0});
  const auto px = cam.project({1.0, -2.0, 8.0});
  ASSERT_TRUE(px.has_value());
  EXPECT_DOUBLE_EQ(px->x(), 216 * 1.0 / 8.0 + 124.5);  // (2.6)
  EXPECT_DOUBLE_EQ(px->y(), 210 * -2.0 / 8.0 + 120.0);
  EXPECT_FALSE(cam.project({0, 0, -1}).has_value());
  EXPECT_FALSE(cam.project({0, 0, 0}).has_value());
  EXPECT_FALSE(cam.project({NAN, 0, 1}).has_value());
}

TEST(PinholeCamera, RayPointsBackAtTheProjectedPoint) {
  Random rng(3);
  for (const auto& [name, cam] : testing::test_cameras()) {
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector2d pixel(rng.uniform(0, cam.width() - 1),
                                  rng.uniform(0, cam.height() - 1));
      const auto ray = cam.ray(pixel);
      ASSERT_TRUE(ray.has_value()) << name;
      EXPECT_NEAR(ray->norm(), 1.0, 1e-15);
      EXPECT_LT((*cam.project(*ray * 7.0) - pixel).norm(), 1e-9) << name;
    }
  }
}

TEST(PinholeCamera, BatchRaysAreTheRaysOfEachPixelAndNanForANanPixel) {
  Random rng(5);
  for (const auto& [name, cam] : testing::test_cameras()) {
    std::vector<Eigen::Vector2d> pixels;
    for (int i = 0; i < 200; ++i)
      pixels.emplace_back(rng.uniform(0, cam.width() - 1), rng.uniform(0, cam.height() - 1));
    pixels.emplace_back(NAN, 3.0);
    const std::vector<Eigen::Vector3d> rays = cam.rays(pixels);
    ASSERT_EQ(rays.size(), pixels.size());
    for (std::size_t i = 0; i + 1 < pixels.size(); ++i) {
      const auto one = cam.ray(pixels[i]);
      ASSERT_TRUE(one.has_value()) << name;
      EXPECT_LT((rays[i] - *one).norm(), 1e-12) << name << " pixel " << pixels[i].transpose();
    }
    EXPECT_TRUE(rays.back().array().isNaN().all()) << name;
  }
}

TEST(PinholeCamera, SensorRatiosServeAnyResolution) {
  // (A.1): the same lens on a sensor twice as large maps a ray to the same place on the sensor.
  const PinholeCamera cam(250, 250, {216, 216, 124.5, 124.5},
                          {-0.45, 0.18, 0.0006, -0.0004, -0.02});
  const PinholeCamera big = cam.resized(500, 500);
  EXPECT_DOUBLE_EQ(big.intrinsics().fx, 432.0);
  EXPECT_DOUBLE_EQ(big.intrinsics().cx, 249.5);
  const Eigen::Vector2d xn(0.3, -0.2);
  const Eigen::Vector2d small_px = cam.normalized_to_pixel(xn);
  const Eigen::Vector2d big_px = big.normalized_to_pixel(xn);
  EXPECT_LT(((small_px.array() + 0.5) * 2.0 - 0.5 - big_px.array()).matrix().norm(), 1e-12);
  const SensorRatios r = cam.sensor_ratios();
  EXPECT_DOUBLE_EQ(r.cx, 0.5);
  EXPECT_DOUBLE_EQ(r.fx, 216.0 / 250.0);
}

TEST(PinholeCamera, RejectsInvalidParameters) {
  EXPECT_THROW(PinholeCamera(0, 10, {1, 1, 0, 0}), InvalidArgument);
  EXPECT_THROW(PinholeCamera(10, 10, {-1, 1, 0, 0}), InvalidArgument);
  EXPECT_THROW(PinholeCamera(10, 10, {1, NAN, 0, 0}), InvalidArgument);
  EXPECT_THROW(PinholeCamera(10, 10, {1, 1, INFINITY, 0}), InvalidArgument);
  EXPECT_THROW(PinholeCamera(10, 10, {1, 1, 0, 0}, {NAN, 0, 0, 0, 0}), InvalidArgument);
}

TEST(PinholeCamera, DetectsLensesThatFoldInsideTheImage) {
  // r (1 − 0.5 r²) turns back at r = 0.816 (distorted 0.544); a 150 px focal length puts the
  // corners of a 250 px image at 1.18 normalised: not invertible.
  const PinholeCamera folded(250, 250, {150, 150, 124.5, 124.5}, {-0.5, 0, 0, 0, 0});
  std::string why;
  EXPECT_FALSE(folded.distortion_invertible_over_image(&why));
  EXPECT_NE(why.find("not invertible"), std::string::npos);
  for (const auto& [name, cam] : testing::test_cameras()) {
    EXPECT_TRUE(cam.distortion_invertible_over_image(&why)) << name << ": " << why;
  }
}

}  // namespace
}  // namespace onlinesurg::camera

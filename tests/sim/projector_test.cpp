#include "onlinesurg/sim/projector.hpp"

#include <gtest/gtest.h>

#include <cstdint>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/sim/rig.hpp"

namespace onlinesurg::sim {
namespace {
TEST(Projector, PlacementPoseAndPatternChecks) {
  ProjectorPlacement p;
  p.rotation_deg = 90.0;
  const Eigen::Isometry3d T = p.T_projector_world();
  EXPECT_NEAR((T * p.position_mm).norm(), 0.0, 1e-15);
  // Rotated by 90° about its axis: the world x axis becomes the projector's −y axis.
  EXPECT_NEAR((T.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, -1, 0)).norm(), 0.0,
              1e-12);
  const camera::PinholeCamera lens(10, 10, {8, 8, 4.5, 4.5});
  EXPECT_THROW(Projector(lens, cv::Mat(), {}), InvalidArgument);
  EXPECT_THROW(Projector(lens, cv::Mat(10, 12, CV_8UC1), {}), InvalidArgument);
  EXPECT_THROW(Projector(lens, cv::Mat(10, 10, CV_32FC1), {}), InvalidArgument);
  ProjectorPlacement dark;
  dark.intensity = -1.0;
  EXPECT_THROW(Projector(lens, random_binary_pattern(10, 10, 1), dark), InvalidArgument);
  const cv::Mat pattern = random_binary_pattern(100, 100, 4);
  EXPECT_NEAR(cv::countNonZero(pattern) / 1e4, 0.5, 0.03);
  EXPECT_EQ(cv::norm(pattern, random_binary_pattern(100, 100, 4), cv::NORM_INF), 0.0);
  // Point light: I·cos/r².
  const Projector projector(lens, random_binary_pattern(10, 10, 1), {});
  const Eigen::Vector3d X(0.6, 0.6, 10.0);
  EXPECT_NEAR(projector.point_light(X, {0, 0, -1}), 80.0 / 100.0, 1e-12);
  EXPECT_EQ(projector.point_light(X, {0, 0, 1}), 0.0);
  EXPECT_FALSE(projector.sample(Eigen::Vector3d(0.6, 0.6, -1.0)).has_value());  // behind
  EXPECT_FALSE(
      projector.sample(Eigen::Vector3d(50.0, 0.6, 1.0)).has_value());  // outside the pattern
  const auto centre = projector.sample(X);
  ASSERT_TRUE(centre.has_value());
  EXPECT_EQ(centre->col, 5);  // 4.5 rounds up into cell 5 (cells centred on integers)
  EXPECT_EQ(centre->attenuation,
            pattern.empty() ? 0.0 : projector.pattern().at<std::uint8_t>(5, 5) / 255.0);
}

}  // namespace
}  // namespace onlinesurg::sim

#include "onlinesurg/camera/stereo_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::camera {
namespace {

StereoRig default_rig() {
  return read_stereo_rig(ONLINESURG_DATA_DIR "/calibration/naneye_stereo.yaml");
}

TEST(StereoRig, BaselinesThatAreNoStereoCameraAreInvalid) {
  StereoRig rig = default_rig();
  std::string why;
  ASSERT_TRUE(rig.is_valid(&why)) << why;
  // Hostile-input finding: T_z = 1e300 overflowed |T| in rectification.
  for (const Eigen::Vector3d& t :
       {Eigen::Vector3d(-1.2, 0, 1e300), Eigen::Vector3d(2e6, 0, 0), Eigen::Vector3d(0, 0, 0)}) {
    rig.T_right_left.translation() = t;
    EXPECT_FALSE(rig.is_valid(&why)) << t.transpose();
    EXPECT_NE(why.find("baseline must be finite, non-zero and at most 1000000 mm"),
              std::string::npos)
        << why;
  }
}

TEST(Triangulate, RecoversExactSyntheticPointsThroughTheDistortedRig) {
  const StereoRig rig = default_rig();
  Random rng(5);
  int tested = 0;
  for (int i = 0; i < 500; ++i) {
    const double z = rng.uniform(3.0, 15.0);  // the NanEye working range, mm
    const Eigen::Vector3d point(rng.uniform(-0.5, 0.5) * z, rng.uniform(-0.5, 0.5) * z, z);
    const auto left = rig.left.project(point);
    const auto right = rig.right.project(rig.T_right_left * point);
    if (!left || !right || !rig.left.contains(*left) || !rig.right.contains(*right)) continue;
    const auto t = triangulate(rig, *left, *right);
    ASSERT_TRUE(t.has_value());
    EXPECT_LT((t->point - point).norm(), 1e-8 * z);
    EXPECT_LT(t->max_ray_distance, 1e-8);
    ++tested;
  }
  EXPECT_GT(tested, 200);
}

TEST(Triangulate, NoisyCorrespondenceGivesTheClosestPointBetweenRays) {
  // Two skew rays with a known common perpendicular: x axis at z = 0 and a line along y at z = 2.
  const Ray rays[2] = {Ray{{0, 0, 0}, {1, 0, 0}}, Ray{{3, -4, 2}, {0, 1, 0}}};
  const auto t = intersect_rays(rays);
  ASSERT_TRUE(t.has_value());
  EXPECT_LT((t->point - Eigen::Vector3d(3, 0, 1)).norm(), 1e-12);
  EXPECT_NEAR(t->max_ray_distance, 1.0, 1e-12);
}

TEST(IntersectRays, ThreeRaysMinimiseTheSquaredDistances) {
  Random rng(8);
  std::vector<Ray> rays;
  for (int i = 0; i < 3; ++i) {
    rays.push_back({Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()),
                    Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal())});
  }
  const auto t = intersect_rays(rays);
  ASSERT_TRUE(t.has_value());
  const auto cost = [&](const Eigen::Vector3d& x) {
    double sum = 0;
    for (const auto& r : rays) {
      const Eigen::Vector3d d = r.direction.normalized();
      const Eigen::Vector3d v = x - r.origin;
      sum += (v - v.dot(d) * d).squaredNorm();
    }
    return sum;
  };
  for (int i = 0; i < 200; ++i) {  // no nearby point is better
    const Eigen::Vector3d probe =
        t->point + 1e-3 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    EXPECT_GE(cost(probe), cost(t->point));
  }
}

TEST(IntersectRays, ParallelOrTooFewRaysGiveNothing) {
  const Ray parallel[2] = {Ray{{0, 0, 0}, {0, 0, 1}}, Ray{{1, 0, 0}, {0, 0, 2}}};
  EXPECT_FALSE(intersect_rays(parallel).has_value());
  const Ray one[1] = {Ray{}};
  EXPECT_FALSE(intersect_rays(std::span<const Ray>(one, 1)).has_value());
  const Ray degenerate[2] = {Ray{{0, 0, 0}, {0, 0, 0}}, Ray{{1, 0, 0}, {0, 0, 1}}};
  EXPECT_FALSE(intersect_rays(degenerate).has_value());
}

TEST(StereoDesign, ReproducesTable31WithFocalLength125) {
  // Dissertation Table 3.1 (distance and baseline in mm, disparity in px); ERRATA: f = 125 px.
  const double baselines[] = {1.2, 1.5, 2.0, 3.0};
  const double distances[] = {2, 4, 6, 8, 10, 15};
  const long printed[4][6] = {{75, 38, 25, 19, 15, 10},
                              {94, 47, 31, 23, 19, 13},
                              {125, 63, 42, 31, 25, 17},
                              {188, 94, 63, 47, 38, 25}};
  const DisparityTable table = disparity_table(125.0, baselines, distances);
  for (int b = 0; b < 4; ++b) {
    for (int z = 0; z < 6; ++z)
      EXPECT_EQ(table.rounded[b][z], printed[b][z])
          << "b=" << baselines[b] << " z=" << distances[z];
  }
  // With the calibrated 216 px the table does not match (the reason for the erratum).
  EXPECT_NE(disparity_table(216.0, baselines, distances).rounded[0][0], 75);
}

TEST(StereoDesign, DepthErrorIsTheDifferenceOfTwoDepths) {
  // (3.32): ε_z = fb/d − fb/(d + ε_d), and ≈ z²ε/(fb) for small ε.
  const double f = 216, b = 1.2, z = 10, eps = 0.5;
  const double d = disparity_from_depth(f, b, z);
  EXPECT_NEAR(depth_error(z, f, b, eps), f * b / d - f * b / (d + eps), 1e-12);
  EXPECT_NEAR(depth_error_linear(z, f, b, eps), z * z * eps / (f * b), 1e-12);
  EXPECT_NEAR(depth_error(z, f, b, 1e-6) / depth_error_linear(z, f, b, 1e-6), 1.0, 1e-6);
  EXPECT_DOUBLE_EQ(depth_from_disparity(f, b, d), z);
  EXPECT_THROW((void)depth_from_disparity(f, b, 0.0), InvalidArgument);
}

TEST(StereoDesign, OverlapDistance) {
  // (3.33): fields of view of 90° with b = 1.2 mm meet at 0.6 mm.
  EXPECT_NEAR(overlap_distance(1.2, std::numbers::pi / 2), 0.6, 1e-12);
  EXPECT_THROW((void)overlap_distance(1.2, 0.0), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::camera

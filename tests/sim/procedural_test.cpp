#include "onlinesurg/sim/procedural.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/sim/renderer.hpp"
#include "onlinesurg/sim/rig.hpp"

namespace onlinesurg::sim {
namespace {

camera::StereoRig small_rig() {
  const camera::StereoRig rig = naneye_stereo_rig();
  return {rig.left.resized(48, 48), rig.right.resized(48, 48), rig.T_right_left};
}

TEST(ProceduralScene, NamesRoundTrip) {
  for (const SceneKind k : {SceneKind::kPlane, SceneKind::kTilted, SceneKind::kSphere,
                            SceneKind::kTissue, SceneKind::kTooth}) {
    EXPECT_EQ(parse_scene_kind(to_string(k)), k);
  }
  EXPECT_FALSE(parse_scene_kind("bunny").has_value());
  EXPECT_THROW((void)make_scene({.distance_mm = 0.0}), InvalidArgument);
  EXPECT_THROW((void)make_scene({.kind = SceneKind::kTissue, .grid = 3}), InvalidArgument);
}

TEST(ProceduralScene, TissueDepthFollowsTheHeightField) {
  const double z0 = 10.0;
  const Scene scene = make_scene({.kind = SceneKind::kTissue, .distance_mm = z0});
  const StereoRenderer renderer(small_rig(), {.samples_per_pixel = 1, .threads = 2});
  const StereoFrame frame = renderer.render(scene, nullptr);
  const camera::PinholeCamera& cam = renderer.rig().left;
  double worst = 0.0;
  int n = 0;
  for (int r = 0; r < 48; ++r) {
    for (int c = 0; c < 48; ++c) {
      const float depth = frame.left.depth.at<float>(r, c);
      ASSERT_TRUE(std::isfinite(depth)) << r << "," << c;  // the field covers the whole view
      const Eigen::Vector3d X =
          *cam.ray(Eigen::Vector2d(c, r)) * (depth / cam.ray(Eigen::Vector2d(c, r))->z());
      worst = std::max(worst, std::abs(X.z() - (z0 - tissue_height(X.x(), X.y(), z0))));
      ++n;
    }
  }
  // Linear interpolation on a 0.13 mm grid of a groove with σ = 0.3 mm: error ≈ h''·step²/8.
  EXPECT_LT(worst, 0.02);
  // The vessel groove exists: its bottom lies deeper than the ridge beside it.
  const double x = 0.0;
  const double centre = 1.2 * std::sin(0.4);
  EXPECT_LT(tissue_height(x, centre, z0) + 0.3, tissue_height(x, centre + 0.9, z0));
}

TEST(ProceduralScene, TiltedPlaneAndSphereDepths) {
  const StereoRenderer renderer(small_rig(), {.samples_per_pixel = 1, .threads = 2});
  const Scene tilted =
      make_scene({.kind = SceneKind::kTilted, .distance_mm = 10.0, .tilt_deg = 30.0});
  const StereoFrame frame = renderer.render(tilted, nullptr);
  // The centre pixel is (close to) on the axis: z = 10 there; depth grows towards +x for this tilt.
  const double a = 30.0 * std::numbers::pi / 180.0;
  const camera::PinholeCamera& cam = renderer.rig().left;
  for (const int c : {5, 24, 42}) {
    const Eigen::Vector3d d = *cam.ray(Eigen::Vector2d(c, 24));
    // Plane: sin(a)·x − cos(a)·(z − 10) = 0  →  s = 10·cos(a) / (cos(a)·d_z − sin(a)·d_x)
    const double s = 10.0 * std::cos(a) / (std::cos(a) * d.z() - std::sin(a) * d.x());
    EXPECT_NEAR(frame.left.depth.at<float>(24, c), s * d.z(), 1e-4);
  }
  const Scene sphere = make_scene({.kind = SceneKind::kSphere, .distance_mm = 9.0});
  const StereoFrame s = renderer.render(sphere, nullptr);
  // Axis ray meets the sphere front at z = 9 − 3 = 6 (the centre pixel is 0.5 px off the axis).
  EXPECT_NEAR(s.left.depth.at<float>(24, 24), 6.0, 0.01);
  EXPECT_NEAR(s.left.depth.at<float>(0, 0), 13.5, 1e-4);  // the background plane at 1.5·9
}

TEST(ProceduralScene, ToothRisesFromItsPlane) {
  const double z0 = 10.0;
  EXPECT_GT(tooth_height(0.0, 0.0, z0), 2.0);
  EXPECT_LT(std::abs(tooth_height(12.0, 12.0, z0)), 1e-6);
  const Scene scene = make_scene({.kind = SceneKind::kTooth, .distance_mm = z0, .grid = 120});
  const auto hit = scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->point.z(), z0 - tooth_height(0, 0, z0), 0.05);
}

TEST(ProceduralScene, MarkingIsDrawnAlongItsCurveAndTheCurveLiesOnTheSurface) {
  ProceduralOptions o{.kind = SceneKind::kTissue, .distance_mm = 8.0};
  o.marking.enabled = true;
  const Scene scene = make_scene(o);
  ASSERT_NE(scene.material(0).texture, nullptr);
  const Texture& texture = *scene.material(0).texture;
  const SurfaceMarking& m = o.marking;
  const std::vector<Eigen::Vector3d> curve = marking_curve(o, 101);
  ASSERT_EQ(curve.size(), 101u);
  EXPECT_DOUBLE_EQ(curve.front().x(), m.x_min_mm);
  EXPECT_DOUBLE_EQ(curve.back().x(), m.x_max_mm);
  for (std::size_t i = 5; i + 5 < curve.size(); i += 7) {
    const Eigen::Vector3d& p = curve[i];
    EXPECT_DOUBLE_EQ(p.y(), m.amplitude_mm * std::sin(2 * std::numbers::pi * p.x() / 8.0));
    EXPECT_DOUBLE_EQ(p.z(), 8.0 - tissue_height(p.x(), p.y(), 8.0));
    // On the line: the darkness (anti-aliasing reaches half a texel in); a width away: none.
    EXPECT_NEAR(texture.value_at(p), m.darkness, 1e-6) << i;
    EXPECT_NEAR(texture.value_at(p + Eigen::Vector3d(0, m.width_mm, 0)), 1.0, 1e-6) << i;
    // The ray along z through the curve point meets the rendered mesh there (its facets are
    // 0.11 mm apart: linear interpolation of the field, h'' ≤ 6 /mm: ≤ 0.01 mm).
    const auto hit = scene.intersect({p.x(), p.y(), 0.0}, Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->point.z(), p.z(), 0.02) << i;
  }
  // Beyond the caps nothing is drawn; a disabled marking has no curve.
  EXPECT_NEAR(texture.value_at({m.x_max_mm + 0.1, marking_y(m, m.x_max_mm + 0.1), 8.0}), 1.0, 1e-6);
  EXPECT_THROW((void)marking_curve({.kind = SceneKind::kTissue}), InvalidArgument);
  // A plane's curve is at its distance, a tilted plane's on the plane.
  ProceduralOptions tilted{.kind = SceneKind::kTilted, .distance_mm = 10.0, .tilt_deg = 20.0};
  tilted.marking.enabled = true;
  for (const Eigen::Vector3d& p : marking_curve(tilted, 5)) {
    const Eigen::Vector3d n(std::sin(20 * std::numbers::pi / 180), 0,
                            -std::cos(20 * std::numbers::pi / 180));
    EXPECT_NEAR(n.dot(p - Eigen::Vector3d(0, 0, 10)), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace onlinesurg::sim

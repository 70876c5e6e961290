#include "onlinesurg/sim/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/sim/mesh_io.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/testing/data.hpp"

namespace onlinesurg::sim {
namespace {
const std::filesystem::path kData = testing::data_dir();

TEST(Scene, SphereHitMatchesClosedForm) {
  Scene scene;
  scene.add_sphere({1.0, -0.5, 9.0}, 2.0);
  scene.commit();
  const Eigen::Vector3d dir = Eigen::Vector3d(0.1, -0.04, 1.0).normalized();
  const auto hit = scene.intersect(Eigen::Vector3d::Zero(), dir);
  ASSERT_TRUE(hit.has_value());
  // |t·d − c|² = r²  →  t = d·c − sqrt((d·c)² − |c|² + r²)
  const Eigen::Vector3d c(1.0, -0.5, 9.0);
  const double t = dir.dot(c) - std::sqrt(dir.dot(c) * dir.dot(c) - c.squaredNorm() + 4.0);
  EXPECT_NEAR(hit->t, t, 1e-12);
  EXPECT_NEAR((hit->point - c).norm(), 2.0, 1e-12);
  EXPECT_TRUE(hit->front_face);
  EXPECT_LT(hit->normal.dot(dir), 0.0);
  EXPECT_FALSE(scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 0)).has_value());
  // From inside, the far wall is hit from its back.
  const auto inside = scene.intersect(c, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(inside.has_value());
  EXPECT_FALSE(inside->front_face);
  EXPECT_NEAR(inside->t, 2.0, 1e-12);
}

TEST(Scene, MeshSquareMatchesAnalyticPlane) {
  TriangleMesh square;
  square.vertices = {{-5, -5, 10}, {5, -5, 10}, {5, 5, 10}, {-5, 5, 10}};
  square.triangles = {{0, 3, 2}, {0, 2, 1}};  // normals towards −z
  Scene scene;
  scene.add_mesh(square);
  scene.commit();
  EXPECT_EQ(scene.triangle_count(), 2u);
  for (const Eigen::Vector3d& d :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -0.2, 1), Eigen::Vector3d(-0.45, 0.4, 1)}) {
    const auto hit = scene.intersect(Eigen::Vector3d::Zero(), d.normalized());
    ASSERT_TRUE(hit.has_value());
    EXPECT_NEAR(hit->point.z(), 10.0, 1e-5);
    EXPECT_NEAR(hit->t, 10.0 / d.normalized().z(), 1e-4);
    EXPECT_TRUE(hit->front_face);
    EXPECT_NEAR(hit->normal.z(), -1.0, 1e-6);
  }
  EXPECT_FALSE(
      scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 1).normalized()).has_value());
  EXPECT_TRUE(scene.occluded(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.0, 11.0));
  EXPECT_FALSE(scene.occluded(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 0.0, 9.0));
}

TEST(Scene, ClosestOfAnalyticAndMeshWins) {
  TriangleMesh square;
  square.vertices = {{-5, -5, 6}, {5, -5, 6}, {5, 5, 6}, {-5, 5, 6}};
  square.triangles = {{0, 3, 2}, {0, 2, 1}};
  Scene scene;
  const int plane = scene.add_plane({0, 0, 8}, {0, 0, -1});
  const int mesh = scene.add_mesh(square);
  const int sphere = scene.add_sphere({0, 0, 4}, 0.5);
  scene.commit();
  EXPECT_EQ(scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ())->object, sphere);
  EXPECT_EQ(
      scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0, 1).normalized())->object,
      mesh);
  EXPECT_EQ(
      scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(1.2, 0, 1).normalized())->object,
      plane);
}

TEST(Scene, BatchQueriesEqualSingleRayQueries) {
  Scene scene;
  add_procedural(scene, {.kind = SceneKind::kTissue, .distance_mm = 10.0, .grid = 60});
  scene.add_sphere({1.0, 1.0, 7.0}, 1.0);
  scene.add_plane({0, 0, 9.5}, {0.1, 0.0, -1.0});
  scene.commit();
  std::vector<Eigen::Vector3d> origins;
  std::vector<Eigen::Vector3d> directions;
  for (int i = 0; i < 500; ++i) {
    const double a = (i % 25) / 25.0 - 0.5;
    const double b = (i / 25) / 20.0 - 0.5;
    origins.emplace_back(0.01 * (i % 7), 0.0, 0.0);
    directions.push_back(Eigen::Vector3d(1.6 * a, 1.6 * b, 1.0).normalized());
  }
  directions[17] = Eigen::Vector3d::Constant(NAN);  // a failed lens inversion
  std::vector<std::optional<Hit>> hits(origins.size());
  scene.intersect_batch(origins, directions, 0.0, hits);
  std::vector<double> t_max;
  for (std::size_t i = 0; i < origins.size(); ++i) {
    if (i == 17) {
      EXPECT_FALSE(hits[i].has_value());
      t_max.push_back(1.0);
      directions[i] = Eigen::Vector3d::UnitZ();
      continue;
    }
    const auto single = scene.intersect(origins[i], directions[i], 0.0);
    ASSERT_EQ(single.has_value(), hits[i].has_value()) << i;
    if (!single) {
      t_max.push_back(20.0);
      continue;
    }
    EXPECT_EQ(single->object, hits[i]->object) << i;
    EXPECT_NEAR(single->t, hits[i]->t, 1e-5) << i;
    EXPECT_NEAR((single->normal - hits[i]->normal).norm(), 0.0, 1e-6) << i;
    t_max.push_back(0.5 * single->t +
                    (i % 2) * single->t);  // half short of the hit, half beyond it
  }
  std::vector<std::uint8_t> blocked(origins.size());
  scene.occluded_batch(origins, directions, 1e-4, t_max, blocked);
  for (std::size_t i = 0; i < origins.size(); ++i) {
    EXPECT_EQ(blocked[i] != 0, scene.occluded(origins[i], directions[i], 1e-4, t_max[i])) << i;
  }
  EXPECT_THROW(scene.intersect_batch(origins, directions, 0.0, std::span(hits).first(3)),
               InvalidArgument);
}

TEST(Scene, LoadedIcosphereApproximatesTheAnalyticSphere) {
  const TriangleMesh unit = load_mesh(kData / "sim/icosphere.ply");
  EXPECT_EQ(unit.vertices.size(), 642u);
  EXPECT_EQ(unit.triangles.size(), 1280u);
  const TriangleMesh mesh = fit_mesh(unit, 4.0, {0, 0, 10});
  const auto [lo, hi] = mesh.bounds();
  EXPECT_NEAR((hi - lo).maxCoeff(), 4.0, 1e-5);
  Scene scene;
  scene.add_mesh(mesh);
  scene.commit();
  Scene analytic;
  analytic.add_sphere({0, 0, 10}, 2.0);
  analytic.commit();
  for (double a = -0.15; a <= 0.15; a += 0.05) {
    const Eigen::Vector3d d = Eigen::Vector3d(a, 0.5 * a, 1).normalized();
    const auto m = scene.intersect(Eigen::Vector3d::Zero(), d);
    const auto s = analytic.intersect(Eigen::Vector3d::Zero(), d);
    ASSERT_TRUE(m && s);
    // 3 subdivisions (edges of about 4.5°): chord and bounding-box fit errors below 1% of the
    // radius.
    EXPECT_NEAR(m->t, s->t, 0.02);
    EXPECT_TRUE(m->front_face);
    EXPECT_GT(m->normal.dot(s->normal), 0.99);  // smooth shading normals
  }
}

TEST(Scene, ViewpointInsideSolidsIsRejected) {
  Scene scene;
  scene.add_mesh(fit_mesh(load_mesh(kData / "sim/icosphere.ply"), 4.0, {0, 0, 10}));
  scene.add_plane({0, 0, 20}, {0, 0, -1});
  scene.commit();
  EXPECT_NO_THROW(scene.check_viewpoint(Eigen::Vector3d::Zero(), "camera"));
  EXPECT_THROW(scene.check_viewpoint(Eigen::Vector3d(0, 0, 10), "camera"), InvalidArgument);
  EXPECT_THROW(scene.check_viewpoint(Eigen::Vector3d(0, 0, 25), "camera"), InvalidArgument);
  EXPECT_THROW(scene.check_viewpoint(Eigen::Vector3d(NAN, 0, 0), "camera"), InvalidArgument);
}

TEST(Scene, DegenerateGeometryIsRejected) {
  Scene scene;
  EXPECT_THROW(scene.add_plane({0, 0, 1}, {0, 0, 0}), InvalidArgument);
  EXPECT_THROW(scene.add_plane({0, 0, NAN}, {0, 0, 1}), InvalidArgument);
  EXPECT_THROW(scene.add_sphere({0, 0, 1}, 0.0), InvalidArgument);
  EXPECT_THROW(scene.add_sphere({0, 0, 1}, -2.0), InvalidArgument);
  EXPECT_THROW(scene.add_sphere({0, 0, 1}, 1.0, {.albedo = 1.5}), InvalidArgument);
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}};
  mesh.triangles = {{0, 1, 2}};  // collinear: zero area
  EXPECT_THROW(scene.add_mesh(mesh), InvalidArgument);
  mesh.triangles = {{0, 1, 3}};
  EXPECT_THROW(scene.add_mesh(mesh), InvalidArgument);
  mesh.vertices[1] = {NAN, 0, 1};
  EXPECT_THROW(scene.add_mesh(mesh), InvalidArgument);
  EXPECT_THROW(scene.commit(), InvalidArgument);  // nothing was added
  EXPECT_THROW((void)scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()),
               InvalidArgument);
}

/// A scene added by add_scene (its meshes instanced) answers every query as the same objects
/// added directly: same hit distance, point, normal, side and object index, bit for bit.
TEST(Scene, AddedSceneHitsAsItsObjectsAddedDirectly) {
  const auto bumps = [](double x, double y) { return 3.0 * std::sin(x / 4.0) * std::cos(y / 5.0); };
  const TriangleMesh ground = height_field_mesh(bumps, 40.0, 30.0, 60);
  TriangleMesh square;
  square.vertices = {{-5, -5, 20}, {5, -5, 20}, {5, 5, 20}, {-5, 5, 20}};
  square.triangles = {{0, 3, 2}, {0, 2, 1}};
  Material grey;
  grey.albedo = 0.3;
  auto base = std::make_shared<Scene>();
  base->add_mesh(ground);
  base->add_sphere({8.0, 3.0, 30.0}, 4.0, grey);
  base->commit();
  Scene instanced, direct;
  instanced.add_mesh(square);  // objects before and after the added scene keep their indices
  EXPECT_EQ(instanced.add_scene(base), 1);
  instanced.add_sphere({-9.0, -6.0, 25.0}, 3.0);
  direct.add_mesh(square);
  direct.add_mesh(ground);
  direct.add_sphere({8.0, 3.0, 30.0}, 4.0, grey);
  direct.add_sphere({-9.0, -6.0, 25.0}, 3.0);
  instanced.commit();
  direct.commit();
  EXPECT_EQ(instanced.object_count(), direct.object_count());
  EXPECT_EQ(instanced.triangle_count(), direct.triangle_count());
  EXPECT_EQ(instanced.material(2).albedo, 0.3);
  Random random(5);
  std::vector<Eigen::Vector3d> origins, dirs;
  for (int i = 0; i < 2000; ++i) {
    origins.emplace_back(random.uniform(-3, 3), random.uniform(-3, 3), random.uniform(-2, 2));
    dirs.push_back(
        Eigen::Vector3d(random.uniform(-0.8, 0.8), random.uniform(-0.8, 0.8), 1.0).normalized());
  }
  std::vector<std::optional<Hit>> a(dirs.size()), b(dirs.size());
  instanced.intersect_batch(origins, dirs, 0.0, a);
  direct.intersect_batch(origins, dirs, 0.0, b);
  int objects[4] = {0, 0, 0, 0};
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const auto one = instanced.intersect(origins[i], dirs[i]);
    ASSERT_EQ(a[i].has_value(), b[i].has_value()) << i;
    ASSERT_EQ(one.has_value(), b[i].has_value()) << i;
    EXPECT_EQ(instanced.occluded(origins[i], dirs[i], 0.0, 35.0),
              direct.occluded(origins[i], dirs[i], 0.0, 35.0))
        << i;
    if (!b[i]) continue;
    for (const Hit* h : {static_cast<const Hit*>(&*a[i]), &*one}) {
      EXPECT_EQ(h->t, b[i]->t) << i;
      EXPECT_EQ(h->point, b[i]->point) << i;
      EXPECT_EQ(h->normal, b[i]->normal) << i;
      EXPECT_EQ(h->front_face, b[i]->front_face) << i;
      EXPECT_EQ(h->object, b[i]->object) << i;
    }
    ++objects[b[i]->object];
  }
  // Every object is hit by some rays (the comparison covers each kind).
  for (const int count : objects) EXPECT_GT(count, 20);
  EXPECT_THROW(direct.add_scene(nullptr), InvalidArgument);
  EXPECT_THROW(direct.add_scene(std::make_shared<Scene>()), InvalidArgument);  // not committed
}

}  // namespace
}  // namespace onlinesurg::sim

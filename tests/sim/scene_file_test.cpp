#include "onlinesurg/sim/scene_file.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"

namespace onlinesurg::sim {
namespace {

const std::filesystem::path kDataSim = std::filesystem::path(ONLINESURG_DATA_DIR) / "sim";

io::Json parse(const char* text) { return io::Json::parse(text); }

TEST(SceneFile, ParsesPlanesSpheresMeshesAndProjector) {
  const io::Json json = parse(R"({
    "ambient": 0.1,
    "objects": [
      {"type": "plane", "point": [0, 0, 14], "normal": [0, 0, -1], "material": {"albedo": 0.6}},
      {"type": "sphere", "center": [-2, 0, 9], "radius": 1},
      {"type": "mesh", "file": "icosphere.ply", "size": 2, "center": [2, 0, 9], "rotation": [10, 20, 30],
       "material": {"albedo": 0.9, "specular": 0.3, "shininess": 40}}
    ],
    "projector": {"position": [0.6, 0.6, 0], "rotation": 3, "intensity": 20}
  })");
  const SceneDescription d = parse_scene(json, kDataSim, "test.json");
  EXPECT_EQ(d.scene.object_count(), 3u);
  EXPECT_TRUE(d.scene.committed());
  EXPECT_DOUBLE_EQ(d.scene.ambient(), 0.1);
  EXPECT_DOUBLE_EQ(d.scene.material(0).albedo, 0.6);
  EXPECT_DOUBLE_EQ(d.scene.material(2).specular, 0.3);
  ASSERT_TRUE(d.projector.has_value());
  EXPECT_DOUBLE_EQ(d.projector->rotation_deg, 3.0);
  EXPECT_DOUBLE_EQ(d.projector->intensity, 20.0);
  const auto hit =
      d.scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 0, 8).normalized());
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->object, 2);
  const auto sphere =
      d.scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(-2, 0, 9).normalized());
  ASSERT_TRUE(sphere.has_value());
  EXPECT_NEAR(sphere->t, Eigen::Vector3d(-2, 0, 9).norm() - 1.0, 1e-12);
}

TEST(SceneFile, ProceduralObjectsInFiles) {
  const SceneDescription d = parse_scene(
      parse(R"({"objects": [{"type": "tissue", "distance": 8, "grid": 40}]})"), kDataSim, "t.json");
  EXPECT_EQ(d.scene.triangle_count(), 2u * 39u * 39u);
  EXPECT_FALSE(d.projector.has_value());
}

TEST(SceneFile, BadFilesAreInputErrors) {
  const auto fails = [](const char* text) {
    EXPECT_THROW((void)parse_scene(io::Json::parse(text), kDataSim, "bad.json"), InputError)
        << text;
  };
  fails(R"({"objects": [{"type": "plane", "pont": [0, 0, 1]}]})");          // unknown key
  fails(R"({"objects": [{"type": "plane"}], "camera": {}})");               // unknown top-level key
  fails(R"({"objects": [{"type": "cube"}]})");                              // unknown type
  fails(R"({"objects": []})");                                              // nothing
  fails(R"({"objects": [{"type": "sphere", "radius": -1}]})");              // degenerate
  fails(R"({"objects": [{"type": "sphere", "radius": "one"}]})");           // wrong type
  fails(R"({"objects": [{"type": "plane", "normal": [0, 0, 0]}]})");        // degenerate
  fails(R"({"objects": [{"type": "plane", "point": [0, 1]}]})");            // wrong size
  fails(R"({"objects": [{"type": "mesh", "file": "missing.ply"}]})");       // missing mesh
  fails(R"({"objects": [{"type": "plane", "material": {"albedo": 2}}]})");  // bad material
  fails(R"({"objects": [{"type": "plane"}], "projector": {"intensity": -5}})");  // bad projector
  fails(R"({"objects": [{"type": "tissue", "grid": 2}]})");                      // bad procedural
  fails(R"([1, 2])");
  fails(R"({"objects": [{"type": "tissue", "grid": 16.5}]})");  // was truncated to 16
  fails(R"({"objects": [{"type": "mesh", "file": "icosphere.ply", "scale": 1e300}]})");  // inf
  fails(R"({"objects": [{"type": "mesh", "file": "icosphere.ply", "size": 1e300}]})");
  EXPECT_THROW((void)read_scene_file(kDataSim / "no_such_scene.json"), InputError);
}

TEST(SceneFile, TriangleCountIsLimited) {
  input_limits().max_items = 3000;  // one icosphere has 1280 triangles
  const char* text =
      R"({"objects": [{"type": "mesh", "file": "icosphere.ply"}, {"type": "mesh", "file": "icosphere.ply"},
                      {"type": "mesh", "file": "icosphere.ply"}]})";
  try {
    (void)parse_scene(io::Json::parse(text), kDataSim, "many.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene triangles 3840 exceed the limit max_items = 3000"),
              std::string::npos)
        << e.what();
  }
  input_limits() = InputLimits{};
}

TEST(SceneFile, DeepNestingAndBadMeshesAreInputErrorsNamingTheFile) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("onlinesurg_scene_hostile_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // 150,000 deep crashed (stack overflow) while the parsed tree was copied.
  io::write_file_atomic(dir / "deep.json", "{\"objects\": " + std::string(150000, '[') +
                                               std::string(150000, ']') + "}");
  EXPECT_THROW((void)read_scene_file(dir / "deep.json"), InputError);
  // A PLY face index outside the vertex list crashed in Assimp's post-processing.
  io::write_file_atomic(dir / "bad.ply",
                        std::string_view("ply\nformat ascii 1.0\nelement vertex 3\nproperty "
                                         "float x\nproperty float y\nproperty float z\nelement "
                                         "face 1\nproperty list uchar int vertex_indices\n"
                                         "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"));
  io::write_file_atomic(
      dir / "scene.json",
      std::string_view(R"({"objects":[{"type":"mesh","file":"bad.ply","size":3}]})"));
  try {
    (void)read_scene_file(dir / "scene.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.ply"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(SceneFile, TexturedMaterialLoadsItsImageRelativeToTheFile) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("onlinesurg_texture_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const cv::Mat texels = (cv::Mat_<std::uint8_t>(2, 2) << 0, 255, 51, 102);
  io::write_image(dir / "tex.png", texels);
  const auto scene_with = [&](const std::string& texture) {
    return io::Json::parse(R"({"objects": [{"type": "plane", "point": [0, 0, 10],
        "material": {"albedo": 0.5, "texture": )" +
                           texture + "}}]}");
  };
  const SceneDescription d =
      parse_scene(scene_with(R"({"file": "tex.png", "texel_mm": 0.5, "origin": [0.25, 0.25, 0]})"),
                  dir, "t.json");
  const Material& m = d.scene.material(0);
  ASSERT_TRUE(m.texture);
  EXPECT_DOUBLE_EQ(m.texture->texel_mm, 0.5);
  // Texel centres: (0.25, 0.25) is texel (0, 0) = 0, (0.75, 0.25) texel (0, 1) = 1.
  EXPECT_NEAR(m.albedo_at({0.25, 0.25, 10}), 0.0, 1e-7);
  EXPECT_NEAR(m.albedo_at({0.75, 0.25, 10}), 0.5, 1e-7);
  EXPECT_NEAR(m.albedo_at({0.75, 0.75, 10}), 0.5 * 0.4, 1e-7);
  EXPECT_NEAR(m.albedo_at({0.5, 0.25, 10}), 0.25, 1e-7);  // bilinear between the two
  EXPECT_NEAR(m.albedo_at({1.25, 0.25, 10}), 0.0, 1e-7);  // tiled
  const auto fails = [&](const std::string& texture) {
    EXPECT_THROW((void)parse_scene(scene_with(texture), dir, "t.json"), InputError) << texture;
  };
  fails(R"({"file": "missing.png"})");
  fails(R"({"file": "tex.png", "texel_mm": -1})");
  fails(R"({"file": "tex.png", "u_axis": [0, 0, 0]})");
  fails(R"({"file": "tex.png", "scale": 2})");
  fails(R"({"texel_mm": 1})");
  std::filesystem::remove_all(dir);
}

TEST(SceneFile, ShippedExampleSceneLoads) {
  const SceneDescription d = read_scene_file(kDataSim / "example_scene.json");
  EXPECT_GE(d.scene.object_count(), 2u);
}

}  // namespace
}  // namespace onlinesurg::sim

#include "onlinesurg/sim/mesh_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/sim/scene.hpp"
#include "onlinesurg/testing/data.hpp"

namespace onlinesurg::sim {
namespace {
const std::filesystem::path kData = testing::data_dir();

TEST(MeshIo, MissingOrMalformedFilesAreInputErrors) {
  EXPECT_THROW((void)load_mesh(kData / "sim/no_such_mesh.ply"), InputError);
  const std::filesystem::path bad =
      std::filesystem::temp_directory_path() / "onlinesurg_sim_bad.ply";
  {
    std::FILE* f = std::fopen(bad.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n", f);
    std::fclose(f);
  }
  EXPECT_THROW((void)load_mesh(bad), InputError);
  std::filesystem::remove(bad);
  EXPECT_THROW((void)fit_mesh(TriangleMesh{}, 4.0, {0, 0, 10}), InvalidArgument);
}

TEST(MeshIo, FaceIndicesOutsideTheVertexListAreInputErrors) {
  // Crashed in Assimp's post-processing before ValidateDataStructure (issue 14).
  for (const char* face : {"3 0 1 7", "3 0 -1 2"}) {
    const std::filesystem::path bad =
        std::filesystem::temp_directory_path() / "onlinesurg_sim_bad_index.ply";
    {
      std::FILE* f = std::fopen(bad.c_str(), "w");
      ASSERT_NE(f, nullptr);
      std::fprintf(f,
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float "
                   "y\nproperty float z\nelement face 1\nproperty list uchar int "
                   "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n%s\n",
                   face);
      std::fclose(f);
    }
    try {
      (void)load_mesh(bad);
      ADD_FAILURE() << face;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("onlinesurg_sim_bad_index.ply"), std::string::npos);
    }
    std::filesystem::remove(bad);
  }
}

TEST(MeshIo, StanfordBunnyScalesIntoTheWorkingRange) {
  const std::filesystem::path bunny = testing::shared_data_dir() / "meshes/bunny.ply";
  if (!std::filesystem::exists(bunny)) GTEST_SKIP() << "no " << bunny;
  const TriangleMesh mesh = fit_mesh(load_mesh(bunny), 8.0, {0, 0, 12});
  EXPECT_GT(mesh.triangles.size(), 60000u);
  Scene scene;
  scene.add_mesh(mesh);
  scene.commit();
  const auto hit = scene.intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(hit.has_value());
  EXPECT_GT(hit->point.z(), 8.0);
  EXPECT_LT(hit->point.z(), 16.0);
}

}  // namespace
}  // namespace onlinesurg::sim

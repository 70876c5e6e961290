// The project's mesh readers (sim::load_mesh: PLY, OBJ, STL) against assimp's import, which they
// replaced because assimp looped forever on a malformed PLY header and leaked on an OBJ (issue 14).
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <array>
#include <assimp/Importer.hpp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/sim/mesh_io.hpp"

namespace onlinesurg::sim {
namespace {

const std::filesystem::path kData = ONLINESURG_DATA_DIR;

using Triangle = std::array<Eigen::Vector3f, 3>;

std::vector<Triangle> triangles_of(const TriangleMesh& mesh) {
  std::vector<Triangle> out;
  for (const auto& t : mesh.triangles)
    out.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
  return out;
}

/// The reference: assimp's import with the flags load_mesh used for PLY before.
std::vector<Triangle> assimp_triangles(const std::filesystem::path& path) {
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                           aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  std::vector<Triangle> out;
  if (scene == nullptr) return out;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3) continue;
      Triangle t;
      for (int k = 0; k < 3; ++k) {
        const aiVector3D& p = part->mVertices[face.mIndices[k]];
        t[k] = {p.x, p.y, p.z};
      }
      out.push_back(t);
    }
  }
  return out;
}

void expect_same_triangles(const std::vector<Triangle>& ours, const std::vector<Triangle>& ref) {
  ASSERT_EQ(ours.size(), ref.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      worst = std::max(worst, static_cast<double>((ours[i][k] - ref[i][k]).cwiseAbs().maxCoeff()));
    }
  }
  // assimp's fast_atof is not always correctly rounded; ours is (std::from_chars).
  EXPECT_LE(worst, 1e-6);
}

std::filesystem::path write_temp(const std::string& name, const std::string& bytes) {
  const auto path = std::filesystem::temp_directory_path() / ("onlinesurg_ply_test_" + name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

const char* kTetraHeader =
    "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 4\nproperty list uchar int vertex_indices\nend_header\n";

TEST(PlyReader, ShippedIcosphereEqualsAssimpsImport) {
  const auto path = kData / "sim/icosphere.ply";
  const TriangleMesh mesh = load_mesh(path);
  EXPECT_EQ(mesh.vertices.size(), 642u);
  EXPECT_EQ(mesh.triangles.size(), 1280u);
  expect_same_triangles(triangles_of(mesh), assimp_triangles(path));
}

TEST(PlyReader, StanfordBunnyEqualsAssimpsImport) {
  const std::filesystem::path bunny =
      std::filesystem::path(ONLINESURG_SHARED_DATA_DIR) / "meshes/bunny.ply";
  if (!std::filesystem::exists(bunny)) GTEST_SKIP() << "no " << bunny;
  // Extra vertex properties (confidence, intensity) are skipped.
  expect_same_triangles(triangles_of(load_mesh(bunny)), assimp_triangles(bunny));
}

TEST(PlyReader, BinaryEncodingsEqualTheAsciiFile) {
  const float v[4][3] = {{0, 0, 0}, {1.5f, 0, 0}, {0, 2.25f, 0}, {0, 0, -3}};
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::string ascii = std::string("ply\nformat ascii 1.0\n") + kTetraHeader;
  for (const auto& p : v)
    ascii += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + "\n";
  for (const auto& t : f)
    ascii += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
             "\n";
  const auto reference = triangles_of(load_mesh(write_temp("tetra.ply", ascii)));
  ASSERT_EQ(reference.size(), 4u);
  for (const bool big_endian : {false, true}) {
    std::string bytes = std::string("ply\nformat ") +
                        (big_endian ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" +
                        kTetraHeader;
    auto append = [&](const void* data, int size) {
      std::string raw(static_cast<const char*>(data), static_cast<std::size_t>(size));
      if (big_endian) std::reverse(raw.begin(), raw.end());  // this machine is little endian
      bytes += raw;
    };
    for (const auto& p : v)
      for (float c : p) append(&c, 4);
    for (const auto& t : f) {
      bytes += '\3';
      for (int i : t) append(&i, 4);
    }
    const auto binary = triangles_of(load_mesh(write_temp("tetra_binary.ply", bytes)));
    ASSERT_EQ(binary.size(), reference.size()) << big_endian;
    for (std::size_t i = 0; i < binary.size(); ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(binary[i][k], reference[i][k]) << big_endian;
  }
}

TEST(PlyReader, PolygonsAreFansAndUnusedVerticesAreDropped) {
  const std::string quad =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n9 9 9\n4 0 1 2 3\n2 0 1\n";
  const TriangleMesh mesh = load_mesh(write_temp("quad.ply", quad));
  ASSERT_EQ(mesh.triangles.size(), 2u);  // the 2-corner face (a line) is no surface
  EXPECT_EQ(mesh.vertices.size(), 4u);   // vertex (9, 9, 9) is used by no face
  const auto t = triangles_of(mesh);
  EXPECT_EQ(t[0][2], Eigen::Vector3f(1, 1, 0));
  EXPECT_EQ(t[1][1], Eigen::Vector3f(1, 1, 0));
  EXPECT_EQ(t[1][2], Eigen::Vector3f(0, 1, 0));
}

TEST(PlyReader, MalformedFilesAreInputErrorsNamingTheFile) {
  const std::string head = "ply\nformat ascii 1.0\n";
  const std::string vertices3 =
      "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string faces1 = "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const std::string points = "0 0 0\n1 0 0\n0 1 0\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"no header end", head + vertices3},
      {"count beyond the data", head +
                                    "element vertex 4000000000\nproperty float x\nproperty "
                                    "float y\nproperty float z\n" +
                                    faces1 + points + "3 0 1 2\n"},
      {"list count NaN", head + vertices3 + faces1 + points + "nan 0 1 2\n"},
      {"list count huge", head + vertices3 + faces1 + points + "1e300 0 1 2\n"},
      {"index not an integer", head + vertices3 + faces1 + points + "3 0 1 1.5\n"},
      {"index beyond the list", head + vertices3 + faces1 + points + "3 0 1 3\n"},
      {"negative index", head + vertices3 + faces1 + points + "3 0 -1 2\n"},
      {"index infinite", head + vertices3 + faces1 + points + "3 0 1 inf\n"},
      {"truncated body", head + vertices3 + faces1 + "0 0 0\n1 0\n"},
      {"vertex without z", head + "element vertex 3\nproperty float x\nproperty float y\n" +
                               faces1 + "0 0\n1 0\n0 1\n3 0 1 2\n"},
      {"unknown keyword", head + "elephant 3\n" + vertices3 + faces1 + points + "3 0 1 2\n"},
      {"bad version", "ply\nformat ascii 2.0\n" + vertices3 + faces1 + points + "3 0 1 2\n"},
      {"truncated binary",
       "ply\nformat binary_little_endian 1.0\n" + vertices3 + faces1 + std::string(20, '\0')},
      {"no triangle", head + vertices3 + faces1 + points + "2 0 1\n"},
      {"non-finite vertex", head + vertices3 + faces1 + "0 0 0\n1 0 0\n0 inf 0\n3 0 1 2\n"},
  };
  for (const auto& [what, bytes] : cases) {
    const auto path = write_temp("bad.ply", bytes);
    try {
      (void)load_mesh(path);
      ADD_FAILURE() << what << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("onlinesurg_ply_test_bad.ply"), std::string::npos)
          << what << ": " << e.what();
    }
  }
}

/// `mesh` written as OBJ (1-based corners), ASCII STL or binary STL.
std::string as_obj(const TriangleMesh& mesh) {
  std::string out = "# icosphere\no sphere\n";
  char line[128];
  for (const auto& v : mesh.vertices) {
    std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
    out += line;
  }
  for (const auto& t : mesh.triangles) {
    std::snprintf(line, sizeof line, "f %d/1 %d//1 %d/1/1\n", t[0] + 1, t[1] + 1, t[2] + 1);
    out += line;
  }
  return out;
}

std::string as_ascii_stl(const TriangleMesh& mesh) {
  std::string out = "solid icosphere\n";
  char line[128];
  for (const auto& t : mesh.triangles) {
    out += "facet normal 0 0 0\n outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = mesh.vertices[t[k]];
      std::snprintf(line, sizeof line, "  vertex %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
      out += line;
    }
    out += " endloop\nendfacet\n";
  }
  return out + "endsolid icosphere\n";
}

std::string as_binary_stl(const TriangleMesh& mesh) {
  std::string out = "solid but binary" + std::string(64, ' ');  // some writers do start so
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  out.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : mesh.triangles) {
    out.append(12, '\0');  // normal
    for (int k = 0; k < 3; ++k)
      out.append(reinterpret_cast<const char*>(mesh.vertices[t[k]].data()), 12);
    out.append(2, '\0');
  }
  return out;
}

TEST(ObjAndStlReaders, IcosphereEqualsAssimpsImportInEveryFormat) {
  const TriangleMesh sphere = load_mesh(kData / "sim/icosphere.ply");
  for (const auto& [name, bytes] : std::vector<std::pair<std::string, std::string>>{
           {"sphere.obj", as_obj(sphere)},
           {"sphere_ascii.stl", as_ascii_stl(sphere)},
           {"sphere_binary.stl", as_binary_stl(sphere)}}) {
    const auto path = write_temp(name, bytes);
    const TriangleMesh mesh = load_mesh(path);
    EXPECT_EQ(mesh.triangles.size(), 1280u) << name;
    EXPECT_EQ(mesh.vertices.size(), 642u) << name;  // STL's repeated corners joined
    expect_same_triangles(triangles_of(mesh), assimp_triangles(path));
    expect_same_triangles(triangles_of(mesh), triangles_of(sphere));
  }
}

TEST(ObjAndStlReaders, NegativeObjIndicesCountFromTheEnd) {
  const TriangleMesh mesh =
      load_mesh(write_temp("relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nl 1 2\n"));
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(triangles_of(mesh)[0][1], Eigen::Vector3f(1, 0, 0));
}

TEST(ObjAndStlReaders, MalformedFilesAreInputErrorsNamingTheFile) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"bad.obj", "v 0 0\nf 1 2 3\n"},
      {"bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n"},
      {"bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"},
      {"bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"},
      {"bad.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"},
      {"bad.obj", "# nothing\n"},
      {"bad.stl", "solid x\nfacet\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"},
      {"bad.stl", "solid x\nouter loop\nvertex 0 0\n"},
      {"bad.stl", std::string(84, '\0') + "short"},
      {"bad.stl", "not an stl at all, and long enough to have a triangle count in it ........."},
      {"bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
      {"bad.obj", "\x01"},  // tests/fuzz/regressions/mesh/leak-assimp-obj.obj starts so
  };
  for (const auto& [name, bytes] : cases) {
    const auto path = write_temp(name, bytes);
    try {
      (void)load_mesh(path);
      ADD_FAILURE() << bytes << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("onlinesurg_ply_test_" + name), std::string::npos)
          << e.what();
    }
  }
}

TEST(ObjAndStlReaders, InputThatLeakedInAssimpIsRead) {
  // tests/fuzz/regressions/mesh/leak-assimp-obj.obj (its first byte picked .obj): assimp 5.2's
  // OBJ import leaked 1376 bytes on it; the project's reader refuses it or reads it, leak-free
  // (AddressSanitizer's leak check in the debug build).
  const auto file = kData / "../tests/fuzz/regressions/mesh/leak-assimp-obj.obj";
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  ASSERT_GT(bytes.size(), 1u);
  try {
    const TriangleMesh mesh = load_mesh(write_temp("leak.obj", bytes.substr(1)));
    EXPECT_FALSE(mesh.triangles.empty());
  } catch (const InputError&) {
  }
}

TEST(PlyReader, HeaderThatHungAssimpIsRefusedAtOnce) {
  // tests/fuzz/regressions/mesh/: "format ascii 1:0" and "elementv ertex 4" made assimp 5.2's
  // PLY import loop in fread for ever.
  const std::string bytes =
      "ply\nformat ascii 1:0\nelementv ertex 4\nproperty float x\nproperty float y\nproperty "
      "float z\nelement face 5\nproperty list uchar int ve\xf2tex_indices\n\nv 1 v 0 0\n";
  // (a hang is caught by CTest's timeout)
  EXPECT_THROW((void)load_mesh(write_temp("hang.ply", bytes)), InputError);
}

TEST(PlyReader, FloatListItemsBeyondAnIndexAreRefused) {
  // tests/fuzz/regressions/mesh/ub-ply-float-list-index-out-of-range.ply: a binary face list of
  // floats holding 4.7e30 was cast to int64 (undefined behaviour, UBSan).
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float "
      "y\nproperty float z\nelement face 1\nproperty list uchar float vertex_indices\n"
      "end_header\n";
  const auto put_float = [&bytes](float v) {
    char raw[4];
    std::memcpy(raw, &v, 4);
    bytes.append(raw, 4);
  };
  for (int v = 0; v < 3; ++v)
    for (int axis = 0; axis < 3; ++axis) put_float(axis == v ? 1.0f : 0.0f);
  bytes += '\x03';
  for (const float index : {0.0f, 1.0f, 4.7e30f}) put_float(index);
  const std::string message = [&] {
    try {
      (void)load_mesh(write_temp("floats.ply", bytes));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  }();
  EXPECT_NE(message.find("outside the range of an index"), std::string::npos) << message;
  // The same file with an in-range float index list reads.
  bytes.resize(bytes.size() - 4);
  put_float(2.0f);
  EXPECT_EQ(load_mesh(write_temp("floats_ok.ply", bytes)).triangles.size(), 1U);
}

}  // namespace
}  // namespace onlinesurg::sim

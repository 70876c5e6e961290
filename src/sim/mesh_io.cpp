#include "onlinesurg/sim/mesh_io.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <system_error>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"
#include "ply_reader.hpp"

namespace onlinesurg::sim {

TriangleMesh load_mesh(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), "mesh file not found");
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec) {
    check_limit(bytes, input_limits().max_file_bytes, path.string(), "file bytes",
                "max_file_bytes");
  }
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".ply") return detail::read_ply(io::read_file(path), path.string());
  Assimp::Importer importer;
  // ValidateDataStructure runs first: a face index outside the vertex list (or negative) is
  // refused instead of crashing the later steps.
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_ValidateDataStructure | aiProcess_Triangulate |
                                           aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (scene == nullptr)
    throw InputError(path.string(), std::string("cannot read mesh: ") + importer.GetErrorString());
  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < part->mNumVertices; ++v) {
      const aiVector3D& p = part->mVertices[v];
      mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      for (unsigned k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= part->mNumVertices)
          throw InputError(path.string(), "a face index is outside the vertex list");
      }
      mesh.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]),
                                  base + static_cast<int>(face.mIndices[1]),
                                  base + static_cast<int>(face.mIndices[2]));
    }
  }
  if (mesh.triangles.empty()) throw InputError(path.string(), "the mesh holds no triangle");
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) throw InputError(path.string(), "the mesh has a non-finite vertex");
  }
  return mesh;
}

TriangleMesh fit_mesh(const TriangleMesh& mesh, double size_mm, const Eigen::Vector3d& centre_mm) {
  check_argument(!mesh.vertices.empty(), "fit_mesh: the mesh is empty");
  check_argument(std::isfinite(size_mm) && size_mm > 0.0, "fit_mesh: size_mm must be > 0, got ",
                 size_mm);
  check_argument(centre_mm.allFinite(), "fit_mesh: the centre must be finite");
  const auto [lo, hi] = mesh.bounds();
  const double extent = (hi - lo).maxCoeff();
  check_argument(extent > 0.0, "fit_mesh: the mesh has zero extent");
  const double scale = size_mm / extent;
  const Eigen::Vector3d middle = 0.5 * (lo + hi).cast<double>();
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = ((v.cast<double>() - middle) * scale + centre_mm).cast<float>();
  return out;
}

}  // namespace onlinesurg::sim

#include "onlinesurg/sim/mesh_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <system_error>

#include "mesh_readers.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::sim {

TriangleMesh load_mesh(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), "mesh file not found");
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  if (!ec) {
    check_limit(file_bytes, input_limits().max_file_bytes, path.string(), "file bytes",
                "max_file_bytes");
  }
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".ply" && extension != ".obj" && extension != ".stl")
    throw InputError(path.string(),
                     "unsupported mesh format '" + extension + "' (PLY, OBJ or STL)");
  const std::string bytes = io::read_file(path);
  if (extension == ".ply") return detail::read_ply(bytes, path.string());
  if (extension == ".obj") return detail::read_obj(bytes, path.string());
  return detail::read_stl(bytes, path.string());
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

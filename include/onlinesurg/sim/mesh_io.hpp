#pragma once
/// Loading triangle meshes (PLY, OBJ, STL) and fitting them into
/// the 3–15 mm working range of the micro camera.

#include <Eigen/Core>
#include <filesystem>

#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim {

/// Loads all triangles of a PLY (ASCII or binary), OBJ or STL (ASCII or binary) file, chosen by
/// the extension: faces are triangulated, identical vertices joined, unused ones dropped. Throws
/// InputError naming the file when it is missing, of another format, malformed (every count is
/// checked against the file size and input_limits()) or holds no triangle.
[[nodiscard]] TriangleMesh load_mesh(const std::filesystem::path& path);

/// Scales and moves a mesh so its bounding box is centred at `centre_mm` with largest side
/// `size_mm` (Fig. 3.19: the down-scaled Stanford bunny). Throws InvalidArgument for an empty or
/// flat-to-a-point mesh or size_mm ≤ 0.
[[nodiscard]] TriangleMesh fit_mesh(const TriangleMesh& mesh, double size_mm,
                                    const Eigen::Vector3d& centre_mm);

}  // namespace onlinesurg::sim

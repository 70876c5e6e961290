#pragma once
/// Loading triangle meshes (PLY, OBJ, STL and the other formats of assimp) and fitting them into
/// the 3–15 mm working range of the micro camera.

#include <Eigen/Core>
#include <filesystem>

#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim {

/// Loads all triangles of a mesh file (faces are triangulated, identical vertices joined). PLY is
/// read by the project's own bounded reader, the other formats by assimp.
/// Throws InputError naming the file when it is missing, does not parse or holds no triangle.
[[nodiscard]] TriangleMesh load_mesh(const std::filesystem::path& path);

/// Scales and moves a mesh so its bounding box is centred at `centre_mm` with largest side
/// `size_mm` (Fig. 3.19: the down-scaled Stanford bunny). Throws InvalidArgument for an empty or
/// flat-to-a-point mesh or size_mm ≤ 0.
[[nodiscard]] TriangleMesh fit_mesh(const TriangleMesh& mesh, double size_mm,
                                    const Eigen::Vector3d& centre_mm);

}  // namespace onlinesurg::sim

#pragma once
/// The project's own PLY reader (ASCII and binary): every count is checked against the file's size
/// and input_limits() before anything is allocated, and it never reads past the data. Assimp's
/// PLY import loops forever on some malformed headers (found by tests/fuzz/mesh_fuzz, issue 14).

#include <string>

#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim::detail {

/// Parses the PLY file `bytes` (named `source` in errors) into triangles: polygons as fans, points
/// and lines skipped, identical positions joined, unused vertices dropped. Throws InputError
/// naming `source` and the reason for anything malformed.
[[nodiscard]] TriangleMesh read_ply(const std::string& bytes, const std::string& source);

}  // namespace onlinesurg::sim::detail

#pragma once
/// The project's own mesh readers (PLY ASCII/binary, OBJ, STL ASCII/binary): every count is
/// checked against the file's size and input_limits() before anything is allocated, and they never
/// read past the data. They replaced assimp, whose PLY import looped forever on a malformed header
/// and whose OBJ import leaked on another (tests/fuzz/mesh_fuzz, issue 14).

#include <string>

#include "onlinesurg/sim/scene.hpp"

namespace onlinesurg::sim::detail {

/// Parse the file `bytes` (named `source` in errors) into triangles: polygons as fans, points and
/// lines skipped, identical positions joined, unused vertices dropped. Throw InputError naming
/// `source` and the reason for anything malformed.
[[nodiscard]] TriangleMesh read_ply(const std::string& bytes, const std::string& source);
[[nodiscard]] TriangleMesh read_obj(const std::string& bytes, const std::string& source);
[[nodiscard]] TriangleMesh read_stl(const std::string& bytes, const std::string& source);

}  // namespace onlinesurg::sim::detail

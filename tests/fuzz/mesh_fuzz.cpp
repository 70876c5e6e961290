// Mesh files of a scene (sim::load_mesh on assimp): the first byte picks the file's extension
// (PLY, OBJ or STL, the formats the README names), the rest is the file.
#include <array>

#include "fuzz_common.hpp"
#include "onlinesurg/sim/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  if (size == 0) return 0;
  static constexpr std::array<const char*, 3> kNames = {"mesh.ply", "mesh.obj", "mesh.stl"};
  const std::string_view bytes = fuzz::text(data + 1, size - 1);
  const auto path = fuzz::write_scratch(kNames[data[0] % kNames.size()], bytes);
  fuzz::expect_only_input_errors([&] { (void)sim::load_mesh(path); });
  return 0;
}

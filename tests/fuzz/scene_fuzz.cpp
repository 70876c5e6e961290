// Scene JSON of `simulate --scene` (sim::parse_scene); relative mesh/texture names resolve in
// data/sim, so the shipped example scene loads its icosphere.
#include "fuzz_common.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/sim/scene_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  fuzz::expect_only_input_errors([&] {
    const io::Json json = io::parse_json(fuzz::text(data, size), "scene.json");
    (void)sim::parse_scene(json, std::filesystem::path(ONLINESURG_DATA_DIR) / "sim", "scene.json");
  });
  return 0;
}

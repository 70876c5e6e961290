// Portable float maps (io::parse_pfm): ground-truth disparities and written disparity maps.
#include "fuzz_common.hpp"
#include "onlinesurg/io/image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  fuzz::expect_only_input_errors([&] { (void)io::parse_pfm(fuzz::text(data, size), "map.pfm"); });
  return 0;
}

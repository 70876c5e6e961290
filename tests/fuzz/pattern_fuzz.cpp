// A pattern's JSON sidecar (pattern::read_pattern) beside the shipped 125×125 pattern PNG; the
// PNG decoder itself is image_fuzz.
#include "fuzz_common.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  static const std::filesystem::path png = [] {
    const std::string bytes =
        io::read_file(std::filesystem::path(ONLINESURG_DATA_DIR) / "pattern/pattern_125_7_8.png");
    return fuzz::write_scratch("pattern.png", bytes);
  }();
  (void)fuzz::write_scratch(pattern::sidecar_path(png).filename().string(), fuzz::text(data, size));
  fuzz::expect_only_input_errors([&] { (void)pattern::read_pattern(png); });
  return 0;
}

// Program descriptions (program::parse_program_file, what `onlinesurg run PROGRAM.json` reads):
// any text either parses into options the program accepts, or is refused with an InputError.
#include <cstdio>
#include <cstdlib>

#include "fuzz_common.hpp"
#include "onlinesurg/program/program_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  fuzz::expect_only_input_errors([&] {
    const program::ProgramFile file =
        program::parse_program_file(fuzz::text(data, size), "program.json", "/programs");
    std::string why;
    if (!file.options.is_valid(&why)) {
      std::fprintf(stderr, "parsed options are invalid: %s\n", why.c_str());
      std::abort();
    }
  });
  return 0;
}

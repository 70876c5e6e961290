// Numeric CSV (io::parse_csv): points, GCPs, joint readings; with the option sets the readers use.
#include "fuzz_common.hpp"
#include "onlinesurg/io/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const std::string_view text = fuzz::text(data, size);
  fuzz::expect_only_input_errors([&] { (void)io::parse_csv(text, "points.csv"); });
  fuzz::expect_only_input_errors([&] {
    (void)io::parse_csv(text, "joints.csv",
                        {.expected_columns = 2, .allow_header = false, .allow_non_finite = true});
  });
  return 0;
}

// Hand-eye station poses YAML of `handeye` (control::read_hand_eye_data).
#include "fuzz_common.hpp"
#include "onlinesurg/control/handeye.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const auto path = fuzz::write_scratch("poses.yaml", fuzz::text(data, size));
  fuzz::expect_only_input_errors([&] { (void)control::read_hand_eye_data(path); });
  return 0;
}

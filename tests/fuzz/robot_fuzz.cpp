// Robot description JSON of `track --robot` (tracking::read_robot_description).
#include "fuzz_common.hpp"
#include "onlinesurg/tracking/kinematics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const auto path = fuzz::write_scratch("robot.json", fuzz::text(data, size));
  fuzz::expect_only_input_errors([&] { (void)tracking::read_robot_description(path); });
  return 0;
}

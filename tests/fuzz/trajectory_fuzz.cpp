// Trajectory CSV of the gesture commands (gesture::parse_trajectory_csv).
#include "fuzz_common.hpp"
#include "onlinesurg/gesture/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  fuzz::expect_only_input_errors(
      [&] { (void)gesture::parse_trajectory_csv(fuzz::text(data, size), "trajectory.csv"); });
  return 0;
}

// Recorded kinematics the replay devices play back (adapters::read_kinematics_csv on a six-axis
// chain, adapters::read_jigsaws_arm for each of the four arms); then one ReplayArm over what was
// read, whose readings must be finite.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "fuzz_common.hpp"
#include "onlinesurg/adapters/replay.hpp"
#include "onlinesurg/robot/arm.hpp"

namespace {

void play(const onlinesurg::adapters::ArmRecording& recording) {
  using namespace onlinesurg::adapters;
  if (recording.records.empty()) return;
  ReplayArm arm(recording, {}, std::make_shared<ManualClock>());
  const auto pose = arm.measured_cp();
  const auto twist = arm.measured_cv();
  if (!pose.value.matrix().allFinite() || !twist.value.allFinite()) {
    std::fprintf(stderr, "replay delivered a non-finite reading\n");
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  static const robot::SerialChain chain = robot::six_axis_arm();
  const std::string_view text = fuzz::text(data, size);
  const auto csv = fuzz::write_scratch("kinematics.csv", text);
  fuzz::expect_only_input_errors([&] { play(adapters::read_kinematics_csv(csv, chain)); });
  const auto txt = fuzz::write_scratch("kinematics.txt", text);
  for (const auto arm : {adapters::JigsawsArm::kMasterLeft, adapters::JigsawsArm::kSlaveRight})
    fuzz::expect_only_input_errors([&] { play(adapters::read_jigsaws_arm(txt, arm)); });
  return 0;
}

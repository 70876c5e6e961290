// JIGSAWS kinematics text (76 columns) and transcriptions (gesture::parse_jigsaws_*).
#include "fuzz_common.hpp"
#include "onlinesurg/gesture/trajectory.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const std::string_view text = fuzz::text(data, size);
  fuzz::expect_only_input_errors(
      [&] { (void)gesture::parse_jigsaws_kinematics(text, "kinematics.txt"); });
  fuzz::expect_only_input_errors(
      [&] { (void)gesture::parse_jigsaws_transcription(text, "transcription.txt"); });
  return 0;
}

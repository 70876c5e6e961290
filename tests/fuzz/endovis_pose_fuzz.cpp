// EndoVis 2015 pose annotation JSON and the plain tip CSV (tracking::parse_endovis_pose_json,
// parse_tip_csv), the ground truth `track DIR --gt FILE` reads.
#include "fuzz_common.hpp"
#include "onlinesurg/tracking/ground_truth.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const std::string_view text = fuzz::text(data, size);
  fuzz::expect_only_input_errors(
      [&] { (void)tracking::parse_endovis_pose_json(text, "labels.json", "tool1"); });
  fuzz::expect_only_input_errors([&] { (void)tracking::parse_tip_csv(text, "tips.csv"); });
  return 0;
}

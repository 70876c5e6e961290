// Gesture recogniser model JSON (GestureRecognizer::from_json) and a bare HMM
// (DiscreteHmm::from_json) of `gesture recognize/eval --model`.
#include "fuzz_common.hpp"
#include "onlinesurg/gesture/hmm.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/io/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  fuzz::expect_only_input_errors([&] {
    const io::Json json = io::parse_json(fuzz::text(data, size), "model.json");
    fuzz::expect_only_input_errors(
        [&] { (void)gesture::GestureRecognizer::from_json(json, "model.json"); });
    fuzz::expect_only_input_errors(
        [&] { (void)gesture::DiscreteHmm::from_json(json, "hmm.json"); });
  });
  return 0;
}

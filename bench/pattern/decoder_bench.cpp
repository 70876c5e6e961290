// Decoding one 250×250 camera image of the default 125×125 / 7×7 / d = 8 pattern (α = 0.5).
#include <benchmark/benchmark.h>

#include "onlinesurg/pattern/decoder.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/testing/data.hpp"
#include "onlinesurg/testing/pattern_view.hpp"

namespace {
using namespace onlinesurg::pattern;

const Pattern& default_pattern() {
  static const Pattern p =
      read_pattern(onlinesurg::testing::data_dir() / "pattern/pattern_125_7_8.png");
  return p;
}

cv::Mat camera_image(double angle_deg = 0.0) {
  return onlinesurg::testing::camera_view(default_pattern().cells, 0.7, 8.0, angle_deg, 3);
}

// Arg: index kind (0 trie, 1 brute force, 2 multi-index hash).
void BM_Pattern_Decode(benchmark::State& state) {
  const auto kind = static_cast<IndexKind>(state.range(0));
  const PatternDecoder decoder(default_pattern(), {.alpha = 0.5, .index = kind});
  const cv::Mat image = camera_image();
  DecodeResult r;
  for (auto _ : state) {
    r = decoder.decode(image);
    benchmark::DoNotOptimize(r.windows_decoded);
  }
  state.counters["decoded"] = static_cast<double>(r.windows_decoded);
  state.counters["windows"] = static_cast<double>(r.windows_total);
  state.SetLabel(std::string(to_string(kind)));
}
BENCHMARK(BM_Pattern_Decode)
    ->Name("BM_Pattern_Decode/250x250")
    ->ArgNames({"index"})
    ->Arg(2)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

// Times decoding `image` on the allocation-free path (one DecodeWorkspace and one DecodeResult
// reused for every frame) and reports the windows decoded.
DecodeResult decode_reusing_workspace(benchmark::State& state, const PatternDecoder& decoder,
                                      const cv::Mat& image) {
  DecodeWorkspace workspace;
  DecodeResult r;
  for (auto _ : state) {
    decoder.decode(image, r, workspace);
    benchmark::DoNotOptimize(r.windows_decoded);
  }
  state.counters["decoded"] = static_cast<double>(r.windows_decoded);
  state.counters["windows"] = static_cast<double>(r.windows_total);
  return r;
}

// The allocation-free path: one DecodeWorkspace and one DecodeResult reused for every frame.
void BM_Pattern_DecodeWorkspace(benchmark::State& state) {
  const PatternDecoder decoder(default_pattern(), {.alpha = 0.5});
  (void)decode_reusing_workspace(state, decoder, camera_image());
  state.SetLabel("multi-index-hash, reused workspace");
}
BENCHMARK(BM_Pattern_DecodeWorkspace)
    ->Name("BM_Pattern_Decode/250x250/workspace")
    ->Unit(benchmark::kMillisecond);

// A 3° rotated image: plain decoding against the rotation search (±6° in steps of 1.5°: 9 decodes).
// Arg: max rotation in degrees (0 = plain).
void BM_Pattern_DecodeRotated(benchmark::State& state) {
  const double max_rotation = static_cast<double>(state.range(0));
  const PatternDecoder decoder(default_pattern(), {.alpha = 0.5, .max_rotation_deg = max_rotation});
  const DecodeResult r = decode_reusing_workspace(state, decoder, camera_image(3.0));
  state.counters["rotation"] = r.rotation_deg;
  state.SetLabel(max_rotation > 0 ? "3° rotated image, rotation search ±6°"
                                  : "3° rotated image, no rotation search");
}
BENCHMARK(BM_Pattern_DecodeRotated)
    ->Name("BM_Pattern_Decode/250x250/rotated3")
    ->ArgNames({"max_rotation"})
    ->Arg(0)
    ->Arg(6)
    ->Unit(benchmark::kMillisecond);

void BM_Pattern_DecoderSetup(benchmark::State& state) {
  for (auto _ : state) {
    const PatternDecoder decoder(default_pattern(), {});
    benchmark::DoNotOptimize(decoder.correction_radius());
  }
}
BENCHMARK(BM_Pattern_DecoderSetup)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

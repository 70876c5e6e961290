/// Online command spotting (issue 18): cost per 30 Hz kinematics line of features + block
/// average + standardisation + token passing over 3 command HMMs and the 12-state null model,
/// and the synthetic study's detection figures as counters of the same run.
#include <benchmark/benchmark.h>

#include <memory>

#include "onlinesurg/gesture.hpp"

namespace {

using namespace onlinesurg::gesture;

/// The default study, run once: its figures and a trained spotter for the timing.
struct Setup {
  SpottingStudyResult study;
  std::unique_ptr<GestureSpotter> spotter;
  KinematicNormalizer normalizer;
  Eigen::MatrixXd stream;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup out;
    const SpottingStudyOptions o;
    out.study = run_spotting_study(o);
    // The timed spotter: the study's own network, one held-out user.
    SpotterOptions so = o.spotter;
    so.frame_s = o.features.decimation / 30.0;
    out.spotter = std::make_unique<GestureSpotter>(train_spotting_network(o), so);
    const SyntheticSurgeon test = random_surgeon(o.seed + 50, "X");
    out.normalizer =
        KinematicNormalizer::fit(synthesize_jigsaws_trial(test, 900, 10).columns, o.features);
    out.stream = synthesize_command_stream(test, 20, 2, 4, 7).columns;
    return out;
  }();
  return s;
}

void BM_Gesture_SpotStream(benchmark::State& state) {
  const Setup& s = setup();
  GestureSpotter& spotter = *s.spotter;
  std::size_t reports = 0;
  for (auto _ : state) {
    const auto r = spot_stream(spotter, s.normalizer, s.stream);
    reports = r.size();
    benchmark::DoNotOptimize(reports);
  }
  const auto lines = static_cast<double>(s.stream.rows());
  state.counters["lines"] = lines;
  state.counters["reports"] = static_cast<double>(reports);
  state.counters["flat_states"] = spotter.network().flat_states();
  state.counters["per_line"] = benchmark::Counter(
      lines, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  const SpottingScore& t = s.study.total;
  state.counters["study_commands"] = static_cast<double>(t.commands);
  state.counters["study_detected"] = static_cast<double>(t.detected);
  state.counters["study_detection_rate"] = t.detection_rate();
  state.counters["study_false_alarms"] = static_cast<double>(t.false_alarms);
  state.counters["study_manipulation_h"] = t.manipulation_s / 3600;
  state.counters["study_false_per_hour"] = t.false_alarms_per_hour();
  state.counters["study_mean_delay_s"] = t.mean_delay_s;
  state.counters["study_max_delay_s"] = t.max_delay_s;
  state.counters["study_us_per_line"] = 1e6 * s.study.seconds_per_sample;
  state.SetLabel("20 cycles, 3 commands + null");
}
BENCHMARK(BM_Gesture_SpotStream)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

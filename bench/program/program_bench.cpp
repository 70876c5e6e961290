/// The main job as a benchmark: the guided dissection program run to its end on simulated
/// devices (program::run_simulated_dissection), without the depth step and with it (the default
/// pattern on the simulated tissue). Counters carry what the run measured: the wall time of the
/// whole program, of the depth step, and the tail of the 1 kHz cutting tick against its 1 ms
/// budget, plus the errors the program scored, so the report (bench/onlinesurg_bench/program.py)
/// prints only numbers of this run.
#include <benchmark/benchmark.h>

#include <memory>

#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/program/simulated_run.hpp"
#include "onlinesurg/testing/data.hpp"

namespace {

using namespace onlinesurg;

void run_program(benchmark::State& state, std::shared_ptr<const pattern::Pattern> pattern) {
  program::SimulatedDissectionRun run;
  for (auto _ : state) {
    run = program::run_simulated_dissection({}, pattern);
    benchmark::ClobberMemory();  // (DoNotOptimize on a double member clobbered it with GCC 12)
  }
  if (run.final_state != "done") state.SkipWithError("the program did not reach done");
  const program::GuidedDissectionResult& r = run.result;
  state.counters["simulated_s"] = run.simulated_seconds;
  state.counters["depth_wall_s"] = r.steps[3].wall_s;
  state.counters["cut_wall_s"] = r.steps[4].wall_s;
  state.counters["tick_p50_us"] = run.cut_ticks.p50_us;
  state.counters["tick_p99_us"] = run.cut_ticks.p99_us;
  state.counters["tick_p999_us"] = run.cut_ticks.p999_us;
  state.counters["tick_max_us"] = run.cut_ticks.max_us;
  state.counters["ticks"] = static_cast<double>(run.cut_ticks.ticks);
  state.counters["servo_error_mm"] = r.servo_final_error_mm;
  state.counters["depth_bad_1px_percent"] = r.depth_metrics.bad_percent;
  state.counters["depth_rms_px"] = r.depth_metrics.rms;
  state.counters["cut_rms_mm"] = r.cut_rms_mm;
  state.counters["cut_max_mm"] = r.cut_max_mm;
}

void BM_Program_GuidedDissection(benchmark::State& state) { run_program(state, nullptr); }
BENCHMARK(BM_Program_GuidedDissection)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Program_GuidedDissectionWithDepth(benchmark::State& state) {
  static const auto pattern = std::make_shared<const pattern::Pattern>(
      pattern::read_pattern(testing::data_dir() / "pattern/pattern_125_7_8.png"));
  run_program(state, pattern);
}
BENCHMARK(BM_Program_GuidedDissectionWithDepth)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();

/// Tracking benchmarks on the synthetic PAL sequences (720×576, 250 frames, occlusion and exit):
/// frames/s of the hybrid tracker on one core, its tip error against the kinematic prediction
/// alone, the recovery delay after the instrument reappears, and OpenCV contrib's CSRT and KCF
/// trackers (started on the first frame's ground truth) in the same run. Rendering is not timed.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <opencv2/core.hpp>

#include "onlinesurg/tracking.hpp"
#include "peers.hpp"

namespace {
using namespace onlinesurg::tracking;
using onlinesurg::bench_tracking::thread_seconds;
using Clock = std::chrono::steady_clock;

const ShaftColor kColors[] = {ShaftColor::kDarkGrey, ShaftColor::kBlack, ShaftColor::kBlue,
                              ShaftColor::kMetallic, ShaftColor::kGreen};

SyntheticSequence make_sequence(ShaftColor color, bool joint_space = false) {
  SyntheticOptions options;
  options.color = color;
  options.joint_space = joint_space;
  return SyntheticSequence(options);
}

void run_sequence(benchmark::State& state, const SyntheticSequence& seq) {
  for (auto _ : state) {
    InstrumentTracker tracker;
    std::vector<double> tip, pred, end;
    std::vector<FrameResult> results;
    double seconds = 0.0, cpu = 0.0;
    for (int i = 0; i < seq.size(); ++i) {
      const cv::Mat frame = seq.render(i);
      const auto t0 = Clock::now();
      const double c0 = thread_seconds();
      FrameResult r = tracker.track(frame, seq.prediction(i));
      cpu += thread_seconds() - c0;
      seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      benchmark::DoNotOptimize(r);
      const SyntheticTruth& t = seq.truth(i);
      if (t.visible) {
        tip.push_back((r.tip - t.tip).norm());
        pred.push_back((r.predicted_tip - t.tip).norm());
        end.push_back((r.state.end() - t.state.end()).norm());
      }
      results.push_back(r);
    }
    state.SetIterationTime(seconds);
    // Frames from the instrument reappearing to the first good frame, worst over the gaps.
    int worst_recovery = 0;
    for (const auto& [first, last] : seq.invisible_intervals()) {
      if (last >= seq.size()) continue;
      int k = last;
      while (k < seq.size() && !results[static_cast<std::size_t>(k)].good()) ++k;
      worst_recovery = std::max(worst_recovery, k - last);
    }
    const ErrorStats a = error_stats(tip), b = error_stats(pred), c = error_stats(end);
    onlinesurg::bench_tracking::report_hybrid_run(state, seq.size(), seconds, cpu, a, b,
                                                  tracker.losses(), tracker.recoveries(),
                                                  worst_recovery);
    state.counters["end_mean_px"] = c.mean;
  }
}

void BM_Tracking_HybridSequence(benchmark::State& state) {
  const ShaftColor color = kColors[state.range(0)];
  state.SetLabel(to_string(color));
  run_sequence(state, make_sequence(color));
}

// The prediction from joint readings: forward kinematics (3.3)-(3.5) of a robot description whose
// base-to-base transform is off by 0.4 deg and 2 mm (SyntheticOptions::joint_space).
void BM_Tracking_JointSpaceSequence(benchmark::State& state) {
  const ShaftColor color = kColors[state.range(0)];
  state.SetLabel(to_string(color));
  run_sequence(state, make_sequence(color, true));
}
BENCHMARK(BM_Tracking_JointSpaceSequence)
    ->Name("BM_Tracking_JointSpaceSequence/720x576")
    ->Arg(0)
    ->Arg(3)
    ->Apply(onlinesurg::bench_tracking::one_sequence_run);

BENCHMARK(BM_Tracking_HybridSequence)
    ->Name("BM_Tracking_HybridSequence/720x576")
    ->DenseRange(0, 4)
    ->Apply(onlinesurg::bench_tracking::one_sequence_run);

void BM_Tracking_CcdFit(benchmark::State& state) {
  SyntheticOptions options;
  options.frames = 1;
  options.occlusion = false;
  const SyntheticSequence seq(options);
  const cv::Mat frame = seq.render(0);
  ShaftState start = seq.truth(0).state;
  start.tx += 8.0;
  start.ty -= 6.0;
  start.theta += 0.05;
  CcdFitter fitter;
  for (auto _ : state) benchmark::DoNotOptimize(fitter.fit(frame, start));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Tracking_CcdFit)->Name("BM_Tracking_CcdFit/720x576")->Unit(benchmark::kMicrosecond);

#ifdef ONLINESURG_HAVE_OPENCV_TRACKING
template <typename Make>
void run_peer(benchmark::State& state, Make make) {
  const SyntheticSequence seq = make_sequence(ShaftColor::kDarkGrey);
  onlinesurg::bench_tracking::run_peer(
      state, make, seq.size(), seq.truth(0).state.hx, [&](int i) { return seq.render(i); },
      [&](int i) -> std::optional<Eigen::Vector2d> {
        if (!seq.truth(i).visible) return std::nullopt;
        return seq.truth(i).tip;
      });
}

void BM_Tracking_OpenCvCsrt(benchmark::State& state) {
  run_peer(state, [] { return cv::TrackerCSRT::create(); });
}
BENCHMARK(BM_Tracking_OpenCvCsrt)
    ->Name("BM_Tracking_OpenCvCSRT/720x576/dark-grey")
    ->Apply(onlinesurg::bench_tracking::one_sequence_run);

void BM_Tracking_OpenCvKcf(benchmark::State& state) {
  run_peer(state, [] { return cv::TrackerKCF::create(); });
}
BENCHMARK(BM_Tracking_OpenCvKcf)
    ->Name("BM_Tracking_OpenCvKCF/720x576/dark-grey")
    ->Apply(onlinesurg::bench_tracking::one_sequence_run);
#endif

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, for us and the peers
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

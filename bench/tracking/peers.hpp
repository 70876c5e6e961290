/// What the flat (tracker_bench.cpp) and the rendered (rendered_bench.cpp) tracking benchmarks
/// share: the thread CPU clock and the one run of an OpenCV contrib peer (CSRT, KCF) over a
/// sequence, started on the first frame's ground-truth box around the tip, so both comparisons
/// set the peers up the same way.
#pragma once

#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <vector>

#include "onlinesurg/tracking/evaluation.hpp"

#ifdef ONLINESURG_HAVE_OPENCV_TRACKING
#include <opencv2/tracking.hpp>
#endif

namespace onlinesurg::bench_tracking {

/// The counters the bench report reads from a run of the hybrid tracker over `frames` frames in
/// `seconds` (wall, `cpu` CPU): rates, tip error statistics, the kinematic prediction's mean error
/// and the ratio, losses and recoveries, the worst recovery after an occlusion.
inline void report_hybrid_run(benchmark::State& state, int frames, double seconds, double cpu,
                              const tracking::ErrorStats& tip,
                              const tracking::ErrorStats& prediction, int losses, int recoveries,
                              int worst_recovery) {
  state.counters["fps"] = frames / seconds;
  state.counters["fps_cpu"] = frames / cpu;
  state.counters["tip_mean_px"] = tip.mean;
  state.counters["tip_median_px"] = tip.median;
  state.counters["tip_p95_px"] = tip.p95;
  state.counters["prediction_mean_px"] = prediction.mean;
  state.counters["improvement"] = prediction.mean / tip.mean;
  state.counters["losses"] = losses;
  state.counters["recoveries"] = recoveries;
  state.counters["worst_recovery_frames"] = worst_recovery;
  state.counters["frames"] = frames;
}

/// A whole sequence per run, timed by the run itself (SetIterationTime): one iteration, in ms.
/// For Benchmark::Apply.
inline void one_sequence_run(benchmark::internal::Benchmark* b) {
  b->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
}

/// CPU time of this thread: frames/s on one core even when the machine is shared.
inline double thread_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

#ifdef ONLINESURG_HAVE_OPENCV_TRACKING
/// One peer over `frames` frames. frame(i) gives frame i (not timed, so rendering is left out);
/// tip(i) the true tip pixel when the tip is visible in it. The box is a square of side
/// 4 · half_width around the first true tip (the trackers' templates need the shaft's context).
/// Sets the counters fps, fps_cpu, tip_mean_px/median/p95, failed_updates, frames.
template <typename Make, typename Frame, typename Tip>
void run_peer(benchmark::State& state, Make make, int frames, double half_width, Frame frame,
              Tip tip) {
  using Clock = std::chrono::steady_clock;
  for (auto _ : state) {
    cv::Ptr<cv::Tracker> tracker = make();
    const Eigen::Vector2d t0 = *tip(0);
    const int side = static_cast<int>(std::lround(4.0 * half_width));
    cv::Rect box(static_cast<int>(std::lround(t0.x())) - side / 2,
                 static_cast<int>(std::lround(t0.y())) - side / 2, side, side);
    double seconds = 0.0, cpu = 0.0;
    std::vector<double> errors;
    int failures = 0;
    for (int i = 0; i < frames; ++i) {
      const cv::Mat image = frame(i);
      const auto start = Clock::now();
      const double c0 = thread_seconds();
      if (i == 0) {
        tracker->init(image, box);
      } else if (!tracker->update(image, box)) {
        ++failures;
      }
      cpu += thread_seconds() - c0;
      seconds += std::chrono::duration<double>(Clock::now() - start).count();
      if (const std::optional<Eigen::Vector2d> t = tip(i)) {
        const Eigen::Vector2d centre(box.x + 0.5 * box.width, box.y + 0.5 * box.height);
        errors.push_back((centre - *t).norm());
      }
    }
    state.SetIterationTime(seconds);
    const tracking::ErrorStats a = tracking::error_stats(errors);
    state.counters["fps"] = frames / seconds;
    state.counters["fps_cpu"] = frames / cpu;
    state.counters["tip_mean_px"] = a.mean;
    state.counters["tip_median_px"] = a.median;
    state.counters["tip_p95_px"] = a.p95;
    state.counters["failed_updates"] = failures;
    state.counters["frames"] = frames;
  }
}
#endif

}  // namespace onlinesurg::bench_tracking

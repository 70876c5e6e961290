/// The hybrid tracker on ray-traced laparoscope sequences (sim::LaparoscopeSequence, issue 17):
/// five variants (plain = no highlights, specular + motion blur, smoke, a tissue fold passing over
/// the tip, a second instrument crossing in front of the tip), 250 PAL frames each through the
/// wide-angle lens, undistorted as `track DIR` does; mean/p95 tip error, the kinematic prediction's
/// error, the recovery after the occlusion, and frames/s of track() on one core; OpenCV contrib's
/// CSRT and KCF on the same frames (started on the first frame's ground-truth box around the tip).
/// Recovery: frames from the end of each occlusion until the tip error is within 10 px again.
/// Rendering is not timed; each variant is rendered once (1 sample per pixel,
/// ONLINESURG_BENCH_FRAMES overrides the 250 frames).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>

#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/tracking.hpp"
#include "peers.hpp"

namespace {
using namespace onlinesurg;
using bench_tracking::thread_seconds;
using Clock = std::chrono::steady_clock;

/// Tip error (px) below which a frame after an occlusion counts as recovered: the p95 goal of the
/// rendered sequences (bench/goals.json, tracking.rendered_tip_p95).
constexpr double kRecoveredPx = 10.0;
constexpr double kNotScored = std::numeric_limits<double>::infinity();

const char* const kVariants[] = {"plain", "specular-blur", "smoke", "occlusion", "crossing"};
constexpr int kVariantCount = 5;

/// One rendered variant, as the tracker sees it (undistorted frames, ideal-pixel truth).
struct Rendered {
  std::vector<cv::Mat> frames;
  std::vector<tracking::KinematicPrediction> kinematics;
  std::vector<sim::LaparoscopeTruth> truth;
  std::vector<std::pair<int, int>> occluded;
};

sim::LaparoscopeSequenceOptions variant_options(int v) {
  sim::LaparoscopeSequenceOptions o;
  const char* env = std::getenv("ONLINESURG_BENCH_FRAMES");
  o.frames = env ? std::max(1, std::atoi(env)) : 250;
  o.samples_per_side = 1;
  o.effects.specular = v != 0;
  if (v == 1) o.effects.motion_blur_subframes = 4;
  if (v == 2) o.effects.smoke = 0.5;
  if (v == 3) o.effects.occlusion = true;
  if (v == 4) o.second_instrument = sim::SecondInstrument{};  // crosses in the middle
  return o;
}

/// The current variant's frames (one variant in memory at a time: 250 PAL frames are 311 MB).
const Rendered& rendered(int v) {
  static int current = -1;
  static std::unique_ptr<Rendered> cache;
  if (current == v) return *cache;
  cache.reset();
  auto r = std::make_unique<Rendered>();
  const sim::LaparoscopeSequenceOptions o = variant_options(v);
  const sim::LaparoscopeSequence seq(o);
  const camera::PinholeCamera& lens = seq.camera();
  const camera::PinholeCamera ideal(lens.width(), lens.height(), lens.intrinsics());
  const tracking::FrameSource undistort = tracking::undistorted_frames(
      [&](std::size_t i) -> std::optional<cv::Mat> {
        return seq.render(static_cast<int>(i)).image;
      },
      lens);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < seq.size(); ++i) {
    const sim::LaparoscopeTruth& t = seq.truth(i);
    r->frames.push_back(*undistort(static_cast<std::size_t>(i)));
    const tracking::ShaftAxis axis{t.predicted_distal_end_mm, t.predicted_direction,
                                   o.instrument.shaft_radius_mm, o.instrument.model_length_mm,
                                   t.predicted_tip_mm};
    tracking::KinematicPrediction k;
    k.time_s = t.time_s;
    k.k1 = {nan, nan};
    if (const auto p = tracking::project_axis(axis, ideal, t.time_s)) k = *p;
    r->kinematics.push_back(k);
    r->truth.push_back(t);
  }
  r->occluded = seq.occluded_intervals();
  cache = std::move(r);
  current = v;
  return *cache;
}

void BM_Tracking_Rendered(benchmark::State& state) {
  const int v = static_cast<int>(state.range(0));
  state.SetLabel(kVariants[v]);
  const Rendered& r = rendered(v);
  const int n = static_cast<int>(r.frames.size());
  for (auto _ : state) {
    tracking::InstrumentTracker tracker;
    std::vector<double> tip, pred;
    std::vector<double> frame_error(static_cast<std::size_t>(n), kNotScored);
    double seconds = 0.0, cpu = 0.0;
    for (int i = 0; i < n; ++i) {
      const auto t0 = Clock::now();
      const double c0 = thread_seconds();
      const tracking::FrameResult f = tracker.track(r.frames[i], r.kinematics[i]);
      cpu += thread_seconds() - c0;
      seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      benchmark::DoNotOptimize(f);
      if (r.truth[i].visible) {
        tip.push_back((f.tip - r.truth[i].tip_ideal_px).norm());
        frame_error[static_cast<std::size_t>(i)] = tip.back();
        pred.push_back((f.predicted_tip - r.truth[i].tip_ideal_px).norm());
      }
    }
    state.SetIterationTime(seconds);
    // Frames from the end of each occlusion to the first frame whose tip error is within the
    // bound again (a frame reported good but still off does not count as recovered).
    int worst_recovery = 0;
    for (const auto& [first, last] : r.occluded) {
      int k = last;
      while (k < n && !(frame_error[static_cast<std::size_t>(k)] <= kRecoveredPx)) ++k;
      worst_recovery = std::max(worst_recovery, k - last);
    }
    const tracking::ErrorStats a = tracking::error_stats(tip), b = tracking::error_stats(pred);
    onlinesurg::bench_tracking::report_hybrid_run(state, n, seconds, cpu, a, b, tracker.losses(),
                                                  tracker.recoveries(), worst_recovery);
    state.counters["occlusions"] = static_cast<double>(r.occluded.size());
  }
}

#ifdef ONLINESURG_HAVE_OPENCV_TRACKING
template <typename Make>
void run_peer(benchmark::State& state, Make make) {
  const int v = static_cast<int>(state.range(0));
  state.SetLabel(kVariants[v]);
  const Rendered& r = rendered(v);
  bench_tracking::run_peer(
      state, make, static_cast<int>(r.frames.size()),
      tracking::state_from_prediction(r.kinematics[0]).hx,
      [&](int i) { return r.frames[static_cast<std::size_t>(i)]; },
      [&](int i) -> std::optional<Eigen::Vector2d> {
        const sim::LaparoscopeTruth& t = r.truth[static_cast<std::size_t>(i)];
        if (!t.visible) return std::nullopt;
        return t.tip_ideal_px;
      });
}
void BM_Tracking_RenderedCsrt(benchmark::State& state) {
  run_peer(state, [] { return cv::TrackerCSRT::create(); });
}
void BM_Tracking_RenderedKcf(benchmark::State& state) {
  run_peer(state, [] { return cv::TrackerKCF::create(); });
}
#endif

/// Hybrid, CSRT and KCF per variant, so each variant is rendered once.
void register_all() {
  for (int v = 0; v < kVariantCount; ++v) {
    benchmark::RegisterBenchmark("BM_Tracking_Rendered/720x576", BM_Tracking_Rendered)
        ->Arg(v)
        ->Apply(onlinesurg::bench_tracking::one_sequence_run);
#ifdef ONLINESURG_HAVE_OPENCV_TRACKING
    benchmark::RegisterBenchmark("BM_Tracking_RenderedCSRT/720x576", BM_Tracking_RenderedCsrt)
        ->Arg(v)
        ->Apply(onlinesurg::bench_tracking::one_sequence_run);
    benchmark::RegisterBenchmark("BM_Tracking_RenderedKCF/720x576", BM_Tracking_RenderedKcf)
        ->Arg(v)
        ->Apply(onlinesurg::bench_tracking::one_sequence_run);
#endif
  }
}

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core for the trackers (the renderer uses its own threads)
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

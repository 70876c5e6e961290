/// Middlebury accuracy and time, ours (census + BP / α-expansion) against OpenCV StereoSGBM and
/// StereoBM in the same run: bad pixels > 1 px over all pixels with known GT, invalid counted as
/// bad (peers' holes filled with the same fill_gaps as ours). Skips scenes whose data is absent
/// ($ONLINESURG_SHARED_DATA_DIR or the compiled-in path).
#include <benchmark/benchmark.h>

#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "onlinesurg/stereo.hpp"
#include "onlinesurg/testing/middlebury.hpp"

namespace {
using namespace onlinesurg;
using namespace onlinesurg::stereo;

using onlinesurg::testing::kMiddleburyScenes;
using onlinesurg::testing::load_middlebury;
using onlinesurg::testing::MiddleburyPair;

/// The scene of the benchmark's argument; without the shared data the benchmark is skipped.
std::optional<MiddleburyPair> load_or_skip(benchmark::State& state) {
  std::optional<MiddleburyPair> loaded = load_middlebury(kMiddleburyScenes[state.range(0)]);
  if (!loaded) state.SkipWithError("no Middlebury data");
  return loaded;
}

void report(benchmark::State& state, const cv::Mat& disparity, const cv::Mat& gt) {
  const DisparityMetrics m = evaluate_disparity(disparity, gt, 1.0);
  state.counters["bad_percent"] = m.bad_percent;
  state.counters["bad_half_px_percent"] = m.bad_half_px_percent;
  state.counters["rms_px"] = m.rms;
}

void BM_Stereo_Middlebury_Ours(benchmark::State& state, OptimizerType opt) {
  const auto& s = kMiddleburyScenes[state.range(0)];
  const std::optional<MiddleburyPair> loaded = load_or_skip(state);
  if (!loaded) return;
  const MiddleburyPair& d = *loaded;
  StereoOptions o;
  o.cost.num_disparities = s.labels;
  o.optimizer = opt;
  o.bp.record_energies = false;
  o.expansion.record_energies = false;
  StereoResult r;
  for (auto _ : state) r = compute_disparity({d.left, d.right, {}}, o);
  report(state, r.disparity, d.ground_truth);
  state.counters["energy"] = r.energy;
  state.SetLabel(s.name);
}

cv::Mat to_float_filled(const cv::Mat& fixed16) {
  cv::Mat f;
  fixed16.convertTo(f, CV_32F, 1.0 / 16);
  f.setTo(std::numeric_limits<float>::quiet_NaN(), fixed16 < 0);
  fill_gaps(f);
  return f;
}

void BM_Stereo_Middlebury_SGBM(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& s = kMiddleburyScenes[state.range(0)];
  const std::optional<MiddleburyPair> loaded = load_or_skip(state);
  if (!loaded) return;
  const MiddleburyPair& d = *loaded;
  const int nd = (s.labels + 15) / 16 * 16;
  auto sgbm = cv::StereoSGBM::create(0, nd, 3, 8 * 9 * 3, 32 * 9 * 3, 1, 0, 10, 100, 1,
                                     cv::StereoSGBM::MODE_HH);
  cv::Mat disp;
  for (auto _ : state) sgbm->compute(d.left, d.right, disp);
  report(state, to_float_filled(disp), d.ground_truth);
  state.SetLabel(s.name);
}

void BM_Stereo_Middlebury_BM(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& s = kMiddleburyScenes[state.range(0)];
  const std::optional<MiddleburyPair> loaded = load_or_skip(state);
  if (!loaded) return;
  const MiddleburyPair& d = *loaded;
  cv::Mat gl, gr, disp;
  cv::cvtColor(d.left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(d.right, gr, cv::COLOR_BGR2GRAY);
  auto bm = cv::StereoBM::create((s.labels + 15) / 16 * 16, 9);
  for (auto _ : state) bm->compute(gl, gr, disp);
  report(state, to_float_filled(disp), d.ground_truth);
  state.SetLabel(s.name);
}

BENCHMARK_CAPTURE(BM_Stereo_Middlebury_Ours, bp, OptimizerType::kBeliefPropagation)
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Stereo_Middlebury_Ours, gc, OptimizerType::kAlphaExpansion)
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Stereo_Middlebury_SGBM)
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_Stereo_Middlebury_BM)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();

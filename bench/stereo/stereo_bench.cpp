/// Dense stereo benchmarks: census + BP / α-expansion at 250×250×64 against OpenCV StereoSGBM and
/// StereoBM on the same synthetic pair, one core, in the same run; the whole pipeline at 640×480,
/// 720×576 (128 labels) and 1280×1024×256 on 1 and 2 threads against StereoSGBM HH and 3-way
/// (BM_Stereo_Scale_*; _Pipeline = the defaults, label-pruned BP from 96 labels on, label
/// "pruned"; _PipelineFullBP = the full-label path). Counters: fps, MB (peak RSS), user/system CPU
/// per frame.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "onlinesurg/stereo.hpp"
#include "onlinesurg/testing/images.hpp"

namespace {
using namespace onlinesurg::stereo;

struct Pair {
  cv::Mat left, right;
};

/// A textured slanted plane (disparity 10..50 px across the image), 8-bit grey.
Pair make_pair(int w, int h) {
  Pair p;
  onlinesurg::testing::smooth_noise(w, h, 7).convertTo(p.left, CV_8U);
  cv::Mat mapx(h, w, CV_32F), mapy(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      mapx.at<float>(y, x) = static_cast<float>(x + 10.0 + 40.0 * x / w);
      mapy.at<float>(y, x) = static_cast<float>(y);
    }
  cv::remap(p.left, p.right, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return p;
}

double peak_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

void count_fps(benchmark::State& state) {
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

StereoOptions options_for(int labels, OptimizerType opt) {
  StereoOptions o;
  o.cost.num_disparities = labels;
  o.optimizer = opt;
  o.bp.record_energies = false;
  o.expansion.record_energies = false;
  o.threads = 1;  // one core (the CPU time counted is the benchmark thread's)
  return o;
}

/// The optimiser alone on the left view (cost volume built outside the loop).
void BM_Stereo_BP(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1)),
            L = static_cast<int>(state.range(2));
  const Pair p = make_pair(w, h);
  StereoOptions o = options_for(L, OptimizerType::kBeliefPropagation);
  const MrfProblem problem = build_problem({p.left, p.right, {}}, o);
  const BeliefPropagation bp(o.bp);
  for (auto _ : state) benchmark::DoNotOptimize(bp.minimize(problem).energy);
  count_fps(state);
}

/// The optimiser alone with one BP kernel (0 reference, 1 SSE2, 2 AVX2, 3 AVX-512BW); skipped
/// when the CPU lacks it. Same problem and options as BM_Stereo_BP.
void BM_Stereo_BPKernel(benchmark::State& state) {
  const BpKernel kernels[] = {BpKernel::kReference, BpKernel::kSse2, BpKernel::kAvx2,
                              BpKernel::kAvx512};
  const BpKernel k = kernels[state.range(0)];
  if (!bp_kernel_supported(k)) {
    state.SkipWithError("kernel not supported by this CPU");
    return;
  }
  const Pair p = make_pair(250, 250);
  StereoOptions o = options_for(64, OptimizerType::kBeliefPropagation);
  o.bp.kernel = k;
  const MrfProblem problem = build_problem({p.left, p.right, {}}, o);
  const BeliefPropagation bp(o.bp);
  for (auto _ : state) benchmark::DoNotOptimize(bp.minimize(problem).energy);
  state.SetLabel(to_string(k));
}

/// The census cost volume + edge weights alone (build_problem).
void BM_Stereo_CensusVolume(benchmark::State& state) {
  const Pair p = make_pair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const StereoOptions o =
      options_for(static_cast<int>(state.range(2)), OptimizerType::kBeliefPropagation);
  for (auto _ : state)
    benchmark::DoNotOptimize(build_problem({p.left, p.right, {}}, o).unary.cost.data());
}

/// Census cost volume + BP on the left view (one frame of the depth stream) with `levels` ×
/// `iterations` (0 keeps the defaults); the label names the BP kernel used.
void census_bp(benchmark::State& state, int levels, int iterations) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1)),
            L = static_cast<int>(state.range(2));
  const Pair p = make_pair(w, h);
  StereoOptions o = options_for(L, OptimizerType::kBeliefPropagation);
  if (levels > 0) o.bp.levels = levels;
  if (iterations > 0) o.bp.iterations = iterations;
  const BeliefPropagation bp(o.bp);
  for (auto _ : state) {
    const MrfProblem problem = build_problem({p.left, p.right, {}}, o);
    benchmark::DoNotOptimize(bp.minimize(problem).energy);
  }
  count_fps(state);
  state.SetLabel(to_string(bp.kernel_for(build_problem({p.left, p.right, {}}, o))));
}

void BM_Stereo_CensusBP(benchmark::State& state) {
  census_bp(state, 0, 0);
  state.counters["peak_MB"] = peak_mb();
}

/// The same with 5 levels × 4 iterations (on Middlebury: +0.16 % bad pixels on tsukuba, +0.05 %
/// venus).
void BM_Stereo_CensusBPFast(benchmark::State& state) { census_bp(state, 5, 4); }

void BM_Stereo_CensusExpansion(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1)),
            L = static_cast<int>(state.range(2));
  const Pair p = make_pair(w, h);
  StereoOptions o = options_for(L, OptimizerType::kAlphaExpansion);
  const AlphaExpansion gc(o.expansion);
  double e = 0;
  for (auto _ : state) {
    const MrfProblem problem = build_problem({p.left, p.right, {}}, o);
    e = gc.minimize(problem).energy;
    benchmark::DoNotOptimize(e);
  }
  count_fps(state);
}

/// The full pipeline (both views, LR check, speckles, gap fill).
void BM_Stereo_PipelineBP(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1)),
            L = static_cast<int>(state.range(2));
  const Pair p = make_pair(w, h);
  const StereoOptions o = options_for(L, OptimizerType::kBeliefPropagation);
  for (auto _ : state)
    benchmark::DoNotOptimize(compute_disparity({p.left, p.right, {}}, o).invalid_pixels);
  count_fps(state);
}

/// An OpenCV matcher on the same pair, one thread.
void opencv_matcher(benchmark::State& state, const cv::Ptr<cv::StereoMatcher>& matcher) {
  const Pair p = make_pair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat disp;
  for (auto _ : state) {
    matcher->compute(p.left, p.right, disp);
    benchmark::DoNotOptimize(disp.data);
  }
  count_fps(state);
}

int opencv_disparities(const benchmark::State& state) {
  return (static_cast<int>(state.range(2)) + 15) / 16 * 16;
}

void opencv_sgbm(benchmark::State& state, int mode) {
  cv::setNumThreads(1);
  opencv_matcher(state, cv::StereoSGBM::create(0, opencv_disparities(state), 3, 8 * 9, 32 * 9, 1, 0,
                                               10, 100, 1, mode));
}

void BM_Stereo_OpenCVSGBM(benchmark::State& state) { opencv_sgbm(state, cv::StereoSGBM::MODE_HH); }

void BM_Stereo_OpenCVSGBM_SGBM(benchmark::State& state) {
  opencv_sgbm(state, cv::StereoSGBM::MODE_SGBM);
}

void BM_Stereo_OpenCVBM(benchmark::State& state) {
  cv::setNumThreads(1);
  opencv_matcher(state, cv::StereoBM::create(opencv_disparities(state), 9));
}

/// User and system CPU seconds of the whole process so far.
std::pair<double, double> process_cpu() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto sec = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  return {sec(u.ru_utime), sec(u.ru_stime)};
}

/// Counters of the scale cases: user / system CPU per frame (the whole process, all threads),
/// the system share, fps and peak RSS (the process's peak so far: the cases run in increasing
/// size, so it is this case's unless an earlier, larger one ran).
void scale_counters(benchmark::State& state, std::pair<double, double> before, int threads) {
  const auto after = process_cpu();
  const double n = std::max<double>(1.0, static_cast<double>(state.iterations()));
  const double user = (after.first - before.first) / n, sys = (after.second - before.second) / n;
  state.counters["user_ms"] = 1000 * user;
  state.counters["sys_ms"] = 1000 * sys;
  state.counters["sys_pct"] = user > 0 ? 100 * sys / user : 0.0;
  state.counters["peak_MB"] = peak_mb();
  state.counters["threads"] = threads;
  count_fps(state);
}

/// The whole pipeline (both views, LR check, speckles, gap fill) at endoscope scale, as a video
/// loop runs it: one StereoWorkspace kept across frames, `threads` threads (args w, h, L,
/// threads). CPU time is the process's (all threads).
void scale_pipeline(benchmark::State& state, LabelPruningMode pruning) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1)),
            L = static_cast<int>(state.range(2)), threads = static_cast<int>(state.range(3));
  const Pair p = make_pair(w, h);
  StereoOptions o = options_for(L, OptimizerType::kBeliefPropagation);
  o.bp.record_energies = true;  // as the CLI runs it (it prints the energies)
  o.threads = threads;
  o.pruning.mode = pruning;
  o.max_cost_volume = std::max<std::uint64_t>(o.max_cost_volume, 1ULL * w * h * L);
  StereoWorkspace ws;
  (void)compute_disparity({p.left, p.right, {}}, o, ws);  // sizes the workspace (first frame)
  const auto before = process_cpu();
  for (auto _ : state)
    benchmark::DoNotOptimize(compute_disparity({p.left, p.right, {}}, o, ws).invalid_pixels);
  scale_counters(state, before, threads);
  state.SetLabel(uses_label_pruning(o, false) ? "pruned" : "full");
}

/// The defaults: label-pruned BP from 96 labels on (pruned_bp.hpp).
void BM_Stereo_Scale_Pipeline(benchmark::State& state) {
  scale_pipeline(state, LabelPruningMode::kAuto);
}
/// The full-label path at every size (registered after the default: its larger peak RSS would
/// mask the default's).
void BM_Stereo_Scale_PipelineFullBP(benchmark::State& state) {
  scale_pipeline(state, LabelPruningMode::kOff);
}

/// OpenCV StereoSGBM (mode HH or 3-way) on the same pair and labels, `threads` OpenCV threads.
void scale_sgbm(benchmark::State& state, int mode) {
  const int threads = static_cast<int>(state.range(3));
  cv::setNumThreads(threads);
  const Pair p = make_pair(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto sgbm = cv::StereoSGBM::create(0, opencv_disparities(state), 3, 8 * 9, 32 * 9, 1, 0, 10,
                                           100, 1, mode);
  cv::Mat disp;
  sgbm->compute(p.left, p.right, disp);
  const auto before = process_cpu();
  for (auto _ : state) {
    sgbm->compute(p.left, p.right, disp);
    benchmark::DoNotOptimize(disp.data);
  }
  scale_counters(state, before, threads);
  cv::setNumThreads(1);
}

void BM_Stereo_Scale_OpenCVSGBM_HH(benchmark::State& state) {
  scale_sgbm(state, cv::StereoSGBM::MODE_HH);
}
void BM_Stereo_Scale_OpenCVSGBM_3WAY(benchmark::State& state) {
  scale_sgbm(state, cv::StereoSGBM::MODE_SGBM_3WAY);
}

#define STEREO_SIZE ->Args({250, 250, 64})->Unit(benchmark::kMillisecond)->MinTime(1.0)
BENCHMARK(BM_Stereo_CensusBP)->Name("BM_Stereo_CensusBP/250x250x64") STEREO_SIZE;
BENCHMARK(BM_Stereo_CensusBPFast)->Name("BM_Stereo_CensusBP_5x4/250x250x64") STEREO_SIZE;
BENCHMARK(BM_Stereo_BP)->Name("BM_Stereo_BP/250x250x64") STEREO_SIZE;
BENCHMARK(BM_Stereo_CensusVolume)->Name("BM_Stereo_CensusVolume/250x250x64") STEREO_SIZE;
BENCHMARK(BM_Stereo_BPKernel)
    ->Name("BM_Stereo_BPKernel/250x250x64")
    ->DenseRange(0, 3)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.3);
BENCHMARK(BM_Stereo_CensusExpansion)
    ->Name("BM_Stereo_CensusExpansion/250x250x64")
    ->Args({250, 250, 64})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK(BM_Stereo_PipelineBP)->Name("BM_Stereo_PipelineBP/250x250x64") STEREO_SIZE;
BENCHMARK(BM_Stereo_OpenCVSGBM)->Name("BM_Stereo_OpenCVSGBM_HH/250x250x64") STEREO_SIZE;
BENCHMARK(BM_Stereo_OpenCVSGBM_SGBM)->Name("BM_Stereo_OpenCVSGBM/250x250x64") STEREO_SIZE;
BENCHMARK(BM_Stereo_OpenCVBM)->Name("BM_Stereo_OpenCVBM/250x250x64") STEREO_SIZE;

// Endoscope scale: VGA and PAL at 128 labels, 1 and 2 threads, ours and the peers in one run;
// HD 1280x1024x256 (about 3 GB with the current full-resolution messages) one frame each.
#define STEREO_SCALE(fn, label)              \
  BENCHMARK(fn)                              \
      ->Name(label)                          \
      ->ArgNames({"w", "h", "L", "threads"}) \
      ->Args({640, 480, 128, 1})             \
      ->Args({640, 480, 128, 2})             \
      ->Args({720, 576, 128, 1})             \
      ->Args({720, 576, 128, 2})             \
      ->Unit(benchmark::kMillisecond)        \
      ->MeasureProcessCPUTime()              \
      ->UseRealTime()                        \
      ->MinTime(1.0);                        \
  BENCHMARK(fn)                              \
      ->Name(label)                          \
      ->ArgNames({"w", "h", "L", "threads"}) \
      ->Args({1280, 1024, 256, 1})           \
      ->Args({1280, 1024, 256, 2})           \
      ->Unit(benchmark::kMillisecond)        \
      ->MeasureProcessCPUTime()              \
      ->UseRealTime()                        \
      ->Iterations(1)
STEREO_SCALE(BM_Stereo_Scale_Pipeline, "BM_Stereo_Scale_Pipeline");
STEREO_SCALE(BM_Stereo_Scale_PipelineFullBP, "BM_Stereo_Scale_PipelineFullBP");
STEREO_SCALE(BM_Stereo_Scale_OpenCVSGBM_HH, "BM_Stereo_Scale_OpenCVSGBM_HH");
STEREO_SCALE(BM_Stereo_Scale_OpenCVSGBM_3WAY, "BM_Stereo_Scale_OpenCVSGBM_3WAY");

}  // namespace

BENCHMARK_MAIN();

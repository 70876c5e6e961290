/// α-expansion at teddy scale (issue 16): the optimiser alone on one view's energy (3.49), cost
/// volume built outside the timed loop. Energies: a teddy-sized synthetic scene (450×375, 60
/// labels: slanted background and fronto-parallel objects, census costs, image edge weights as the
/// CLI builds them), Middlebury tsukuba and venus (teddy's size) when the shared data hold them.
/// Counters: energy reached, cycles, and the CPU seconds of one minimisation (the benchmark's CPU
/// time).
#include <benchmark/benchmark.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "onlinesurg/io/image.hpp"
#include "onlinesurg/stereo.hpp"
#include "onlinesurg/testing/images.hpp"
#include "onlinesurg/testing/middlebury.hpp"

namespace {
using namespace onlinesurg;
using namespace onlinesurg::stereo;

/// Left image: blurred uniform noise; right image: the left warped by a layered disparity field
/// (slanted plane 6..30 px, a box at 44 px, a disc at 57 px, a slanted box 32..40 px) plus
/// Gaussian noise of 3 grey levels, so occlusions and noise make the unary term imperfect.
std::pair<cv::Mat, cv::Mat> synthetic_teddy_pair(int w, int h) {
  const cv::Mat noise = onlinesurg::testing::smooth_noise(w, h, 16);
  auto disparity = [w, h](int x, int y) {
    const double cx = 0.7 * w, cy = 0.35 * h, r = 0.12 * w;
    if (std::hypot(x - cx, y - cy) < r) return 57.0;
    if (x > 0.1 * w && x < 0.4 * w && y > 0.5 * h && y < 0.9 * h) return 44.0;
    if (x > 0.5 * w && x < 0.9 * w && y > 0.65 * h) return 32.0 + 8.0 * (y - 0.65 * h) / (0.35 * h);
    return 6.0 + 24.0 * x / w;
  };
  cv::Mat mapx(h, w, CV_32F), mapy(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      mapx.at<float>(y, x) = static_cast<float>(x + disparity(x, y));
      mapy.at<float>(y, x) = static_cast<float>(y);
    }
  cv::Mat left, right;
  cv::remap(noise, right, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  cv::Mat n(h, w, CV_32F);
  cv::randn(n, 0.0, 3.0);
  right += n;
  noise.convertTo(left, CV_8U);
  right.convertTo(right, CV_8U);
  return {left, right};
}

/// The energy the CLI's `stereo --optimizer gc` minimises for the left view (census, truncated
/// linear smoothness, image edge weights).
MrfProblem problem_of(const cv::Mat& left, const cv::Mat& right, int labels) {
  StereoOptions o;
  o.cost.num_disparities = labels;
  o.optimizer = OptimizerType::kAlphaExpansion;
  return build_problem({left, right, {}}, o);
}

/// Energy 0: synthetic teddy-sized; 1: tsukuba (384×288, 16 labels); 2: venus (434×383, 20
/// labels, teddy's size) from the shared Middlebury data. Built once per energy.
const std::optional<MrfProblem>& energy_of(int which) {
  static std::optional<MrfProblem> cache[3];
  static bool built[3] = {};
  if (!built[which]) {
    built[which] = true;
    if (which == 0) {
      const auto [l, r] = synthetic_teddy_pair(450, 375);
      cache[0] = problem_of(l, r, 60);
    } else {
      const testing::MiddleburyScene& scene = testing::kMiddleburyScenes[which - 1];
      if (const auto pair = testing::load_middlebury(scene))
        cache[which] = problem_of(pair->left, pair->right, scene.labels);
    }
  }
  return cache[which];
}

const char* const kEnergyNames[] = {"synthetic 450x375x60", "tsukuba 384x288x16",
                                    "venus 434x383x20"};

/// Arguments: energy (0 synthetic, 1 tsukuba, 2 venus), path (0 the reference path = the code
/// before issue 16, 1 the fast path, 2 the fast path with fewest_switches). 0 and 1 reach the
/// same energy up to min-cut ties; 2 takes the other extreme cut of each move.
void BM_Expansion(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const bool reference = state.range(1) == 0;
  const bool fewest = state.range(1) == 2;
  const std::optional<MrfProblem>& problem = energy_of(which);
  if (!problem) {
    state.SkipWithError("no shared data for this scene");
    return;
  }
  AlphaExpansionOptions o;
  o.max_cycles = 8;  // the CLI's default --iterations
  o.record_energies = false;
  o.reference_path = reference;
  o.fewest_switches = fewest;
  const AlphaExpansion gc(o);
  OptimizerResult r;
  for (auto _ : state) r = gc.minimize(*problem);
  state.counters["energy"] = r.energy;
  state.counters["cycles"] = r.iterations;
  state.SetLabel(std::string(kEnergyNames[which]) + (reference ? " reference"
                                                     : fewest  ? " fast fewest_switches"
                                                               : " fast"));
}
BENCHMARK(BM_Expansion)
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}})
    ->ArgNames({"energy", "fast"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

/// What the GCP prior costs on top of the plain pipeline (issue 16: ≤ 20 %). A NanEye-sized pair
/// (250×250 px, 64 labels, a slanted textured plane) with GCPs as the pattern decoder gives them:
/// one per projected cell on a 4-px jittered grid over 80 % of the image (~3,100 GCPs, in the
/// range of the 3,498 decoded on the simulated tissue). Cases: the dense prior (3.57)-(3.59) alone,
/// adding its energy to the cost volume (the threshold form and the per-entry logarithm it
/// replaced), and the whole pipeline (both views + refinement) with and without GCPs.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "onlinesurg/stereo.hpp"

namespace {
using namespace onlinesurg::stereo;

constexpr int kW = 250, kH = 250, kLabels = 64;

double plane(double x, double y) { return 12.0 + 0.08 * x + 0.03 * y; }

struct Scene {
  StereoInput input;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    std::mt19937 rng(5);
    cv::Mat noise(kH, kW * 2, CV_32F);
    cv::randu(noise, 0, 255);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.0);
    cv::Mat left(kH, kW, CV_8UC1), right(kH, kW, CV_8UC1);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        left.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(noise.at<float>(y, x + 60));
        // right x_r sees left x with x - plane(x, y) = x_r
        const double xl = (x + 12.0 + 0.03 * y) / (1 - 0.08) + 60;
        const int x0 = static_cast<int>(xl);
        const double a = xl - x0;
        right.at<uint8_t>(y, x) =
            cv::saturate_cast<uint8_t>((1 - a) * noise.at<float>(y, x0) +
                                       a * noise.at<float>(y, std::min(x0 + 1, 2 * kW - 1)));
      }
    }
    std::uniform_real_distribution<double> jitter(-0.5, 0.5);
    std::vector<GroundControlPoint> gcps;
    for (double y = 0.1 * kH; y < 0.9 * kH; y += 4)
      for (double x = 0.1 * kW; x < 0.9 * kW + 20; x += 4) {
        const double gx = std::min(x + jitter(rng), kW - 1.0), gy = y + jitter(rng);
        gcps.push_back({gx, gy, plane(gx, gy), 1.0});
      }
    sc.input = {left, right, gcps};
    return sc;
  }();
  return s;
}

void BM_Stereo_GcpPrior_Propagate(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) {
    GcpPrior p = propagate_gcps(s.input.gcps, kW, kH, GcpOptions{});
    benchmark::DoNotOptimize(p.disparity.data);
  }
  state.counters["gcps"] = static_cast<double>(s.input.gcps.size());
}
BENCHMARK(BM_Stereo_GcpPrior_Propagate)->Unit(benchmark::kMillisecond);

/// The propagation as first written (a k-d tree query per pixel): the "before" of the tiles.
void BM_Stereo_GcpPrior_PropagateReference(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) {
    GcpPrior p = detail::propagate_gcps_reference(s.input.gcps, kW, kH, GcpOptions{});
    benchmark::DoNotOptimize(p.disparity.data);
  }
}
BENCHMARK(BM_Stereo_GcpPrior_PropagateReference)->Unit(benchmark::kMillisecond);

/// Adding the GCP energy to a fresh copy of the cost volume with `add` (the copy is not timed).
template <void (*add)(CostVolume&, const GcpPrior&, const GcpOptions&)>
void add_energy_loop(benchmark::State& state) {
  const Scene& s = scene();
  const GcpPrior p = propagate_gcps(s.input.gcps, kW, kH, GcpOptions{});
  CostOptions co;
  co.num_disparities = kLabels;
  const CostVolume base = compute_cost_volume(s.input.left, s.input.right, co);
  for (auto _ : state) {
    state.PauseTiming();
    CostVolume v = base;
    state.ResumeTiming();
    add(v, p, GcpOptions{});
    benchmark::DoNotOptimize(v.cost.data());
  }
}

/// The energy as first written (lround(λ ψ) per entry, a logarithm each): the "before".
void BM_Stereo_GcpPrior_AddEnergyReference(benchmark::State& state) {
  add_energy_loop<detail::add_gcp_energy_reference>(state);
}
BENCHMARK(BM_Stereo_GcpPrior_AddEnergyReference)->Unit(benchmark::kMillisecond);

void BM_Stereo_GcpPrior_AddEnergy(benchmark::State& state) {
  add_energy_loop<add_gcp_energy>(state);
}
BENCHMARK(BM_Stereo_GcpPrior_AddEnergy)->Unit(benchmark::kMillisecond);

/// The whole pipeline (both views, LR check, refinement), arg 1 with GCPs, 0 without.
void BM_Stereo_GcpPrior_Pipeline(benchmark::State& state) {
  const Scene& s = scene();
  StereoInput in = s.input;
  if (state.range(0) == 0) in.gcps.clear();
  StereoOptions o;
  o.cost.num_disparities = kLabels;
  for (auto _ : state) {
    StereoResult r = compute_disparity(in, o);
    benchmark::DoNotOptimize(r.disparity.data);
  }
  state.counters["gcps"] = static_cast<double>(in.gcps.size());
  state.SetLabel(state.range(0) ? "with_gcps" : "without_gcps");
}
BENCHMARK(BM_Stereo_GcpPrior_Pipeline)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

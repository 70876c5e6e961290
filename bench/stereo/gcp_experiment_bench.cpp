/// Fig. 3.20 in numbers: a simulated scene (binary pseudo-random pattern on a slanted plane, noise
/// σ = 0.16 of the grey range), AD cost, BP stopped after 4 and 8 iterations, with and without the
/// GCP prior, and census + GCP. Without the pattern decoder (issue 'pattern') the GCPs are taken
/// from the ground truth in clustered patches covering ~30 % of the image (Table 3.3 decodes 28-41
/// %). Counters: bad pixels > 1 px (%), RMS (px), energy; no refinement but speckle removal, as in
/// the text.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "onlinesurg/stereo.hpp"

namespace {
using namespace onlinesurg::stereo;

constexpr int kW = 250, kH = 250, kLabels = 32;

double truth(int x, int y) {
  return 8.0 + 12.0 * x / kW + 4.0 * y / kH;
}  // slanted plane, left pixels

struct Scene {
  cv::Mat left, right, gt;
  std::vector<GroundControlPoint> gcps;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    std::mt19937 rng(3);
    // Binary pattern of 2x2-pixel cells (projector at half the camera resolution), smoothed by the
    // optics.
    cv::Mat cells(kH / 2 + 40, kW / 2 + 40, CV_32F);
    std::bernoulli_distribution bit(0.5);
    for (int y = 0; y < cells.rows; ++y)
      for (int x = 0; x < cells.cols; ++x) cells.at<float>(y, x) = bit(rng) ? 0.8f : 0.2f;
    cv::Mat pattern;
    cv::resize(cells, pattern, cv::Size(), 2, 2, cv::INTER_NEAREST);
    cv::GaussianBlur(pattern, pattern, cv::Size(0, 0), 0.7);
    cv::Mat lf(kH, kW, CV_32F), rf(kH, kW, CV_32F);
    sc.gt = cv::Mat(kH, kW, CV_32F);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        lf.at<float>(y, x) = pattern.at<float>(y, x + 40);
        sc.gt.at<float>(y, x) = static_cast<float>(truth(x, y));
      }
    // Right pixel x_r sees the left point x with x - truth(x) = x_r (solved by fixed-point
    // iteration).
    for (int y = 0; y < kH; ++y)
      for (int xr = 0; xr < kW; ++xr) {
        double x = xr + truth(xr, y);
        for (int k = 0; k < 20; ++k)
          x = xr + truth(static_cast<int>(x), y) + 12.0 * (x - static_cast<int>(x)) / kW;
        const double px = x + 40;
        const int x0 = static_cast<int>(px);
        const double a = px - x0;
        rf.at<float>(y, xr) =
            static_cast<float>((1 - a) * pattern.at<float>(y, std::min(x0, pattern.cols - 1)) +
                               a * pattern.at<float>(y, std::min(x0 + 1, pattern.cols - 1)));
      }
    std::normal_distribution<float> noise(0.f, 0.16f);
    for (auto* m : {&lf, &rf}) {
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
          m->at<float>(y, x) = std::clamp(m->at<float>(y, x) + noise(rng), 0.f, 1.f);
    }
    lf.convertTo(sc.left, CV_8U, 255);
    rf.convertTo(sc.right, CV_8U, 255);
    // GCP clusters: 12 discs of radius 18 px at random places, every second pixel (the decoded
    // grid).
    std::uniform_int_distribution<int> cx(20, kW - 20), cy(20, kH - 20);
    for (int c = 0; c < 12; ++c) {
      const int x0 = cx(rng), y0 = cy(rng);
      for (int y = y0 - 18; y <= y0 + 18; y += 2)
        for (int x = x0 - 18; x <= x0 + 18; x += 2)
          if (x >= 0 && y >= 0 && x < kW && y < kH &&
              (x - x0) * (x - x0) + (y - y0) * (y - y0) <= 18 * 18)
            sc.gcps.push_back({double(x), double(y), std::round(truth(x, y)), 1.0});
    }
    return sc;
  }();
  return s;
}

void run(benchmark::State& state, CostType cost, int iterations, bool with_gcps) {
  const Scene& s = scene();
  StereoOptions o;
  o.cost.type = cost;
  o.cost.num_disparities = kLabels;
  if (cost == CostType::kAbsoluteDifference) {
    o.cost.truncation = 60;
    o.smoothness.lambda = 8;
    o.smoothness.truncation = 60;
    o.gcp.lambda = 30;
  }
  o.smoothness.edge_threshold = 0;
  o.bp.iterations = iterations;
  o.bp.levels = 1;  // iterations as in the text: no coarse-to-fine help
  o.refinement.left_right_check = false;
  o.refinement.fill_gaps = false;
  StereoResult r;
  for (auto _ : state)
    r = compute_disparity({s.left, s.right, with_gcps ? s.gcps : std::vector<GroundControlPoint>{}},
                          o);
  // Pixels whose match is inside the right image.
  cv::Mat gt = s.gt.clone();
  gt.colRange(0, 28).setTo(std::numeric_limits<float>::quiet_NaN());
  const DisparityMetrics m = evaluate_disparity(r.disparity, gt, 1.0);
  state.counters["bad_percent"] = m.bad_percent;
  state.counters["bad_half_px_percent"] = m.bad_half_px_percent;
  state.counters["rms_px"] = m.rms;
  state.counters["gcps"] = with_gcps ? static_cast<double>(s.gcps.size()) : 0.0;
  state.counters["bp_iterations"] = iterations;
  state.SetLabel(std::string(cost == CostType::kCensus ? "census" : "ad") + "_" +
                 std::to_string(iterations) + "it_" + (with_gcps ? "gcp" : "smoothness_only"));
}

BENCHMARK_CAPTURE(run, ad_4it_smoothness_only, CostType::kAbsoluteDifference, 4, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run, ad_8it_smoothness_only, CostType::kAbsoluteDifference, 8, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run, ad_4it_gcp, CostType::kAbsoluteDifference, 4, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run, ad_8it_gcp, CostType::kAbsoluteDifference, 8, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run, census_8it_smoothness_only, CostType::kCensus, 8, false)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(run, census_8it_gcp, CostType::kCensus, 8, true)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

// Undistortion of full pixel grids: onlinesurg's vectorised Newton against cv::undistortPoints,
// in the same run, on the NanEye-like wide-angle lens. Each benchmark reports the largest
// round-trip error |K·distort(x) − pixel| in px as the counter `max_err_px`.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>
#include <vector>

#include "onlinesurg/camera.hpp"

namespace {
using onlinesurg::camera::PinholeCamera;

PinholeCamera naneye(int width, int height) {
  const auto rig =
      onlinesurg::camera::read_stereo_rig(ONLINESURG_DATA_DIR "/calibration/naneye_stereo.yaml");
  return rig.left.resized(width, height);
}

std::vector<Eigen::Vector2d> grid(const PinholeCamera& cam) {
  std::vector<Eigen::Vector2d> pixels;
  for (int v = 0; v < cam.height(); ++v) {
    for (int u = 0; u < cam.width(); ++u) pixels.emplace_back(u, v);
  }
  return pixels;
}

double max_round_trip(const PinholeCamera& cam, const std::vector<Eigen::Vector2d>& pixels,
                      const std::vector<Eigen::Vector2d>& normalized) {
  double worst = 0.0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const double e = (cam.normalized_to_pixel(normalized[i]) - pixels[i]).norm();
    worst = std::max(worst, std::isfinite(e) ? e : 1e30);
  }
  return worst;
}

void BM_Camera_UndistortNewton(benchmark::State& state) {
  const PinholeCamera cam =
      naneye(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto pixels = grid(cam);
  std::vector<Eigen::Vector2d> distorted(pixels.size()), normalized(pixels.size());
  for (auto _ : state) {
    // K⁻¹ is part of the job, as in cv::undistortPoints.
    for (std::size_t i = 0; i < pixels.size(); ++i)
      distorted[i] = cam.pixel_to_distorted(pixels[i]);
    benchmark::DoNotOptimize(
        onlinesurg::camera::undistort_points(cam.distortion(), distorted, normalized));
    benchmark::ClobberMemory();
  }
  state.counters["max_err_px"] = max_round_trip(cam, pixels, normalized);
  state.counters["w"] = static_cast<double>(state.range(0));
  state.counters["h"] = static_cast<double>(state.range(1));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(pixels.size()));
}

void BM_Camera_UndistortFixedPoint(benchmark::State& state) {
  const PinholeCamera cam =
      naneye(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto pixels = grid(cam);
  std::vector<Eigen::Vector2d> distorted(pixels.size()), normalized(pixels.size());
  const onlinesurg::camera::UndistortOptions options{
      .method = onlinesurg::camera::UndistortMethod::kFixedPoint, .max_iterations = 200};
  for (auto _ : state) {
    for (std::size_t i = 0; i < pixels.size(); ++i)
      distorted[i] = cam.pixel_to_distorted(pixels[i]);
    benchmark::DoNotOptimize(
        onlinesurg::camera::undistort_points(cam.distortion(), distorted, normalized, options));
  }
  state.counters["max_err_px"] = max_round_trip(cam, pixels, normalized);
  state.counters["w"] = static_cast<double>(state.range(0));
  state.counters["h"] = static_cast<double>(state.range(1));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(pixels.size()));
}

void opencv_undistort(benchmark::State& state, const cv::TermCriteria& criteria) {
  const PinholeCamera cam =
      naneye(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const auto pixels = grid(cam);
  std::vector<cv::Point2d> in;
  for (const auto& p : pixels) in.emplace_back(p.x(), p.y());
  cv::Mat K(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) K.at<double>(r, c) = cam.K()(r, c);
  }
  const auto coeffs = cam.distortion().coefficients();
  const std::vector<double> D(coeffs.begin(), coeffs.end());
  std::vector<cv::Point2d> out;
  for (auto _ : state) {
    cv::undistortPoints(in, out, K, D, cv::noArray(), cv::noArray(), criteria);
    benchmark::DoNotOptimize(out.data());
  }
  std::vector<Eigen::Vector2d> normalized;
  for (const auto& p : out) normalized.emplace_back(p.x, p.y);
  state.counters["max_err_px"] = max_round_trip(cam, pixels, normalized);
  state.counters["w"] = static_cast<double>(state.range(0));
  state.counters["h"] = static_cast<double>(state.range(1));
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(pixels.size()));
}

// OpenCV's default: 5 fixed-point iterations.
void BM_Camera_UndistortOpenCVDefault(benchmark::State& state) {
  opencv_undistort(state, cv::TermCriteria(cv::TermCriteria::COUNT, 5, 0.01));
}
// OpenCV iterated until it is as accurate as it gets.
void BM_Camera_UndistortOpenCVTight(benchmark::State& state) {
  opencv_undistort(state,
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-15));
}

void grids(benchmark::internal::Benchmark* b) {
  b->Args({250, 250})->Args({720, 576})->ArgNames({"w", "h"})->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_Camera_UndistortNewton)->Apply(grids);
BENCHMARK(BM_Camera_UndistortOpenCVDefault)->Apply(grids);
BENCHMARK(BM_Camera_UndistortOpenCVTight)->Apply(grids);
BENCHMARK(BM_Camera_UndistortFixedPoint)->Apply(grids);

}  // namespace

BENCHMARK_MAIN();

/// Rendering speed of the simulator: a 250×250 NanEye stereo pair with projector, 4 rays/px
/// (goal: tissue scene ≤ 100 ms on 2 cores), the ray-table set-up, and the bare ray casting as
/// the floor the full pipeline is compared with.
#include <benchmark/benchmark.h>

#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/projector.hpp"
#include "onlinesurg/sim/renderer.hpp"
#include "onlinesurg/sim/rig.hpp"

namespace {
using namespace onlinesurg::sim;

const Scene& scene_of(SceneKind kind) {
  static Scene plane = make_scene({.kind = SceneKind::kPlane});
  static Scene tissue = make_scene({.kind = SceneKind::kTissue});
  return kind == SceneKind::kPlane ? plane : tissue;
}

void render(benchmark::State& state, SceneKind kind) {
  const onlinesurg::camera::StereoRig rig = naneye_stereo_rig();
  RenderOptions options{.samples_per_pixel = 4, .threads = static_cast<int>(state.range(0))};
  options.sensor.noise_sigma = 0.15;
  const StereoRenderer renderer(rig, options);
  const Projector projector =
      Projector::with_camera_lens(rig.left, random_binary_pattern(125, 125, 1));
  const Scene& scene = scene_of(kind);
  std::size_t rays = 0;
  for (auto _ : state) {
    const StereoFrame frame = renderer.render(scene, &projector);
    rays += frame.summary.camera_rays + frame.summary.shadow_rays + frame.summary.truth_rays;
    benchmark::DoNotOptimize(frame.left.image.data);
  }
  state.counters["rays_per_s"] =
      benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_frame"] =
      static_cast<double>(rays) / static_cast<double>(state.iterations());
  state.counters["render_threads"] = options.threads;
}

void BM_Sim_RenderStereo_Tissue(benchmark::State& state) { render(state, SceneKind::kTissue); }
void BM_Sim_RenderStereo_Plane(benchmark::State& state) { render(state, SceneKind::kPlane); }

/// Primary rays only (no shading, no shadow rays, no ground truth), one thread: the cost floor.
/// range(0) = 0: one intersect() call per ray; 1: intersect_batch() per image row (as render()).
void BM_Sim_TraceOnly_Tissue(benchmark::State& state) {
  const onlinesurg::camera::StereoRig rig = naneye_stereo_rig();
  const StereoRenderer renderer(rig, {.samples_per_pixel = 4, .threads = 1});
  const Scene& scene = scene_of(SceneKind::kTissue);
  std::vector<Eigen::Vector3d> directions;
  for (int r = 0; r < 250; ++r) {
    for (int c = 0; c < 250; ++c) {
      for (const auto& d : renderer.sample_directions(0, c, r)) directions.push_back(d);
    }
  }
  const bool batch = state.range(0) == 1;
  const std::size_t row = 250 * 4;
  std::vector<std::optional<Hit>> hits(row);
  for (auto _ : state) {
    std::size_t count = 0;
    for (int view = 0; view < 2; ++view) {
      const Eigen::Vector3d origin(1.2 * view, 0.0, 0.0);
      if (batch) {
        const std::vector<Eigen::Vector3d> origins(row, origin);
        for (std::size_t start = 0; start < directions.size(); start += row) {
          scene.intersect_batch(origins, std::span(directions).subspan(start, row), 0.0, hits);
          for (const auto& h : hits) count += h ? 1 : 0;
        }
      } else {
        for (const auto& d : directions)
          count += scene.intersect(origin, d, 0.0).has_value() ? 1 : 0;
      }
    }
    benchmark::DoNotOptimize(count);
  }
  state.counters["rays_per_s"] = benchmark::Counter(
      static_cast<double>(2 * directions.size() * state.iterations()), benchmark::Counter::kIsRate);
  state.counters["rays_per_frame"] = static_cast<double>(2 * directions.size());
  state.counters["render_threads"] = 1;
  state.counters["batch"] = batch ? 1 : 0;
}

void BM_Sim_BuildRayTables(benchmark::State& state) {
  const onlinesurg::camera::StereoRig rig = naneye_stereo_rig();
  for (auto _ : state) {
    const StereoRenderer renderer(rig, {.samples_per_pixel = 4, .threads = 1});
    benchmark::DoNotOptimize(&renderer);
  }
}

void BM_Sim_BuildTissueScene(benchmark::State& state) {
  for (auto _ : state) {
    const Scene scene = make_scene({.kind = SceneKind::kTissue});
    benchmark::DoNotOptimize(&scene);
  }
}

}  // namespace

BENCHMARK(BM_Sim_RenderStereo_Tissue)
    ->Name("BM_Sim_RenderStereo/tissue/250x250x4/threads")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Sim_RenderStereo_Plane)
    ->Name("BM_Sim_RenderStereo/plane/250x250x4/threads")
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Sim_TraceOnly_Tissue)
    ->Name("BM_Sim_TraceOnly/tissue/250x250x4/batch")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Sim_BuildRayTables)
    ->Name("BM_Sim_BuildRayTables/250x250x4")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Sim_BuildTissueScene)
    ->Name("BM_Sim_BuildScene/tissue/240x240")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();

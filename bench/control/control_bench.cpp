/// Control benchmarks: the 1 kHz haptic step, 10 s of guided cutting, the Fig. 4.7 servo simulation
/// and hand-eye calibration (Ceres vs OpenCV's five methods on the same noisy data). Accuracy
/// figures are exported as counters so bench/control/report.sh prints only what this run measured.
#include <benchmark/benchmark.h>

#include <numbers>

#include "onlinesurg/control.hpp"
#include "onlinesurg/core/se3.hpp"

namespace {

using namespace onlinesurg;
using namespace onlinesurg::control;

void BM_Control_HapticStep(benchmark::State& state) {
  const PlanarPath path = make_sine_path();
  HapticGuide guide(path);
  guide.engage({1, 0.5}, 0.6, {0, 0});
  HapticInput in;
  long k = 0;
  for (auto _ : state) {
    in.device_position = Eigen::Vector2d(0.003 * static_cast<double>(k % 20000), 0.0);
    in.has_vision = k % 40 == 0;
    in.vision_blade = Eigen::Vector2d(1 + 0.003 * static_cast<double>(k % 20000), 0.5);
    benchmark::DoNotOptimize(guide.step(in));
    ++k;
  }
}
BENCHMARK(BM_Control_HapticStep);

void BM_Control_CutSim10s(benchmark::State& state) {
  const CutMode mode = state.range(0) == 0 ? CutMode::kGuided : CutMode::kManual;
  CutSimulationResult r;
  for (auto _ : state) {
    r = simulate_cut({.mode = mode, .duration = 10.0, .sample_every = 100});
    benchmark::DoNotOptimize(r.lateral_rms);
  }
  state.SetLabel(mode == CutMode::kGuided ? "guided" : "manual");
}
BENCHMARK(BM_Control_CutSim10s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

/// Full 30 s Fig. 4.11 cut; accuracy after the approach as counters.
/// Arg 0: guided on the true path, 1: manual, 2: guided on the path re-extracted from the
/// rendered micro-camera image every vision frame.
void BM_Control_CutAccuracy(benchmark::State& state) {
  const CutMode mode = state.range(0) == 1 ? CutMode::kManual : CutMode::kGuided;
  CutSimulationResult r;
  for (auto _ : state)
    r = simulate_cut({.mode = mode, .path_from_image = state.range(0) == 2, .seed = 1});
  state.counters["lateral_rms_mm"] = r.lateral_rms;
  state.counters["lateral_rms_px"] = r.lateral_rms_px;
  state.counters["angle_rms_deg"] = r.angle_rms_deg;
  state.counters["max_force_N"] = r.max_force;
  state.counters["image_frames"] = static_cast<double>(r.image_frames);
  state.counters["image_failures"] = static_cast<double>(r.image_failures);
  state.counters["path_dev_rms_px"] = r.path_deviation_rms_px;
  state.counters["path_dev_max_px"] = r.path_deviation_max_px;
  state.SetLabel(state.range(0) == 1   ? "manual"
                 : state.range(0) == 2 ? "guided, image path"
                                       : "guided");
}
BENCHMARK(BM_Control_CutAccuracy)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_Control_InstrumentServoStep(benchmark::State& state) {
  const InstrumentServo servo;
  const Eigen::Isometry3d T =
      make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-5, 0, 0));
  const Eigen::Vector4d s(0.1, 0.05, 0.04, 0.05), g(0.0, 0.0, -0.05, 0.0);
  for (auto _ : state)
    benchmark::DoNotOptimize(servo.step(s, g, 80, 80, T, Eigen::Matrix3d::Identity(), 60));
}
BENCHMARK(BM_Control_InstrumentServoStep);

void BM_Control_ServoFig47(benchmark::State& state) {
  const ServoTask task = state.range(0) == 0 ? ServoTask::kInstrument : ServoTask::kCamera;
  ServoSimulationResult r;
  for (auto _ : state) r = simulate_servo({.task = task});
  state.counters["iterations_to_1px"] = r.iterations_to_1px;
  state.counters["final_error_px"] = r.final_error_px;
  state.counters["max_rcm_mm"] = r.max_rcm_distance;
  state.SetLabel(task == ServoTask::kInstrument ? "instrument" : "camera");
}
BENCHMARK(BM_Control_ServoFig47)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Control_HandEye(benchmark::State& state) {
  const auto method = static_cast<HandEyeMethod>(state.range(0));
  const Eigen::Isometry3d X = make_transform(
      rotation_from_rodrigues(Eigen::Vector3d(0.1, -0.3, 0.2)), Eigen::Vector3d(12, -4, 85));
  const Eigen::Isometry3d Y = make_transform(
      rotation_from_rodrigues(Eigen::Vector3d(0.0, 0.1, 1.2)), Eigen::Vector3d(400, 100, -50));
  std::vector<HandEyeData> sets;
  for (unsigned seed = 1; seed <= 10; ++seed)
    sets.push_back(make_synthetic_hand_eye(X, Y, {.seed = seed}));
  double rot = 0, trans = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    const HandEyeResult r = calibrate_hand_eye(sets[i % sets.size()], {.method = method});
    benchmark::DoNotOptimize(r.rms_residual);
    ++i;
  }
  for (const HandEyeData& d : sets) {  // accuracy over the same 10 data sets for every method
    const PoseError e = pose_error(calibrate_hand_eye(d, {.method = method}).T_gripper_cam, X);
    rot += e.rotation * 180.0 / std::numbers::pi / 10.0;
    trans += e.translation / 10.0;
  }
  state.counters["rot_err_deg"] = rot;
  state.counters["trans_err_mm"] = trans;
  state.SetLabel(to_string(method));
}
BENCHMARK(BM_Control_HandEye)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

/// Noise levels of the hand-eye accuracy comparison: σ (camera rotation rad, translation mm, robot
/// rotation rad, translation mm).
constexpr double kHandEyeNoise[][4] = {{1e-3, 0.15, 1e-4, 0.025},  // 0: half the default
                                       {2e-3, 0.3, 2e-4, 0.05},    // 1: default
                                       {4e-3, 0.6, 4e-4, 0.1},     // 2: twice the default
                                       {1e-3, 0.1, 1e-3, 0.2}};    // 3: robot as noisy as camera
constexpr int kHandEyeSets = 60;

/// Mean rotation/translation error of X over kHandEyeSets data sets (15 stations each) at one
/// noise level, for one method; Ceres is told the true σ. The same data for every method.
void BM_Control_HandEyeAccuracy(benchmark::State& state) {
  const auto level = static_cast<std::size_t>(state.range(0));
  const auto method = static_cast<HandEyeMethod>(state.range(1));
  const double* n = kHandEyeNoise[level];
  const Eigen::Isometry3d X = make_transform(
      rotation_from_rodrigues(Eigen::Vector3d(0.1, -0.3, 0.2)), Eigen::Vector3d(12, -4, 85));
  const Eigen::Isometry3d Y = make_transform(
      rotation_from_rodrigues(Eigen::Vector3d(0.0, 0.1, 1.2)), Eigen::Vector3d(400, 100, -50));
  double rot = 0, trans = 0, trans2 = 0;
  for (auto _ : state) {
    rot = trans = trans2 = 0;
    for (int seed = 1; seed <= kHandEyeSets; ++seed) {
      const HandEyeData d = make_synthetic_hand_eye(
          X, Y,
          {.camera_rotation_noise = n[0],
           .camera_translation_noise = n[1],
           .robot_rotation_noise = n[2],
           .robot_translation_noise = n[3],
           .seed = 1000u * static_cast<unsigned>(level) + static_cast<unsigned>(seed)});
      const HandEyeResult r = calibrate_hand_eye(d, {.method = method,
                                                     .camera_rotation_sigma = n[0],
                                                     .camera_translation_sigma = n[1],
                                                     .robot_rotation_sigma = n[2],
                                                     .robot_translation_sigma = n[3]});
      const PoseError e = pose_error(r.T_gripper_cam, X);
      rot += e.rotation * 180.0 / std::numbers::pi / kHandEyeSets;
      trans += e.translation / kHandEyeSets;
      trans2 += e.translation * e.translation / kHandEyeSets;
    }
  }
  state.counters["rot_err_deg"] = rot;
  state.counters["trans_err_mm"] = trans;
  state.counters["trans_rms_mm"] = std::sqrt(trans2);
  state.SetLabel(to_string(method));
}
BENCHMARK(BM_Control_HandEyeAccuracy)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2, 3, 4, 5}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

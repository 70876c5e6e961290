/// Control benchmarks: the 1 kHz haptic step, 10 s of guided cutting, the Fig. 4.7 servo simulation
/// and hand-eye calibration (Ceres vs OpenCV's five methods on the same noisy data). Accuracy
/// figures are exported as counters so the report (bench/onlinesurg_bench/control.py) prints only
/// what this run measured.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "onlinesurg/control.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/testing/predictor_bridge.hpp"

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

/// Tail latency of the haptic step: 10⁶ steps (1000 s of the 1 kHz loop, same input as
/// BM_Control_HapticStep), each timed with the steady clock; p50/p99/p99.99/max in ns as counters.
/// The times include one clock read (clock_ns: median of back-to-back reads, for reference).
void BM_Control_HapticStepLatency(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  constexpr std::size_t kSteps = 1'000'000;
  const PlanarPath path = make_sine_path();
  std::vector<double> ns(kSteps), clock_ns(kSteps / 100);
  for (auto _ : state) {
    HapticGuide guide(path);
    guide.engage({1, 0.5}, 0.6, {0, 0});
    HapticInput in;
    for (std::size_t k = 0; k < kSteps; ++k) {
      const auto i = static_cast<double>(k % 20000);
      in.device_position = Eigen::Vector2d(0.003 * i, 0.0);
      in.has_vision = k % 40 == 0;
      in.vision_blade = Eigen::Vector2d(1 + 0.003 * i, 0.5);
      const auto t0 = Clock::now();
      benchmark::DoNotOptimize(guide.step(in));
      const auto t1 = Clock::now();
      ns[k] = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
    for (double& c : clock_ns) {
      const auto t0 = Clock::now();
      const auto t1 = Clock::now();
      c = std::chrono::duration<double, std::nano>(t1 - t0).count();
    }
  }
  const auto quantile = [](std::vector<double>& v, double q) {
    const auto n = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), v.end());
    return v[n];
  };
  state.counters["p50_ns"] = quantile(ns, 0.5);
  state.counters["p99_ns"] = quantile(ns, 0.99);
  state.counters["p9999_ns"] = quantile(ns, 0.9999);
  state.counters["max_ns"] = *std::max_element(ns.begin(), ns.end());
  state.counters["clock_ns"] = quantile(clock_ns, 0.5);
  state.counters["steps"] = static_cast<double>(kSteps);
}
BENCHMARK(BM_Control_HapticStepLatency)->Unit(benchmark::kMillisecond)->Iterations(1);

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
/// rendered micro-camera image every vision frame, 3: guided with the blade held (zero-order)
/// between vision frames instead of the Kalman prediction.
void BM_Control_CutAccuracy(benchmark::State& state) {
  const CutMode mode = state.range(0) == 1 ? CutMode::kManual : CutMode::kGuided;
  CutSimulationResult r;
  CutSimulationOptions o{.mode = mode, .path_from_image = state.range(0) == 2, .seed = 1};
  o.guide.predict_between_frames = state.range(0) != 3;
  for (auto _ : state) r = simulate_cut(o);
  state.counters["lateral_rms_mm"] = r.lateral_rms;
  state.counters["lateral_rms_px"] = r.lateral_rms_px;
  state.counters["angle_rms_deg"] = r.angle_rms_deg;
  state.counters["max_force_N"] = r.max_force;
  state.counters["image_frames"] = static_cast<double>(r.image_frames);
  state.counters["image_failures"] = static_cast<double>(r.image_failures);
  state.counters["path_dev_rms_px"] = r.path_deviation_rms_px;
  state.counters["path_dev_max_px"] = r.path_deviation_max_px;
  const char* const labels[] = {"guided", "manual", "guided, image path", "guided, hold"};
  state.SetLabel(labels[state.range(0)]);
}
BENCHMARK(BM_Control_CutAccuracy)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->Iterations(1);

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
constexpr int kHandEyeSets = 150;

/// Errors of X for every method on the same kHandEyeSets data sets (15 stations each) at one
/// noise level; Ceres is told the true σ. Counters: mean rotation (deg) and translation (mm) per
/// method, and the paired difference Ceres − best OpenCV method (by mean) with its standard error.
void BM_Control_HandEyeAccuracy(benchmark::State& state) {
  const auto level = static_cast<std::size_t>(state.range(0));
  const double* n = kHandEyeNoise[level];
  const Eigen::Isometry3d X = make_transform(
      rotation_from_rodrigues(Eigen::Vector3d(0.1, -0.3, 0.2)), Eigen::Vector3d(12, -4, 85));
  const Eigen::Isometry3d Y = make_transform(
      rotation_from_rodrigues(Eigen::Vector3d(0.0, 0.1, 1.2)), Eigen::Vector3d(400, 100, -50));
  std::vector<std::array<double, 6>> rot(kHandEyeSets), trans(kHandEyeSets);
  for (auto _ : state) {
    for (int seed = 1; seed <= kHandEyeSets; ++seed) {
      const HandEyeData d = make_synthetic_hand_eye(
          X, Y,
          {.camera_rotation_noise = n[0],
           .camera_translation_noise = n[1],
           .robot_rotation_noise = n[2],
           .robot_translation_noise = n[3],
           .seed = 1000u * static_cast<unsigned>(level) + static_cast<unsigned>(seed)});
      for (int m = 0; m < 6; ++m) {
        const HandEyeResult r = calibrate_hand_eye(d, {.method = static_cast<HandEyeMethod>(m),
                                                       .camera_rotation_sigma = n[0],
                                                       .camera_translation_sigma = n[1],
                                                       .robot_rotation_sigma = n[2],
                                                       .robot_translation_sigma = n[3]});
        const PoseError e = pose_error(r.T_gripper_cam, X);
        rot[seed - 1][m] = e.rotation * 180.0 / std::numbers::pi;
        trans[seed - 1][m] = e.translation;
      }
    }
  }
  const char* names[] = {"ceres", "tsai", "park", "horaud", "andreff", "daniilidis"};
  double mr[6] = {}, mt[6] = {};
  for (int i = 0; i < kHandEyeSets; ++i) {
    for (int m = 0; m < 6; ++m)
      mr[m] += rot[i][m] / kHandEyeSets, mt[m] += trans[i][m] / kHandEyeSets;
  }
  for (int m = 0; m < 6; ++m) {
    state.counters[std::string(names[m]) + "_rot_deg"] = mr[m];
    state.counters[std::string(names[m]) + "_trans_mm"] = mt[m];
  }
  const int br = static_cast<int>(std::min_element(mr + 1, mr + 6) - mr);
  const int bt = static_cast<int>(std::min_element(mt + 1, mt + 6) - mt);
  auto paired = [&](const std::vector<std::array<double, 6>>& v, int best, double* mean,
                    double* se) {
    double s1 = 0, s2 = 0;
    for (const auto& row : v)
      s1 += row[0] - row[best], s2 += (row[0] - row[best]) * (row[0] - row[best]);
    *mean = s1 / kHandEyeSets;
    *se = std::sqrt((s2 / kHandEyeSets - *mean * *mean) / (kHandEyeSets - 1));
  };
  double m1, s1, m2, s2;
  paired(rot, br, &m1, &s1);
  paired(trans, bt, &m2, &s2);
  state.counters["best_rot"] = br;
  state.counters["best_trans"] = bt;
  state.counters["drot_mean_deg"] = m1;
  state.counters["drot_se_deg"] = s1;
  state.counters["dtrans_mean_mm"] = m2;
  state.counters["dtrans_se_mm"] = s2;
}
BENCHMARK(BM_Control_HandEyeAccuracy)
    ->DenseRange(0, 3)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

/// The 25 frames/s → 1 kHz bridge of the haptic loop: RMS of the blade estimate against the truth
/// for a blade moving along the Fig. 4.11 sine at 3 mm/s, vision noise 0.01 mm. Arg 0: hold
/// (zero-order), 1: Kalman prediction (the HapticGuide predictor).
void BM_Control_Bridge(benchmark::State& state) {
  const bool predict = state.range(0) == 1;
  double rms = 0;
  for (auto _ : state) rms = onlinesurg::testing::bridge_rms(predict, 3.0, 0.01);
  state.counters["rms_mm"] = rms;
  state.SetLabel(predict ? "kalman" : "hold");
}
BENCHMARK(BM_Control_Bridge)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

/// Gaze-contingent laparoscope alignment (A.3), 4 fixations; arg = τ in ms.
void BM_Control_Gaze(benchmark::State& state) {
  GazeSimulationOptions o;
  o.filter.tau = static_cast<double>(state.range(0)) * 1e-3;
  o.fixation_duration = std::max(4.0, 0.5 + 10.0 * o.filter.tau);
  GazeSimulationResult r;
  for (auto _ : state) r = simulate_gaze(o);
  state.counters["raw_jitter_px"] = r.raw_jitter_px;
  state.counters["filtered_jitter_px"] = r.filtered_jitter_px;
  state.counters["jitter_reduction"] = r.jitter_reduction;
  state.counters["white_noise_reduction"] = r.white_noise_reduction;
  state.counters["max_reaction_s"] = r.max_reaction_time;
  state.counters["max_final_error_px"] = r.max_final_error_px;
  state.counters["aligned"] = r.status == GazeSimulationStatus::kConverged ? 1 : 0;
  state.counters["fixation_s"] = o.fixation_duration;
  state.counters["tau_s"] = o.filter.tau;
}
BENCHMARK(BM_Control_Gaze)
    ->Arg(100)
    ->Arg(300)
    ->Arg(800)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

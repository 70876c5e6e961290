#include "onlinesurg/control/cut_simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {
namespace {
TEST(CutSimulation, KalmanBridgeBeatsHoldInTheLoop) {
  // The same guided cut, the blade estimate between frames predicted or held (zero-order).
  CutSimulationOptions o{.duration = 15.0, .seed = 3, .sample_every = 1};
  const CutSimulationResult kalman = simulate_cut(o);
  o.guide.predict_between_frames = false;
  const CutSimulationResult hold = simulate_cut(o);
  auto force_rms = [](const CutSimulationResult& r) {
    double s2 = 0;
    for (const CutSample& c : r.samples) s2 += c.force * c.force;
    return std::sqrt(s2 / static_cast<double>(r.samples.size()));
  };
  std::printf(
      "guided cut: lateral RMS Kalman %.4f mm, hold %.4f mm (x%.2f); force RMS Kalman %.4f N, hold "
      "%.4f N (x%.2f)\n",
      kalman.lateral_rms, hold.lateral_rms, hold.lateral_rms / kalman.lateral_rms,
      force_rms(kalman), force_rms(hold), force_rms(hold) / force_rms(kalman));
  // Hold lags mostly along the tangent, which the lateral error barely sees: a modest gain in the
  // loop (×1.29 measured), the large one is in the bridge itself (test above).
  EXPECT_GT(hold.lateral_rms, 1.15 * kalman.lateral_rms);
  EXPECT_GT(force_rms(hold), force_rms(kalman));
}

TEST(CutSimulation, GuidedMeetsAccuracyGoalsAndBeatsManual) {
  const CutSimulationResult guided = simulate_cut({.mode = CutMode::kGuided});
  const CutSimulationResult manual = simulate_cut({.mode = CutMode::kManual});
  EXPECT_LE(guided.lateral_rms, 0.05);
  EXPECT_LE(guided.angle_rms_deg, 1.0);
  EXPECT_GT(manual.lateral_rms, 3 * guided.lateral_rms);
  EXPECT_GT(manual.angle_rms_deg, 2 * guided.angle_rms_deg);
  EXPECT_LE(guided.max_force, guided.samples.empty() ? 0.0 : 3.0 + 1e-9);
  EXPECT_GT(guided.completed_length, 40.0);
}

TEST(CutSimulation, GuidedConvergesFromBothSides) {
  for (double offset : {1.5, -1.5}) {
    const CutSimulationResult r =
        simulate_cut({.mode = CutMode::kGuided, .duration = 12.0, .start_offset = offset});
    EXPECT_LE(r.lateral_rms, 0.05) << offset;
    EXPECT_GT(std::abs(r.samples.front().lateral_error), 1.0);
  }
}

TEST(CutSimulation, PathFromMicroCameraImageKeepsTheGoals) {
  // The guide follows the path re-extracted from the rendered micro-camera image every vision
  // frame (25 Hz) instead of the true path; same operator, same seed.
  const CutSimulationResult truth = simulate_cut({.duration = 12.0, .seed = 2});
  const CutSimulationResult image =
      simulate_cut({.duration = 12.0, .path_from_image = true, .seed = 2});
  EXPECT_EQ(image.image_frames, 300u);  // 12 s at 25 frames/s
  EXPECT_LE(image.image_failures, 3u);
  // The extracted path lies within a pixel of the truth (RMS), a few px at worst.
  EXPECT_LT(image.path_deviation_rms_px, 1.0);
  EXPECT_GT(image.path_deviation_rms_px, 0.0);
  EXPECT_LT(image.path_deviation_max_px, 5.0);
  EXPECT_EQ(truth.image_frames, 0u);
  // The blade follows what the camera sees: the lateral error grows by about the path error
  // but stays within the goal (≤ 0.05 mm) and on the structure.
  EXPECT_GT(image.lateral_rms, truth.lateral_rms);
  EXPECT_LT(image.lateral_rms, truth.lateral_rms + 1.5 * image.path_deviation_rms_px * 0.025);
  EXPECT_LE(image.lateral_rms, 0.05);
  EXPECT_LE(image.angle_rms_deg, 1.0);
  EXPECT_EQ(image.time_on_structure, 1.0);
  std::printf(
      "cut path from image: lateral RMS %.4f mm vs %.4f mm from the truth, path deviation "
      "%.3f px RMS, %.3f px max\n",
      image.lateral_rms, truth.lateral_rms, image.path_deviation_rms_px,
      image.path_deviation_max_px);
}

TEST(CutSimulation, RejectsInvalidOptions) {
  EXPECT_THROW((void)simulate_cut({.duration = -1}), InvalidArgument);
  EXPECT_THROW((void)simulate_cut({.path_from_image = true, .image_width = 8}), InvalidArgument);
  EXPECT_THROW((void)simulate_cut({.path_from_image = true, .image_height = 64}),
               InvalidArgument);  // the 60 px structure does not fit
  CutSimulationOptions o;
  o.guide.law.theta_a = 2.0;
  EXPECT_THROW((void)simulate_cut(o), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::control

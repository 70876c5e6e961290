#include "onlinesurg/adapters/simulated_devices.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/rig.hpp"
#include "onlinesurg/testing/data.hpp"

namespace onlinesurg::adapters {
namespace {

using namespace std::chrono_literals;

TEST(SimulatedStereoCamera, FramesAreTheRenderersAtTheFrameRate) {
  auto clock = std::make_shared<ManualClock>();
  auto scene = std::make_shared<sim::Scene>(sim::make_scene({.kind = sim::SceneKind::kTissue}));
  auto renderer = std::make_shared<sim::StereoRenderer>(
      sim::naneye_stereo_rig(),
      sim::RenderOptions{.samples_per_pixel = 1, .jitter = false, .threads = 1});
  // The default pattern projected, so that the images have structure.
  const cv::Mat pattern =
      io::read_image(testing::data_dir() / "pattern" / "pattern_125_7_8.png", io::ImageMode::kGray);
  auto projector = std::make_shared<sim::Projector>(
      sim::Projector::with_camera_lens(renderer->rig().left, pattern));
  SimulatedStereoCamera camera(scene, renderer, projector, {.frame_rate_hz = 25.0}, clock);
  const TimePoint start = clock->now();
  const Sample<StereoImages> first = camera.read();
  ASSERT_EQ(first.status, ReadStatus::kOk);
  EXPECT_EQ(first.sequence, 1u);
  EXPECT_EQ(first.stamp, start);
  const sim::StereoFrame reference = renderer->render(*scene, projector.get());
  EXPECT_EQ(cv::norm(first.value.left, reference.left.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(first.value.right, reference.right.image, cv::NORM_INF), 0.0);
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(first.value.left, &lo, &hi);
  EXPECT_GT(hi - lo, 50.0) << "the projected pattern is visible";
  clock->advance(20ms);  // within the 40 ms frame period: the same pair
  EXPECT_EQ(camera.read().sequence, 1u);
  clock->advance(110ms);  // t = 130 ms: frame 3 due, frames 1 and 2 (40, 80 ms) never read
  const Sample<StereoImages> later = camera.read();
  EXPECT_EQ(later.sequence, 4u);
  EXPECT_EQ(later.stamp, start + 120ms);
  EXPECT_DOUBLE_EQ(later.value.source_time_s, 0.12);
  EXPECT_EQ(camera.dropped_frames(), 2u);
  // A new scene shows from the next frame on: a plane instead of the tissue.
  auto plane = std::make_shared<sim::Scene>(sim::make_scene({.kind = sim::SceneKind::kPlane}));
  camera.set_scene(plane);
  clock->advance(40ms);
  const Sample<StereoImages> moved = camera.read();
  EXPECT_EQ(moved.sequence, 5u);
  const sim::StereoFrame plane_reference = renderer->render(*plane, projector.get());
  EXPECT_EQ(cv::norm(moved.value.left, plane_reference.left.image, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(moved.value.left, reference.left.image, cv::NORM_INF), 0.0);
  EXPECT_THROW(camera.set_scene(nullptr), InvalidArgument);
}

TEST(SimulatedHapticDevice, ReportsTheOperatorsStylusAndYieldsToFreshForceOnly) {
  auto clock = std::make_shared<ManualClock>();
  SimulatedHapticOptions o;
  o.cut.duration = 2.0;
  SimulatedHapticDevice device(o, clock);
  // The operator's path, from the same simulation.
  control::CutSimulationOptions cut = o.cut;
  cut.sample_every = 1;
  const control::CutSimulationResult run = control::simulate_cut(cut);
  clock->advance(500ms);  // sample 500 exactly
  const Sample<Eigen::Isometry3d> cp = device.measured_cp();
  EXPECT_EQ(cp.status, ReadStatus::kOk);
  EXPECT_NEAR((cp.value.translation().head<2>() - run.samples[500].device).norm(), 0.0, 1e-9);
  EXPECT_EQ(cp.value.translation().z(), 0.0);
  // A 1 N push along y for its 50 ms validity moves the stylus by compliance · f · 0.05 s.
  Vector6d wrench = Vector6d::Zero();
  wrench(1) = 1.0;
  ASSERT_EQ(device.servo_cf({wrench, clock->now()}), CommandStatus::kAccepted);
  EXPECT_TRUE(device.rendered_wrench().isApprox(wrench));
  clock->advance(300ms);  // t = 0.8 s, the force expired at 0.55 s
  EXPECT_TRUE(device.rendered_wrench().isZero()) << "a stale force is not rendered";
  const Eigen::Vector2d p = device.measured_cp().value.translation().head<2>();
  const Eigen::Vector2d expected =
      run.samples[800].device + Eigen::Vector2d(0.0, o.cut.human.hand_compliance * 0.05);
  EXPECT_NEAR((p - expected).norm(), 0.0, 1e-9);
  // After the simulated run the operator lets go: the device ages into disconnected.
  clock->advance(2s);
  EXPECT_EQ(device.measured_cp().status, ReadStatus::kDisconnected);
}

TEST(SimulatedEyeTracker, ReplaysTheGazeSimulationsTrackerOutput) {
  auto clock = std::make_shared<ManualClock>();
  SimulatedEyeTracker tracker({}, clock);
  const TimePoint start = clock->now();
  const auto& samples = tracker.samples();
  ASSERT_GT(samples.size(), 1000u);
  std::size_t blinks = 0, checked = 0;
  for (std::size_t n = 0; n < samples.size(); n += 7) {
    clock->set(start + std::chrono::duration_cast<Duration>(
                           std::chrono::duration<double>((n + 0.5) / 220.0)));
    const Sample<GazePoint> s = tracker.read();
    ASSERT_EQ(s.sequence, n + 1);
    ASSERT_EQ(s.status, ReadStatus::kOk);
    if (samples[n].raw_px.allFinite()) {
      EXPECT_TRUE(s.value.valid);
      EXPECT_EQ(s.value.screen_px, samples[n].raw_px);
    } else {
      EXPECT_FALSE(s.value.valid);
      ++blinks;
    }
    ++checked;
  }
  EXPECT_GT(blinks, 0u) << "the default simulation blinks every 3 s";
  EXPECT_GT(checked, 400u);
}

}  // namespace
}  // namespace onlinesurg::adapters

// Step 2 of the guided dissection: the laparoscope follows the instrument (hybrid tracker on
// rendered PAL frames, camera servo (4.24)), scored against the renderer's truth; the tracker
// loss fault; and the caller-posed render (sim::LaparoscopeSequence::render_view) it runs on.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/program/simulated_run.hpp"
#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/testing/sequences.hpp"

namespace onlinesurg::program {
namespace {

/// A short run: no pattern (step 4 skipped) and a 10 mm cut, so step 2 dominates.
SimulatedDissectionOptions quick() {
  SimulatedDissectionOptions o;
  o.program.path_length = 10.0;
  return o;
}

/// The transitions into and out of step 2's states, "from>to:event".
std::vector<std::string> follow_log(const SimulatedDissectionRun& run) {
  std::vector<std::string> out;
  for (const Transition& t : run.log) {
    if (t.from.starts_with("follow") || t.to.starts_with("follow"))
      out.push_back(t.from + ">" + t.to + ":" + std::string(to_string(t.event)));
  }
  return out;
}

/// Every camera command is finite and within the servo's speed limit λ0 (ServoCommand's bound).
void expect_bounded_commands(const SimulatedDissectionRun& run, double lambda0) {
  EXPECT_TRUE(run.result.commands_finite);
  for (const FollowSample& s : run.result.follow) {
    EXPECT_TRUE(std::isfinite(s.camera_speed)) << s.time_s;
    EXPECT_LE(s.camera_speed, lambda0 + 1e-9) << s.time_s;
  }
}

TEST(LaparoscopeFollowing, TracksTheInstrumentAndCentresItsTip) {
  const SimulatedDissectionOptions o = quick();
  const SimulatedDissectionRun run = run_simulated_dissection(o, nullptr);
  const GuidedDissectionResult& r = run.result;
  RecordProperty("tip_rms_px", std::to_string(r.follow_tip_rms_px));
  RecordProperty("final_centre_px", std::to_string(r.follow_final_centre_px));
  RecordProperty("step_wall_s", std::to_string(r.steps[1].wall_s));
  ASSERT_EQ(run.final_state, "done");
  EXPECT_EQ(follow_log(run), (std::vector<std::string>{"await_gesture>follow:gesture_recognised",
                                                       "follow>servo:target_reached"}));
  ASSERT_EQ(r.follow.size(), static_cast<std::size_t>(o.program.follow.frames));
  EXPECT_EQ(r.follow_tracked_frames, o.program.follow.frames);
  // The tip starts about 100 px off the centre of the 720×576 image (the instrument at (18, 14,
  // 78) mm seen from the home pose) and ends within the tolerance: the loop did the centring.
  EXPECT_GT(r.follow.front().centre_error_px, 80.0);
  EXPECT_LT(r.follow_final_centre_px, o.program.follow.centre_tolerance_px);
  EXPECT_EQ(r.steps[1].outcome, "done");
  EXPECT_DOUBLE_EQ(r.steps[1].error, r.follow_final_centre_px);
  EXPECT_EQ(r.steps[1].error_unit, "px");
  // The hybrid tracker against the renderer's tip: a few px (the kinematic prediction alone is
  // off by the 1.5°/4 mm base-to-base error, tens of px at this depth).
  EXPECT_GT(r.follow_tip_rms_px, 0.0);
  EXPECT_LT(r.follow_tip_rms_px, 6.0);
  EXPECT_LT(r.follow_tip_max_px, 12.0);
  expect_bounded_commands(run, o.program.follow.camera_servo.lambda0);
  // The camera stops at the end of the step; step 3 still reaches the incision point from the
  // moved laparoscope.
  EXPECT_EQ(r.steps[2].outcome, "done");
  EXPECT_LT(r.servo_final_error_mm, 0.5);
  EXPECT_FALSE(r.follow_overlay.empty());
  EXPECT_GT(r.follow_render_seconds, 0.0);
  const nlohmann::json j = to_json(run)["follow"];
  EXPECT_EQ(j["frames"].get<int>(), o.program.follow.frames);
  EXPECT_DOUBLE_EQ(j["tip_error_rms_px"].get<double>(), r.follow_tip_rms_px);
  EXPECT_DOUBLE_EQ(j["final_centre_error_px"].get<double>(), r.follow_final_centre_px);
  ASSERT_EQ(j["centre_error_px"].size(), r.follow.size());
}

TEST(LaparoscopeFollowing, TrackerLossHoldsTheCameraAndResumes) {
  SimulatedDissectionOptions o = quick();
  o.program.follow.occlude_from = 6;  // a fold over the distal end for frames 6..10
  o.program.follow.occlude_frames = 5;
  const SimulatedDissectionRun run = run_simulated_dissection(o, nullptr);
  const GuidedDissectionResult& r = run.result;
  ASSERT_EQ(run.final_state, "done");
  EXPECT_EQ(follow_log(run),
            (std::vector<std::string>{
                "await_gesture>follow:gesture_recognised", "follow>follow_hold:vision_lost",
                "follow_hold>follow:vision_regained", "follow>servo:target_reached"}));
  // Lost at the first occluded frame's time, regained at a later frame, and the camera held
  // (exactly zero velocity) on every untrusted frame.
  double lost_at = -1, regained_at = -1;
  for (const Transition& t : run.log) {
    if (t.event == Event::kVisionLost) lost_at = t.time_s;
    if (t.event == Event::kVisionRegained) regained_at = t.time_s;
  }
  EXPECT_NEAR(lost_at, r.follow[6].time_s, 1e-9);
  EXPECT_GT(regained_at, lost_at);
  int untrusted = 0;
  for (const FollowSample& s : r.follow) {
    if (s.tracked) continue;
    ++untrusted;
    EXPECT_EQ(s.camera_speed, 0.0) << s.time_s;
    EXPECT_TRUE(std::isnan(s.tip_error_px));
  }
  EXPECT_GE(untrusted, 3);
  EXPECT_LE(untrusted, 6);
  expect_bounded_commands(run, o.program.follow.camera_servo.lambda0);
  // The tip drifted off centre while the camera held, and the loop brought it back.
  EXPECT_LT(r.follow_final_centre_px, o.program.follow.centre_tolerance_px);
  EXPECT_EQ(r.steps[1].outcome, "done");
}

TEST(LaparoscopeFollowing, LossUntilTheEndFailsTheStepAndTheProgramGoesOn) {
  SimulatedDissectionOptions o = quick();
  o.program.follow.frames = 12;
  o.program.follow.occlude_from = 8;
  o.program.follow.occlude_frames = 100;
  const SimulatedDissectionRun run = run_simulated_dissection(o, nullptr);
  const GuidedDissectionResult& r = run.result;
  EXPECT_EQ(follow_log(run), (std::vector<std::string>{"await_gesture>follow:gesture_recognised",
                                                       "follow>follow_hold:vision_lost",
                                                       "follow_hold>servo:target_reached"}));
  EXPECT_EQ(r.steps[1].outcome, "failed");  // ended holding, not tracking
  for (std::size_t k = 8; k < r.follow.size(); ++k) EXPECT_EQ(r.follow[k].camera_speed, 0.0);
  expect_bounded_commands(run, o.program.follow.camera_servo.lambda0);
  // A held camera is no hazard: steps 3 and 5 run from where it stopped.
  EXPECT_EQ(run.final_state, "done");
  EXPECT_EQ(r.steps[2].outcome, "done");
}

TEST(LaparoscopeFollowing, WithoutALaparoscopeArmTheStepIsSkipped) {
  SimulatedDissectionOptions o = quick();
  o.laparoscope_arm = false;
  const SimulatedDissectionRun run = run_simulated_dissection(o, nullptr);
  EXPECT_EQ(run.final_state, "done");
  EXPECT_EQ(run.result.steps[1].outcome, "skipped");
  EXPECT_TRUE(run.result.follow.empty());
  EXPECT_EQ(follow_log(run), (std::vector<std::string>{"await_gesture>follow:gesture_recognised",
                                                       "follow>servo:target_reached"}));
}

TEST(LaparoscopeFollowing, InvalidFollowOptionsAreRefused) {
  SimulatedDissectionOptions o;
  o.program.follow.frames = 0;
  EXPECT_FALSE(o.is_valid(nullptr));
  EXPECT_THROW((void)run_simulated_dissection(o, nullptr), InvalidArgument);
  o = {};
  o.program.follow.occlude_frames = -1;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.program.follow.centre_tolerance_px = std::nan("");
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.program.calibration.laparoscope_trocar.x() = INFINITY;
  EXPECT_FALSE(o.is_valid(nullptr));
}

/// A small sequence for the render checks (fast: 96×80, one ray per pixel).
sim::LaparoscopeSequenceOptions small_sequence() { return testing::fast_sequence(96, 80, 2, 1); }

TEST(LaparoscopeRenderView, HomePoseReproducesTheScriptedFrameByteForByte) {
  const sim::LaparoscopeSequence sequence(small_sequence());
  const sim::LaparoscopeFrame scripted = sequence.render(1);
  const sim::LaparoscopeFrame view = sequence.render_view(
      {scripted.truth.time_s, scripted.truth.posture, Eigen::Isometry3d::Identity(), {}, {}});
  EXPECT_EQ(cv::norm(scripted.image, view.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(scripted.parts, view.parts, cv::NORM_INF), 0.0);
  EXPECT_TRUE(view.truth.tip_px.isApprox(scripted.truth.tip_px, 1e-12));
}

TEST(LaparoscopeRenderView, MovedCameraSeesTheWorldFromItsPose) {
  const sim::LaparoscopeSequence sequence(small_sequence());
  const sim::LaparoscopeTruth& home = sequence.truth(0);
  // The camera shifted 6 mm along x and turned 3° about y: the truth is the world tip seen from
  // there (an independent projection), and the scene moved in the image.
  Eigen::Isometry3d T_W_C = Eigen::Isometry3d::Identity();
  T_W_C.linear() = Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).matrix();
  T_W_C.translation() = Eigen::Vector3d(6.0, 0.0, 0.0);
  const sim::LaparoscopeFrame moved = sequence.render_view({0.0, home.posture, T_W_C, {}, {}});
  const Eigen::Vector3d tip_C = T_W_C.inverse() * home.tip_mm;
  const Eigen::Vector2d expected = *sequence.camera().project(tip_C);
  EXPECT_TRUE(moved.truth.tip_px.isApprox(expected, 1e-9));
  EXPECT_GT((moved.truth.tip_px - home.tip_px).norm(), 3.0);
  const sim::LaparoscopeFrame at_home =
      sequence.render_view({0.0, home.posture, Eigen::Isometry3d::Identity(), {}, {}});
  EXPECT_GT(cv::norm(at_home.parts, moved.parts, cv::NORM_L1), 0.0);
  // An injected fold on the line of sight hides the tip.
  const sim::LaparoscopeFrame folded = sequence.render_view(
      {0.0,
       home.posture,
       Eigen::Isometry3d::Identity(),
       std::pair{Eigen::Vector3d(0.5 * home.tip_mm), 0.25 * home.tip_mm.norm()},
       {}});
  EXPECT_TRUE(folded.truth.occluded);
  EXPECT_FALSE(folded.truth.visible);
  EXPECT_THROW((void)sequence.render_view({-1.0, home.posture, T_W_C, {}, {}}), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::program

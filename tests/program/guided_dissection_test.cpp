#include "onlinesurg/program/guided_dissection.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "onlinesurg/adapters/simulated_devices.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/robot/trocar.hpp"
#include "onlinesurg/testing/data.hpp"

namespace onlinesurg::program {
namespace {

using adapters::ManualClock;
using std::chrono::milliseconds;

/// One recogniser for the whole file (training takes a moment).
std::shared_ptr<const gesture::GestureRecognizer> recognizer() {
  static const auto r = train_synthetic_recognizer(10, 1);
  return r;
}

/// A user the recogniser was not trained on (seed 7), so step 1 sees a new demonstration.
gesture::Trajectory demo(gesture::GestureKind kind) {
  return gesture::synthesize_demo(kind, gesture::teacher_user(7), 3);
}

const Eigen::Vector3d kTipStart{18.0, 14.0, 78.0};

/// A micro camera that only clocks frames: 25 frames/s of 8×8 images on the manual clock, dark
/// (status kStale, no new frame) inside [dark_from, dark_until) s after construction.
class FrameClockCamera final : public adapters::StereoCameraInterface {
 public:
  explicit FrameClockCamera(std::shared_ptr<const adapters::Clock> clock)
      : clock_(std::move(clock)), start_(clock_->now()) {}
  [[nodiscard]] std::string name() const override { return "frame_clock"; }
  adapters::Sample<adapters::StereoImages> read() override {
    const double t = std::chrono::duration<double>(clock_->now() - start_).count();
    if (t >= dark_from && t < dark_until) {
      last_.status = adapters::ReadStatus::kStale;
      return last_;
    }
    const auto frame = static_cast<std::uint64_t>(std::floor(t * 25.0)) + 1;
    if (frame != last_.sequence) {
      last_.value.left = cv::Mat::zeros(8, 8, CV_8UC1);
      last_.value.right = last_.value.left;
      last_.sequence = frame;
      last_.stamp = clock_->now();
    }
    last_.status = adapters::ReadStatus::kOk;
    return last_;
  }
  [[nodiscard]] std::uint64_t dropped_frames() const override { return 0; }
  double dark_from = 1e9, dark_until = 1e9;

 private:
  std::shared_ptr<const adapters::Clock> clock_;
  adapters::TimePoint start_;
  adapters::Sample<adapters::StereoImages> last_;
};

/// A master whose stylus reads NaN from `nan_from` s on (a corrupted measurement).
class NanAfterMaster final : public adapters::HapticInterface {
 public:
  NanAfterMaster(adapters::HapticInterface& inner, std::shared_ptr<const adapters::Clock> clock)
      : inner_(inner), clock_(std::move(clock)), start_(clock_->now()) {}
  [[nodiscard]] std::string name() const override { return inner_.name(); }
  adapters::Sample<Eigen::Isometry3d> measured_cp() override {
    adapters::Sample<Eigen::Isometry3d> s = inner_.measured_cp();
    if (std::chrono::duration<double>(clock_->now() - start_).count() >= nan_from)
      s.value.translation().x() = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  adapters::Sample<Vector6d> measured_cv() override { return inner_.measured_cv(); }
  adapters::CommandStatus servo_cf(const adapters::WrenchCommand& c) override {
    return inner_.servo_cf(c);
  }
  [[nodiscard]] adapters::CommandCounters command_counters() const override {
    return inner_.command_counters();
  }
  double nan_from = 1e9;

 private:
  adapters::HapticInterface& inner_;
  std::shared_ptr<const adapters::Clock> clock_;
  adapters::TimePoint start_;
};

/// The simulated operating room: instrument arm, haptic master (the simulated operator, 240 mm
/// of motion so the recording outlasts the program), the program on them; run() ticks at 1 kHz.
struct Room {
  std::shared_ptr<ManualClock> clock = std::make_shared<ManualClock>();
  GuidedDissectionOptions options;
  std::unique_ptr<adapters::SimulatedArm> arm;
  std::unique_ptr<adapters::SimulatedHapticDevice> master;
  std::unique_ptr<FrameClockCamera> camera;
  std::unique_ptr<NanAfterMaster> nan_master;
  std::unique_ptr<GuidedDissection> program;
  double max_wrench = 0.0;
  bool wrench_finite = true;

  explicit Room(gesture::GestureKind kind = gesture::GestureKind::kRetract,
                bool with_camera = false, bool with_nan = false,
                std::shared_ptr<const pattern::Pattern> pattern = {},
                const std::function<void(GuidedDissectionOptions&)>& configure = {}) {
    if (configure) configure(options);
    arm = simulated_instrument_arm(options.calibration, kTipStart, clock);
    adapters::SimulatedHapticOptions h;
    h.cut.length = 240.0;
    h.cut.duration = 120.0;
    master = std::make_unique<adapters::SimulatedHapticDevice>(h, clock);
    GuidedDissectionDevices devices{arm.get(), master.get(), nullptr};
    if (with_camera) {
      camera = std::make_unique<FrameClockCamera>(clock);
      devices.micro_camera = camera.get();
    }
    if (with_nan) {
      nan_master = std::make_unique<NanAfterMaster>(*master, clock);
      devices.master = nan_master.get();
    }
    program = std::make_unique<GuidedDissection>(
        options, devices, GuidedDissectionInputs{recognizer(), demo(kind), pattern});
    program->start(clock->now());
  }
  /// Ticks until the program finishes or `until_s`; `hook(t)` runs before every tick.
  void run(double until_s, const std::function<void(double)>& hook = {}) {
    while (!program->finished() && ticks_ * 1e-3 < until_s) {
      clock->advance(milliseconds(1));
      ++ticks_;
      if (hook) hook(ticks_ * 1e-3);
      program->step(clock->now());
      const Vector6d w = master->rendered_wrench();
      wrench_finite = wrench_finite && w.allFinite();
      max_wrench = std::max(max_wrench, w.norm());
    }
  }
  [[nodiscard]] double cut_start() const { return program->result().steps[4].start_s; }
  [[nodiscard]] std::vector<std::string> states() const {
    std::vector<std::string> s;
    for (const Transition& t : program->machine().log()) s.push_back(t.to);
    return s;
  }
  [[nodiscard]] const Transition& last() const { return program->machine().log().back(); }
  long ticks_ = 0;
};

using States = std::vector<std::string>;

TEST(GuidedDissection, NominalRunCutsAlongThePlannedPath) {
  Room room;
  room.run(120.0);
  const GuidedDissectionResult& r = room.program->result();
  // The measured numbers, in the XML output (--gtest_output=xml) for the report.
  RecordProperty("cut_rms_mm", std::to_string(r.cut_rms_mm));
  RecordProperty("cut_max_mm", std::to_string(r.cut_max_mm));
  RecordProperty("servo_final_error_px", std::to_string(r.servo_final_error_px));
  RecordProperty("servo_final_error_mm", std::to_string(r.servo_final_error_mm));
  RecordProperty("servo_s", std::to_string(r.steps[2].end_s - r.steps[2].start_s));
  RecordProperty("cut_s", std::to_string(r.steps[4].end_s - r.steps[4].start_s));
  RecordProperty("cut_max_force_n", std::to_string(r.cut_max_force));
  ASSERT_EQ(room.program->state(), "done");
  EXPECT_EQ(room.states(),
            (States{"await_gesture", "follow", "servo", "depth", "cutting", "done"}));
  EXPECT_EQ(r.gesture.gesture, "retract");
  EXPECT_GT(*r.gesture.log_likelihood_ratio, r.gesture.ratio_threshold);
  const std::vector<std::string> outcomes{"done", "skipped", "done", "skipped", "done", "done"};
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(r.steps[i].outcome, outcomes[i]) << i;
  // Step 3 closed the loop through the arm: under 1 px, and the tip (the arm's exact kinematics)
  // at the incision point within the stereo resolution at 92 mm (~1 mm per px of disparity/…).
  EXPECT_LT(r.servo_final_error_px, 1.0);
  EXPECT_LT(r.servo_final_error_mm, 0.5);
  const Eigen::Vector3d tip = room.arm->measured_cp().value.translation();
  EXPECT_LT((tip - room.options.calibration.incision_point).norm(), 0.5);
  // Step 5: the whole planned path, the measured deviation (this slice: see the report).
  EXPECT_GT(r.cut_length_mm, room.options.path_length - 1.0);
  // Measured 0.0020 mm RMS, 0.0058 mm max (seed 1); the goal is 0.05 mm.
  EXPECT_LT(r.cut_rms_mm, 0.01);
  EXPECT_LT(r.cut_max_mm, 0.03);
  // The trace's deviations against a brute-force closest point on the densely sampled path.
  const control::PlanarPath& path = room.program->planned_path();
  ASSERT_GT(r.cut_trace.size(), 100u);
  double brute2 = 0.0;
  int brute_n = 0;
  for (std::size_t i = 0; i < r.cut_trace.size(); i += 97) {
    double best = 1e9;
    for (double u = 0.0; u <= path.length(); u += 0.002)
      best = std::min(best, (path.evaluate(u).position - r.cut_trace[i].blade).norm());
    // closest_local's Newton tolerance leaves sub-micrometre differences
    EXPECT_NEAR(std::abs(r.cut_trace[i].lateral_error), best, 1e-3) << i;
    brute2 += best * best;
    ++brute_n;
  }
  EXPECT_LT(std::sqrt(brute2 / brute_n), 0.01);
  // The trocar constraint held through step 3 (the RCM chain keeps the shaft on the trocar).
  EXPECT_LT(robot::rcm_distance(room.arm->measured_cp().value,
                                room.options.calibration.instrument_trocar),
            1e-6);
  EXPECT_LE(r.cut_max_force, room.options.guide.force.max_force + 1e-12);
  EXPECT_TRUE(r.commands_finite);
  EXPECT_TRUE(room.wrench_finite);
  // Timings on the program clock are consistent: steps follow each other.
  for (std::size_t i = 1; i < 6; ++i) EXPECT_GE(r.steps[i].start_s, r.steps[i - 1].start_s);
  EXPECT_NEAR(r.vision_frames, (r.steps[4].end_s - r.steps[4].start_s) * 25.0, 2.0);
}

TEST(GuidedDissection, DepthStepRunsTheChainScoredOnTheSimulatorsTruth) {
  auto pattern = std::make_shared<const pattern::Pattern>(
      pattern::read_pattern(testing::data_dir() / "pattern/pattern_125_7_8.png"));
  Room room(gesture::GestureKind::kRetract, false, false, pattern,
            [](GuidedDissectionOptions& o) { o.depth.samples_per_pixel = 1; });
  room.run(120.0);
  const GuidedDissectionResult& r = room.program->result();
  ASSERT_EQ(room.program->state(), "done");
  ASSERT_TRUE(r.depth_ran);
  EXPECT_EQ(r.steps[3].outcome, "done");
  RecordProperty("depth_bad_percent", std::to_string(r.depth_metrics.bad_percent));
  RecordProperty("depth_rms_px", std::to_string(r.depth_metrics.rms));
  RecordProperty("depth_seconds", std::to_string(r.depth_seconds));
  // The same chain and score as experiment::evaluate_simulated_pair called directly.
  const experiment::SimulatedPairResult direct =
      experiment::evaluate_simulated_pair(*pattern, room.options.depth);
  EXPECT_EQ(r.depth_metrics.evaluated, direct.runs.front().metrics.evaluated);
  EXPECT_GT(r.depth_metrics.evaluated, 1000);
  EXPECT_DOUBLE_EQ(r.depth_metrics.bad_percent, direct.runs.front().metrics.bad_percent);
  EXPECT_DOUBLE_EQ(r.steps[3].error, r.depth_metrics.rms);
  EXPECT_LT(r.depth_metrics.bad_percent, 5.0);  // measured 1.9 % bad, 0.59 px RMS at 1 spp
  // The structure to cut, extracted from the rendered micro image, against the marking's truth.
  RecordProperty("extraction_rms_mm", std::to_string(r.extraction_rms_mm));
  RecordProperty("extraction_max_mm", std::to_string(r.extraction_max_mm));
  RecordProperty("plane_rms_mm", std::to_string(r.plane_rms_mm));
  RecordProperty("cut_rms_mm", std::to_string(r.cut_rms_mm));
  RecordProperty("cut_max_mm", std::to_string(r.cut_max_mm));
  ASSERT_EQ(r.extraction_status, control::StructureStatus::kOk) << r.extraction_message;
  EXPECT_TRUE(r.path_extracted);
  // The report's point cloud: the step's disparity on every 3rd pixel (counted by brute force),
  // all of it on the tissue around 8 mm; the centre line triangulated point for point.
  std::size_t valid = 0;
  for (int v = 0; v < r.depth_disparity.rows; v += 3)
    for (int u = 0; u < r.depth_disparity.cols; u += 3) {
      const float d = r.depth_disparity.at<float>(v, u);
      valid += std::isfinite(d) && d > 0.0F ? 1 : 0;
    }
  EXPECT_GT(valid, 4000u);
  EXPECT_EQ(r.depth_points.size(), valid);
  for (const Eigen::Vector3d& p : r.depth_points) ASSERT_TRUE(p.z() > 6.0 && p.z() < 10.0) << p;
  EXPECT_EQ(r.extracted_points_cam.size(), r.extracted_px.size());
  EXPECT_EQ(room.states(),
            (States{"await_gesture", "follow", "servo", "depth", "cutting", "done"}));
  // Measured 0.033 mm RMS (about 0.9 px at 0.037 mm/px), 0.08 mm max, seed 1, 1 spp: the
  // projected pattern's residual in the lit envelope moves the centre line by up to a pixel.
  EXPECT_LT(r.extraction_rms_mm, 0.05);
  EXPECT_LT(r.extraction_max_mm, 0.12);
  EXPECT_LT(r.plane_rms_mm, 0.3);  // the tissue is not flat: what the planar cut model ignores
  // The cut followed the extracted path to its end, scored against the true curve: the issue's
  // goal, 0.05 mm RMS.
  const control::PlanarPath& followed = room.program->planned_path();
  EXPECT_GT(followed.length(), 6.0);  // the marked 6.8 mm sine, a skeleton's ends short
  EXPECT_GT(r.cut_length_mm, followed.length() - 1.0);
  EXPECT_LE(r.cut_rms_mm, 0.05);
  EXPECT_LT(r.cut_max_mm, 0.15);
  // The trace's deviations are to the true path, not the followed one (brute force).
  const control::PlanarPath& truth = room.program->true_path();
  ASSERT_GT(r.cut_trace.size(), 20u);
  for (std::size_t i = 0; i < r.cut_trace.size(); i += 37) {
    double best = 1e9;
    for (double u = 0.0; u <= truth.length(); u += 0.001)
      best = std::min(best, (truth.evaluate(u).position - r.cut_trace[i].blade).norm());
    EXPECT_NEAR(std::abs(r.cut_trace[i].lateral_error), best, 1e-3) << i;
  }
}

TEST(GuidedDissection, NoMarkingVisibleEndsInTheSafeStateBeforeCutting) {
  auto pattern = std::make_shared<const pattern::Pattern>(
      pattern::read_pattern(testing::data_dir() / "pattern/pattern_125_7_8.png"));
  Room room(gesture::GestureKind::kRetract, false, false, pattern, [](GuidedDissectionOptions& o) {
    o.depth.samples_per_pixel = 1;
    o.depth.scene.marking.enabled = false;  // the tissue carries nothing to cut along
  });
  room.run(120.0);
  const GuidedDissectionResult& r = room.program->result();
  EXPECT_EQ(room.program->state(), "safe");
  EXPECT_EQ(room.states(), (States{"await_gesture", "follow", "servo", "depth", "safe"}));
  EXPECT_EQ(room.last().event, Event::kVisionLost);
  EXPECT_TRUE(r.depth_ran);
  EXPECT_EQ(r.extraction_status, control::StructureStatus::kNoStructure);
  EXPECT_NE(r.extraction_message.find("no marking"), std::string::npos) << r.extraction_message;
  EXPECT_FALSE(r.path_extracted);
  EXPECT_EQ(r.steps[3].outcome, "failed");
  EXPECT_EQ(r.steps[4].outcome, "not_reached");
  EXPECT_EQ(r.cut_steps, 0u);
  EXPECT_EQ(room.master->rendered_wrench().norm(), 0.0);
  EXPECT_EQ(room.arm->measured_cv().value.norm(), 0.0);  // the arm holds
  EXPECT_TRUE(r.commands_finite);
}

TEST(GuidedDissection, ManipulationThatIsNoCommandDoesNotStartIt) {
  Room room(gesture::GestureKind::kNull);
  const Eigen::Vector3d before = room.arm->measured_cp().value.translation();
  room.run(5.0);
  EXPECT_EQ(room.program->state(), "rejected");
  EXPECT_EQ(room.states(), (States{"await_gesture", "rejected"}));
  EXPECT_EQ(room.last().event, Event::kGestureRejected);
  EXPECT_EQ(room.program->result().steps[0].outcome, "failed");
  EXPECT_EQ(room.program->result().steps[2].outcome, "not_reached");
  EXPECT_EQ(room.arm->command_counters().accepted, 0u);  // nothing was commanded
  EXPECT_EQ((room.arm->measured_cp().value.translation() - before).norm(), 0.0);
}

TEST(GuidedDissection, PedalReleasedMidCutPausesWithZeroForceAndResumes) {
  Room room;
  double paused_at = -1, blade_x = 0;
  bool zero_while_paused = true;
  room.run(120.0, [&](double) {
    const double cut = room.cut_start();
    if (room.program->state() == "cutting" && paused_at < 0 &&
        room.program->result().cut_steps > 5000) {
      room.program->set_pedal(false);
      blade_x = room.program->result().cut_trace.back().blade.x();
      paused_at = cut;
    }
    if (room.program->state() == "cut_paused") {
      zero_while_paused = zero_while_paused && room.master->rendered_wrench().norm() == 0.0;
      EXPECT_EQ(room.program->result().cut_trace.back().blade.x(), blade_x);
      static int ticks = 0;
      if (++ticks == 1000) room.program->set_pedal(true);
    }
  });
  ASSERT_GT(paused_at, 0.0);
  EXPECT_TRUE(zero_while_paused);
  EXPECT_EQ(room.program->state(), "done");
  EXPECT_EQ(room.states(), (States{"await_gesture", "follow", "servo", "depth", "cutting",
                                   "cut_paused", "cutting", "done"}));
  const auto& log = room.program->machine().log();
  EXPECT_EQ(log[5].event, Event::kPedalReleased);
  EXPECT_EQ(log[6].event, Event::kPedalPressed);
  EXPECT_NEAR(log[6].time_s - log[5].time_s, 1.0, 0.002);
  EXPECT_LT(room.program->result().cut_rms_mm, 0.1);
  EXPECT_TRUE(room.wrench_finite);
}

TEST(GuidedDissection, VisionLostForOneSecondFadesToHoldAndResumes) {
  Room room(gesture::GestureKind::kRetract, /*with_camera=*/true);
  double dark_from = -1;
  Eigen::Vector2d blade_at_hold = Eigen::Vector2d::Zero();
  double force_end_of_hold = -1;
  Eigen::Vector2d blade_end_of_hold = Eigen::Vector2d::Zero();
  double damping_end_of_hold = -1;
  Eigen::Vector2d q_1 = Eigen::Vector2d::Zero(), q_2 = Eigen::Vector2d::Zero();
  room.run(120.0, [&](double t) {
    if (dark_from < 0 && room.program->state() == "cutting" &&
        room.program->result().cut_steps > 8000) {
      dark_from = t;
      room.camera->dark_from = t;
      room.camera->dark_until = t + 1.0;
    }
    // The stylus as the program reads it this tick; the rendered wrench is last tick's command,
    // made from the readings of the two ticks before.
    const Eigen::Vector2d q = room.master->measured_cp().value.translation().head<2>();
    if (room.program->state() == "cut_hold") {
      if (blade_at_hold.isZero()) blade_at_hold = room.program->result().cut_trace.back().blade;
      force_end_of_hold = room.master->rendered_wrench().head<2>().norm();
      damping_end_of_hold = control::damping_force(q_2, q_1, 1e-3, room.options.guide.force).norm();
      blade_end_of_hold = room.program->result().cut_trace.back().blade;
    }
    q_2 = q_1;
    q_1 = q;
  });
  ASSERT_GT(dark_from, 0.0);
  EXPECT_EQ(room.program->state(), "done");
  EXPECT_EQ(room.states(), (States{"await_gesture", "follow", "servo", "depth", "cutting",
                                   "cut_hold", "cutting", "done"}));
  const auto& log = room.program->machine().log();
  EXPECT_EQ(log[5].event, Event::kVisionLost);
  EXPECT_EQ(log[6].event, Event::kVisionRegained);
  // Lost once no frame came for stale_after (0.2 s) after the last one (≤ 40 ms before dark).
  EXPECT_GE(log[5].time_s - dark_from, 0.2 - 0.04 - 0.002);
  EXPECT_LE(log[5].time_s - dark_from, 0.2 + 0.002);
  EXPECT_NEAR(log[6].time_s - log[5].time_s, 1.0 - 0.2, 0.05);
  // The fixture faded out (stale_fade 0.5 s < the 0.8 s hold): the force at the end of the hold
  // is exactly the damping (4.40) of the stylus's own last motion, no fixture left.
  RecordProperty("force_end_of_hold_n", std::to_string(force_end_of_hold));
  EXPECT_GT(force_end_of_hold, 0.0);
  EXPECT_NEAR(force_end_of_hold, damping_end_of_hold, 1e-9);
  EXPECT_LE(force_end_of_hold, room.options.guide.force.damping_max_force);
  // Hold: the blade stopped while nobody saw it (the trace is decimated: ≤ 10 ms of motion).
  EXPECT_LT((blade_end_of_hold - blade_at_hold).norm(), 0.1);
  EXPECT_LT(room.program->result().cut_rms_mm, 0.1);
  EXPECT_TRUE(room.wrench_finite);
}

TEST(GuidedDissection, ArmDisconnectedMidCutEntersTheSafeState) {
  Room room;
  double cut_off = -1;
  room.run(120.0, [&](double t) {
    if (cut_off < 0 && room.program->state() == "cutting" &&
        room.program->result().cut_steps > 3000) {
      cut_off = t;
      room.arm->set_responding(false);
    }
  });
  ASSERT_GT(cut_off, 0.0);
  EXPECT_EQ(room.program->state(), "safe");
  EXPECT_EQ(room.states(),
            (States{"await_gesture", "follow", "servo", "depth", "cutting", "safe"}));
  EXPECT_EQ(room.last().event, Event::kDeviceDisconnected);
  // Stale after 100 ms of silence (SafetyOptions::stale_after).
  EXPECT_GT(room.last().time_s - cut_off, 0.1);
  EXPECT_LT(room.last().time_s - cut_off, 0.11);
  EXPECT_EQ(room.master->rendered_wrench().norm(), 0.0);
  EXPECT_EQ(room.program->result().steps[4].outcome, "failed");
  EXPECT_EQ(room.program->result().steps[5].outcome, "not_reached");
  // Further ticks command nothing but zero force.
  room.program->step(room.clock->now());
  EXPECT_EQ(room.master->rendered_wrench().norm(), 0.0);
}

TEST(GuidedDissection, MasterDisconnectedDuringServoEntersTheSafeState) {
  Room room;
  room.run(120.0, [&](double t) {
    if (t > 2.0 && room.program->state() == "servo") room.master->set_responding(false);
  });
  // Every device is watched in every active step: the master's silence stops the servo.
  EXPECT_EQ(room.program->state(), "safe");
  EXPECT_EQ(room.states(), (States{"await_gesture", "follow", "servo", "safe"}));
  EXPECT_EQ(room.last().event, Event::kDeviceDisconnected);
  EXPECT_GT(room.last().time_s, 2.1);  // stale 100 ms after it went silent
  EXPECT_LT(room.last().time_s, 2.12);
  EXPECT_EQ(room.program->result().steps[2].outcome, "failed");
  room.clock->advance(milliseconds(10));
  room.program->step(room.clock->now());
  EXPECT_EQ(room.arm->measured_cv().value.norm(), 0.0);  // the arm holds
}

TEST(GuidedDissection, NanStylusMeasurementEntersTheSafeState) {
  Room room(gesture::GestureKind::kRetract, false, /*with_nan=*/true);
  room.run(120.0, [&](double t) {
    if (room.program->state() == "cutting" && room.program->result().cut_steps == 2000)
      room.nan_master->nan_from = t;
  });
  EXPECT_EQ(room.program->state(), "safe");
  EXPECT_EQ(room.states(),
            (States{"await_gesture", "follow", "servo", "depth", "cutting", "safe"}));
  EXPECT_EQ(room.last().event, Event::kMeasurementInvalid);
  EXPECT_EQ(room.master->rendered_wrench().norm(), 0.0);
  EXPECT_TRUE(room.program->result().commands_finite);
  EXPECT_TRUE(room.wrench_finite);
}

TEST(GuidedDissection, StopDuringServoHoldsTheArm) {
  Room room;
  room.run(1.0);
  ASSERT_EQ(room.program->state(), "servo");
  room.program->stop(room.clock->now());
  EXPECT_EQ(room.program->state(), "safe");
  EXPECT_EQ(room.last().event, Event::kOperatorAbort);
  EXPECT_EQ(room.program->result().steps[2].outcome, "failed");
  const Eigen::Vector3d held = room.arm->measured_cp().value.translation();
  room.clock->advance(milliseconds(500));
  room.program->step(room.clock->now());
  EXPECT_LT((room.arm->measured_cp().value.translation() - held).norm(), 1e-9);
}

TEST(GuidedDissection, OptionsAndInputsAreChecked) {
  const GuidedDissectionOptions defaults;
  EXPECT_TRUE(defaults.is_valid(nullptr));
  std::string why;
  GuidedDissectionOptions bad = defaults;
  bad.calibration.incision_point.z() = -1.0;
  EXPECT_FALSE(bad.is_valid(&why));
  EXPECT_NE(why.find("calibration"), std::string::npos);
  bad = defaults;
  bad.vision_rate_hz = 2000.0;  // faster than the haptic loop
  EXPECT_FALSE(bad.is_valid(nullptr));
  bad = defaults;
  bad.path_length = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(bad.is_valid(nullptr));

  Room room;
  GuidedDissectionDevices none{};
  EXPECT_THROW(GuidedDissection(defaults, none, {recognizer(), {}, {}}), InvalidArgument);
  GuidedDissectionOptions unknown = defaults;
  unknown.command_gesture = "wave";
  EXPECT_THROW(GuidedDissection(unknown, {room.arm.get(), room.master.get(), nullptr},
                                {recognizer(), {}, {}}),
               InvalidArgument);
  EXPECT_THROW(GuidedDissection(defaults, {room.arm.get(), room.master.get(), nullptr}, {}),
               InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::program

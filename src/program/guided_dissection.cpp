#include "onlinesurg/program/guided_dissection.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/robot/trocar.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/rig.hpp"
#include "onlinesurg/tracking/evaluation.hpp"

namespace onlinesurg::program {

namespace {

// State names (the public vocabulary of the transition log).
constexpr const char* kIdle = "idle";
constexpr const char* kAwaitGesture = "await_gesture";
constexpr const char* kFollow = "follow";
constexpr const char* kFollowHold = "follow_hold";
constexpr const char* kRejected = "rejected";
constexpr const char* kServo = "servo";
constexpr const char* kDepth = "depth";
constexpr const char* kCutting = "cutting";
constexpr const char* kCutHold = "cut_hold";
constexpr const char* kCutPaused = "cut_paused";
constexpr const char* kDone = "done";
constexpr const char* kSafe = "safe";

/// Where the blade starts along the planned path, mm (as control::simulate_cut).
constexpr double kStartR = 1.0;
constexpr double kMaxReachMm = 10000.0;  ///< positions and path sizes beyond 10 m are refused

StateMachine make_machine() {
  StateMachine m(kIdle, kSafe);
  for (const char* s : {kAwaitGesture, kRejected, kFollow, kFollowHold, kServo, kDepth, kCutting,
                        kCutHold, kCutPaused, kDone})
    m.add_state(s);
  m.add_transition(kIdle, Event::kStart, kAwaitGesture);
  m.add_transition(kAwaitGesture, Event::kGestureRecognised, kFollow);
  m.add_transition(kFollow, Event::kVisionLost, kFollowHold);
  m.add_transition(kFollowHold, Event::kVisionRegained, kFollow);
  // Step 2 ends after its frames whatever the tracker does: a held camera is not a hazard.
  m.add_transition(kFollow, Event::kTargetReached, kServo);
  m.add_transition(kFollowHold, Event::kTargetReached, kServo);
  m.add_transition(kAwaitGesture, Event::kGestureRejected, kRejected);
  m.add_transition(kServo, Event::kTargetReached, kDepth);
  m.add_transition(kDepth, Event::kTargetReached, kCutting);
  // No structure to cut: nothing to guide along, the program holds (a fault of the step).
  m.add_transition(kDepth, Event::kVisionLost, kSafe);
  m.add_transition(kCutting, Event::kVisionLost, kCutHold);
  m.add_transition(kCutHold, Event::kVisionRegained, kCutting);
  m.add_transition(kCutting, Event::kPedalReleased, kCutPaused);
  m.add_transition(kCutHold, Event::kPedalReleased, kCutPaused);
  m.add_transition(kCutPaused, Event::kPedalPressed, kCutting);
  m.add_transition(kCutting, Event::kTargetReached, kDone);
  return m;
}

Eigen::Vector2d project(const Eigen::Vector3d& p) { return {p.x() / p.z(), p.y() / p.z()}; }

/// The rectified micro stereo camera step 4's disparity is defined on (the NanEye-like rig).
control::RectifiedCamera micro_rectified_camera() {
  const sim::Rectification rect = sim::rectification(sim::naneye_stereo_rig());
  return {{rect.focal_px, rect.focal_px, rect.cx, rect.cy, 0.0}, rect.baseline_mm};
}

double seconds_between(adapters::TimePoint a, adapters::TimePoint b) {
  return std::chrono::duration<double>(b - a).count();
}

control::ServoOptions servo_options(const GuidedDissectionOptions& o) {
  control::ServoOptions s = o.servo;
  s.focal_px = o.calibration.focal_px;
  return s;
}

/// The rendered laparoscope's focal length, px (sim's default: 0.62·width).
double follow_focal_px(const FollowOptions& f) {
  return f.render.focal_px > 0.0 ? f.render.focal_px : 0.62 * f.render.width;
}

control::ServoOptions camera_servo_options(const GuidedDissectionOptions& o) {
  control::ServoOptions s = o.follow.camera_servo;
  s.focal_px = follow_focal_px(o.follow);
  return s;
}

/// The believed base-to-base transform's error: a rotation about a fixed oblique axis and a shift
/// along a fixed oblique direction (fixed, so runs are comparable).
Eigen::Isometry3d base_to_base_error(const FollowOptions& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(f.prediction_rotation_error_deg * std::numbers::pi / 180.0,
                                 Eigen::Vector3d(0.3, -0.8, 0.5).normalized())
                   .matrix();
  T.translation() =
      f.prediction_translation_error_mm * Eigen::Vector3d(0.6, 0.5, -0.62).normalized();
  return T;
}

/// The instrument posture of a shaft end pose E (z along the shaft into the patient) with the
/// held wrist: the renderer's mount M lies shaft_length behind E.
sim::InstrumentPosture posture_of(const Eigen::Isometry3d& T_E, const FollowOptions& f) {
  sim::InstrumentPosture p;
  p.T_C_M = T_E * Eigen::Translation3d(0.0, 0.0, -f.render.instrument.shaft_length_mm);
  p.pitch_rad = f.wrist_pitch_rad;
  p.jaw1_rad = 0.5 * f.clasper_rad;
  p.jaw2_rad = -0.5 * f.clasper_rad;
  return p;
}

}  // namespace

bool GuidedDissectionCalibration::is_valid(std::string* why) const {
  // A workspace of metres, not light years: beyond it the kinematics overflow long before
  // anything physical happens.
  if (!(instrument_trocar.allFinite() && instrument_trocar.norm() <= kMaxReachMm))
    return invalid(why, detail::concat("instrument_trocar must be finite and within ", kMaxReachMm,
                                       " mm of the camera"));
  if (!(incision_point.allFinite() && incision_point.norm() <= kMaxReachMm))
    return invalid(why, detail::concat("incision_point must be finite and within ", kMaxReachMm,
                                       " mm of the camera"));
  if (!(laparoscope_trocar.allFinite() && laparoscope_trocar.norm() <= kMaxReachMm))
    return invalid(why, detail::concat("laparoscope_trocar must be finite and within ", kMaxReachMm,
                                       " mm of the camera"));
  if (!(incision_point.z() > 0.0))
    return invalid(why, "the incision point must be in front of the camera");
  if (!(focal_px > 0.0 && std::isfinite(focal_px))) return invalid(why, "focal_px must be > 0");
  if (width < 16 || height < 16) return invalid(why, "width and height must be >= 16");
  if (!(baseline > 0.0 && std::isfinite(baseline))) return invalid(why, "baseline must be > 0");
  return true;
}

bool FollowOptions::is_valid(std::string* why) const {
  std::string inner;
  if (frames < 1 || frames > 10000) return invalid(why, "frames must be in [1, 10000]");
  if (!render.is_valid(&inner)) return invalid(why, "render: " + inner);
  if (!tracker.is_valid(&inner)) return invalid(why, "tracker: " + inner);
  if (!camera_servo.is_valid(&inner)) return invalid(why, "camera_servo: " + inner);
  if (!(centre_tolerance_px > 0.0 && std::isfinite(centre_tolerance_px)))
    return invalid(why, "centre_tolerance_px must be finite and > 0");
  if (!(prediction_rotation_error_deg >= 0.0 && prediction_rotation_error_deg < 90.0))
    return invalid(why, "prediction_rotation_error_deg must be in [0, 90)");
  if (!(prediction_translation_error_mm >= 0.0 && prediction_translation_error_mm < 1000.0))
    return invalid(why, "prediction_translation_error_mm must be in [0, 1000)");
  if (!(std::abs(wrist_pitch_rad) <= 1.5)) return invalid(why, "wrist_pitch_rad must be in ±1.5");
  if (!(clasper_rad >= 0.0 && clasper_rad <= 1.5))
    return invalid(why, "clasper_rad must be in [0, 1.5]");
  if (occlude_from < 0 || occlude_frames < 0)
    return invalid(why, "occlude_from and occlude_frames must be >= 0");
  return true;
}

bool GuidedDissectionOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!calibration.is_valid(&inner)) return invalid(why, "calibration: " + inner);
  if (!follow.is_valid(&inner)) return invalid(why, "follow: " + inner);
  if (!servo.is_valid(&inner)) return invalid(why, "servo: " + inner);
  if (!guide.is_valid(&inner)) return invalid(why, "guide: " + inner);
  if (!depth.is_valid(&inner)) return invalid(why, "depth: " + inner);
  if (!extraction.is_valid(&inner)) return invalid(why, "extraction: " + inner);
  if (depth.runs.empty()) return invalid(why, "depth: one matcher run is needed");
  if (command_gesture.empty()) return invalid(why, "command_gesture must not be empty");
  if (!(vision_rate_hz > 0.0 && vision_rate_hz <= guide.rate_hz))
    return invalid(why, "vision_rate_hz must be in (0, guide.rate_hz]");
  if (!(servo_tolerance_px > 0.0 && std::isfinite(servo_tolerance_px)))
    return invalid(why, "servo_tolerance_px must be finite and > 0");
  if (!(servo_timeout_s > 0.0 && std::isfinite(servo_timeout_s)))
    return invalid(why, "servo_timeout_s must be finite and > 0");
  if (!(cut_timeout_s > 0.0 && std::isfinite(cut_timeout_s)))
    return invalid(why, "cut_timeout_s must be finite and > 0");
  if (!(feature_noise_px >= 0.0 && std::isfinite(feature_noise_px)))
    return invalid(why, "feature_noise_px must be finite and >= 0");
  if (!(blade_vision_noise >= 0.0 && std::isfinite(blade_vision_noise)))
    return invalid(why, "blade_vision_noise must be finite and >= 0");
  if (!(std::abs(path_amplitude) <= kMaxReachMm))
    return invalid(why, detail::concat("path_amplitude must be within ±", kMaxReachMm, " mm"));
  if (!(path_wavelength > 0.0 && path_wavelength <= kMaxReachMm))
    return invalid(why, detail::concat("path_wavelength must be in (0, ", kMaxReachMm, "] mm"));
  if (!(path_length > 2.0 * kStartR && path_length <= kMaxReachMm))
    return invalid(
        why, detail::concat("path_length must be in (", 2.0 * kStartR, ", ", kMaxReachMm, "] mm"));
  if (!(std::abs(start_offset) <= kMaxReachMm))
    return invalid(why, detail::concat("start_offset must be within ±", kMaxReachMm, " mm"));
  if (trace_every < 1) return invalid(why, "trace_every must be >= 1");
  if (point_cloud_stride < 1 || point_cloud_stride > 64)
    return invalid(why, "point_cloud_stride must be in [1, 64]");
  return true;
}

control::PlanarPath make_planned_path(const GuidedDissectionOptions& options) {
  return control::make_sine_path(options.path_amplitude, options.path_wavelength,
                                 options.path_length, 481);
}

GuidedDissection::GuidedDissection(const GuidedDissectionOptions& options,
                                   GuidedDissectionDevices devices, GuidedDissectionInputs inputs)
    : options_((check_options(options, "GuidedDissectionOptions"), options)),
      devices_(devices),
      inputs_(std::move(inputs)),
      machine_(make_machine()),
      path_(make_planned_path(options)),
      servo_(servo_options(options)),
      guide_(path_, options.guide),
      rng_(options.seed),
      camera_servo_(camera_servo_options(options)),
      T_error_(base_to_base_error(options.follow)) {
  check_argument(devices_.instrument != nullptr && devices_.master != nullptr,
                 "GuidedDissection: the instrument arm and the haptic master are required");
  check_argument(inputs_.recognizer != nullptr, "GuidedDissection: a recogniser is required");
  const auto& g = inputs_.recognizer->gestures();
  check_argument(std::any_of(g.begin(), g.end(),
                             [&](const auto& m) { return m.name == options.command_gesture; }),
                 "GuidedDissection: the recogniser does not know the command gesture '" +
                     options.command_gesture + "'");
  const GuidedDissectionCalibration& c = options_.calibration;
  T_right_left_ = make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-c.baseline, 0, 0));
  const Eigen::Vector3d right = T_right_left_ * c.incision_point;
  s_goal_ << project(c.incision_point), project(right);
  const char* names[] = {"command_gesture", "laparoscope_following", "visual_servoing",
                         "depth",           "guided_cutting",        "done"};
  const char* units[] = {"nats", "px", "mm", "px", "mm", "mm"};
  for (int i = 0; i < 6; ++i)
    result_.steps.push_back({i + 1, names[i], "not_reached", 0, 0, 0, 0, units[i]});
  if (devices_.laparoscope != nullptr) {
    sim::LaparoscopeSequenceOptions r = options_.follow.render;
    r.frames = 1;
    r.effects.occlusion = false;
    r.motion.trocar_mm = c.instrument_trocar;  // where the rendered shaft enters
    scene_ = std::make_unique<sim::LaparoscopeSequence>(r);
    tracker_ = std::make_unique<tracking::InstrumentTracker>(options_.follow.tracker);
    const camera::PinholeCamera& lens = scene_->camera();
    ideal_.emplace(lens.width(), lens.height(), lens.intrinsics(), camera::Distortion{});
    undistort_ = tracking::undistorted_frames(
        [this](std::size_t) -> std::optional<cv::Mat> { return frame_; }, lens);
  }
}

bool GuidedDissection::finished() const {
  const std::string& s = machine_.state();
  return s == kDone || s == kRejected || s == kSafe;
}

void GuidedDissection::fire(Event event, double t) {
  const bool was_safe = machine_.in_safe_state();
  machine_.fire(event, t);
  if (!was_safe && machine_.in_safe_state()) enter_safe(now_);
}

void GuidedDissection::begin_step(int number, double t) {
  StepReport& s = result_.steps[static_cast<std::size_t>(number - 1)];
  s.start_s = s.end_s = t;
  step_wall_start_[number - 1] = std::chrono::steady_clock::now();
}

void GuidedDissection::end_step(int number, double t, const std::string& outcome) {
  StepReport& s = result_.steps[static_cast<std::size_t>(number - 1)];
  s.end_s = t;
  s.outcome = outcome;
  const auto begun = step_wall_start_[number - 1];
  if (begun != std::chrono::steady_clock::time_point{})
    s.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - begun).count();
}

void GuidedDissection::start(adapters::TimePoint now) {
  if (started_) return;
  started_ = true;
  start_ = now_ = now;
  fire(Event::kStart, 0.0);
  begin_step(1, 0.0);
}

void GuidedDissection::stop(adapters::TimePoint now) {
  now_ = now;
  fire(Event::kOperatorAbort, started_ ? seconds_between(start_, now) : 0.0);
}

/// The safe state: zero force to the master, zero velocity to the arm; the step that was running
/// is marked failed.
void GuidedDissection::enter_safe(adapters::TimePoint now) {
  send_force(Eigen::Vector2d::Zero(), now);
  servo_twist_.setZero();
  camera_twist_.setZero();
  (void)devices_.instrument->servo_cv({Vector6d::Zero(), now});
  if (devices_.laparoscope != nullptr)
    (void)devices_.laparoscope->servo_cv({Vector6d::Zero(), now});
  const double t = started_ ? seconds_between(start_, now) : 0.0;
  if (!started_) return;
  for (StepReport& s : result_.steps) {
    if (s.outcome != "not_reached") continue;
    end_step(s.number, t, "failed");  // the step that was running
    break;
  }
}

void GuidedDissection::send_force(const Eigen::Vector2d& force, adapters::TimePoint now) {
  Vector6d w = Vector6d::Zero();
  w.head<2>() = force;
  if (!w.allFinite()) {
    result_.commands_finite = false;
    w.setZero();
  }
  result_.cut_max_force = std::max(result_.cut_max_force, w.head<3>().norm());
  (void)devices_.master->servo_cf({w, now});
}

void GuidedDissection::step(adapters::TimePoint now) {
  if (!started_ || finished()) {
    if (machine_.in_safe_state()) send_force(Eigen::Vector2d::Zero(), now);
    return;
  }
  now_ = now;
  const double t = seconds_between(start_, now);
  const std::string& s = machine_.state();
  if (s == kAwaitGesture) {
    step_gesture(t);
  } else if (s == kFollow || s == kFollowHold) {
    step_follow(t);
  } else if (s == kServo) {
    step_servo(t);
  } else if (s == kDepth) {
    step_depth(t);
  } else if (s == kCutting || s == kCutHold || s == kCutPaused) {
    step_cut(t, now);
  }
}

/// Step 1: one call of the recogniser on the operator's manipulation.
void GuidedDissection::step_gesture(double t) {
  result_.gesture = inputs_.recognizer->recognize(inputs_.operator_motion);
  const bool command =
      result_.gesture.recognized() && result_.gesture.gesture == options_.command_gesture;
  StepReport& report = result_.steps[0];
  report.error = result_.gesture.log_likelihood_ratio.value_or(0.0);
  end_step(1, t, command ? "done" : "failed");
  fire(command ? Event::kGestureRecognised : Event::kGestureRejected, t);
  if (!command) return;
  begin_step(2, t);
  next_frame_s_ = t;
  if (devices_.laparoscope == nullptr) {  // no laparoscope arm: nothing to follow with
    end_step(2, t, "skipped");
    begin_servo(t);
    return fire(Event::kTargetReached, t);
  }
}

/// Step 2, one tick: at every laparoscope frame render, track, and a new camera command, re-sent
/// every tick; after the last frame, step 3.
void GuidedDissection::step_follow(double t) {
  if (!read_devices(t)) return;
  if (t >= next_frame_s_) {
    next_frame_s_ += 1.0 / options_.vision_rate_hz;
    if (!follow_frame(t)) return;  // a fault was fired
    if (static_cast<int>(result_.follow.size()) >= options_.follow.frames) return end_follow(t);
  }
  (void)devices_.laparoscope->servo_cv({camera_twist_, now_});
}

/// One laparoscope frame of step 2: the view of both arms' poses rendered (with the injected
/// fold, if any), the hybrid tracker on it with the kinematic prediction, scoring on the
/// renderer's truth, the camera servo (4.24) on the tracked tip. False when a fault was fired.
bool GuidedDissection::follow_frame(double t) {
  const FollowOptions& f = options_.follow;
  const adapters::Sample<Eigen::Isometry3d> arm = devices_.instrument->measured_cp();
  const Eigen::Isometry3d& T_W_E = arm.value;  // checked by read_devices
  const Eigen::Isometry3d T_W_C = devices_.laparoscope->measured_cp().value;
  const sim::InstrumentPosture posture = posture_of(T_W_E, f);
  sim::LaparoscopeView view{t, posture, T_W_C, std::nullopt, std::nullopt};
  const int k = static_cast<int>(result_.follow.size());
  if (k >= f.occlude_from && k < f.occlude_from + f.occlude_frames) {
    const Eigen::Vector3d tip = sim::instrument_frames(f.render.instrument, posture).tip_mm;
    const Eigen::Vector3d eye = T_W_C.translation();
    view.occluder = {{eye + 0.5 * (tip - eye), 0.25 * (tip - eye).norm()}};
  }
  Stopwatch render_watch;
  const sim::LaparoscopeFrame frame = scene_->render_view(view);
  result_.follow_render_seconds += render_watch.seconds();
  // The kinematic prediction (3.3)–(3.5): both arms' readings through the believed base-to-base
  // transform, the held wrist.
  const Eigen::Isometry3d T_C_E = T_W_C.inverse() * T_error_ * T_W_E;
  const sim::InstrumentFrames p = sim::instrument_frames(f.render.instrument, posture_of(T_C_E, f));
  const tracking::ShaftAxis axis{p.T_C_E.translation(), -p.T_C_E.linear().col(2),
                                 f.render.instrument.shaft_radius_mm,
                                 f.render.instrument.model_length_mm, p.tip_mm};
  tracking::KinematicPrediction prediction;
  prediction.time_s = t;
  prediction.k1.setConstant(std::numeric_limits<double>::quiet_NaN());  // invalid input
  if (const auto projected = tracking::project_axis(axis, *ideal_, t)) prediction = *projected;
  Stopwatch track_watch;
  frame_ = frame.image;
  const cv::Mat undistorted = *undistort_(0);
  const tracking::FrameResult tracked = tracker_->track(undistorted, prediction);
  result_.follow_track_seconds += track_watch.seconds();
  score_follow(t, frame.truth, tracked);
  const bool trusted = result_.follow.back().tracked;
  if (trusted) {
    result_.follow_overlay = tracking::draw_overlay(undistorted, tracked);
    const Eigen::Vector2d& g = frame.truth.tip_ideal_px;
    cv::drawMarker(result_.follow_overlay, cv::Point2d(g.x(), g.y()), cv::Scalar(0, 255, 0),
                   cv::MARKER_CROSS, 18, 2, cv::LINE_AA);
  }
  if (!trusted && machine_.state() == kFollow) fire(Event::kVisionLost, t);
  if (trusted && machine_.state() == kFollowHold) fire(Event::kVisionRegained, t);
  camera_twist_.setZero();  // held unless the tracker is trusted
  if (trusted) {
    const camera::Intrinsics& K = ideal_->intrinsics();
    const Eigen::Vector2d s((tracked.tip.x() - K.cx) / K.fx, (tracked.tip.y() - K.cy) / K.fy);
    const double depth = robot::insertion_depth(T_W_C, options_.calibration.laparoscope_trocar);
    const control::ServoCommand command = camera_servo_.step(s, p.tip_mm.z(), depth);
    if (command.status == control::ServoStatus::kOk ||
        command.status == control::ServoStatus::kSingular) {
      // The servo's twist is of C in C; the arm takes it in its base frame W.
      camera_twist_.head<3>() = T_W_C.linear() * command.twist.head<3>();
      camera_twist_.tail<3>() = T_W_C.linear() * command.twist.tail<3>();
    }
  }
  if (!camera_twist_.allFinite()) {
    result_.commands_finite = false;
    camera_twist_.setZero();
    fire(Event::kMeasurementInvalid, t);
    return false;
  }
  result_.follow.back().camera_speed = camera_twist_.head<3>().norm();
  return true;
}

/// The frame's score on the renderer's truth: tracked tip against the true tip, the true tip
/// against the image centre (both in the undistorted image the tracker sees).
void GuidedDissection::score_follow(double t, const sim::LaparoscopeTruth& truth,
                                    const tracking::FrameResult& tracked) {
  FollowSample sample;
  sample.time_s = t;
  sample.status = tracked.status;
  sample.tracked = tracked.good() && tracked.tip.allFinite() && ideal_->contains(tracked.tip);
  sample.tip_px = tracked.tip;
  sample.true_tip_px = truth.tip_ideal_px;
  const camera::Intrinsics& K = ideal_->intrinsics();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  sample.centre_error_px = truth.tip_ideal_px.allFinite()
                               ? (truth.tip_ideal_px - Eigen::Vector2d(K.cx, K.cy)).norm()
                               : nan;
  sample.tip_error_px =
      sample.tracked && truth.visible ? (tracked.tip - truth.tip_ideal_px).norm() : nan;
  if (std::isfinite(sample.tip_error_px)) {
    sum_tip2_ += sample.tip_error_px * sample.tip_error_px;
    ++n_tip_;
    result_.follow_tip_rms_px = std::sqrt(sum_tip2_ / n_tip_);
    result_.follow_tip_max_px = std::max(result_.follow_tip_max_px, sample.tip_error_px);
  }
  if (sample.tracked) ++result_.follow_tracked_frames;
  result_.follow_final_centre_px = sample.centre_error_px;
  result_.follow.push_back(sample);
}

/// The end of step 2: the camera stops; done when it ends tracking and centred.
void GuidedDissection::end_follow(double t) {
  camera_twist_.setZero();
  (void)devices_.laparoscope->servo_cv({camera_twist_, now_});
  const bool centred = machine_.state() == kFollow &&
                       result_.follow_final_centre_px <= options_.follow.centre_tolerance_px;
  result_.steps[1].error = result_.follow_final_centre_px;
  end_step(2, t, centred ? "done" : "failed");
  begin_servo(t);
  fire(Event::kTargetReached, t);
}

/// Step 3 starts: the laparoscope's pose is frozen as the servo's camera; the goal is the
/// incision point seen from it.
void GuidedDissection::begin_servo(double t) {
  begin_step(3, t);
  next_frame_s_ = t;
  T_C_W_.setIdentity();
  if (devices_.laparoscope != nullptr) {
    const adapters::Sample<Eigen::Isometry3d> cam = devices_.laparoscope->measured_cp();
    if (cam.ok() && cam.value.matrix().allFinite()) T_C_W_ = cam.value.inverse();
  }
  const Eigen::Vector3d left = T_C_W_ * options_.calibration.incision_point;
  s_goal_ << project(left), project(T_right_left_ * left);
}

/// Step 3, one tick: at every vision frame a new servo command from the tracked tip (IBVS once
/// the tip is in both images, PBVS on the arm's kinematics before), re-sent every tick so that
/// the arm's velocity command stays fresh.
void GuidedDissection::step_servo(double t) {
  if (!read_devices(t)) return;  // every device is watched in every active step
  const adapters::Sample<Eigen::Isometry3d> pose = devices_.instrument->measured_cp();
  if (!pose.ok()) return fire(Event::kDeviceDisconnected, t);
  if (!pose.value.matrix().allFinite()) return fire(Event::kMeasurementInvalid, t);
  if (t >= next_frame_s_) {
    next_frame_s_ += 1.0 / options_.vision_rate_hz;
    const GuidedDissectionCalibration& c = options_.calibration;
    const Eigen::Isometry3d& T = pose.value;  // E in W
    const Eigen::Vector3d p_left = T_C_W_ * T.translation(), p_right = T_right_left_ * p_left;
    const double noise = options_.feature_noise_px / c.focal_px;
    Eigen::Vector4d s;
    s << project(p_left), project(p_right);
    for (int i = 0; i < 4; ++i) s(i) += noise * gauss_(rng_);
    const double hw = 0.5 * (c.width - 10) / c.focal_px, hh = 0.5 * (c.height - 10) / c.focal_px;
    const bool in_view = p_left.z() > 0 && p_right.z() > 0 && std::abs(s(0)) < hw &&
                         std::abs(s(1)) < hh && std::abs(s(2)) < hw && std::abs(s(3)) < hh;
    image_based_ = image_based_ || in_view;
    const Eigen::Matrix3d R_E_left = (T_C_W_.linear() * T.linear()).transpose();
    const double depth = robot::insertion_depth(T, c.instrument_trocar);
    control::ServoCommand command;
    if (image_based_) {
      const double disparity = s(0) - s(2);
      const double z = disparity > 1e-9 ? c.baseline / disparity : -1.0;
      command = servo_.step(s, s_goal_, z, z, T_right_left_, R_E_left, depth);
    } else {
      command = servo_.step_position(p_left, T_C_W_ * c.incision_point, R_E_left, depth);
    }
    // The servo's twist is of E in E; the arm takes it in its base frame (the left camera).
    servo_twist_.head<3>() = T.linear() * command.twist.head<3>();
    servo_twist_.tail<3>() = T.linear() * command.twist.tail<3>();
    if (!servo_twist_.allFinite()) {
      result_.commands_finite = false;
      return fire(Event::kMeasurementInvalid, t);
    }
    ++result_.servo_frames;
    const double err_px = image_based_ ? (s - s_goal_).cwiseAbs().maxCoeff() * c.focal_px : 1e9;
    result_.servo_error_px.push_back(image_based_ ? err_px : -1.0);
    // Scoring on the truth: the simulated arm's reading is its exact forward kinematics.
    result_.servo_final_error_px = err_px;
    result_.servo_final_error_mm = (T.translation() - c.incision_point).norm();
    result_.steps[2].error = result_.servo_final_error_mm;
    if (image_based_ && err_px < options_.servo_tolerance_px) {
      servo_twist_.setZero();
      (void)devices_.instrument->servo_cv({servo_twist_, now_});
      end_step(3, t, "done");
      begin_step(4, t);
      return fire(Event::kTargetReached, t);
    }
  }
  if (t - result_.steps[2].start_s > options_.servo_timeout_s)
    return fire(Event::kOperatorAbort, t);
  (void)devices_.instrument->servo_cv({servo_twist_, now_});
}

/// Step 4: the depth chain in one call (blocking), scored on the simulator's disparity, then
/// the structure to cut extracted from its left image and disparity.
void GuidedDissection::step_depth(double t) {
  if (inputs_.pattern != nullptr) {
    const experiment::SimulatedPairResult r =
        experiment::evaluate_simulated_pair(*inputs_.pattern, options_.depth);
    result_.depth_ran = true;
    result_.depth_metrics = r.runs.front().metrics;
    result_.depth_seconds = r.seconds;
    result_.depth_left = r.pair.left_sensor;
    result_.depth_disparity = r.runs.front().result.disparity;
    result_.depth_truth = r.pair.truth;
    result_.depth_rectified_left = r.pair.rectified.left;
    result_.depth_points = control::disparity_points(
        result_.depth_disparity, micro_rectified_camera(), options_.point_cloud_stride);
    result_.steps[3].error = r.runs.front().metrics.rms;
    if (!extract_path(t, r)) return;
    end_step(4, t, "done");
  } else {
    end_step(4, t, "skipped");
  }
  begin_step(5, t);
  engage_cut();
  last_vision_s_ = t;
  fire(Event::kTargetReached, t);
}

/// The structure to cut from step 4's rectified left image and disparity: on success the guide
/// follows it and the cut is scored against the marking's true curve; otherwise vision_lost
/// (the safe state) and false.
bool GuidedDissection::extract_path(double t, const experiment::SimulatedPairResult& depth) {
  const control::StructureExtractionResult e =
      control::extract_structure(depth.pair.rectified.left, depth.runs.front().result.disparity,
                                 micro_rectified_camera(), options_.extraction);
  result_.extraction_status = e.status;
  result_.extraction_message = e.message;
  result_.extraction_seconds = e.seconds;
  result_.extracted_px = e.centreline_px;
  result_.extracted_points_cam = e.points_cam;
  if (e.status != control::StructureStatus::kOk || e.path->length() <= 2.0 * kStartR) {
    if (e.status == control::StructureStatus::kOk) {
      result_.extraction_status = control::StructureStatus::kFailed;
      result_.extraction_message = "the extracted path is shorter than 2 mm";
    }
    fire(Event::kVisionLost, t);
    return false;
  }
  result_.T_cam_cut = e.T_cam_cut;
  result_.extracted_path_mm = e.path_mm;
  result_.plane_fit_rms_mm = e.plane_rms_mm;
  score_extraction(e);
  path_ = *e.path;
  guide_.set_path(path_);
  result_.path_extracted = true;
  return true;
}

/// The extraction against the simulator's truth: the marked 3D curve projected into the fitted
/// cut plane K is the true path (the cut's reference from now on); the extracted points' distance
/// to it and the true curve's distance to the plane. No truth without a marking: NaN.
void GuidedDissection::score_extraction(const control::StructureExtractionResult& e) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!options_.depth.scene.marking.enabled) {
    result_.extraction_rms_mm = result_.extraction_max_mm = nan;
    result_.plane_rms_mm = result_.plane_max_mm = nan;
    return;
  }
  const std::vector<Eigen::Vector3d> curve = sim::marking_curve(options_.depth.scene, 401);
  const Eigen::Vector3d n = e.T_cam_cut.linear().col(2);
  double s2 = 0.0;
  result_.true_path_mm.clear();
  result_.plane_max_mm = 0.0;
  for (const Eigen::Vector3d& p : curve) {
    result_.true_path_mm.push_back(control::to_cut_plane(e.T_cam_cut, p));
    const double d = std::abs((p - e.T_cam_cut.translation()).dot(n));
    s2 += d * d;
    result_.plane_max_mm = std::max(result_.plane_max_mm, d);
  }
  result_.plane_rms_mm = std::sqrt(s2 / static_cast<double>(curve.size()));
  truth_.emplace(result_.true_path_mm);
  const control::PathDeviation d = control::path_deviation(*truth_, e.path_mm);
  result_.extraction_rms_mm = d.rms;
  result_.extraction_max_mm = d.max;
}

/// (Re-)engages the guide at the blade's last measurement and the stylus's current position.
void GuidedDissection::engage_cut() {
  if (!cut_engaged_) {
    const control::PathPoint p0 = path_.evaluate(kStartR);
    const Eigen::Vector2d t0 = p0.d1.normalized(), n0(-t0.y(), t0.x());
    blade_ = p0.position + options_.start_offset * n0;
    theta_m_ = p0.tangent_angle();
    last_seen_ = blade_;
    r_track_ = path_.closest(blade_);
    r_score_ = true_path().closest(blade_);
    cut_engaged_ = true;
  }
  const adapters::Sample<Eigen::Isometry3d> stylus = devices_.master->measured_cp();
  device_ = stylus.value.translation().head<2>();
  if (!device_.allFinite()) device_.setZero();  // the next tick reports the invalid measurement
  guide_.engage(last_seen_, theta_m_, device_);
}

/// Reads both devices; fires the fault and returns false when one does not answer or reports a
/// non-finite value. Sets device_ to the stylus position.
bool GuidedDissection::read_devices(double t) {
  const adapters::Sample<Eigen::Isometry3d> stylus = devices_.master->measured_cp();
  const adapters::Sample<Eigen::Isometry3d> arm = devices_.instrument->measured_cp();
  if (!stylus.ok() || !arm.ok()) {
    fire(Event::kDeviceDisconnected, t);
    return false;
  }
  if (!stylus.value.matrix().allFinite() || !arm.value.matrix().allFinite()) {
    fire(Event::kMeasurementInvalid, t);
    return false;
  }
  if (devices_.laparoscope != nullptr) {
    const adapters::Sample<Eigen::Isometry3d> camera = devices_.laparoscope->measured_cp();
    if (!camera.ok()) {
      fire(Event::kDeviceDisconnected, t);
      return false;
    }
    if (!camera.value.matrix().allFinite()) {
      fire(Event::kMeasurementInvalid, t);
      return false;
    }
  }
  device_ = stylus.value.translation().head<2>();
  return true;
}

/// Whether a new blade measurement arrived this tick: a new micro-camera frame with status ok, or
/// (no camera) the next 1/vision_rate_hz tick.
bool GuidedDissection::vision_frame(double t) {
  if (devices_.micro_camera != nullptr) {
    const adapters::Sample<adapters::StereoImages> frame = devices_.micro_camera->read();
    if (!frame.ok() || frame.sequence == camera_sequence_) return false;
    camera_sequence_ = frame.sequence;
    return true;
  }
  if (t - last_vision_s_ + 1e-9 < 1.0 / options_.vision_rate_hz) return false;
  return true;
}

/// Step 5, one haptic tick.
void GuidedDissection::step_cut(double t, adapters::TimePoint now) {
  if (!read_devices(t)) return;
  const bool frame = vision_frame(t);
  if (frame) {
    last_vision_s_ = t;
    last_seen_ = blade_ + options_.blade_vision_noise * Eigen::Vector2d(gauss_(rng_), gauss_(rng_));
    ++result_.vision_frames;
  }
  if (machine_.state() == kCutPaused) {
    send_force(Eigen::Vector2d::Zero(), now);
    if (pedal_) {
      engage_cut();
      fire(Event::kPedalPressed, t);
    }
    return;
  }
  if (!pedal_) {
    fire(Event::kPedalReleased, t);
    send_force(Eigen::Vector2d::Zero(), now);
    return;
  }
  const bool stale = t - last_vision_s_ > options_.guide.stale_after;
  if (stale && machine_.state() == kCutting) fire(Event::kVisionLost, t);
  if (frame && machine_.state() == kCutHold) fire(Event::kVisionRegained, t);
  control::HapticInput in;
  in.device_position = device_;
  in.has_vision = frame;
  in.vision_blade = last_seen_;
  const control::HapticOutput out = guide_.step(in);
  const double dt = 1.0 / options_.guide.rate_hz;
  blade_ += dt * out.v * Eigen::Vector2d(std::cos(theta_m_), std::sin(theta_m_));
  theta_m_ = out.blade_angle;
  send_force(out.force, now);
  ++result_.cut_steps;
  score_cut_step(t, device_, out.force.norm());
  if (r_track_ >= path_.length() - 0.5) {
    end_step(5, t, "done");
    end_step(6, t, "done");
    result_.steps[5].start_s = t;
    result_.steps[5].error = result_.cut_rms_mm;
    send_force(Eigen::Vector2d::Zero(), now);
    return fire(Event::kTargetReached, t);
  }
  if (t - result_.steps[4].start_s > options_.cut_timeout_s) fire(Event::kOperatorAbort, t);
}

/// The cut's scoring on the truth, in one place: the true blade's signed distance to the true
/// path (the marking's curve in K, or the planned path without step 4) at its closest point
/// (4.28), over the whole cut. The progress along the followed path ends the cut.
void GuidedDissection::score_cut_step(double t, const Eigen::Vector2d& device, double force) {
  r_track_ = path_.closest_local(blade_, r_track_);
  const control::PlanarPath& truth = true_path();
  r_score_ = truth.closest_local(blade_, r_score_);
  const control::PathErrors e = truth.errors(blade_, theta_m_, r_score_);
  sum_y2_ += e.y1 * e.y1;
  ++n_scored_;
  result_.cut_max_mm = std::max(result_.cut_max_mm, std::abs(e.y1));
  result_.cut_rms_mm = std::sqrt(sum_y2_ / static_cast<double>(n_scored_));
  result_.cut_length_mm = r_track_;
  result_.steps[4].error = result_.cut_rms_mm;
  if (result_.cut_steps % static_cast<std::size_t>(options_.trace_every) == 1 ||
      options_.trace_every == 1)
    result_.cut_trace.push_back({t, blade_, device, e.y1, force});
}

namespace {

/// An arm through `trocar` (the RCM chain, pointed at `tip`), at `tip`, moved by RCM inverse
/// kinematics: the instrument arm and the laparoscope arm are both this.
std::unique_ptr<adapters::SimulatedArm> simulated_rcm_arm(
    const char* name, const Eigen::Vector3d& trocar, const Eigen::Vector3d& tip,
    std::shared_ptr<const adapters::Clock> clock, double max_joint_speed, const char* refusal) {
  robot::SerialChain chain = robot::make_rcm_instrument(robot::rcm_frame_towards(trocar, tip));
  const std::optional<robot::JointVector> q0 = robot::rcm_inverse_kinematics(chain, tip);
  check_argument(q0.has_value(), refusal);
  adapters::SimulatedArmOptions o;
  o.name = name;
  o.initial_position = *q0;
  o.max_joint_speed = max_joint_speed;
  o.inverse_kinematics = [](const robot::SerialChain& c, const Eigen::Isometry3d& target,
                            const robot::JointVector&) {
    return robot::rcm_inverse_kinematics(c, target.translation());
  };
  return std::make_unique<adapters::SimulatedArm>(std::move(chain), o, std::move(clock));
}

}  // namespace

std::unique_ptr<adapters::SimulatedArm> simulated_instrument_arm(
    const GuidedDissectionCalibration& calibration, const Eigen::Vector3d& tip_start,
    std::shared_ptr<const adapters::Clock> clock, double max_joint_speed) {
  return simulated_rcm_arm("PSM1", calibration.instrument_trocar, tip_start, std::move(clock),
                           max_joint_speed,
                           "simulated_instrument_arm: the start coincides with the trocar");
}

std::unique_ptr<adapters::SimulatedArm> simulated_laparoscope_arm(
    const GuidedDissectionCalibration& calibration, std::shared_ptr<const adapters::Clock> clock,
    double max_joint_speed) {
  return simulated_rcm_arm("ECM", calibration.laparoscope_trocar, Eigen::Vector3d::Zero(),
                           std::move(clock), max_joint_speed,
                           "simulated_laparoscope_arm: the trocar is at the camera");
}

std::shared_ptr<const gesture::GestureRecognizer> train_synthetic_recognizer(int per_gesture,
                                                                             std::uint64_t seed) {
  std::vector<gesture::LabeledTrajectory> demos;
  for (const gesture::SyntheticDemo& d :
       gesture::synthesize_set({gesture::teacher_user(seed)}, per_gesture, true))
    demos.push_back({gesture::to_string(d.kind), d.trajectory});
  return std::make_shared<const gesture::GestureRecognizer>(
      gesture::GestureRecognizer::train(demos).recognizer);
}

}  // namespace onlinesurg::program

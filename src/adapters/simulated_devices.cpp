#include "onlinesurg/adapters/simulated_devices.hpp"

#include <algorithm>
#include <cmath>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters {

namespace {

double seconds(Duration d) { return std::chrono::duration<double>(d).count(); }

Duration to_duration(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}

}  // namespace

// ---- stereo camera on the renderer --------------------------------------------------------------

bool SimulatedCameraOptions::is_valid(std::string* why) const {
  if (name.empty()) return invalid(why, "name must not be empty");
  if (!(std::isfinite(frame_rate_hz) && frame_rate_hz > 0.0))
    return invalid(why, "frame_rate_hz must be finite and > 0");
  return safety.is_valid(why);
}

SimulatedStereoCamera::SimulatedStereoCamera(std::shared_ptr<const sim::Scene> scene,
                                             std::shared_ptr<const sim::StereoRenderer> renderer,
                                             std::shared_ptr<const sim::Projector> projector,
                                             const SimulatedCameraOptions& options,
                                             std::shared_ptr<const Clock> clock)
    : scene_(std::move(scene)),
      renderer_(std::move(renderer)),
      projector_(std::move(projector)),
      options_(options),
      guard_(options.safety, std::move(clock)) {
  check_options(options_, "SimulatedCameraOptions");
  check_argument(scene_ != nullptr && renderer_ != nullptr,
                 "SimulatedStereoCamera: scene and renderer must not be null");
  check_argument(scene_->committed(), "SimulatedStereoCamera: the scene must be committed");
  start_ = guard_.now();
}

Sample<StereoImages> SimulatedStereoCamera::read() {
  const std::scoped_lock lock(mutex_);
  const TimePoint now = guard_.now();
  const auto due = static_cast<std::uint64_t>(
      std::floor(seconds(now - start_) * options_.frame_rate_hz));  // frame index due now
  if (!responding_ || (last_.sequence > 0 && due + 1 == last_.sequence)) {
    last_.status = guard_.classify(last_.stamp);
    return last_;
  }
  if (last_.sequence > 0 && due > last_.sequence) dropped_ += due - last_.sequence;
  const sim::StereoFrame frame = renderer_->render(*scene_, projector_.get());
  Sample<StereoImages> s;
  s.value.left = frame.left.image;
  s.value.right = frame.right.image;
  s.value.source_time_s = static_cast<double>(due) / options_.frame_rate_hz;
  s.stamp = start_ + to_duration(s.value.source_time_s);
  s.sequence = due + 1;
  guard_.heard_from_device(s.stamp);
  s.status = guard_.classify(s.stamp);
  last_ = s;
  return s;
}

std::uint64_t SimulatedStereoCamera::dropped_frames() const {
  const std::scoped_lock lock(mutex_);
  return dropped_;
}

void SimulatedStereoCamera::set_scene(std::shared_ptr<const sim::Scene> scene) {
  check_argument(scene != nullptr && scene->committed(),
                 "SimulatedStereoCamera::set_scene: the scene must be committed");
  const std::scoped_lock lock(mutex_);
  scene_ = std::move(scene);
}

void SimulatedStereoCamera::set_responding(bool responding) {
  const std::scoped_lock lock(mutex_);
  responding_ = responding;
}

// ---- haptic device held by the simulated operator -----------------------------------------------

bool SimulatedHapticOptions::is_valid(std::string* why) const {
  if (name.empty()) return invalid(why, "name must not be empty");
  if (!cut.is_valid(why)) return false;
  return safety.is_valid(why);
}

SimulatedHapticDevice::SimulatedHapticDevice(const SimulatedHapticOptions& options,
                                             std::shared_ptr<const Clock> clock)
    : options_(options), guard_(options.safety, std::move(clock)) {
  check_options(options_, "SimulatedHapticOptions");
  options_.cut.sample_every = 1;
  const control::CutSimulationResult run = control::simulate_cut(options_.cut);
  path_.reserve(run.samples.size());
  for (const control::CutSample& s : run.samples) path_.push_back(s.device);
  check_argument(!path_.empty(), "SimulatedHapticDevice: the cut simulation has no samples");
  start_ = guard_.now();
  last_update_ = start_;
  position_ = path_.front();
  guard_.heard_from_device(start_);
  sequence_ = 1;
}

void SimulatedHapticDevice::advance() {
  const TimePoint now = guard_.now();
  if (!responding_ || now <= last_update_) return;
  const double rate = options_.cut.guide.rate_hz;
  const double elapsed = seconds(now - start_);
  if (elapsed * rate > static_cast<double>(path_.size() - 1)) return;  // the operator let go
  // The force acts only while its command is fresh (stamp + command_timeout).
  const TimePoint until = wrench_stamp_ == TimePoint{}
                              ? last_update_
                              : wrench_stamp_ + guard_.options().command_timeout;
  const double pushed = std::max(0.0, seconds(std::min(now, until) - last_update_));
  offset_ += options_.cut.human.hand_compliance * pushed * wrench_.head<2>();
  const double x = elapsed * rate;
  const auto i = static_cast<std::size_t>(x);
  const double w = x - static_cast<double>(i);
  const Eigen::Vector2d hand =
      i + 1 < path_.size() ? Eigen::Vector2d((1.0 - w) * path_[i] + w * path_[i + 1]) : path_[i];
  const Eigen::Vector2d p = hand + offset_;
  velocity_ = (p - position_) / seconds(now - last_update_);
  position_ = p;
  last_update_ = now;
  guard_.heard_from_device(now);
  ++sequence_;
}

Sample<Eigen::Isometry3d> SimulatedHapticDevice::measured_cp() {
  const std::scoped_lock lock(mutex_);
  advance();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << position_, 0.0;
  return {T, last_update_, sequence_, guard_.classify(last_update_)};
}

Sample<Vector6d> SimulatedHapticDevice::measured_cv() {
  const std::scoped_lock lock(mutex_);
  advance();
  Vector6d v = Vector6d::Zero();
  v.head<2>() = velocity_;
  return {v, last_update_, sequence_, guard_.classify(last_update_)};
}

CommandStatus SimulatedHapticDevice::servo_cf(const WrenchCommand& command) {
  const std::scoped_lock lock(mutex_);
  advance();
  const CommandStatus status = guard_.check_wrench(command, Readiness::kReady);
  if (status != CommandStatus::kAccepted) return status;
  wrench_ = command.value;
  wrench_stamp_ = command.stamp;
  return status;
}

CommandCounters SimulatedHapticDevice::command_counters() const {
  const std::scoped_lock lock(mutex_);
  return guard_.counters();
}

Vector6d SimulatedHapticDevice::rendered_wrench() const {
  const std::scoped_lock lock(mutex_);
  return guard_.still_valid(wrench_stamp_) ? wrench_ : Vector6d::Zero();
}

void SimulatedHapticDevice::set_responding(bool responding) {
  const std::scoped_lock lock(mutex_);
  advance();
  responding_ = responding;
}

// ---- eye tracker on the gaze simulation ---------------------------------------------------------

bool SimulatedEyeTrackerOptions::is_valid(std::string* why) const {
  if (name.empty()) return invalid(why, "name must not be empty");
  if (!gaze.is_valid(why)) return false;
  return safety.is_valid(why);
}

SimulatedEyeTracker::SimulatedEyeTracker(const SimulatedEyeTrackerOptions& options,
                                         std::shared_ptr<const Clock> clock)
    : options_(options), guard_(options.safety, std::move(clock)) {
  check_options(options_, "SimulatedEyeTrackerOptions");
  options_.gaze.sample_every = 1;
  samples_ = control::simulate_gaze(options_.gaze).samples;
  check_argument(!samples_.empty(), "SimulatedEyeTracker: the gaze simulation has no samples");
  start_ = guard_.now();
}

Sample<GazePoint> SimulatedEyeTracker::read() {
  const std::scoped_lock lock(mutex_);
  const double x = seconds(guard_.now() - start_) * options_.gaze.sample_rate_hz;
  const auto due = static_cast<std::size_t>(std::floor(x));
  if (responding_ && due < samples_.size() && due + 1 != last_.sequence) {
    const control::GazeSample& g = samples_[due];
    last_.value.screen_px = g.raw_px;
    last_.value.valid = g.raw_px.allFinite();
    last_.stamp = start_ + to_duration(static_cast<double>(due) / options_.gaze.sample_rate_hz);
    last_.sequence = due + 1;
    guard_.heard_from_device(last_.stamp);
  }
  last_.status = guard_.classify(last_.stamp);
  return last_;
}

void SimulatedEyeTracker::set_responding(bool responding) {
  const std::scoped_lock lock(mutex_);
  responding_ = responding;
}

}  // namespace onlinesurg::adapters

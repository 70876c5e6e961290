#pragma once
/// Value types of the device interfaces (CRTK names, as the dVRK uses them from 2.2 on): monotonic
/// time stamps, an injectable clock, a status and a sequence number on every read, timestamped
/// commands.
///
/// Units are the library's: mm, rad, s, N, N·mm (a ROS 2 bridge converts to m). Poses are
/// `Eigen::Isometry3d` T_base_tool (core/se3.hpp conventions), twists and wrenches [linear;
/// angular] as `Vector6d`.
///
/// Thread safety: SteadyClockSource and ManualClock are safe to call from any thread.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <limits>
#include <memory>
#include <opencv2/core.hpp>

#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::adapters {

using SteadyClock = std::chrono::steady_clock;
using TimePoint = SteadyClock::time_point;
using Duration = SteadyClock::duration;

/// Source of monotonic time. Every device takes one, so that tests step time by hand instead of
/// sleeping.
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual TimePoint now() const = 0;
};

/// std::chrono::steady_clock.
class SteadyClockSource final : public Clock {
 public:
  [[nodiscard]] TimePoint now() const override { return SteadyClock::now(); }
};

/// The process-wide steady clock, the default of every device.
[[nodiscard]] std::shared_ptr<const Clock> steady_clock_source();

/// A clock that moves only when told to (tests, offline replays). Starts at an arbitrary fixed
/// point far from the epoch, so that `TimePoint{}` ("never") is always older than any reading.
class ManualClock final : public Clock {
 public:
  ManualClock() = default;
  [[nodiscard]] TimePoint now() const override { return TimePoint(Duration(ticks_.load())); }
  void advance(Duration d) { ticks_.fetch_add(d.count()); }
  void set(TimePoint t) { ticks_.store(t.time_since_epoch().count()); }

 private:
  std::atomic<Duration::rep> ticks_{
      std::chrono::duration_cast<Duration>(std::chrono::hours(1000)).count()};
};

/// The state of a reading. kStale: the device answered before, but its newest sample is older than
/// SafetyOptions::stale_after; kDisconnected: older than disconnect_after, never received, or the
/// device closed (end of a file, a failed capture).
enum class ReadStatus { kOk, kStale, kDisconnected };
[[nodiscard]] const char* to_string(ReadStatus status);

/// What every read returns: the value, when the device produced it, its sequence number (1, 2, …
/// per new sample of this stream; 0 = none yet) and the status at the time of the read.
/// With kDisconnected the value is the last one received (or default constructed).
template <typename T>
struct Sample {
  T value{};
  TimePoint stamp{};
  std::uint64_t sequence = 0;
  ReadStatus status = ReadStatus::kDisconnected;
  [[nodiscard]] bool ok() const noexcept { return status == ReadStatus::kOk; }
};

/// A command with the time it was issued (the sender's clock, the same monotonic clock as the
/// device's: one process, or a transport that maps its time). SafetyOptions says how old it may be.
template <typename T>
struct Command {
  T value{};
  TimePoint stamp{};
};

/// CRTK measured_js / setpoint_js: joint positions (rad or mm), velocities (rad/s or mm/s) and
/// efforts (N·mm or N); velocity and effort may be empty when the device does not report them.
struct JointState {
  Eigen::VectorXd position;
  Eigen::VectorXd velocity;
  Eigen::VectorXd effort;
};

/// CRTK operating states ("DISABLED", "ENABLED", "PAUSED", "FAULT").
enum class OperatingStateKind { kDisabled, kEnabled, kPaused, kFault };
[[nodiscard]] const char* to_string(OperatingStateKind state);

/// CRTK operating_state (crtk_msgs/OperatingState without the header).
struct OperatingState {
  OperatingStateKind state = OperatingStateKind::kDisabled;
  bool is_homed = false;
  bool is_busy = false;
};

/// CRTK state_command verbs.
enum class StateCommand { kEnable, kDisable, kPause, kResume };

/// Outcome of a command. Only kAccepted commands reach the device.
enum class CommandStatus {
  kAccepted,
  kStale,         ///< stamp older than command_timeout: not executed
  kInvalid,       ///< NaN/Inf, wrong size, outside the bounds, stamped in the future, unreachable
  kDisconnected,  ///< the device is not answering (its readings are stale or disconnected)
  kNotEnabled,    ///< operating state is not ENABLED
  kUnsupported,   ///< the device cannot execute this command (replays, sensors)
};
[[nodiscard]] const char* to_string(CommandStatus status);

using JointCommand = Command<Eigen::VectorXd>;   ///< servo_jp: joint positions, rad or mm
using PoseCommand = Command<Eigen::Isometry3d>;  ///< servo_cp: T_base_tool, mm
using TwistCommand = Command<Vector6d>;          ///< servo_cv: [v mm/s; ω rad/s], base frame
using WrenchCommand = Command<Vector6d>;  ///< servo_cf: body wrench [f N; τ N·mm], tool frame

/// Both images of a stereo camera, taken together.
struct StereoImages {
  cv::Mat left;
  cv::Mat right;
  /// the source's own time of the frame, s (video position, file time); NaN when it has none
  double source_time_s = std::numeric_limits<double>::quiet_NaN();
};

/// One eye-tracker sample: the gaze point on the screen, px. `valid` is false in a blink or when
/// the tracker lost the eye (then `screen_px` is NaN).
struct GazePoint {
  Eigen::Vector2d screen_px = Eigen::Vector2d::Zero();
  bool valid = false;
};

}  // namespace onlinesurg::adapters

#pragma once
/// The safety contract every device implementation keeps, in one place (CommandGuard):
///
/// 1. A command older than `command_timeout` (its stamp against the device's clock) is not
///    executed (kStale); a velocity or force command acts only until its stamp + command_timeout,
///    after which the device stops (zero velocity, zero force) unless a newer command came.
/// 2. A command with a NaN/Inf, the wrong number of joints, a value outside the joint limits or
///    beyond the bounds below, or stamped in the future is refused (kInvalid), counted, never
///    forwarded.
/// 3. A device whose newest sample is older than `stale_after` reads kStale, older than
///    `disconnect_after` kDisconnected; commands to a device that is not answering are refused
///    (kDisconnected). No read and no command waits for the device: reads return at once with
///    the last sample and its status.
///
/// Thread safety: a guard is not synchronised; the device that owns it serialises access.

#include <cstdint>
#include <memory>
#include <string>

#include "onlinesurg/adapters/types.hpp"

namespace onlinesurg::adapters {

struct SafetyOptions {
  /// default 50 ms; a command whose stamp is older is not executed, and a velocity or force
  /// command stops acting this long after its stamp; > 0
  Duration command_timeout = std::chrono::milliseconds(50);
  /// default 5 ms; a command stamped later than now + this is refused (clocks disagree), ≥ 0
  Duration future_tolerance = std::chrono::milliseconds(5);
  /// default 100 ms; a reading older than this is kStale; > 0
  Duration stale_after = std::chrono::milliseconds(100);
  /// default 500 ms; a reading older than this is kDisconnected; ≥ stale_after
  Duration disconnect_after = std::chrono::milliseconds(500);
  double max_position_mm = 1e4;  ///< default 1e4 (10 m); |translation| of a pose, > 0
  double max_joint_value = 1e4;  ///< default 1e4; |joint| beyond the chain's limits, rad/mm, > 0
  double max_linear_speed = 1000.0;  ///< default 1000; ‖v‖ of servo_cv, mm/s, > 0
  double max_angular_speed = 10.0;   ///< default 10; ‖ω‖ of servo_cv, rad/s, > 0
  double max_force_n = 40.0;         ///< default 40; ‖f‖ of servo_cf, N, > 0
  double max_torque_nmm = 4000.0;    ///< default 4000; ‖τ‖ of servo_cf, N·mm, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What happened to the commands a device received.
struct CommandCounters {
  std::uint64_t accepted = 0;
  std::uint64_t stale = 0;
  std::uint64_t invalid = 0;
  std::uint64_t disconnected = 0;
  std::uint64_t not_enabled = 0;
  std::uint64_t unsupported = 0;
  [[nodiscard]] std::uint64_t refused() const noexcept {
    return stale + invalid + disconnected + not_enabled + unsupported;
  }
};

/// Whether the device can act on a valid, fresh command.
enum class Readiness { kReady, kNotEnabled, kReadOnly };

/// Checks commands and classifies readings for one device; counts every outcome. The order of the
/// checks is fixed: validity, age, link, readiness (a NaN command is kInvalid even when stale).
class CommandGuard {
 public:
  /// Throws InvalidArgument for invalid options or a null clock.
  explicit CommandGuard(const SafetyOptions& options = {},
                        std::shared_ptr<const Clock> clock = steady_clock_source());

  /// servo_jp: size equals lower.size() (= upper.size()), finite, within [lower, upper] and
  /// ±max_joint_value.
  CommandStatus check_joints(const JointCommand& command, const Eigen::VectorXd& lower,
                             const Eigen::VectorXd& upper, Readiness readiness);
  /// servo_cp: finite, orthonormal rotation (1e-6), |t| ≤ max_position_mm.
  CommandStatus check_pose(const PoseCommand& command, Readiness readiness);
  /// servo_cv: finite, ‖v‖ ≤ max_linear_speed, ‖ω‖ ≤ max_angular_speed.
  CommandStatus check_twist(const TwistCommand& command, Readiness readiness);
  /// servo_cf: finite, ‖f‖ ≤ max_force_n, ‖τ‖ ≤ max_torque_nmm.
  CommandStatus check_wrench(const WrenchCommand& command, Readiness readiness);
  /// Counts a command the device decided on itself (a state command: kAccepted or a refusal).
  CommandStatus refuse(CommandStatus status);
  /// The command the guard just accepted cannot be executed after all (an unreachable pose):
  /// counted as `status` instead of accepted.
  CommandStatus overrule(CommandStatus status);

  /// The device answered at `stamp` (its newest sample).
  void heard_from_device(TimePoint stamp) noexcept;
  /// The device is closed for good (end of file, capture failed): reads are kDisconnected.
  void mark_closed() noexcept { closed_ = true; }
  [[nodiscard]] bool closed() const noexcept { return closed_; }
  /// Status of a sample stamped `stamp`, now (TimePoint{} = never received).
  [[nodiscard]] ReadStatus classify(TimePoint stamp) const;
  /// Status of the device: classify() of the newest sample it answered with.
  [[nodiscard]] ReadStatus link_status() const { return classify(last_heard_); }
  /// True while a command stamped `stamp` may still act (velocity, force): now ≤ stamp + timeout.
  [[nodiscard]] bool still_valid(TimePoint stamp) const;

  [[nodiscard]] TimePoint now() const { return clock_->now(); }
  [[nodiscard]] const std::shared_ptr<const Clock>& clock() const noexcept { return clock_; }
  [[nodiscard]] const SafetyOptions& options() const noexcept { return options_; }
  [[nodiscard]] const CommandCounters& counters() const noexcept { return counters_; }

 private:
  CommandStatus finish(bool valid, TimePoint stamp, Readiness readiness);

  SafetyOptions options_;
  std::shared_ptr<const Clock> clock_;
  CommandCounters counters_;
  TimePoint last_heard_{};
  bool closed_ = false;
};

}  // namespace onlinesurg::adapters

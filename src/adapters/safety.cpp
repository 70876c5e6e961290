#include "onlinesurg/adapters/safety.hpp"

#include <cmath>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters {

std::shared_ptr<const Clock> steady_clock_source() {
  static const auto clock = std::make_shared<const SteadyClockSource>();
  return clock;
}

const char* to_string(ReadStatus status) {
  return enum_name(status, {"ok", "stale", "disconnected"});
}

const char* to_string(OperatingStateKind state) {
  switch (state) {
    case OperatingStateKind::kDisabled:
      return "DISABLED";
    case OperatingStateKind::kEnabled:
      return "ENABLED";
    case OperatingStateKind::kPaused:
      return "PAUSED";
    case OperatingStateKind::kFault:
      return "FAULT";
  }
  return "FAULT";
}

const char* to_string(CommandStatus status) {
  return enum_name(status,
                   {"accepted", "stale", "invalid", "disconnected", "not_enabled", "unsupported"});
}

bool SafetyOptions::is_valid(std::string* why) const {
  if (!(command_timeout > Duration::zero())) return invalid(why, "command_timeout must be > 0");
  if (future_tolerance < Duration::zero()) return invalid(why, "future_tolerance must be >= 0");
  if (!(stale_after > Duration::zero())) return invalid(why, "stale_after must be > 0");
  if (disconnect_after < stale_after)
    return invalid(why, "disconnect_after must be >= stale_after");
  for (const double v : {max_position_mm, max_joint_value, max_linear_speed, max_angular_speed,
                         max_force_n, max_torque_nmm}) {
    if (!(std::isfinite(v) && v > 0.0))
      return invalid(why, detail::concat("every bound must be finite and > 0, got ", v));
  }
  return true;
}

CommandGuard::CommandGuard(const SafetyOptions& options, std::shared_ptr<const Clock> clock)
    : options_(options), clock_(std::move(clock)) {
  check_options(options_, "SafetyOptions");
  check_argument(clock_ != nullptr, "CommandGuard: clock must not be null");
}

CommandStatus CommandGuard::refuse(CommandStatus status) {
  switch (status) {
    case CommandStatus::kAccepted:
      ++counters_.accepted;
      break;
    case CommandStatus::kStale:
      ++counters_.stale;
      break;
    case CommandStatus::kInvalid:
      ++counters_.invalid;
      break;
    case CommandStatus::kDisconnected:
      ++counters_.disconnected;
      break;
    case CommandStatus::kNotEnabled:
      ++counters_.not_enabled;
      break;
    case CommandStatus::kUnsupported:
      ++counters_.unsupported;
      break;
  }
  return status;
}

CommandStatus CommandGuard::overrule(CommandStatus status) {
  if (counters_.accepted > 0) --counters_.accepted;
  return refuse(status);
}

CommandStatus CommandGuard::finish(bool valid, TimePoint stamp, Readiness readiness) {
  const TimePoint t = now();
  if (!valid || stamp > t + options_.future_tolerance) return refuse(CommandStatus::kInvalid);
  if (t - stamp > options_.command_timeout) return refuse(CommandStatus::kStale);
  if (link_status() != ReadStatus::kOk) return refuse(CommandStatus::kDisconnected);
  if (readiness == Readiness::kReadOnly) return refuse(CommandStatus::kUnsupported);
  if (readiness == Readiness::kNotEnabled) return refuse(CommandStatus::kNotEnabled);
  return refuse(CommandStatus::kAccepted);
}

CommandStatus CommandGuard::check_joints(const JointCommand& command, const Eigen::VectorXd& lower,
                                         const Eigen::VectorXd& upper, Readiness readiness) {
  const Eigen::VectorXd& q = command.value;
  bool valid = q.size() == lower.size() && q.size() == upper.size() && q.size() > 0 &&
               q.allFinite() && q.cwiseAbs().maxCoeff() <= options_.max_joint_value;
  for (Eigen::Index i = 0; valid && i < q.size(); ++i) valid = q(i) >= lower(i) && q(i) <= upper(i);
  return finish(valid, command.stamp, readiness);
}

CommandStatus CommandGuard::check_pose(const PoseCommand& command, Readiness readiness) {
  const Eigen::Matrix4d& m = command.value.matrix();
  const Eigen::Matrix3d R = command.value.linear();
  const bool valid =
      m.allFinite() &&
      (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
      R.determinant() > 0.0 && command.value.translation().norm() <= options_.max_position_mm;
  return finish(valid, command.stamp, readiness);
}

CommandStatus CommandGuard::check_twist(const TwistCommand& command, Readiness readiness) {
  const Vector6d& x = command.value;
  const bool valid = x.allFinite() && x.head<3>().norm() <= options_.max_linear_speed &&
                     x.tail<3>().norm() <= options_.max_angular_speed;
  return finish(valid, command.stamp, readiness);
}

CommandStatus CommandGuard::check_wrench(const WrenchCommand& command, Readiness readiness) {
  const Vector6d& w = command.value;
  const bool valid = w.allFinite() && w.head<3>().norm() <= options_.max_force_n &&
                     w.tail<3>().norm() <= options_.max_torque_nmm;
  return finish(valid, command.stamp, readiness);
}

void CommandGuard::heard_from_device(TimePoint stamp) noexcept {
  if (stamp > last_heard_) last_heard_ = stamp;
}

ReadStatus CommandGuard::classify(TimePoint stamp) const {
  if (closed_ || stamp == TimePoint{}) return ReadStatus::kDisconnected;
  const Duration age = now() - stamp;
  if (age > options_.disconnect_after) return ReadStatus::kDisconnected;
  if (age > options_.stale_after) return ReadStatus::kStale;
  return ReadStatus::kOk;
}

bool CommandGuard::still_valid(TimePoint stamp) const {
  return stamp != TimePoint{} && now() - stamp <= options_.command_timeout;
}

}  // namespace onlinesurg::adapters

#include "onlinesurg/adapters/simulated_arm.hpp"

#include <algorithm>
#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/arm.hpp"

namespace onlinesurg::adapters {

namespace {

/// Integration step of servo_cv (the Jacobian is re-evaluated every step), s.
constexpr double kVelocityStep = 1e-3;

double seconds(Duration d) { return std::chrono::duration<double>(d).count(); }

robot::JointVector to_joints(const Eigen::VectorXd& q) { return robot::JointVector(q); }

}  // namespace

bool SimulatedArmOptions::is_valid(std::string* why) const {
  if (name.empty()) return invalid(why, "name must not be empty");
  if (!(std::isfinite(max_joint_speed) && max_joint_speed > 0.0))
    return invalid(why, "max_joint_speed must be finite and > 0");
  if (!(std::isfinite(ik_damping) && ik_damping >= 0.0))
    return invalid(why, "ik_damping must be finite and >= 0");
  if (!initial_position.allFinite()) return invalid(why, "initial_position must be finite");
  return safety.is_valid(why);
}

SimulatedArm::SimulatedArm(robot::SerialChain chain, const SimulatedArmOptions& options,
                           std::shared_ptr<const Clock> clock)
    : chain_(std::move(chain)), options_(options), guard_(options.safety, std::move(clock)) {
  check_options(options_, "SimulatedArmOptions");
  const int n = chain_.dof();
  lower_.resize(n);
  upper_.resize(n);
  for (int i = 0; i < n; ++i) {
    lower_(i) = chain_.joint(i).lower;
    upper_(i) = chain_.joint(i).upper;
  }
  if (options_.initial_position.size() == 0) {
    q_ = Eigen::VectorXd::Zero(n);
  } else {
    check_argument(options_.initial_position.size() == n,
                   "SimulatedArmOptions: initial_position has ", options_.initial_position.size(),
                   " values, the chain ", n, " joints");
    q_ = options_.initial_position;
  }
  q_ = Eigen::VectorXd(chain_.clamp(to_joints(q_)));
  setpoint_ = q_;
  q_dot_ = Eigen::VectorXd::Zero(n);
  state_ = options_.start_enabled ? OperatingStateKind::kEnabled : OperatingStateKind::kDisabled;
  last_update_ = guard_.now();
  guard_.heard_from_device(last_update_);
  sequence_ = 1;
}

void SimulatedArm::advance() {
  const TimePoint now = guard_.now();
  if (!responding_ || now <= last_update_) return;
  const double dt = seconds(now - last_update_);
  if (velocity_stamp_ != TimePoint{}) {
    // servo_cv acts until its stamp + command_timeout, then the arm stops where it is.
    const TimePoint until = velocity_stamp_ + guard_.options().command_timeout;
    double remaining = std::max(0.0, seconds(std::min(now, until) - last_update_));
    while (remaining > 0.0) {
      const double h = std::min(kVelocityStep, remaining);
      const robot::JointVector q = to_joints(q_);
      Eigen::VectorXd rate =
          robot::joint_rates(chain_.jacobian_world(q), twist_, options_.ik_damping);
      const double peak = rate.cwiseAbs().maxCoeff();
      if (peak > options_.max_joint_speed) rate *= options_.max_joint_speed / peak;
      q_ = Eigen::VectorXd(chain_.clamp(to_joints(q_ + h * rate)));
      q_dot_ = rate;
      remaining -= h;
    }
    if (now >= until) {
      velocity_stamp_ = TimePoint{};
      q_dot_.setZero();
    }
    setpoint_ = q_;
  } else {
    const double max_step = options_.max_joint_speed * dt;
    const Eigen::VectorXd step = (setpoint_ - q_).cwiseMax(-max_step).cwiseMin(max_step);
    q_ += step;
    q_dot_ = step / dt;
  }
  last_update_ = now;
  guard_.heard_from_device(now);
  ++sequence_;
}

template <typename T>
Sample<T> SimulatedArm::sample(const T& value) const {
  return {value, last_update_, sequence_, guard_.classify(last_update_)};
}

Readiness SimulatedArm::readiness() const {
  return state_ == OperatingStateKind::kEnabled ? Readiness::kReady : Readiness::kNotEnabled;
}

Sample<JointState> SimulatedArm::measured_js() {
  const std::scoped_lock lock(mutex_);
  advance();
  return sample(JointState{q_, q_dot_, Eigen::VectorXd()});
}

Sample<JointState> SimulatedArm::setpoint_js() {
  const std::scoped_lock lock(mutex_);
  advance();
  return sample(JointState{setpoint_, Eigen::VectorXd(), Eigen::VectorXd()});
}

Sample<Eigen::Isometry3d> SimulatedArm::measured_cp() {
  const std::scoped_lock lock(mutex_);
  advance();
  return sample(chain_.forward_kinematics(to_joints(q_)));
}

Sample<Eigen::Isometry3d> SimulatedArm::setpoint_cp() {
  const std::scoped_lock lock(mutex_);
  advance();
  return sample(chain_.forward_kinematics(to_joints(setpoint_)));
}

Sample<Vector6d> SimulatedArm::measured_cv() {
  const std::scoped_lock lock(mutex_);
  advance();
  const robot::JointVector q = to_joints(q_);
  return sample(Vector6d(chain_.jacobian_world(q) * to_joints(q_dot_)));
}

Sample<OperatingState> SimulatedArm::operating_state() {
  const std::scoped_lock lock(mutex_);
  advance();
  return sample(OperatingState{state_, true, velocity_stamp_ != TimePoint{} || q_ != setpoint_});
}

CommandStatus SimulatedArm::servo_jp(const JointCommand& command) {
  const std::scoped_lock lock(mutex_);
  advance();
  const CommandStatus status = guard_.check_joints(command, lower_, upper_, readiness());
  if (status != CommandStatus::kAccepted) return status;
  velocity_stamp_ = TimePoint{};
  setpoint_ = command.value;
  return status;
}

CommandStatus SimulatedArm::servo_cp(const PoseCommand& command) {
  const std::scoped_lock lock(mutex_);
  advance();
  // Validity and age first (the guard), then reachability (inverse kinematics from the setpoint).
  const CommandStatus status = guard_.check_pose(command, readiness());
  if (status != CommandStatus::kAccepted) return status;
  const robot::JointVector seed = to_joints(setpoint_);
  const std::optional<robot::JointVector> q =
      options_.inverse_kinematics ? options_.inverse_kinematics(chain_, command.value, seed)
                                  : robot::arm_inverse_kinematics(chain_, command.value, seed);
  if (!q || q->size() != chain_.dof() || !q->allFinite() ||
      !Eigen::VectorXd(chain_.clamp(*q)).isApprox(Eigen::VectorXd(*q), 1e-12)) {
    return guard_.overrule(CommandStatus::kInvalid);
  }
  velocity_stamp_ = TimePoint{};
  setpoint_ = Eigen::VectorXd(*q);
  return status;
}

CommandStatus SimulatedArm::servo_cv(const TwistCommand& command) {
  const std::scoped_lock lock(mutex_);
  advance();
  const CommandStatus status = guard_.check_twist(command, readiness());
  if (status != CommandStatus::kAccepted) return status;
  twist_ = command.value;
  velocity_stamp_ = command.stamp;
  return status;
}

CommandStatus SimulatedArm::state_command(StateCommand command) {
  const std::scoped_lock lock(mutex_);
  advance();
  if (guard_.link_status() != ReadStatus::kOk) return guard_.refuse(CommandStatus::kDisconnected);
  switch (command) {
    case StateCommand::kEnable:
    case StateCommand::kResume:
      state_ = OperatingStateKind::kEnabled;
      break;
    case StateCommand::kDisable:
      state_ = OperatingStateKind::kDisabled;
      break;
    case StateCommand::kPause:
      state_ = OperatingStateKind::kPaused;
      break;
  }
  if (state_ != OperatingStateKind::kEnabled) {
    velocity_stamp_ = TimePoint{};  // a disabled or paused arm holds where it is
    q_dot_.setZero();
    setpoint_ = q_;
  }
  return guard_.refuse(CommandStatus::kAccepted);
}

CommandCounters SimulatedArm::command_counters() const {
  const std::scoped_lock lock(mutex_);
  return guard_.counters();
}

void SimulatedArm::set_responding(bool responding) {
  const std::scoped_lock lock(mutex_);
  advance();
  responding_ = responding;
  if (responding) last_update_ = guard_.now();  // the device resumes from where it stopped
}

}  // namespace onlinesurg::adapters

#pragma once
/// A simulated arm on a robot::SerialChain (the six-axis arm, an RCM instrument, …): the
/// ArmInterface without hardware, kinematically exact (measured_cp = the chain's forward
/// kinematics of measured_js).
///
/// Model: the joints move towards the servo_jp / servo_cp setpoint at most `max_joint_speed`
/// per joint (a rate-limited position servo); servo_cv sets joint rates q̇ = J⁺ξ ((4.26), damped
/// least squares) that act until the command's stamp + command_timeout and then stop. Joints stay
/// inside the chain's limits. Time comes from the clock: every call integrates the motion up to
/// now (no thread, no sleeping), so a ManualClock gives exact, repeatable runs.
///
/// Thread safety: every method locks an internal mutex.

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "onlinesurg/adapters/interfaces.hpp"
#include "onlinesurg/robot/serial_chain.hpp"

namespace onlinesurg::adapters {

/// Inverse kinematics for servo_cp: joints that put the tool at `target`, started at `seed` (the
/// current setpoint); nullopt when unreachable.
using InverseKinematics = std::function<std::optional<robot::JointVector>(
    const robot::SerialChain& chain, const Eigen::Isometry3d& target,
    const robot::JointVector& seed)>;

struct SimulatedArmOptions {
  std::string name = "PSM1";  ///< default "PSM1"; the arm's name (dVRK style)
  /// default empty = zeros (clamped into the limits); initial joints, dof() values
  Eigen::VectorXd initial_position{};
  double max_joint_speed = 2.0;  ///< default 2; per-joint speed limit, rad/s or mm/s, > 0
  double ik_damping = 1e-3;   ///< default 1e-3; μ of the damped pseudo-inverse for servo_cv, ≥ 0
  bool start_enabled = true;  ///< default true; operating state ENABLED (else DISABLED)
  /// default empty = robot::arm_inverse_kinematics (full pose, damped least squares; needs six
  /// joints for an arbitrary pose); an RCM instrument passes robot::rcm_inverse_kinematics of the
  /// target's position, for instance
  InverseKinematics inverse_kinematics{};
  SafetyOptions safety{};

  [[nodiscard]] bool is_valid(std::string* why) const;
};

class SimulatedArm final : public ArmInterface {
 public:
  /// Throws InvalidArgument for invalid options or an initial position of the wrong size.
  explicit SimulatedArm(robot::SerialChain chain, const SimulatedArmOptions& options = {},
                        std::shared_ptr<const Clock> clock = steady_clock_source());

  [[nodiscard]] std::string name() const override { return options_.name; }
  [[nodiscard]] int dof() const override { return chain_.dof(); }
  Sample<JointState> measured_js() override;
  Sample<JointState> setpoint_js() override;
  Sample<Eigen::Isometry3d> measured_cp() override;
  Sample<Eigen::Isometry3d> setpoint_cp() override;
  Sample<Vector6d> measured_cv() override;
  Sample<OperatingState> operating_state() override;
  CommandStatus servo_jp(const JointCommand& command) override;
  CommandStatus servo_cp(const PoseCommand& command) override;
  CommandStatus servo_cv(const TwistCommand& command) override;
  CommandStatus state_command(StateCommand command) override;
  [[nodiscard]] CommandCounters command_counters() const override;

  /// Fault injection for tests: a device that stops answering (false) keeps its last samples,
  /// which age into kStale and kDisconnected; true resumes.
  void set_responding(bool responding);
  [[nodiscard]] const robot::SerialChain& chain() const noexcept { return chain_; }

 private:
  void advance();  // integrates the motion up to now; caller holds mutex_
  template <typename T>
  Sample<T> sample(const T& value) const;
  [[nodiscard]] Readiness readiness() const;

  robot::SerialChain chain_;
  SimulatedArmOptions options_;
  mutable std::mutex mutex_;
  CommandGuard guard_;
  Eigen::VectorXd lower_, upper_;
  Eigen::VectorXd q_, q_dot_, setpoint_;
  Vector6d twist_ = Vector6d::Zero();
  TimePoint velocity_stamp_{};  // stamp of the active servo_cv ({} = position mode)
  TimePoint last_update_{};
  std::uint64_t sequence_ = 0;
  bool responding_ = true;
  OperatingStateKind state_ = OperatingStateKind::kEnabled;
};

}  // namespace onlinesurg::adapters

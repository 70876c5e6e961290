#pragma once
/// A remote arm (a dVRK arm over ROS 2, or an onlinesurg DeviceServer in another process) as an
/// adapters::ArmInterface, on top of ArmProxy: application code written against ArmInterface
/// drives it like the SimulatedArm, in the library's units (mm; units.hpp converts).
///
/// Reads never wait: each returns the newest received sample of its topic with the status the age
/// of its arrival gives (SafetyOptions::stale_after → kStale, disconnect_after → kDisconnected;
/// nothing received yet → kDisconnected); `stamp` is the sender's stamp mapped onto the local
/// steady clock. Every CRTK read is subscribed (measured_js, measured_cp, operating_state,
/// setpoint_js, setpoint_cp, measured_cv); one not received yet reads kDisconnected, value
/// default; a setpoint_js that is not dof long reads as not received.
///
/// Commands pass this side's CommandGuard before anything is published (validity, age, link —
/// the newest measured sample of any topic must be kOk — and the remote operating state, which
/// must be ENABLED): a refused command is counted and never sent. A command that passes but finds
/// no reader on its topic (the device's subscription not discovered yet, or gone) is not sent
/// either and counts as kDisconnected: it would be lost. An accepted one is published
/// with its own stamp (mapped to ROS time), so the receiving device applies its own timeout too.
/// state_command is kUnsupported (no CRTK state_command topic in this transport).
///
/// Time: the clock is the process's steady clock (stamps are mapped from it, units.hpp).
/// Thread safety: every method locks an internal mutex; Cyclone's listener threads update the
/// samples.

#include <memory>
#include <string>
#include <vector>

#include "onlinesurg/adapters/dds/arm_proxy.hpp"
#include "onlinesurg/adapters/interfaces.hpp"

namespace onlinesurg::adapters_dds {

struct DdsArmOptions {
  /// default "PSM1"; ROS namespace of the arm without the leading '/' (dVRK names)
  std::string arm = "PSM1";
  /// default 6; joints of the arm (measured_js of another length is refused and counted), ≥ 1
  int dof = 6;
  /// default empty = every joint revolute; else dof entries, true for a prismatic joint (mm here,
  /// m on the topics)
  std::vector<bool> prismatic_joints;
  /// default empty = "joint_1" … "joint_<dof>"; else dof names, sent in servo_jp
  std::vector<std::string> joint_names;
  /// default empty = unbounded (the remote arm enforces its own); else dof values each, the
  /// joint limits servo_jp is checked against here (rad or mm)
  Eigen::VectorXd joint_lower{}, joint_upper{};
  /// default empty; header.frame_id of the commands
  std::string frame_id;
  /// timeouts of the reads and of the commands; defaults in SafetyOptions
  adapters::SafetyOptions safety{};
  /// checks on received samples; defaults in ReceiveLimits
  ReceiveLimits limits;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Received samples refused by DdsArm's own checks (after the transport's).
struct DdsArmStats {
  std::uint64_t wrong_dof = 0;      ///< measured_js whose positions are not dof long
  std::uint64_t unknown_state = 0;  ///< operating_state other than the four CRTK states
  std::uint64_t publish_failed =
      0;  ///< accepted commands whose write failed (counted kDisconnected)
};

class DdsArm final : public adapters::ArmInterface {
 public:
  /// Throws InvalidArgument for invalid options, IoError when Cyclone cannot create the
  /// endpoints. `participant` must outlive the arm.
  DdsArm(const Participant& participant, const DdsArmOptions& options = {});
  ~DdsArm() override;
  DdsArm(const DdsArm&) = delete;
  DdsArm& operator=(const DdsArm&) = delete;

  [[nodiscard]] std::string name() const override;
  [[nodiscard]] int dof() const override;
  adapters::Sample<adapters::JointState> measured_js() override;
  adapters::Sample<adapters::JointState> setpoint_js() override;
  adapters::Sample<Eigen::Isometry3d> measured_cp() override;
  adapters::Sample<Eigen::Isometry3d> setpoint_cp() override;
  adapters::Sample<Vector6d> measured_cv() override;
  adapters::Sample<adapters::OperatingState> operating_state() override;
  adapters::CommandStatus servo_jp(const adapters::JointCommand& command) override;
  adapters::CommandStatus servo_cp(const adapters::PoseCommand& command) override;
  adapters::CommandStatus servo_cv(const adapters::TwistCommand& command) override;
  adapters::CommandStatus state_command(adapters::StateCommand command) override;
  [[nodiscard]] adapters::CommandCounters command_counters() const override;

  [[nodiscard]] DdsArmStats stats() const;
  /// The transport underneath (receive counts, matched readers).
  [[nodiscard]] const ArmProxy& proxy() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds

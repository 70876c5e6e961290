#pragma once
/// The device side of a CRTK arm on DDS: any adapters::ArmInterface (the SimulatedArm, a replay, a
/// real driver) served on ROS 2 topics as a dVRK arm node serves them, so that a ROS 2 node, a
/// DdsArm or another onlinesurg process drives it.
///
/// Published at `rate_hz` (ROS 2 default QoS): /<arm>/measured_js (sensor_msgs/JointState),
/// /<arm>/measured_cp (geometry_msgs/PoseStamped), /<arm>/operating_state
/// (crtk_msgs/OperatingState), and, when the arm's reading of each is kOk, /<arm>/setpoint_js
/// (JointState), /<arm>/setpoint_cp (PoseStamped) and /<arm>/measured_cv
/// (geometry_msgs/TwistStamped, m/s and rad/s, base frame). Served: /<arm>/servo_jp (JointState,
/// positions only),
/// /<arm>/servo_cp (PoseStamped), /<arm>/servo_cv (TwistStamped). Units on the topics are ROS 2's
/// (m, rad; units.hpp converts); the arm sees the library's (mm, rad).
///
/// Safety: a received command goes to the arm with its header stamp mapped onto the steady clock
/// (units.hpp, steady_time), so the arm's CommandGuard applies its command_timeout to the age the
/// sender gave the command: a stale command (or one without a stamp) is refused and counted by the
/// arm, never executed. Samples that fail the transport's checks (NaN, non-unit quaternion,
/// wrong lengths) never reach the arm. A reading that is not kOk (the device stopped answering)
/// is not published, so that subscribers see the silence and report the arm stale, then
/// disconnected, instead of receiving old values under new stamps.
///
/// The arm's clock must be the process's steady clock (adapters::steady_clock_source(), every
/// device's default): stamps are mapped from it.
///
/// Thread safety: the publishing thread and Cyclone's listener threads call the arm concurrently
/// (ArmInterface implementations lock internally). stats() may be called from any thread.

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "onlinesurg/adapters/dds/transport.hpp"
#include "onlinesurg/adapters/interfaces.hpp"

namespace onlinesurg::adapters_dds {

struct DeviceServerOptions {
  /// default empty = the arm's name(); ROS namespace of the topics without the leading '/'
  /// ("PSM1", "site/PSM2"); must make valid topic names
  std::string arm;
  /// default 200; publishing rate of the measured topics, Hz, in [0, 10000]; 0 = no thread, the
  /// caller publishes with publish_once()
  double rate_hz = 200.0;
  /// default empty = every joint revolute; else dof() entries, true for a prismatic joint (its
  /// values are mm here and m on the topics)
  std::vector<bool> prismatic_joints;
  /// default empty = "joint_1" … "joint_<dof>"; else dof() names for measured_js
  std::vector<std::string> joint_names;
  /// default empty; header.frame_id of the published samples (the dVRK leaves the base frame's
  /// name there, e.g. "PSM1_base")
  std::string frame_id;
  /// checks on received commands; defaults in ReceiveLimits
  ReceiveLimits limits;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What the server did (each field a snapshot of an atomic counter).
struct DeviceServerStats {
  std::uint64_t published = 0;  ///< publishing ticks that sent measured_js and measured_cp
  std::uint64_t skipped = 0;    ///< ticks with a reading that was not kOk or not new
  std::uint64_t servo_jp = 0;   ///< servo_jp samples handed to the arm
  std::uint64_t servo_cp = 0;   ///< servo_cp samples handed to the arm
  std::uint64_t servo_cv = 0;   ///< servo_cv samples handed to the arm
  std::uint64_t executed = 0;   ///< of those, accepted by the arm (kAccepted)
  std::uint64_t refused = 0;    ///< of those, refused by the arm (stale, invalid, …)
  /// samples refused by the transport's checks before reaching the arm (all servo topics)
  std::uint64_t transport_refused = 0;
};

class DeviceServer {
 public:
  /// Serves `arm` (not null) and, with rate_hz > 0, starts the publishing thread. Throws
  /// InvalidArgument for invalid options or a null arm, IoError when Cyclone cannot create the
  /// endpoints.
  DeviceServer(const Participant& participant, std::shared_ptr<adapters::ArmInterface> arm,
               const DeviceServerOptions& options = {});
  /// Stops the thread and the subscriptions (no callback runs after it returns).
  ~DeviceServer();
  DeviceServer(const DeviceServer&) = delete;
  DeviceServer& operator=(const DeviceServer&) = delete;

  /// Reads the arm once and publishes measured_js, measured_cp, operating_state and the setpoints
  /// and velocity (what the
  /// thread does every period); false when the reading was not kOk or not new (nothing sent).
  bool publish_once();
  [[nodiscard]] DeviceServerStats stats() const;
  /// Readers matched by the measured_cp publisher (clients listening).
  [[nodiscard]] std::uint32_t measured_cp_readers() const;
  /// The topic namespace in use ("PSM1").
  [[nodiscard]] const std::string& arm() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds

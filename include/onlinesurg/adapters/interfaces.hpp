#pragma once
/// Abstract device interfaces named after CRTK (Collaborative Robotics Toolkit, the dVRK's
/// conventions): an arm, a haptic device, a stereo camera, an eye tracker. Application code is
/// written against these; simulated, replay, OpenCV and (later) DDS implementations plug in.
///
/// Contract of every implementation (safety.hpp, CommandGuard): reads never block and carry a
/// status and a sequence number; commands carry their stamp and return a CommandStatus; stale,
/// invalid and unanswered commands are refused, counted and never executed.
///
/// Thread safety: implementations in this library lock an internal mutex in every method (reads
/// and commands may come from different threads).

#include <cstdint>
#include <string>

#include "onlinesurg/adapters/safety.hpp"
#include "onlinesurg/adapters/types.hpp"

namespace onlinesurg::adapters {

/// A robot arm (a dVRK PSM/ECM): joint and Cartesian readings, servo commands, operating state.
/// Cartesian values are T_base_tool in mm and twists [v; ω] in the base frame.
class ArmInterface {
 public:
  virtual ~ArmInterface() = default;
  [[nodiscard]] virtual std::string name() const = 0;  ///< "PSM1", "ECM", …
  [[nodiscard]] virtual int dof() const = 0;           ///< joints of measured_js / servo_jp

  virtual Sample<JointState> measured_js() = 0;
  virtual Sample<JointState> setpoint_js() = 0;
  virtual Sample<Eigen::Isometry3d> measured_cp() = 0;
  virtual Sample<Eigen::Isometry3d> setpoint_cp() = 0;
  virtual Sample<Vector6d> measured_cv() = 0;
  virtual Sample<OperatingState> operating_state() = 0;

  /// Joint position setpoint (dof() values).
  virtual CommandStatus servo_jp(const JointCommand& command) = 0;
  /// Cartesian pose setpoint.
  virtual CommandStatus servo_cp(const PoseCommand& command) = 0;
  /// Cartesian velocity; acts until its stamp + command_timeout, then the arm stops.
  virtual CommandStatus servo_cv(const TwistCommand& command) = 0;
  virtual CommandStatus state_command(StateCommand command) = 0;

  [[nodiscard]] virtual CommandCounters command_counters() const = 0;
};

/// A haptic master (a dVRK MTM, a Phantom): stylus pose and velocity, a body wrench to render.
class HapticInterface {
 public:
  virtual ~HapticInterface() = default;
  [[nodiscard]] virtual std::string name() const = 0;  ///< "MTMR", "MTML", …
  virtual Sample<Eigen::Isometry3d> measured_cp() = 0;
  virtual Sample<Vector6d> measured_cv() = 0;
  /// Body wrench [f; τ] in the stylus frame; acts until its stamp + command_timeout, then the
  /// device renders zero force.
  virtual CommandStatus servo_cf(const WrenchCommand& command) = 0;
  [[nodiscard]] virtual CommandCounters command_counters() const = 0;
};

/// A stereo camera: left and right frames taken together, timestamped and sequence numbered.
class StereoCameraInterface {
 public:
  virtual ~StereoCameraInterface() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// The newest pair. A sequence number equal to the previous read's means no new frame; a
  /// jump counts frames this reader missed.
  virtual Sample<StereoImages> read() = 0;
  /// Frames the source produced that no read() delivered (overwritten, skipped, torn pairs).
  [[nodiscard]] virtual std::uint64_t dropped_frames() const = 0;
};

/// An eye tracker: timestamped gaze samples on the screen.
class EyeTrackerInterface {
 public:
  virtual ~EyeTrackerInterface() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// The newest gaze sample (stamp = when the tracker took it).
  virtual Sample<GazePoint> read() = 0;
};

}  // namespace onlinesurg::adapters

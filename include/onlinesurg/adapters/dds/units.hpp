#pragma once
/// The boundary between the library's units and ROS 2's, in one place: every conversion between
/// an adapters:: value (mm, rad, N·mm, steady-clock time points) and a ROS 2 message value (m, rad,
/// N m, builtin_interfaces/Time on the system clock) that onlinesurg::adapters_dds makes goes
/// through these functions (DeviceServer, DdsArm).
///
/// Lengths: mm ↔ m (×1e-3 towards ROS). Angles: rad on both sides. Joint vectors: a prismatic
/// joint's value (mm, mm/s) scales like a length, a revolute joint's (rad, rad/s) does not; a
/// joint effort scales the other way (a revolute joint's torque N·mm ↔ N m, a prismatic joint's
/// force N unchanged).
///
/// Time: adapters:: time points are on the process's steady clock; ROS 2 stamps are on the system
/// clock (ROS time without a simulated clock). A stamp is mapped by its offset from "now" read on
/// both clocks together (ClockPair), so the age of a command survives the trip: a servo_cp
/// stamped 80 ms ago on the sender arrives 80 ms old (plus the transport's latency) at the device
/// server, and its CommandGuard refuses it as stale. Across machines this needs synchronised
/// system clocks (NTP/PTP), as ROS 2 itself does.
///
/// Thread safety: pure functions.

#include <Eigen/Geometry>
#include <chrono>
#include <vector>

#include "onlinesurg/adapters/dds/messages.hpp"
#include "onlinesurg/adapters/types.hpp"

namespace onlinesurg::adapters_dds {

/// Millimetres per metre (the library's length unit per ROS 2's).
inline constexpr double kMillimetresPerMetre = 1000.0;

/// T_base_tool with the translation in mm → the same pose with the translation in m.
[[nodiscard]] Eigen::Isometry3d pose_to_ros(const Eigen::Isometry3d& T_mm);
/// T_base_tool with the translation in m → in mm.
[[nodiscard]] Eigen::Isometry3d pose_from_ros(const Eigen::Isometry3d& T_m);
/// [v mm/s; ω rad/s] → [v m/s; ω rad/s].
[[nodiscard]] Vector6d twist_to_ros(const Vector6d& twist_mm);
/// [v m/s; ω rad/s] → [v mm/s; ω rad/s].
[[nodiscard]] Vector6d twist_from_ros(const Vector6d& twist_m);

/// Body wrench [f N; τ N·mm] → [f N; τ N m] (geometry_msgs/Wrench).
[[nodiscard]] Vector6d wrench_to_ros(const Vector6d& wrench_nmm);
/// [f N; τ N m] → [f N; τ N·mm].
[[nodiscard]] Vector6d wrench_from_ros(const Vector6d& wrench_nm);

/// Joint positions or velocities (rad or mm per joint) → ROS 2's (rad or m): entries i with
/// `prismatic[i]` scaled by 1e-3. `prismatic` empty = every joint revolute (no scaling); else it
/// must have q.size() entries (InvalidArgument otherwise).
[[nodiscard]] Eigen::VectorXd joints_to_ros(const Eigen::VectorXd& q,
                                            const std::vector<bool>& prismatic);
/// The inverse of joints_to_ros.
[[nodiscard]] Eigen::VectorXd joints_from_ros(const Eigen::VectorXd& q,
                                              const std::vector<bool>& prismatic);
/// Joint efforts (N·mm for a revolute joint, N for a prismatic one) → ROS 2's (N m, N): revolute
/// entries scaled by 1e-3. Same rule for `prismatic` as joints_to_ros.
[[nodiscard]] Eigen::VectorXd efforts_to_ros(const Eigen::VectorXd& effort,
                                             const std::vector<bool>& prismatic);
[[nodiscard]] Eigen::VectorXd efforts_from_ros(const Eigen::VectorXd& effort,
                                               const std::vector<bool>& prismatic);

/// The steady clock and the system clock read together (one after the other).
struct ClockPair {
  adapters::TimePoint steady{};
  std::chrono::system_clock::time_point system{};
  [[nodiscard]] static ClockPair now();
};

/// The ROS 2 stamp (system clock, ns resolution) of the steady time point `t`, mapped through
/// `now`. Throws InvalidArgument when the result is outside builtin_interfaces/Time's int32
/// seconds (before 1970 or after 2038).
[[nodiscard]] Time ros_time(adapters::TimePoint t, const ClockPair& now);
/// The steady time point of the ROS 2 stamp `stamp`, mapped through `now` (exact to the
/// nanosecond; a zero stamp, "not set", maps to 1970 and is therefore decades old).
[[nodiscard]] adapters::TimePoint steady_time(const Time& stamp, const ClockPair& now);

}  // namespace onlinesurg::adapters_dds

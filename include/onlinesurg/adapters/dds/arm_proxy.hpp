#pragma once
/// A remote CRTK arm (a dVRK PSM/ECM/MTM over ROS 2, or an onlinesurg device server) seen through
/// its topics: it subscribes /<arm>/measured_js, /<arm>/measured_cp, /<arm>/operating_state,
/// /<arm>/setpoint_js, /<arm>/setpoint_cp and /<arm>/measured_cv (TwistStamped) and
/// publishes /<arm>/servo_jp, /<arm>/servo_cp, /<arm>/servo_cv and /<arm>/servo_cf, with the types
/// the dVRK uses (JointState, PoseStamped, crtk_msgs/OperatingState; JointState, PoseStamped,
/// TwistStamped, WrenchStamped). Values are in ROS 2's units (m); DdsArm (dds_arm.hpp) is the
/// adapters::ArmInterface on top of it, in the library's units.

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "onlinesurg/adapters/dds/transport.hpp"

namespace onlinesurg::adapters_dds {

/// Options of an ArmProxy.
struct ArmProxyOptions {
  /// ROS namespace of the arm without the leading '/': "PSM1", "ECM", "MTML" or a nested
  /// "site/PSM2"; default "PSM1" (the dVRK's names). Must make valid topic names.
  std::string arm = "PSM1";
  /// Checks on the measured samples; defaults in ReceiveLimits.
  ReceiveLimits limits;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A received value with the local monotonic time it arrived at (for staleness checks).
template <typename Message>
struct Received {
  Message value;
  std::chrono::steady_clock::time_point received_at;
};

/// Subscribes the measured topics of one arm and publishes its servo commands.
/// Thread safety: callbacks run on Cyclone listener threads (one at a time per topic, topics
/// concurrently); the latest_*() getters and servo_*() may be called from any thread.
class ArmProxy {
 public:
  using JointCallback = std::function<void(const JointState&)>;
  using PoseCallback = std::function<void(const PoseStamped&)>;
  using StateCallback = std::function<void(const OperatingState&)>;

  /// The proxy; callbacks may be empty (the latest values are kept either way). Throws
  /// InvalidArgument for invalid options, IoError when Cyclone cannot create the endpoints.
  ArmProxy(const Participant& participant, const ArmProxyOptions& options,
           JointCallback on_measured_js = {}, PoseCallback on_measured_cp = {},
           StateCallback on_operating_state = {});
  ~ArmProxy();
  ArmProxy(const ArmProxy&) = delete;
  ArmProxy& operator=(const ArmProxy&) = delete;

  /// Commands the Cartesian pose `T_base_tip` (m) stamped `stamp` in frame `frame_id`; false when
  /// the write failed.
  bool servo_cp(const Eigen::Isometry3d& T_base_tip, const Time& stamp,
                const std::string& frame_id = "");
  /// Commands the joint positions `command.position` (rad or m; `command.name` as long, ROS 2's
  /// rule, or the receiver refuses it); false when the write failed.
  bool servo_jp(const JointState& command);
  /// Commands the Cartesian velocity (linear m/s, angular rad/s) stacked as (linear, angular).
  bool servo_cv(const Eigen::Matrix<double, 6, 1>& twist, const Time& stamp,
                const std::string& frame_id = "");
  /// Commands the Cartesian force/torque (N, N m) stacked as (force, torque).
  bool servo_cf(const Eigen::Matrix<double, 6, 1>& wrench, const Time& stamp,
                const std::string& frame_id = "");

  /// The latest accepted sample of each measured topic, or nullopt before the first.
  [[nodiscard]] std::optional<Received<JointState>> latest_measured_js() const;
  [[nodiscard]] std::optional<Received<PoseStamped>> latest_measured_cp() const;
  [[nodiscard]] std::optional<Received<OperatingState>> latest_operating_state() const;
  [[nodiscard]] std::optional<Received<JointState>> latest_setpoint_js() const;
  [[nodiscard]] std::optional<Received<PoseStamped>> latest_setpoint_cp() const;
  [[nodiscard]] std::optional<Received<TwistStamped>> latest_measured_cv() const;

  /// Receive counts of measured_js, measured_cp and operating_state.
  [[nodiscard]] SubscriberStats measured_js_stats() const;
  [[nodiscard]] SubscriberStats measured_cp_stats() const;
  [[nodiscard]] SubscriberStats operating_state_stats() const;
  /// Receive counts of setpoint_js, setpoint_cp and measured_cv.
  [[nodiscard]] SubscriberStats setpoint_js_stats() const;
  [[nodiscard]] SubscriberStats setpoint_cp_stats() const;
  [[nodiscard]] SubscriberStats measured_cv_stats() const;
  /// Readers matched by the servo_* publishers (the arm is listening).
  [[nodiscard]] std::uint32_t servo_jp_readers() const;
  [[nodiscard]] std::uint32_t servo_cv_readers() const;
  [[nodiscard]] std::uint32_t servo_cp_readers() const;
  [[nodiscard]] std::uint32_t servo_cf_readers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds

#include "onlinesurg/adapters/dds/dds_arm.hpp"

#include <algorithm>
#include <limits>
#include <mutex>
#include <optional>

#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using adapters::CommandStatus;
using adapters::ReadStatus;
using adapters::Sample;
using adapters::TimePoint;

/// The newest received value of one topic.
template <typename T>
struct Slot {
  T value{};
  TimePoint stamp{};     // the sender's stamp on the local steady clock
  TimePoint received{};  // when it arrived (its age gives the read status)
  std::uint64_t sequence = 0;
};

std::optional<adapters::OperatingStateKind> parse_state(const std::string& name) {
  for (const auto kind :
       {adapters::OperatingStateKind::kDisabled, adapters::OperatingStateKind::kEnabled,
        adapters::OperatingStateKind::kPaused, adapters::OperatingStateKind::kFault}) {
    if (name == adapters::to_string(kind)) return kind;
  }
  return std::nullopt;
}

bool sized(std::size_t n, int dof) { return n == 0 || n == static_cast<std::size_t>(dof); }

}  // namespace

bool DdsArmOptions::is_valid(std::string* why) const {
  ArmProxyOptions proxy;
  proxy.arm = arm;
  proxy.limits = limits;
  if (!proxy.is_valid(why)) return false;
  if (dof < 1) return invalid(why, detail::concat("dof must be >= 1, got ", dof));
  if (!sized(prismatic_joints.size(), dof) || !sized(joint_names.size(), dof))
    return invalid(why, "prismatic_joints and joint_names must be empty or have dof entries");
  const auto n = static_cast<std::size_t>(joint_lower.size());
  if (!sized(n, dof) || joint_upper.size() != joint_lower.size())
    return invalid(why, "joint_lower and joint_upper must both be empty or have dof values");
  if (n > 0 && !(joint_lower.array() <= joint_upper.array()).all())
    return invalid(why, "joint_lower must be <= joint_upper");
  return safety.is_valid(why);
}

struct DdsArm::Impl {
  explicit Impl(const DdsArmOptions& o) : options(o), guard(o.safety) {}

  DdsArmOptions options;
  std::vector<std::string> names;
  Eigen::VectorXd lower, upper;
  mutable std::mutex mutex;
  adapters::CommandGuard guard;
  Slot<adapters::JointState> js;
  Slot<Eigen::Isometry3d> cp;
  Slot<adapters::OperatingState> state;
  DdsArmStats stats;
  std::unique_ptr<ArmProxy> proxy;  // last: destroyed first, no callback after the slots go

  template <typename T>
  void store(Slot<T>& slot, T value, const Header& header) {
    slot.value = std::move(value);
    slot.received = adapters::SteadyClock::now();
    slot.stamp = steady_time(header.stamp, ClockPair::now());
    ++slot.sequence;
    guard.heard_from_device(slot.received);
  }
  void on_js(const JointState& m) {
    const std::scoped_lock lock(mutex);
    const std::vector<bool>& prismatic = options.prismatic_joints;
    if (m.position.size() != options.dof) {
      ++stats.wrong_dof;
      return;
    }
    adapters::JointState v;
    v.position = joints_from_ros(m.position, prismatic);
    if (m.velocity.size() == m.position.size()) v.velocity = joints_from_ros(m.velocity, prismatic);
    if (m.effort.size() == m.position.size()) v.effort = efforts_from_ros(m.effort, prismatic);
    store(js, std::move(v), m.header);
  }
  void on_cp(const PoseStamped& m) {
    const std::scoped_lock lock(mutex);
    store(cp, pose_from_ros(m.pose), m.header);
  }
  void on_state(const OperatingState& m) {
    const std::scoped_lock lock(mutex);
    const auto kind = parse_state(m.state);
    if (!kind) {
      ++stats.unknown_state;
      return;
    }
    store(state, adapters::OperatingState{*kind, m.is_homed, m.is_busy}, m.header);
  }

  template <typename T>
  Sample<T> sample(const Slot<T>& slot) const {
    const ReadStatus status =
        slot.sequence == 0 ? ReadStatus::kDisconnected : guard.classify(slot.received);
    return {slot.value, slot.stamp, slot.sequence, status};
  }
  /// A sample of a topic DdsArm does not keep itself (the proxy's latest value); the sequence is
  /// the proxy's count of delivered samples.
  template <typename T, typename Message>
  Sample<T> latest_sample(T value, const Received<Message>& m, std::uint64_t sequence) const {
    return {std::move(value), steady_time(m.value.header.stamp, ClockPair::now()),
            std::max<std::uint64_t>(sequence, 1), guard.classify(m.received_at)};
  }
  [[nodiscard]] adapters::Readiness readiness() const {
    return state.sequence > 0 && state.value.state == adapters::OperatingStateKind::kEnabled
               ? adapters::Readiness::kReady
               : adapters::Readiness::kNotEnabled;
  }
  /// The guard's decision on a Cartesian command (`check`: check_pose, check_twist) under the
  /// lock; when accepted, `stamp` is its ROS stamp.
  template <typename Command>
  CommandStatus admit(const Command& command,
                      CommandStatus (adapters::CommandGuard::*check)(const Command&,
                                                                     adapters::Readiness),
                      Time& stamp) {
    const std::scoped_lock lock(mutex);
    const CommandStatus status = (guard.*check)(command, readiness());
    if (status == CommandStatus::kAccepted) stamp = ros_time(command.stamp, ClockPair::now());
    return status;
  }
  /// Counts a command the guard accepted that could not be sent (nobody subscribes its topic,
  /// e.g. the device's reader has not been discovered yet, or the write failed).
  CommandStatus published(bool ok) {
    if (ok) return CommandStatus::kAccepted;
    const std::scoped_lock lock(mutex);
    ++stats.publish_failed;
    return guard.overrule(CommandStatus::kDisconnected);
  }
};

DdsArm::DdsArm(const Participant& participant, const DdsArmOptions& options)
    : impl_(std::make_unique<Impl>((check_options(options, "DdsArmOptions"), options))) {
  Impl& s = *impl_;
  for (int i = 1; i <= options.dof; ++i) s.names.push_back("joint_" + std::to_string(i));
  if (!options.joint_names.empty()) s.names = options.joint_names;
  constexpr double inf = std::numeric_limits<double>::infinity();
  s.lower = options.joint_lower.size() > 0 ? options.joint_lower
                                           : Eigen::VectorXd::Constant(options.dof, -inf);
  s.upper = options.joint_upper.size() > 0 ? options.joint_upper
                                           : Eigen::VectorXd::Constant(options.dof, inf);
  ArmProxyOptions proxy;
  proxy.arm = options.arm;
  proxy.limits = options.limits;
  s.proxy = std::make_unique<ArmProxy>(
      participant, proxy, [&s](const JointState& m) { s.on_js(m); },
      [&s](const PoseStamped& m) { s.on_cp(m); }, [&s](const OperatingState& m) { s.on_state(m); });
}

DdsArm::~DdsArm() { impl_->proxy.reset(); }

std::string DdsArm::name() const { return impl_->options.arm; }
int DdsArm::dof() const { return impl_->options.dof; }

Sample<adapters::JointState> DdsArm::measured_js() {
  const std::scoped_lock lock(impl_->mutex);
  return impl_->sample(impl_->js);
}
Sample<adapters::JointState> DdsArm::setpoint_js() {
  const auto m = impl_->proxy->latest_setpoint_js();
  const std::uint64_t sequence = impl_->proxy->setpoint_js_stats().delivered;
  const std::scoped_lock lock(impl_->mutex);
  const std::vector<bool>& prismatic = impl_->options.prismatic_joints;
  if (!m || m->value.position.size() != impl_->options.dof) return {};
  adapters::JointState v;
  v.position = joints_from_ros(m->value.position, prismatic);
  if (m->value.velocity.size() == v.position.size())
    v.velocity = joints_from_ros(m->value.velocity, prismatic);
  if (m->value.effort.size() == v.position.size())
    v.effort = efforts_from_ros(m->value.effort, prismatic);
  return impl_->latest_sample(std::move(v), *m, sequence);
}
Sample<Eigen::Isometry3d> DdsArm::measured_cp() {
  const std::scoped_lock lock(impl_->mutex);
  return impl_->sample(impl_->cp);
}
Sample<Eigen::Isometry3d> DdsArm::setpoint_cp() {
  const auto m = impl_->proxy->latest_setpoint_cp();
  const std::uint64_t sequence = impl_->proxy->setpoint_cp_stats().delivered;
  const std::scoped_lock lock(impl_->mutex);
  if (!m) return {Eigen::Isometry3d::Identity(), {}, 0, ReadStatus::kDisconnected};
  return impl_->latest_sample(pose_from_ros(m->value.pose), *m, sequence);
}
Sample<Vector6d> DdsArm::measured_cv() {
  const auto m = impl_->proxy->latest_measured_cv();
  const std::uint64_t sequence = impl_->proxy->measured_cv_stats().delivered;
  const std::scoped_lock lock(impl_->mutex);
  if (!m) return {Vector6d::Zero(), {}, 0, ReadStatus::kDisconnected};
  return impl_->latest_sample(twist_from_ros(m->value.twist), *m, sequence);
}
Sample<adapters::OperatingState> DdsArm::operating_state() {
  const std::scoped_lock lock(impl_->mutex);
  return impl_->sample(impl_->state);
}

// Each command: the guard decides under the lock, the write happens outside it (a reliable write
// may block, and Cyclone may deliver to a local reader on this thread).
CommandStatus DdsArm::servo_jp(const adapters::JointCommand& command) {
  Impl& s = *impl_;
  JointState m;
  {
    const std::scoped_lock lock(s.mutex);
    const CommandStatus status = s.guard.check_joints(command, s.lower, s.upper, s.readiness());
    if (status != CommandStatus::kAccepted) return status;
    m.header = {ros_time(command.stamp, ClockPair::now()), s.options.frame_id};
    m.name = s.names;
    m.position = joints_to_ros(command.value, s.options.prismatic_joints);
  }
  return s.published(s.proxy->servo_jp_readers() > 0 && s.proxy->servo_jp(m));
}

CommandStatus DdsArm::servo_cp(const adapters::PoseCommand& command) {
  Impl& s = *impl_;
  Time stamp;
  const CommandStatus status = s.admit(command, &adapters::CommandGuard::check_pose, stamp);
  if (status != CommandStatus::kAccepted) return status;
  return s.published(s.proxy->servo_cp_readers() > 0 &&
                     s.proxy->servo_cp(pose_to_ros(command.value), stamp, s.options.frame_id));
}

CommandStatus DdsArm::servo_cv(const adapters::TwistCommand& command) {
  Impl& s = *impl_;
  Time stamp;
  const CommandStatus status = s.admit(command, &adapters::CommandGuard::check_twist, stamp);
  if (status != CommandStatus::kAccepted) return status;
  return s.published(s.proxy->servo_cv_readers() > 0 &&
                     s.proxy->servo_cv(twist_to_ros(command.value), stamp, s.options.frame_id));
}

CommandStatus DdsArm::state_command(adapters::StateCommand) {
  const std::scoped_lock lock(impl_->mutex);
  return impl_->guard.refuse(CommandStatus::kUnsupported);
}

adapters::CommandCounters DdsArm::command_counters() const {
  const std::scoped_lock lock(impl_->mutex);
  return impl_->guard.counters();
}

DdsArmStats DdsArm::stats() const {
  const std::scoped_lock lock(impl_->mutex);
  return impl_->stats;
}

const ArmProxy& DdsArm::proxy() const { return *impl_->proxy; }

}  // namespace onlinesurg::adapters_dds

#include "onlinesurg/adapters/dds/device_server.hpp"

#include <algorithm>
#include <atomic>
#include <mutex>
#include <stop_token>
#include <thread>

#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/core/error.hpp"
#include "periodic.hpp"

namespace onlinesurg::adapters_dds {
namespace {

constexpr double kMaxRateHz = 10000.0;

/// The names of measured_js: the options' or "joint_1" … "joint_<dof>".
std::vector<std::string> joint_names(const DeviceServerOptions& options, int dof) {
  if (!options.joint_names.empty()) return options.joint_names;
  std::vector<std::string> names;
  for (int i = 1; i <= dof; ++i) names.push_back("joint_" + std::to_string(i));
  return names;
}

}  // namespace

bool DeviceServerOptions::is_valid(std::string* why) const {
  if (!(rate_hz >= 0.0 && rate_hz <= kMaxRateHz))
    return invalid(why, detail::concat("rate_hz must be in [0, ", kMaxRateHz, "], got ", rate_hz));
  if (!arm.empty()) {
    try {
      (void)dds_topic_name("/" + arm + "/measured_js");
    } catch (const InvalidArgument& e) {
      return invalid(why, std::string("arm: ") + e.what());
    }
  }
  return limits.is_valid(why);
}

struct DeviceServer::Impl {
  std::shared_ptr<adapters::ArmInterface> arm;
  DeviceServerOptions options;
  std::vector<std::string> names;
  std::atomic<std::uint64_t> published{0}, skipped{0}, servo_jp{0}, servo_cp{0}, servo_cv{0},
      executed{0}, refused{0};
  std::mutex publish_mutex;          // one publish_once at a time (thread and caller)
  adapters::TimePoint last_stamp{};  // newest stamp of the last published readings
  JointState js;
  PoseStamped cp;
  OperatingState state;
  JointState setpoint_js;
  PoseStamped setpoint_cp;
  TwistStamped measured_cv_message;
  std::unique_ptr<Publisher<JointState>> js_pub;
  std::unique_ptr<Publisher<JointState>> setpoint_js_pub;
  std::unique_ptr<Publisher<PoseStamped>> setpoint_cp_pub;
  std::unique_ptr<Publisher<TwistStamped>> cv_pub;
  std::unique_ptr<Publisher<PoseStamped>> cp_pub;
  std::unique_ptr<Publisher<OperatingState>> state_pub;
  std::unique_ptr<Subscriber<JointState>> jp_sub;
  std::unique_ptr<Subscriber<PoseStamped>> cp_sub;
  std::unique_ptr<Subscriber<TwistStamped>> cv_sub;
  std::jthread thread;  // last: stopped and joined first

  void count(adapters::CommandStatus status) {
    (status == adapters::CommandStatus::kAccepted ? executed : refused).fetch_add(1);
  }

  void on_servo_jp(const JointState& m) {
    ++servo_jp;
    // A vector of the wrong length goes to the arm unscaled: it refuses (kInvalid) and counts it.
    const bool fits =
        options.prismatic_joints.empty() ||
        m.position.size() == static_cast<Eigen::Index>(options.prismatic_joints.size());
    const Eigen::VectorXd q =
        fits ? joints_from_ros(m.position, options.prismatic_joints) : m.position;
    count(arm->servo_jp({q, steady_time(m.header.stamp, ClockPair::now())}));
  }
  void on_servo_cp(const PoseStamped& m) {
    ++servo_cp;
    count(arm->servo_cp({pose_from_ros(m.pose), steady_time(m.header.stamp, ClockPair::now())}));
  }
  void on_servo_cv(const TwistStamped& m) {
    ++servo_cv;
    count(arm->servo_cv({twist_from_ros(m.twist), steady_time(m.header.stamp, ClockPair::now())}));
  }

  /// setpoint_js, setpoint_cp and measured_cv, each when its reading is kOk (CRTK: not every arm
  /// has them); in ROS 2's units.
  void publish_setpoints_and_velocity(const ClockPair& now) {
    const std::vector<bool>& prismatic = options.prismatic_joints;
    const adapters::Sample<adapters::JointState> sjs = arm->setpoint_js();
    if (sjs.ok() && sjs.value.position.size() == static_cast<Eigen::Index>(names.size())) {
      setpoint_js.header.stamp = ros_time(sjs.stamp, now);
      setpoint_js.position = joints_to_ros(sjs.value.position, prismatic);
      setpoint_js.velocity = sjs.value.velocity.size() == sjs.value.position.size()
                                 ? joints_to_ros(sjs.value.velocity, prismatic)
                                 : Eigen::VectorXd();
      setpoint_js.effort = Eigen::VectorXd();
      setpoint_js_pub->publish(setpoint_js);
    }
    const adapters::Sample<Eigen::Isometry3d> scp = arm->setpoint_cp();
    if (scp.ok()) {
      setpoint_cp.header.stamp = ros_time(scp.stamp, now);
      setpoint_cp.pose = pose_to_ros(scp.value);
      setpoint_cp_pub->publish(setpoint_cp);
    }
    const adapters::Sample<Vector6d> mcv = arm->measured_cv();
    if (mcv.ok()) {
      measured_cv_message.header.stamp = ros_time(mcv.stamp, now);
      measured_cv_message.twist = twist_to_ros(mcv.value);
      cv_pub->publish(measured_cv_message);
    }
  }

  void run(const std::stop_token& stop, DeviceServer& self) {
    run_at_rate(stop, options.rate_hz, [&self] { (void)self.publish_once(); });
  }
};

DeviceServer::DeviceServer(const Participant& participant,
                           std::shared_ptr<adapters::ArmInterface> arm,
                           const DeviceServerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_options(options, "DeviceServerOptions");
  check_argument(arm != nullptr, "DeviceServer: arm must not be null");
  Impl& s = *impl_;
  s.arm = std::move(arm);
  s.options = options;
  if (s.options.arm.empty()) s.options.arm = s.arm->name();
  const int dof = s.arm->dof();
  check_argument(options.prismatic_joints.empty() ||
                     options.prismatic_joints.size() == static_cast<std::size_t>(dof),
                 "DeviceServerOptions: prismatic_joints has ", options.prismatic_joints.size(),
                 " entries for an arm of ", dof, " joints");
  check_argument(
      options.joint_names.empty() || options.joint_names.size() == static_cast<std::size_t>(dof),
      "DeviceServerOptions: joint_names has ", options.joint_names.size(),
      " entries for an arm of ", dof, " joints");
  const std::string ns = "/" + s.options.arm + "/";
  (void)dds_topic_name(ns + "measured_js");  // the arm's own name may not make a topic
  s.names = joint_names(options, dof);
  s.js.name = s.setpoint_js.name = s.names;
  s.js.header.frame_id = s.cp.header.frame_id = s.state.header.frame_id = options.frame_id;
  s.setpoint_js.header.frame_id = s.setpoint_cp.header.frame_id =
      s.measured_cv_message.header.frame_id = options.frame_id;
  EndpointOptions endpoint;
  endpoint.limits = options.limits;
  s.js_pub = std::make_unique<Publisher<JointState>>(participant, ns + "measured_js");
  s.cp_pub = std::make_unique<Publisher<PoseStamped>>(participant, ns + "measured_cp");
  s.state_pub = std::make_unique<Publisher<OperatingState>>(participant, ns + "operating_state");
  s.setpoint_js_pub = std::make_unique<Publisher<JointState>>(participant, ns + "setpoint_js");
  s.setpoint_cp_pub = std::make_unique<Publisher<PoseStamped>>(participant, ns + "setpoint_cp");
  s.cv_pub = std::make_unique<Publisher<TwistStamped>>(participant, ns + "measured_cv");
  s.jp_sub = std::make_unique<Subscriber<JointState>>(
      participant, ns + "servo_jp", [&s](const JointState& m) { s.on_servo_jp(m); }, endpoint);
  s.cp_sub = std::make_unique<Subscriber<PoseStamped>>(
      participant, ns + "servo_cp", [&s](const PoseStamped& m) { s.on_servo_cp(m); }, endpoint);
  s.cv_sub = std::make_unique<Subscriber<TwistStamped>>(
      participant, ns + "servo_cv", [&s](const TwistStamped& m) { s.on_servo_cv(m); }, endpoint);
  if (options.rate_hz > 0.0)
    s.thread = std::jthread([this](const std::stop_token& stop) { impl_->run(stop, *this); });
}

DeviceServer::~DeviceServer() {
  if (impl_->thread.joinable()) {
    impl_->thread.request_stop();
    impl_->thread.join();
  }
  impl_->jp_sub.reset();  // no command callback after this
  impl_->cp_sub.reset();
  impl_->cv_sub.reset();
}

bool DeviceServer::publish_once() {
  Impl& s = *impl_;
  const std::lock_guard lock(s.publish_mutex);
  const adapters::Sample<adapters::JointState> js = s.arm->measured_js();
  const adapters::Sample<Eigen::Isometry3d> cp = s.arm->measured_cp();
  const adapters::Sample<adapters::OperatingState> state = s.arm->operating_state();
  if (!js.ok() || !cp.ok() || js.stamp <= s.last_stamp) {
    ++s.skipped;
    return false;
  }
  s.last_stamp = std::max({js.stamp, cp.stamp, state.stamp});
  const ClockPair now = ClockPair::now();
  const std::vector<bool>& prismatic = s.options.prismatic_joints;
  s.js.header.stamp = ros_time(js.stamp, now);
  s.js.position = joints_to_ros(js.value.position, prismatic);
  s.js.velocity = js.value.velocity.size() == js.value.position.size()
                      ? joints_to_ros(js.value.velocity, prismatic)
                      : Eigen::VectorXd();
  s.js.effort = js.value.effort.size() == js.value.position.size()
                    ? efforts_to_ros(js.value.effort, prismatic)
                    : Eigen::VectorXd();
  s.cp.header.stamp = ros_time(cp.stamp, now);
  s.cp.pose = pose_to_ros(cp.value);
  s.state.header.stamp = ros_time(state.stamp, now);
  s.state.state = adapters::to_string(state.value.state);
  s.state.is_homed = state.value.is_homed;
  s.state.is_busy = state.value.is_busy;
  s.js_pub->publish(s.js);
  s.cp_pub->publish(s.cp);
  s.state_pub->publish(s.state);
  s.publish_setpoints_and_velocity(now);
  ++s.published;
  return true;
}

DeviceServerStats DeviceServer::stats() const {
  const Impl& s = *impl_;
  DeviceServerStats out;
  out.published = s.published.load();
  out.skipped = s.skipped.load();
  out.servo_jp = s.servo_jp.load();
  out.servo_cp = s.servo_cp.load();
  out.servo_cv = s.servo_cv.load();
  out.executed = s.executed.load();
  out.refused = s.refused.load();
  out.transport_refused =
      s.jp_sub->stats().refused + s.cp_sub->stats().refused + s.cv_sub->stats().refused;
  return out;
}

std::uint32_t DeviceServer::measured_cp_readers() const { return impl_->cp_pub->matched_readers(); }

const std::string& DeviceServer::arm() const { return impl_->options.arm; }

}  // namespace onlinesurg::adapters_dds

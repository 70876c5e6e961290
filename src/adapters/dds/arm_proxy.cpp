#include "onlinesurg/adapters/dds/arm_proxy.hpp"

#include <mutex>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

/// The latest value of one topic, guarded by its own mutex.
template <typename Message>
class Latest {
 public:
  void set(const Message& m) {
    std::lock_guard lock(mutex_);
    value_ = Received<Message>{m, std::chrono::steady_clock::now()};
  }
  [[nodiscard]] std::optional<Received<Message>> get() const {
    std::lock_guard lock(mutex_);
    return value_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<Received<Message>> value_;
};

/// A subscriber callback that stores the value and then calls the user's callback, if any.
template <typename Message, typename Callback>
auto keep_and_forward(Latest<Message>& latest, Callback user) {
  return [&latest, user = std::move(user)](const Message& m) {
    latest.set(m);
    if (user) user(m);
  };
}

}  // namespace

bool ArmProxyOptions::is_valid(std::string* why) const {
  try {
    (void)dds_topic_name("/" + arm + "/measured_js");
  } catch (const InvalidArgument& e) {
    if (why != nullptr) *why = std::string("arm: ") + e.what();
    return false;
  }
  return limits.is_valid(why);
}

struct ArmProxy::Impl {
  Latest<JointState> measured_js;
  Latest<PoseStamped> measured_cp;
  Latest<OperatingState> operating_state;
  Latest<JointState> setpoint_js;
  Latest<PoseStamped> setpoint_cp;
  Latest<TwistStamped> measured_cv;
  std::mutex servo_mutex;  // guards the reused command messages
  PoseStamped cp_command;
  WrenchStamped cf_command;
  TwistStamped cv_command;
  // Publishers and subscribers last: destroyed first, so no callback sees a destroyed Latest.
  std::unique_ptr<Publisher<JointState>> servo_jp;
  std::unique_ptr<Publisher<TwistStamped>> servo_cv;
  std::unique_ptr<Publisher<PoseStamped>> servo_cp;
  std::unique_ptr<Publisher<WrenchStamped>> servo_cf;
  std::unique_ptr<Subscriber<JointState>> js;
  std::unique_ptr<Subscriber<PoseStamped>> cp;
  std::unique_ptr<Subscriber<OperatingState>> state;
  std::unique_ptr<Subscriber<JointState>> setpoint_js_sub;
  std::unique_ptr<Subscriber<PoseStamped>> setpoint_cp_sub;
  std::unique_ptr<Subscriber<TwistStamped>> measured_cv_sub;
};

ArmProxy::ArmProxy(const Participant& participant, const ArmProxyOptions& options,
                   JointCallback on_measured_js, PoseCallback on_measured_cp,
                   StateCallback on_operating_state)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  check_argument(options.is_valid(&why), "ArmProxyOptions: ", why);
  const std::string ns = "/" + options.arm + "/";
  EndpointOptions endpoint;
  endpoint.limits = options.limits;
  impl_->servo_jp = std::make_unique<Publisher<JointState>>(participant, ns + "servo_jp");
  impl_->servo_cv = std::make_unique<Publisher<TwistStamped>>(participant, ns + "servo_cv");
  impl_->servo_cp = std::make_unique<Publisher<PoseStamped>>(participant, ns + "servo_cp");
  impl_->servo_cf = std::make_unique<Publisher<WrenchStamped>>(participant, ns + "servo_cf");
  impl_->js = std::make_unique<Subscriber<JointState>>(
      participant, ns + "measured_js",
      keep_and_forward(impl_->measured_js, std::move(on_measured_js)), endpoint);
  impl_->cp = std::make_unique<Subscriber<PoseStamped>>(
      participant, ns + "measured_cp",
      keep_and_forward(impl_->measured_cp, std::move(on_measured_cp)), endpoint);
  impl_->state = std::make_unique<Subscriber<OperatingState>>(
      participant, ns + "operating_state",
      keep_and_forward(impl_->operating_state, std::move(on_operating_state)), endpoint);
  // The setpoints and the velocity are kept only (no callback): DdsArm reads the latest.
  impl_->setpoint_js_sub = std::make_unique<Subscriber<JointState>>(
      participant, ns + "setpoint_js", keep_and_forward(impl_->setpoint_js, JointCallback{}),
      endpoint);
  impl_->setpoint_cp_sub = std::make_unique<Subscriber<PoseStamped>>(
      participant, ns + "setpoint_cp", keep_and_forward(impl_->setpoint_cp, PoseCallback{}),
      endpoint);
  impl_->measured_cv_sub = std::make_unique<Subscriber<TwistStamped>>(
      participant, ns + "measured_cv",
      keep_and_forward(impl_->measured_cv, std::function<void(const TwistStamped&)>{}), endpoint);
}

ArmProxy::~ArmProxy() = default;

bool ArmProxy::servo_cp(const Eigen::Isometry3d& T_base_tip, const Time& stamp,
                        const std::string& frame_id) {
  check_argument(T_base_tip.matrix().allFinite(), "servo_cp: pose must be finite");
  std::lock_guard lock(impl_->servo_mutex);
  impl_->cp_command.header.stamp = stamp;
  impl_->cp_command.header.frame_id = frame_id;
  impl_->cp_command.pose = T_base_tip;
  return impl_->servo_cp->publish(impl_->cp_command);
}

bool ArmProxy::servo_jp(const JointState& command) {
  check_argument(command.position.allFinite(), "servo_jp: positions must be finite");
  return impl_->servo_jp->publish(command);
}

bool ArmProxy::servo_cv(const Eigen::Matrix<double, 6, 1>& twist, const Time& stamp,
                        const std::string& frame_id) {
  check_argument(twist.allFinite(), "servo_cv: twist must be finite");
  std::lock_guard lock(impl_->servo_mutex);
  impl_->cv_command.header.stamp = stamp;
  impl_->cv_command.header.frame_id = frame_id;
  impl_->cv_command.twist = twist;
  return impl_->servo_cv->publish(impl_->cv_command);
}

bool ArmProxy::servo_cf(const Eigen::Matrix<double, 6, 1>& wrench, const Time& stamp,
                        const std::string& frame_id) {
  check_argument(wrench.allFinite(), "servo_cf: wrench must be finite");
  std::lock_guard lock(impl_->servo_mutex);
  impl_->cf_command.header.stamp = stamp;
  impl_->cf_command.header.frame_id = frame_id;
  impl_->cf_command.wrench = wrench;
  return impl_->servo_cf->publish(impl_->cf_command);
}

std::optional<Received<JointState>> ArmProxy::latest_measured_js() const {
  return impl_->measured_js.get();
}
std::optional<Received<PoseStamped>> ArmProxy::latest_measured_cp() const {
  return impl_->measured_cp.get();
}
std::optional<Received<OperatingState>> ArmProxy::latest_operating_state() const {
  return impl_->operating_state.get();
}
std::optional<Received<JointState>> ArmProxy::latest_setpoint_js() const {
  return impl_->setpoint_js.get();
}
std::optional<Received<PoseStamped>> ArmProxy::latest_setpoint_cp() const {
  return impl_->setpoint_cp.get();
}
std::optional<Received<TwistStamped>> ArmProxy::latest_measured_cv() const {
  return impl_->measured_cv.get();
}
SubscriberStats ArmProxy::setpoint_js_stats() const { return impl_->setpoint_js_sub->stats(); }
SubscriberStats ArmProxy::setpoint_cp_stats() const { return impl_->setpoint_cp_sub->stats(); }
SubscriberStats ArmProxy::measured_cv_stats() const { return impl_->measured_cv_sub->stats(); }
SubscriberStats ArmProxy::measured_js_stats() const { return impl_->js->stats(); }
SubscriberStats ArmProxy::measured_cp_stats() const { return impl_->cp->stats(); }
SubscriberStats ArmProxy::operating_state_stats() const { return impl_->state->stats(); }
std::uint32_t ArmProxy::servo_jp_readers() const { return impl_->servo_jp->matched_readers(); }
std::uint32_t ArmProxy::servo_cv_readers() const { return impl_->servo_cv->matched_readers(); }
std::uint32_t ArmProxy::servo_cp_readers() const { return impl_->servo_cp->matched_readers(); }
std::uint32_t ArmProxy::servo_cf_readers() const { return impl_->servo_cf->matched_readers(); }

}  // namespace onlinesurg::adapters_dds

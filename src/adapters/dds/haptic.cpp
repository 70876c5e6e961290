#include "onlinesurg/adapters/dds/haptic.hpp"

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

bool valid_namespace(const std::string& name, std::string* why) {
  try {
    (void)dds_topic_name("/" + name + "/servo_cf");
  } catch (const InvalidArgument& e) {
    return invalid(why, std::string("name: ") + e.what());
  }
  return true;
}

}  // namespace

bool HapticServerOptions::is_valid(std::string* why) const {
  if (!(rate_hz >= 0.0 && rate_hz <= kMaxRateHz))
    return invalid(why, detail::concat("rate_hz must be in [0, ", kMaxRateHz, "], got ", rate_hz));
  if (!name.empty() && !valid_namespace(name, why)) return false;
  return limits.is_valid(why);
}

struct HapticServer::Impl {
  std::shared_ptr<adapters::HapticInterface> device;
  HapticServerOptions options;
  std::atomic<std::uint64_t> published{0}, skipped{0}, servo_cf{0}, executed{0}, refused{0};
  std::mutex publish_mutex;  // one publish_once at a time (thread and caller)
  adapters::TimePoint last_stamp{};
  PoseStamped cp;
  TwistStamped cv;
  std::unique_ptr<Publisher<PoseStamped>> cp_pub;
  std::unique_ptr<Publisher<TwistStamped>> cv_pub;
  std::unique_ptr<Subscriber<WrenchStamped>> cf_sub;
  std::uint64_t transport_refused_at_stop = 0;  // cf_sub's count, kept when stop() drops it
  std::jthread thread;                          // last: stopped and joined first

  void on_servo_cf(const WrenchStamped& m) {
    ++servo_cf;
    const adapters::CommandStatus status = device->servo_cf(
        {wrench_from_ros(m.wrench), steady_time(m.header.stamp, ClockPair::now())});
    (status == adapters::CommandStatus::kAccepted ? executed : refused).fetch_add(1);
  }

  void run(const std::stop_token& stop, HapticServer& self) const {
    run_at_rate(stop, options.rate_hz, [&self] { (void)self.publish_once(); });
  }
};

HapticServer::HapticServer(const Participant& participant,
                           std::shared_ptr<adapters::HapticInterface> device,
                           const HapticServerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_options(options, "HapticServerOptions");
  check_argument(device != nullptr, "HapticServer: device must not be null");
  Impl& s = *impl_;
  s.device = std::move(device);
  s.options = options;
  if (s.options.name.empty()) s.options.name = s.device->name();
  std::string why;
  check_argument(valid_namespace(s.options.name, &why), "HapticServer: ", why);
  const std::string ns = "/" + s.options.name + "/";
  s.cp.header.frame_id = s.cv.header.frame_id = options.frame_id;
  EndpointOptions endpoint;
  endpoint.limits = options.limits;
  s.cp_pub = std::make_unique<Publisher<PoseStamped>>(participant, ns + "measured_cp");
  s.cv_pub = std::make_unique<Publisher<TwistStamped>>(participant, ns + "measured_cv");
  s.cf_sub = std::make_unique<Subscriber<WrenchStamped>>(
      participant, ns + "servo_cf", [&s](const WrenchStamped& m) { s.on_servo_cf(m); }, endpoint);
  if (options.rate_hz > 0.0)
    s.thread = std::jthread([this](const std::stop_token& stop) { impl_->run(stop, *this); });
}

HapticServer::~HapticServer() { stop(); }

void HapticServer::stop() {
  if (impl_->thread.joinable()) {
    impl_->thread.request_stop();
    impl_->thread.join();
  }
  if (impl_->cf_sub) {
    impl_->transport_refused_at_stop = impl_->cf_sub->stats().refused;
    impl_->cf_sub.reset();  // no command callback after this
  }
}

bool HapticServer::publish_once() {
  Impl& s = *impl_;
  const std::lock_guard lock(s.publish_mutex);
  const adapters::Sample<Eigen::Isometry3d> cp = s.device->measured_cp();
  const adapters::Sample<Vector6d> cv = s.device->measured_cv();
  if (!cp.ok() || cp.stamp <= s.last_stamp) {
    ++s.skipped;
    return false;
  }
  s.last_stamp = cp.stamp;
  const ClockPair now = ClockPair::now();
  s.cp.header.stamp = ros_time(cp.stamp, now);
  s.cp.pose = pose_to_ros(cp.value);
  s.cp_pub->publish(s.cp);
  if (cv.ok()) {
    s.cv.header.stamp = ros_time(cv.stamp, now);
    s.cv.twist = twist_to_ros(cv.value);
    s.cv_pub->publish(s.cv);
  }
  ++s.published;
  return true;
}

HapticServerStats HapticServer::stats() const {
  const Impl& s = *impl_;
  HapticServerStats out;
  out.published = s.published.load();
  out.skipped = s.skipped.load();
  out.servo_cf = s.servo_cf.load();
  out.executed = s.executed.load();
  out.refused = s.refused.load();
  out.transport_refused = s.cf_sub ? s.cf_sub->stats().refused : s.transport_refused_at_stop;
  return out;
}

std::uint32_t HapticServer::servo_cf_writers() const {
  return impl_->cf_sub ? impl_->cf_sub->matched_writers() : 0;
}
std::uint32_t HapticServer::measured_cp_readers() const { return impl_->cp_pub->matched_readers(); }
const std::string& HapticServer::name() const { return impl_->options.name; }

// ---------------------------------------------------------------------------------------------
bool DdsHapticOptions::is_valid(std::string* why) const {
  if (!valid_namespace(name, why)) return false;
  return limits.is_valid(why) && safety.is_valid(why);
}

namespace {

template <typename T>
struct Slot {
  T value{};
  adapters::TimePoint stamp{};
  adapters::TimePoint received{};
  std::uint64_t sequence = 0;
};

}  // namespace

struct DdsHaptic::Impl {
  explicit Impl(const DdsHapticOptions& o) : options(o), guard(o.safety) {}

  DdsHapticOptions options;
  mutable std::mutex mutex;
  adapters::CommandGuard guard;
  Slot<Eigen::Isometry3d> cp{Eigen::Isometry3d::Identity()};
  Slot<Vector6d> cv{Vector6d::Zero()};
  std::mutex write_mutex;  // guards `command`, reused between writes
  WrenchStamped command;
  std::unique_ptr<Publisher<WrenchStamped>> cf_pub;
  std::unique_ptr<Subscriber<PoseStamped>> cp_sub;  // subscribers last: destroyed first
  std::unique_ptr<Subscriber<TwistStamped>> cv_sub;

  template <typename T>
  void store(Slot<T>& slot, T value, const Header& header) {
    const std::scoped_lock lock(mutex);
    slot.value = std::move(value);
    slot.received = adapters::SteadyClock::now();
    slot.stamp = steady_time(header.stamp, ClockPair::now());
    ++slot.sequence;
    guard.heard_from_device(slot.received);
  }
  template <typename T>
  adapters::Sample<T> sample(const Slot<T>& slot) const {
    const std::scoped_lock lock(mutex);
    const adapters::ReadStatus status =
        slot.sequence == 0 ? adapters::ReadStatus::kDisconnected : guard.classify(slot.received);
    return {slot.value, slot.stamp, slot.sequence, status};
  }
  bool write(const Vector6d& wrench_ros, adapters::TimePoint stamp) {
    const std::scoped_lock lock(write_mutex);
    command.header = {ros_time(stamp, ClockPair::now()), options.frame_id};
    command.wrench = wrench_ros;
    return cf_pub->publish(command);
  }
};

DdsHaptic::DdsHaptic(const Participant& participant, const DdsHapticOptions& options)
    : impl_(std::make_unique<Impl>((check_options(options, "DdsHapticOptions"), options))) {
  Impl& s = *impl_;
  const std::string ns = "/" + options.name + "/";
  EndpointOptions endpoint;
  endpoint.limits = options.limits;
  s.cf_pub = std::make_unique<Publisher<WrenchStamped>>(participant, ns + "servo_cf");
  s.cp_sub = std::make_unique<Subscriber<PoseStamped>>(
      participant, ns + "measured_cp",
      [&s](const PoseStamped& m) { s.store(s.cp, pose_from_ros(m.pose), m.header); }, endpoint);
  s.cv_sub = std::make_unique<Subscriber<TwistStamped>>(
      participant, ns + "measured_cv",
      [&s](const TwistStamped& m) { s.store(s.cv, twist_from_ros(m.twist), m.header); }, endpoint);
}

DdsHaptic::~DdsHaptic() {
  impl_->cp_sub.reset();
  impl_->cv_sub.reset();
}

std::string DdsHaptic::name() const { return impl_->options.name; }
adapters::Sample<Eigen::Isometry3d> DdsHaptic::measured_cp() { return impl_->sample(impl_->cp); }
adapters::Sample<Vector6d> DdsHaptic::measured_cv() { return impl_->sample(impl_->cv); }

adapters::CommandStatus DdsHaptic::servo_cf(const adapters::WrenchCommand& command) {
  Impl& s = *impl_;
  {
    const std::scoped_lock lock(s.mutex);
    const adapters::CommandStatus status =
        s.guard.check_wrench(command, adapters::Readiness::kReady);
    if (status != adapters::CommandStatus::kAccepted) return status;
  }
  if (s.cf_pub->matched_readers() > 0 && s.write(wrench_to_ros(command.value), command.stamp))
    return adapters::CommandStatus::kAccepted;
  const std::scoped_lock lock(s.mutex);
  return s.guard.overrule(adapters::CommandStatus::kDisconnected);
}

adapters::CommandCounters DdsHaptic::command_counters() const {
  const std::scoped_lock lock(impl_->mutex);
  return impl_->guard.counters();
}

bool DdsHaptic::release() { return impl_->write(Vector6d::Zero(), adapters::SteadyClock::now()); }

std::uint32_t DdsHaptic::servo_cf_readers() const { return impl_->cf_pub->matched_readers(); }
SubscriberStats DdsHaptic::measured_cp_stats() const { return impl_->cp_sub->stats(); }

}  // namespace onlinesurg::adapters_dds

#include "onlinesurg/adapters/dds/transport.hpp"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cctype>
#include <mutex>
#include <type_traits>

#include "onlinesurg/core/error.hpp"
#include "wire.hpp"

namespace onlinesurg::adapters_dds {
namespace {

/// An owned DDS entity (deleting a topic, writer, reader or participant deletes its children).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() {
    if (handle_ > 0) dds_delete(handle_);
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  [[nodiscard]] dds_entity_t get() const { return handle_; }
  /// Takes ownership of `handle` (the entity is created after the owner).
  void reset(dds_entity_t handle) {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = handle;
  }

 private:
  dds_entity_t handle_ = 0;
};

dds_entity_t checked(dds_entity_t handle, const std::string& what) {
  if (handle < 0) throw IoError("DDS: cannot create " + what + ": " + dds_strretcode(handle));
  return handle;
}

/// ROS 2's QoS profiles (rmw_qos_profile_default / rmw_qos_profile_sensor_data); the reliable max
/// blocking time is DDS's default, 100 ms, as rmw_cyclonedds leaves it.
std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> make_qos(QosProfile profile) {
  std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> qos(dds_create_qos(), dds_delete_qos);
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  if (profile == QosProfile::kDefault) {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 10);
  } else {
    dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 5);
  }
  return qos;
}

/// The profile of `options`, or the message's ROS 2 convention.
template <typename Message>
QosProfile profile_of(const EndpointOptions& options) {
  if (options.qos) return *options.qos;
  constexpr bool kSensor = std::is_same_v<Message, Image> || std::is_same_v<Message, FloatImage> ||
                           std::is_same_v<Message, PointCloud2>;
  return kSensor ? QosProfile::kSensorData : QosProfile::kDefault;
}

void check_options(const EndpointOptions& options) {
  std::string why;
  check_argument(options.is_valid(&why), "EndpointOptions: ", why);
}

/// Creates the topic of `Message` named `dds_name` in `participant`, with the default topic QoS:
/// the profile goes on the readers and writers (as rmw_cyclonedds does), and Cyclone refuses a
/// second topic entity of the same name with another QoS.
template <typename Message>
dds_entity_t create_topic(const Participant& participant, const std::string& dds_name) {
  return checked(dds_create_topic(participant.handle(), detail::Wire<Message>::descriptor,
                                  dds_name.c_str(), nullptr, nullptr),
                 "topic " + dds_name);
}

}  // namespace

std::string dds_topic_name(std::string_view ros_topic) {
  check_argument(ros_topic.size() >= 2 && ros_topic.front() == '/' && ros_topic.back() != '/',
                 "ROS topic must be fully qualified ('/name', no trailing '/'): '", ros_topic, "'");
  bool token_start = true;
  for (char c : ros_topic.substr(1)) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '/';
    check_argument(ok, "ROS topic: character '", c, "' not allowed in '", ros_topic, "'");
    check_argument(!(token_start && (c == '/' || std::isdigit(static_cast<unsigned char>(c)))),
                   "ROS topic: empty token or token starting with a digit in '", ros_topic, "'");
    token_start = c == '/';
  }
  return "rt" + std::string(ros_topic);
}

Participant::Participant(std::uint32_t domain_id) : domain_id_(domain_id) {
  check_argument(domain_id <= 232, "Participant: domain_id must be in [0, 232], got ", domain_id);
  handle_ = checked(dds_create_participant(domain_id, nullptr, nullptr), "participant");
}

Participant::~Participant() {
  if (handle_ > 0) dds_delete(handle_);
}

template <typename Message>
std::string_view dds_type_name() {
  return detail::Wire<Message>::type_name;
}

// ---------------------------------------------------------------------------------------------
template <typename Message>
struct Publisher<Message>::Impl {
  std::string topic_name;
  Entity topic;
  Entity writer;
  std::mutex mutex;  // guards `out`, the C view reused between writes
  typename detail::Wire<Message>::Out out;
};

template <typename Message>
Publisher<Message>::Publisher(const Participant& participant, std::string_view ros_topic,
                              const EndpointOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_options(options);
  impl_->topic_name = dds_topic_name(ros_topic);
  const auto qos = make_qos(profile_of<Message>(options));
  impl_->topic.reset(create_topic<Message>(participant, impl_->topic_name));
  impl_->writer.reset(
      checked(dds_create_writer(participant.handle(), impl_->topic.get(), qos.get(), nullptr),
              "writer on " + impl_->topic_name));
}

template <typename Message>
Publisher<Message>::~Publisher() = default;

template <typename Message>
bool Publisher<Message>::publish(const Message& message) {
  std::lock_guard lock(impl_->mutex);
  detail::Wire<Message>::to_wire(message, impl_->out);
  return dds_write(impl_->writer.get(), &impl_->out.c) == DDS_RETCODE_OK;
}

template <typename Message>
std::uint32_t Publisher<Message>::matched_readers() const {
  dds_publication_matched_status_t status{};
  if (dds_get_publication_matched_status(impl_->writer.get(), &status) != DDS_RETCODE_OK) return 0;
  return status.current_count;
}

template <typename Message>
const std::string& Publisher<Message>::topic() const {
  return impl_->topic_name;
}

// ---------------------------------------------------------------------------------------------
template <typename Message>
struct Subscriber<Message>::Impl {
  using W = detail::Wire<Message>;
  std::string topic_name;
  Callback callback;
  ReceiveLimits limits;
  Entity topic;
  Entity reader;
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> delivered{0};
  std::atomic<std::uint64_t> callback_exceptions{0};
  std::array<std::atomic<std::uint64_t>, kRefusalCount> refused{};
  Message value;  // reused between samples (the listener calls are serialised per reader)

  void refuse(Refusal reason) { refused[static_cast<std::size_t>(reason)].fetch_add(1); }

  /// Checks one serialized sample, converts it and hands it to the callback, or counts why not.
  void handle(const ddsi_serdata* serdata) {
    received.fetch_add(1);
    if (ddsi_serdata_size(serdata) > limits.max_sample_bytes) return refuse(Refusal::kTooLarge);
    typename W::C sample{};
    const bool ok = ddsi_serdata_to_sample(serdata, &sample, nullptr, nullptr);
    std::optional<Refusal> refusal =
        ok ? W::from_wire(sample, limits, value) : std::optional(Refusal::kMalformed);
    dds_sample_free(&sample, W::descriptor, DDS_FREE_CONTENTS);
    if (refusal) return refuse(*refusal);
    delivered.fetch_add(1);
    callback(value);
  }

  /// handle() behind a wall: nothing may unwind into Cyclone's C listener thread.
  void handle_guarded(const ddsi_serdata* serdata) noexcept {
    try {
      handle(serdata);
    } catch (...) {
      callback_exceptions.fetch_add(1);
    }
  }

  static void on_data_available(dds_entity_t reader, void* arg) {
    auto* self = static_cast<Impl*>(arg);
    ddsi_serdata* serdata = nullptr;
    dds_sample_info_t info;
    while (dds_takecdr(reader, &serdata, 1, &info, DDS_ANY_STATE) > 0) {
      if (info.valid_data) self->handle_guarded(serdata);
      ddsi_serdata_unref(serdata);
      serdata = nullptr;
    }
  }
};

template <typename Message>
Subscriber<Message>::Subscriber(const Participant& participant, std::string_view ros_topic,
                                Callback callback, const EndpointOptions& options)
    : impl_(std::make_unique<Impl>()) {
  check_options(options);
  check_argument(static_cast<bool>(callback), "Subscriber: callback must not be empty");
  impl_->topic_name = dds_topic_name(ros_topic);
  impl_->callback = std::move(callback);
  impl_->limits = options.limits;
  const auto qos = make_qos(profile_of<Message>(options));
  impl_->topic.reset(create_topic<Message>(participant, impl_->topic_name));
  std::unique_ptr<dds_listener_t, void (*)(dds_listener_t*)> listener(
      dds_create_listener(impl_.get()), dds_delete_listener);
  dds_lset_data_available(listener.get(), &Impl::on_data_available);
  impl_->reader.reset(checked(
      dds_create_reader(participant.handle(), impl_->topic.get(), qos.get(), listener.get()),
      "reader on " + impl_->topic_name));
}

template <typename Message>
Subscriber<Message>::~Subscriber() {
  // The reader first: dds_delete waits for a running listener, which uses `value`, `callback` and
  // the counters. Left to the member order, `value` (declared last) was destroyed while a sample
  // arriving during destruction was still being converted into it (a crash seen in the tests).
  impl_->reader.reset(0);
}

template <typename Message>
SubscriberStats Subscriber<Message>::stats() const {
  SubscriberStats s;
  s.received = impl_->received.load();
  s.delivered = impl_->delivered.load();
  s.callback_exceptions = impl_->callback_exceptions.load();
  for (std::size_t i = 0; i < kRefusalCount; ++i) {
    s.refused_by_reason[i] = impl_->refused[i].load();
    s.refused += s.refused_by_reason[i];
  }
  return s;
}

template <typename Message>
std::uint32_t Subscriber<Message>::matched_writers() const {
  dds_subscription_matched_status_t status{};
  if (dds_get_subscription_matched_status(impl_->reader.get(), &status) != DDS_RETCODE_OK) return 0;
  return status.current_count;
}

template <typename Message>
const std::string& Subscriber<Message>::topic() const {
  return impl_->topic_name;
}

#define ONLINESURG_DDS_INSTANTIATE(Message) \
  template class Publisher<Message>;        \
  template class Subscriber<Message>;       \
  template std::string_view dds_type_name<Message>();
ONLINESURG_DDS_INSTANTIATE(PoseStamped)
ONLINESURG_DDS_INSTANTIATE(TwistStamped)
ONLINESURG_DDS_INSTANTIATE(WrenchStamped)
ONLINESURG_DDS_INSTANTIATE(JointState)
ONLINESURG_DDS_INSTANTIATE(Image)
ONLINESURG_DDS_INSTANTIATE(OperatingState)
ONLINESURG_DDS_INSTANTIATE(FloatImage)
ONLINESURG_DDS_INSTANTIATE(PointCloud2)
#undef ONLINESURG_DDS_INSTANTIATE

}  // namespace onlinesurg::adapters_dds

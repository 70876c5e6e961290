#pragma once
/// Typed DDS publishers and subscribers on Eclipse Cyclone DDS that speak ROS 2's wire format: the
/// ROS 2 topic "/PSM1/measured_cp" travels as the DDS topic "rt/PSM1/measured_cp" with type
/// "geometry_msgs::msg::dds_::PoseStamped_" in XCDR1, with ROS 2's default QoS (or its sensor-data
/// QoS), so an onlinesurg process and a ROS 2 node (rmw_cyclonedds, and any other DDS vendor's rmw)
/// see each other's samples. No ROS installation is involved.
///
/// The network Cyclone uses comes from its own configuration (environment variable CYCLONEDDS_URI,
/// see Cyclone's documentation); the library never sets it.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "onlinesurg/adapters/dds/messages.hpp"

namespace onlinesurg::adapters_dds {

/// A DDS entity handle (Cyclone's dds_entity_t).
using EntityHandle = std::int32_t;

/// The DDS topic name ROS 2 gives the fully qualified topic `ros_topic`: "rt" + ros_topic. Throws
/// InvalidArgument unless ros_topic starts with '/', has no empty or trailing token, and uses only
/// [A-Za-z0-9_/] with no token starting with a digit (ROS 2's topic name rules).
[[nodiscard]] std::string dds_topic_name(std::string_view ros_topic);

/// QoS profiles as ROS 2 defines them (rmw_qos_profile_default, rmw_qos_profile_sensor_data).
enum class QosProfile {
  kDefault,     ///< reliable, volatile, keep last 10
  kSensorData,  ///< best effort, volatile, keep last 5
};

/// A DDS domain participant (RAII). Thread safety: safe to share; entities created from it must be
/// destroyed before it (members of one object, declared after it, are).
class Participant {
 public:
  /// Joins DDS domain `domain_id` (ROS_DOMAIN_ID; 0..232). Throws IoError when Cyclone cannot
  /// create the participant (e.g. a bad CYCLONEDDS_URI), InvalidArgument for a domain out of range.
  explicit Participant(std::uint32_t domain_id = 0);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  [[nodiscard]] EntityHandle handle() const { return handle_; }
  [[nodiscard]] std::uint32_t domain_id() const { return domain_id_; }

 private:
  EntityHandle handle_ = 0;
  std::uint32_t domain_id_ = 0;
};

/// Counts of a subscriber, taken together (each field a snapshot of an atomic counter).
struct SubscriberStats {
  std::uint64_t received = 0;   ///< samples taken from DDS (valid data only)
  std::uint64_t delivered = 0;  ///< passed every check and handed to the callback
  std::uint64_t refused = 0;    ///< refused (sum of `refused_by_reason`)
  /// delivered samples whose callback threw (the exception is swallowed: it must not unwind into
  /// Cyclone's listener thread), or whose conversion ran out of memory
  std::uint64_t callback_exceptions = 0;
  std::array<std::uint64_t, kRefusalCount> refused_by_reason{};  ///< indexed by Refusal
  /// Count of `reason`.
  [[nodiscard]] std::uint64_t count(Refusal reason) const {
    return refused_by_reason[static_cast<std::size_t>(reason)];
  }
};

/// Options of a publisher or subscriber.
struct EndpointOptions {
  /// QoS; default (nullopt) the message's ROS 2 convention: kSensorData for Image, FloatImage and
  /// PointCloud2 (a best-effort reader also matches a reliable camera driver), kDefault for every
  /// other message.
  std::optional<QosProfile> qos;
  /// Checks on received samples (subscribers only); defaults in ReceiveLimits.
  ReceiveLimits limits;
  [[nodiscard]] bool is_valid(std::string* why) const { return limits.is_valid(why); }
};

/// Publishes values of `Message` (one of the types in messages.hpp) on one ROS 2 topic.
/// Thread safety: publish() may be called from several threads (Cyclone serialises writes).
template <typename Message>
class Publisher {
 public:
  /// A writer on `ros_topic` (e.g. "/PSM1/servo_cp"). Throws InvalidArgument for a bad topic name
  /// or options, IoError when Cyclone fails to create the topic or writer.
  Publisher(const Participant& participant, std::string_view ros_topic,
            const EndpointOptions& options = {});
  ~Publisher();
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  /// Serialises and sends `message`; false when Cyclone refuses the write (e.g. a reliable reader
  /// kept it blocked past 100 ms, ROS 2's default max blocking time). Throws InvalidArgument for
  /// a message that cannot be represented (an image that is not 8UC1/8UC3, a mono8 image with 3
  /// channels, joint vectors longer than 2^32). Allocates nothing beyond Cyclone's own buffers (a
  /// strided image is copied first).
  bool publish(const Message& message);
  /// Number of readers currently matched (local and remote).
  [[nodiscard]] std::uint32_t matched_readers() const;
  /// The DDS topic name ("rt/...").
  [[nodiscard]] const std::string& topic() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Delivers received values of `Message` that pass the checks of its ReceiveLimits to a callback;
/// every other sample is refused and counted by reason (stats()), never delivered.
/// Thread safety: the callback runs on a Cyclone listener thread, one sample at a time per
/// subscriber; it must not destroy the subscriber; an exception it throws is counted
/// (SubscriberStats::callback_exceptions) and dropped. stats() may be called from any thread. The
/// destructor waits for a running callback to return.
template <typename Message>
class Subscriber {
 public:
  using Callback = std::function<void(const Message&)>;
  /// A reader on `ros_topic`. Throws InvalidArgument for a bad topic name, options or an empty
  /// callback, IoError when Cyclone fails to create the topic or reader.
  Subscriber(const Participant& participant, std::string_view ros_topic, Callback callback,
             const EndpointOptions& options = {});
  ~Subscriber();
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  [[nodiscard]] SubscriberStats stats() const;
  /// Number of writers currently matched (local and remote).
  [[nodiscard]] std::uint32_t matched_writers() const;
  [[nodiscard]] const std::string& topic() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The DDS type name ROS 2 uses for `Message` ("geometry_msgs::msg::dds_::PoseStamped_").
template <typename Message>
[[nodiscard]] std::string_view dds_type_name();

}  // namespace onlinesurg::adapters_dds

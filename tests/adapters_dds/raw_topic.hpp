#pragma once
/// A raw Cyclone topic for the transport tests: how a faulty or hostile peer, or a test that looks
/// at the bytes on the wire, talks to the library's endpoints without going through them.

#include <dds/dds.h>

#include <string>

#include "onlinesurg/adapters/dds/transport.hpp"

namespace onlinesurg::adapters_dds::testing {

/// The DDS topic of `ros_topic` for a generated C type, with a raw writer and, when asked, a raw
/// reader; reliable (or best-effort) QoS with keep-all history.
class RawTopic {
 public:
  RawTopic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
           const std::string& ros_topic, bool best_effort, bool with_reader) {
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, best_effort ? DDS_RELIABILITY_BEST_EFFORT : DDS_RELIABILITY_RELIABLE,
                         DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    topic_ = dds_create_topic(participant.handle(), descriptor, dds_topic_name(ros_topic).c_str(),
                              nullptr, nullptr);
    if (with_reader) reader_ = dds_create_reader(participant.handle(), topic_, qos, nullptr);
    writer_ = dds_create_writer(participant.handle(), topic_, qos, nullptr);
    dds_delete_qos(qos);
  }
  ~RawTopic() {
    dds_delete(writer_);
    if (reader_ > 0) dds_delete(reader_);
    dds_delete(topic_);
  }
  RawTopic(const RawTopic&) = delete;
  RawTopic& operator=(const RawTopic&) = delete;

  [[nodiscard]] dds_entity_t reader() const { return reader_; }
  [[nodiscard]] dds_entity_t writer() const { return writer_; }
  /// Whether the topic, the writer and the reader (if asked for) exist.
  [[nodiscard]] bool created(bool with_reader) const {
    return topic_ > 0 && writer_ > 0 && (!with_reader || reader_ > 0);
  }

 private:
  dds_entity_t topic_ = 0;
  dds_entity_t reader_ = 0;
  dds_entity_t writer_ = 0;
};

}  // namespace onlinesurg::adapters_dds::testing

// DDS samples as a ROS 2 node, or anything else on the network, could send them (issue 14 covers
// the new readers too): the first byte picks one of the eight message types, the rest is the
// serialized sample (encapsulation header and XCDR1 body). Cyclone deserializes it, and a raw
// writer injects it into an adapters_dds::Subscriber on loopback. Every value the subscriber
// delivers must satisfy its receive checks; everything else must be refused and counted.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "dds_test_env.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"
#include "wire.hpp"

namespace {

using namespace onlinesurg::adapters_dds;

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "delivered a value that breaks the receive checks: %s\n", what);
  std::abort();
}

void check(const onlinesurg::adapters_dds::Header& h) {
  if (h.stamp.nanosec > 999'999'999U) finding("nanosec");
  if (h.frame_id.size() > ReceiveLimits{}.max_string_bytes) finding("frame_id length");
}
void check(const PoseStamped& m) {
  check(m.header);
  if (!m.pose.matrix().allFinite()) finding("pose not finite");
  const Eigen::Matrix3d r = m.pose.linear();
  if (!(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-9)) finding("rotation");
}
void check(const TwistStamped& m) {
  check(m.header);
  if (!m.twist.allFinite()) finding("twist");
}
void check(const WrenchStamped& m) {
  check(m.header);
  if (!m.wrench.allFinite()) finding("wrench");
}
void check(const JointState& m) {
  check(m.header);
  const auto n = static_cast<Eigen::Index>(m.name.size());
  if (m.name.size() > ReceiveLimits{}.max_joints) finding("joint count");
  for (const Eigen::VectorXd* v : {&m.position, &m.velocity, &m.effort}) {
    if (v->size() != 0 && v->size() != n) finding("joint vector length");
    if (!v->allFinite()) finding("joint value");
  }
}
void check(const Image& m) {
  check(m.header);
  const int channels = m.encoding == PixelEncoding::kMono8 ? 1 : 3;
  if (m.image.empty() || m.image.depth() != CV_8U || m.image.channels() != channels)
    finding("image type");
}
void check(const FloatImage& m) {
  check(m.header);
  if (m.image.empty() || m.image.type() != CV_32FC1) finding("float image type");
  if (m.image.total() * sizeof(float) > ReceiveLimits{}.max_image_bytes) finding("image bytes");
}
void check(const PointCloud2& m) {
  check(m.header);
  const ReceiveLimits limits;
  if (m.fields.size() > limits.max_point_fields) finding("field count");
  if (m.data.size() > limits.max_image_bytes) finding("cloud bytes");
  if (std::uint64_t{m.row_step} * m.height != m.data.size()) finding("data size");
  if (m.row_step < std::uint64_t{m.width} * m.point_step) finding("row_step");
  for (const PointField& f : m.fields) {
    const auto d = static_cast<int>(f.datatype);
    if (d < 1 || d > 8) finding("datatype");
    if (f.name.size() > limits.max_string_bytes) finding("field name length");
    if (f.offset + std::uint64_t{size_of(f.datatype)} * f.count > m.point_step)
      finding("field outside the point");
  }
}
void check(const OperatingState& m) {
  check(m.header);
  if (m.state.size() > ReceiveLimits{}.max_string_bytes) finding("state length");
}

/// A Subscriber<Message> plus a raw writer on its topic that sends bytes as a serialized sample.
template <typename Message>
class Channel {
 public:
  Channel(const Participant& participant, const std::string& name, const Message& valid)
      : topic_name_(testing::unique_topic(name)),
        subscriber_(participant, topic_name_, [](const Message& m) { check(m); }) {
    raw_topic_ = dds_create_topic(participant.handle(), detail::Wire<Message>::descriptor,
                                  dds_topic_name(topic_name_).c_str(), nullptr, nullptr);
    // A best-effort reader matches every writer, a reliable writer every reader (images are
    // sensor-data QoS, the rest ROS 2's reliable default).
    dds_qos_t* qos = dds_create_qos();
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    raw_reader_ = dds_create_reader(participant.handle(), raw_topic_, qos, nullptr);
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    raw_writer_ = dds_create_writer(participant.handle(), raw_topic_, qos, nullptr);
    dds_delete_qos(qos);
    // One valid sample through the library's publisher gives the sertype that parses bytes.
    Publisher<Message> publisher(participant, topic_name_);
    dds_sample_info_t info;
    const bool got = testing::wait_until([&] {
      publisher.publish(valid);
      return dds_takecdr(raw_reader_, &type_sample_, 1, &info, DDS_ANY_STATE) > 0;
    });
    if (!got) {
      std::fprintf(stderr, "dds_sample_fuzz: no loopback delivery on %s\n", topic_name_.c_str());
      std::abort();
    }
  }

  void inject(const std::uint8_t* data, std::size_t size) {
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<std::uint8_t*>(data);
    iov.iov_len = static_cast<decltype(iov.iov_len)>(size);
    ddsi_serdata* serdata = ddsi_serdata_from_ser_iov(type_sample_->type, SDK_DATA, 1, &iov, size);
    if (serdata == nullptr) return;  // Cyclone refused the bytes itself
    const auto seen = [this] {
      const SubscriberStats s = subscriber_.stats();
      return s.received + s.refused;
    };
    const std::uint64_t before = seen();
    if (dds_writecdr(raw_writer_, serdata) != DDS_RETCODE_OK) return;
    (void)testing::wait_until([&] { return seen() > before; }, std::chrono::seconds(2));
    ddsi_serdata* drop = nullptr;
    dds_sample_info_t info;
    while (dds_takecdr(raw_reader_, &drop, 1, &info, DDS_ANY_STATE) > 0) {
      ddsi_serdata_unref(drop);
      drop = nullptr;
    }
  }

 private:
  std::string topic_name_;
  Subscriber<Message> subscriber_;
  dds_entity_t raw_topic_ = 0;
  dds_entity_t raw_reader_ = 0;
  dds_entity_t raw_writer_ = 0;
  ddsi_serdata* type_sample_ = nullptr;  // kept for its sertype
};

struct Channels {
  Participant participant{testing::test_domain()};
  Channel<PoseStamped> pose{participant, "pose", PoseStamped{}};
  Channel<TwistStamped> twist{participant, "twist", TwistStamped{}};
  Channel<WrenchStamped> wrench{participant, "wrench", WrenchStamped{}};
  Channel<JointState> joints{participant, "joints", JointState{}};
  Channel<Image> image{participant, "image",
                       Image{{}, cv::Mat(2, 2, CV_8UC1, cv::Scalar(7)), PixelEncoding::kMono8}};
  Channel<OperatingState> state{participant, "state", OperatingState{}};
  Channel<FloatImage> float_image{participant, "float_image",
                                  FloatImage{{}, cv::Mat(2, 2, CV_32FC1, cv::Scalar(1.5f))}};
  Channel<PointCloud2> cloud{participant, "cloud", PointCloud2{}};
};

Channels& channels() {
  static Channels* c = [] {
    testing::ensure_loopback_config();  // loopback only, before the first participant
    return new Channels();              // never destroyed: Cyclone's threads outlive main
  }();
  return *c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  Channels& c = channels();
  const std::uint8_t* body = data + 1;
  const std::size_t n = size - 1;
  switch (data[0] % 8) {
    case 0:
      c.pose.inject(body, n);
      break;
    case 1:
      c.twist.inject(body, n);
      break;
    case 2:
      c.wrench.inject(body, n);
      break;
    case 3:
      c.joints.inject(body, n);
      break;
    case 4:
      c.image.inject(body, n);
      break;
    case 5:
      c.state.inject(body, n);
      break;
    case 6:
      c.float_image.inject(body, n);
      break;
    default:
      c.cloud.inject(body, n);
      break;
  }
  return 0;
}

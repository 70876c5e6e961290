// The bytes on the wire: for every message type, the serialized sample Cyclone sends equals the
// XCDR1 encoding ROS 2 uses (OMG CDR, little endian), computed here from the CDR rules; and those
// hand-made bytes, injected as a raw sample, are received as the value. A layout drift (a field
// order, a type width, an alignment) fails here without a ROS 2 installation.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <mutex>
#include <optional>
#include <vector>

#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/raw_topic.hpp"
#include "crtk_msgs.h"
#include "geometry_msgs.h"
#include "onlinesurg/adapters/dds/transport.hpp"
#include "sensor_msgs.h"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting
using Bytes = std::vector<std::uint8_t>;

static_assert(std::endian::native == std::endian::little, "the hand encoder assumes little endian");

/// XCDR1 little endian by hand: the encapsulation header 00 01 00 00 (CDR_LE, options 0), then each
/// primitive aligned to its own size counted from the end of the header, strings as uint32 length
/// (with the NUL) + bytes + NUL, sequences as uint32 count + elements.
class Cdr {
 public:
  template <typename T>
  Cdr& put(T value) {
    align(sizeof(T));
    const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
    return *this;
  }
  Cdr& str(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
    return *this;
  }
  Cdr& header(std::int32_t sec, std::uint32_t nanosec, const std::string& frame_id) {
    return put(sec).put(nanosec).str(frame_id);
  }
  Cdr& doubles(std::initializer_list<double> values) {
    for (double v : values) put(v);
    return *this;
  }
  /// As Cyclone sends it: padded with zeros to a multiple of 4 bytes, the number of padding bytes
  /// in the two low bits of the options (DDS-XTypes 1.3, 7.6.3.1.2; a reader that ignores the
  /// options, as older ROS 2 stacks do, reads the same data).
  [[nodiscard]] Bytes padded_to_4() const {
    Bytes out = bytes_;
    std::uint8_t padding = 0;
    for (; out.size() % 4 != 0; ++padding) out.push_back(0);
    out[3] = padding;
    return out;
  }
  [[nodiscard]] const Bytes& bytes() const { return bytes_; }

 private:
  void align(std::size_t n) {
    while ((bytes_.size() - 4) % n != 0) bytes_.push_back(0);
  }
  Bytes bytes_{0x00, 0x01, 0x00, 0x00};
};

/// A raw Cyclone reader and writer on the same DDS topic as the library's endpoints: the reader
/// takes serialized samples (the bytes Cyclone put on the wire), the writer sends given bytes.
class RawEndpoints {
 public:
  RawEndpoints(const Participant& participant, const dds_topic_descriptor_t* descriptor,
               const std::string& ros_topic, bool best_effort)
      : raw_(participant, descriptor, ros_topic, best_effort, true) {}
  ~RawEndpoints() {
    if (last_ != nullptr) ddsi_serdata_unref(last_);
  }
  RawEndpoints(const RawEndpoints&) = delete;
  RawEndpoints& operator=(const RawEndpoints&) = delete;
  [[nodiscard]] bool created() const { return raw_.created(true); }

  /// The serialized bytes (encapsulation header included) of the next sample, within 5 s.
  std::optional<Bytes> take_bytes() {
    ddsi_serdata* serdata = nullptr;
    dds_sample_info_t info;
    const bool got = wait_until([&] {
      return dds_takecdr(raw_.reader(), &serdata, 1, &info, DDS_ANY_STATE) > 0 && info.valid_data;
    });
    if (!got) return std::nullopt;
    if (last_ != nullptr) ddsi_serdata_unref(last_);
    last_ = serdata;  // kept: its sertype serializes the injected samples
    Bytes out(ddsi_serdata_size(serdata));
    ddsi_serdata_to_ser(serdata, 0, out.size(), out.data());
    return out;
  }

  /// Sends `bytes` as a serialized sample (needs one take_bytes() first, for the sertype).
  bool inject(const Bytes& bytes) {
    if (last_ == nullptr) return false;
    ddsrt_iovec_t iov;
    iov.iov_base = const_cast<std::uint8_t*>(bytes.data());
    iov.iov_len = static_cast<decltype(iov.iov_len)>(bytes.size());
    ddsi_serdata* serdata = ddsi_serdata_from_ser_iov(last_->type, SDK_DATA, 1, &iov, bytes.size());
    if (serdata == nullptr) return false;
    return dds_writecdr(raw_.writer(), serdata) == DDS_RETCODE_OK;  // consumes the reference
  }

 private:
  RawTopic raw_;
  ddsi_serdata* last_ = nullptr;
};

/// Collects what a Subscriber delivers.
template <typename Message>
struct Inbox {
  std::mutex mutex;
  std::vector<Message> values;
  void push(const Message& m) {
    std::lock_guard lock(mutex);
    values.push_back(m);
  }
  std::size_t size() {
    std::lock_guard lock(mutex);
    return values.size();
  }
};

EndpointOptions with_qos(QosProfile qos) {
  EndpointOptions options;
  options.qos = qos;
  return options;
}

/// Publishes `value`, checks the bytes Cyclone sends against `expected`, that the subscriber
/// receives it (`same`), and that `expected` injected as raw bytes is received as `value` too.
template <typename Message, typename Same>
void expect_wire_format(const Message& value, const Cdr& expected,
                        const dds_topic_descriptor_t* descriptor, QosProfile qos, Same same) {
  ensure_loopback_config();
  Participant participant(test_domain());
  const std::string topic = unique_topic("wire");
  RawEndpoints raw(participant, descriptor, topic, qos == QosProfile::kSensorData);
  ASSERT_TRUE(raw.created());
  Inbox<Message> inbox;
  Subscriber<Message> subscriber(
      participant, topic, [&](const Message& m) { inbox.push(m); }, with_qos(qos));
  Publisher<Message> publisher(participant, topic, with_qos(qos));
  ASSERT_TRUE(publisher.publish(value));

  const auto sent = raw.take_bytes();
  ASSERT_TRUE(sent.has_value());
  EXPECT_EQ(*sent, expected.padded_to_4()) << "CDR bytes differ from the hand encoding";
  ASSERT_TRUE(wait_until([&] { return inbox.size() == 1; }));
  same(inbox.values[0], value);

  // The hand-made bytes (a ROS 2 node's sample), unpadded as a ROS 2 writer may send them.
  ASSERT_TRUE(raw.inject(expected.bytes()));
  ASSERT_TRUE(wait_until([&] { return inbox.size() == 2; }));
  same(inbox.values[1], value);
  EXPECT_EQ(subscriber.stats().refused, 0u);
}

void expect_same_header(const Header& a, const Header& b) {
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_EQ(a.frame_id, b.frame_id);
}

TEST(CdrBytes, HandEncoderMatchesLiteralBytes) {
  // Header {sec 1, nanosec 2, "w"} then a double: the double aligns to 8 after 14 bytes of data.
  const Bytes literal = {0x00, 0x01, 0x00, 0x00,  // encapsulation CDR_LE
                         0x01, 0x00, 0x00, 0x00,  // sec
                         0x02, 0x00, 0x00, 0x00,  // nanosec
                         0x02, 0x00, 0x00, 0x00,  // frame_id length, NUL included
                         'w',  0x00,              // "w\0"
                         0x00, 0x00,              // padding to offset 16
                         0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf0, 0x3f};  // 1.0
  Cdr cdr;
  cdr.header(1, 2, "w").put(1.0);
  EXPECT_EQ(cdr.bytes(), literal);
}

TEST(CdrBytes, PoseStamped) {
  PoseStamped value;
  value.header = {{1700000000, 123456789}, "PSM1_base"};
  const Eigen::Quaterniond q = Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized();
  value.pose = Eigen::Translation3d(0.1, -0.2, 0.3) * q;
  // What the publisher sends: the quaternion of the rotation matrix (same up to sign and rounding).
  const Eigen::Quaterniond qs(value.pose.rotation());
  ASSERT_LT((qs.coeffs() - q.coeffs()).norm(), 1e-12);
  Cdr cdr;
  cdr.header(1700000000, 123456789, "PSM1_base");  // 4 + 4 + 4 + 10 bytes, then pad to 24
  cdr.doubles({0.1, -0.2, 0.3, qs.x(), qs.y(), qs.z(), qs.w()});
  ASSERT_EQ(cdr.bytes().size(), 4u + 24u + 7u * 8u);
  expect_wire_format(value, cdr, &geometry_msgs_msg_dds__PoseStamped__desc, QosProfile::kDefault,
                     [](const PoseStamped& got, const PoseStamped& want) {
                       expect_same_header(got.header, want.header);
                       EXPECT_TRUE(got.pose.isApprox(want.pose, 1e-12));
                     });
}

/// TwistStamped and WrenchStamped: the header (`header_bytes` with its padding to 8), then the six
/// doubles of `field`.
template <typename Message>
void expect_header_and_six_doubles(const Message& value,
                                   Eigen::Matrix<double, 6, 1> Message::*field,
                                   const dds_topic_descriptor_t* descriptor,
                                   std::size_t header_bytes) {
  const Eigen::Matrix<double, 6, 1>& v = value.*field;
  Cdr cdr;
  cdr.header(value.header.stamp.sec, value.header.stamp.nanosec, value.header.frame_id)
      .doubles({v[0], v[1], v[2], v[3], v[4], v[5]});
  ASSERT_EQ(cdr.bytes().size(), 4u + header_bytes + 6u * 8u);
  expect_wire_format(value, cdr, descriptor, QosProfile::kDefault,
                     [field](const Message& got, const Message& want) {
                       expect_same_header(got.header, want.header);
                       EXPECT_EQ(got.*field, want.*field);
                     });
}

TEST(CdrBytes, TwistStamped) {
  TwistStamped value;
  value.header = {{-5, 999999999}, ""};  // empty frame: length 1 (the NUL alone)
  value.twist << 1, 2, 3, -0.5, 0.25, 1e-9;
  expect_header_and_six_doubles(value, &TwistStamped::twist,
                                &geometry_msgs_msg_dds__TwistStamped__desc, 16u);
}

TEST(CdrBytes, WrenchStamped) {
  WrenchStamped value;
  value.header = {{42, 7}, "MTML"};  // 4 + 4 + 4 + 5 = 17 bytes, pad to 24
  value.wrench << 0.5, -1.5, 2.0, 0.01, 0.02, -0.03;
  expect_header_and_six_doubles(value, &WrenchStamped::wrench,
                                &geometry_msgs_msg_dds__WrenchStamped__desc, 24u);
}

TEST(CdrBytes, JointState) {
  JointState value;
  value.header = {{10, 20}, "PSM1"};
  value.name = {"outer_yaw", "outer_pitch", "jaw"};
  value.position = Eigen::Vector3d(0.1, -0.2, 0.3);
  value.velocity = Eigen::VectorXd();  // empty is allowed
  value.effort = Eigen::Vector3d(1.0, 2.0, 3.0);
  Cdr cdr;
  cdr.header(10, 20, "PSM1");
  cdr.put<std::uint32_t>(3).str("outer_yaw").str("outer_pitch").str("jaw");
  cdr.put<std::uint32_t>(3).doubles({0.1, -0.2, 0.3});  // count, then pad to 8 for the doubles
  cdr.put<std::uint32_t>(0);
  cdr.put<std::uint32_t>(3).doubles({1.0, 2.0, 3.0});
  expect_wire_format(value, cdr, &sensor_msgs_msg_dds__JointState__desc, QosProfile::kDefault,
                     [](const JointState& got, const JointState& want) {
                       expect_same_header(got.header, want.header);
                       EXPECT_EQ(got.name, want.name);
                       EXPECT_EQ(got.position, want.position);
                       EXPECT_EQ(got.velocity.size(), 0);
                       EXPECT_EQ(got.effort, want.effort);
                     });
}

TEST(CdrBytes, ImageRgb8) {
  Image value;
  value.header = {{3, 4}, "left"};
  value.encoding = PixelEncoding::kRgb8;
  value.image = cv::Mat(2, 3, CV_8UC3);
  for (int i = 0; i < 18; ++i) value.image.data[i] = static_cast<std::uint8_t>(10 * i + 1);
  Cdr cdr;
  cdr.header(3, 4, "left");
  cdr.put<std::uint32_t>(2).put<std::uint32_t>(3).str("rgb8").put<std::uint8_t>(0);
  cdr.put<std::uint32_t>(9).put<std::uint32_t>(18);  // step (aligned to 4), data count
  for (int i = 0; i < 18; ++i) cdr.put<std::uint8_t>(static_cast<std::uint8_t>(10 * i + 1));
  expect_wire_format(value, cdr, &sensor_msgs_msg_dds__Image__desc, QosProfile::kSensorData,
                     [](const Image& got, const Image& want) {
                       expect_same_header(got.header, want.header);
                       EXPECT_EQ(got.encoding, want.encoding);
                       ASSERT_EQ(got.image.type(), CV_8UC3);
                       EXPECT_EQ(cv::norm(got.image, want.image, cv::NORM_INF), 0.0);
                     });
}

TEST(CdrBytes, ImageMono8) {
  Image value;
  value.header = {{0, 0}, "right_camera"};
  value.encoding = PixelEncoding::kMono8;
  value.image = (cv::Mat_<std::uint8_t>(2, 2) << 0, 255, 128, 7);
  Cdr cdr;
  cdr.header(0, 0, "right_camera");
  cdr.put<std::uint32_t>(2).put<std::uint32_t>(2).str("mono8").put<std::uint8_t>(0);
  cdr.put<std::uint32_t>(2).put<std::uint32_t>(4);
  for (std::uint8_t v : {0, 255, 128, 7}) cdr.put<std::uint8_t>(v);
  expect_wire_format(value, cdr, &sensor_msgs_msg_dds__Image__desc, QosProfile::kSensorData,
                     [](const Image& got, const Image& want) {
                       EXPECT_EQ(got.encoding, PixelEncoding::kMono8);
                       EXPECT_EQ(cv::norm(got.image, want.image, cv::NORM_INF), 0.0);
                     });
}

TEST(CdrBytes, OperatingState) {
  OperatingState value;
  value.header.stamp = {100, 200};
  value.state = "ENABLED";
  value.is_homed = true;
  Cdr cdr;
  cdr.header(100, 200, "").str("ENABLED").put<std::uint8_t>(1).put<std::uint8_t>(0);
  expect_wire_format(
      value, cdr, &crtk_msgs_msg_dds__OperatingState__desc, QosProfile::kDefault,
      [](const OperatingState& got, const OperatingState& want) { EXPECT_EQ(got, want); });
}

TEST(CdrBytes, FloatImage32FC1) {
  FloatImage value;
  value.header = {{5, 6}, "ECM"};
  value.image = (cv::Mat_<float>(2, 2) << 1.5f, -2.25f, std::nanf(""), 1e-3f);
  Cdr cdr;
  cdr.header(5, 6, "ECM");  // 4 + 4 + 4 + 4 = 16 bytes
  cdr.put<std::uint32_t>(2).put<std::uint32_t>(2).str("32FC1").put<std::uint8_t>(0);
  cdr.put<std::uint32_t>(8).put<std::uint32_t>(16);  // step = 2 floats, 16 data bytes
  for (int i = 0; i < 4; ++i) {
    const auto bits =
        std::bit_cast<std::array<std::uint8_t, 4>>(value.image.at<float>(i / 2, i % 2));
    for (std::uint8_t b : bits) cdr.put<std::uint8_t>(b);
  }
  ASSERT_EQ(cdr.bytes().size(), 4u + 16u + 8u + 10u + 1u + 1u + 8u + 16u);  // pad 1 before step
  expect_wire_format(value, cdr, &sensor_msgs_msg_dds__Image__desc, QosProfile::kSensorData,
                     [](const FloatImage& got, const FloatImage& want) {
                       expect_same_header(got.header, want.header);
                       ASSERT_EQ(got.image.type(), CV_32FC1);
                       ASSERT_EQ(got.image.size(), want.image.size());
                       EXPECT_EQ(std::memcmp(got.image.data, want.image.data, 16), 0);
                     });
}

/// PointField by the CDR rules: name string, offset uint32, datatype octet, count uint32.
void put_field(Cdr& cdr, const std::string& name, std::uint32_t offset, std::uint8_t datatype,
               std::uint32_t count) {
  cdr.str(name).put(offset).put(datatype).put(count);
}

TEST(CdrBytes, PointCloud2Xyz) {
  // An organized 1 × 2 cloud of the node's layout: one point and one invalid (NaN) point.
  cv::Mat points(1, 2, CV_32FC3);
  points.at<cv::Vec3f>(0, 0) = {0.5f, -0.25f, 2.0f};
  points.at<cv::Vec3f>(0, 1) = cv::Vec3f::all(std::nanf(""));
  const PointCloud2 value = make_xyz_cloud({{7, 8}, "ECM"}, points);
  ASSERT_EQ(value.point_step, 12u);
  ASSERT_FALSE(value.is_dense);
  Cdr cdr;
  cdr.header(7, 8, "ECM");
  cdr.put<std::uint32_t>(1).put<std::uint32_t>(2);  // height, width
  cdr.put<std::uint32_t>(3);                        // three fields
  put_field(cdr, "x", 0, 7, 1);  // FLOAT32 = 7; "x\0" is 2 bytes, offset pads to 4
  put_field(cdr, "y", 4, 7, 1);
  put_field(cdr, "z", 8, 7, 1);
  cdr.put<std::uint8_t>(0);                           // is_bigendian
  cdr.put<std::uint32_t>(12).put<std::uint32_t>(24);  // point_step, row_step
  cdr.put<std::uint32_t>(24);                         // data count
  for (int c = 0; c < 2; ++c)
    for (int k = 0; k < 3; ++k)
      for (std::uint8_t b :
           std::bit_cast<std::array<std::uint8_t, 4>>(points.at<cv::Vec3f>(0, c)[k]))
        cdr.put<std::uint8_t>(b);
  cdr.put<std::uint8_t>(0);  // is_dense
  expect_wire_format(value, cdr, &sensor_msgs_msg_dds__PointCloud2__desc, QosProfile::kSensorData,
                     [](const PointCloud2& got, const PointCloud2& want) {
                       expect_same_header(got.header, want.header);
                       EXPECT_EQ(got, want);  // the NaN point compares as bytes
                     });
}

TEST(CdrBytes, PointCloud2OtherFieldsAndRowPadding) {
  // Two rows of one point: a FLOAT64 field, a UINT16 field of count 2, is_dense and big-endian
  // flags set, 4 bytes of padding per row; the bytes travel as they are.
  PointCloud2 value;
  value.header = {{-1, 999999999}, ""};
  value.height = 2;
  value.width = 1;
  value.fields = {{"range", 0, PointFieldType::kFloat64, 1},
                  {"ring", 8, PointFieldType::kUint16, 2}};
  value.is_bigendian = true;
  value.point_step = 12;
  value.row_step = 16;
  for (int i = 0; i < 32; ++i) value.data.push_back(static_cast<std::uint8_t>(3 * i));
  value.is_dense = true;
  Cdr cdr;
  cdr.header(-1, 999999999, "");
  cdr.put<std::uint32_t>(2).put<std::uint32_t>(1).put<std::uint32_t>(2);
  put_field(cdr, "range", 0, 8, 1);
  put_field(cdr, "ring", 8, 4, 2);
  cdr.put<std::uint8_t>(1).put<std::uint32_t>(12).put<std::uint32_t>(16).put<std::uint32_t>(32);
  for (std::uint8_t b : value.data) cdr.put<std::uint8_t>(b);
  cdr.put<std::uint8_t>(1);
  expect_wire_format(value, cdr, &sensor_msgs_msg_dds__PointCloud2__desc, QosProfile::kSensorData,
                     [](const PointCloud2& got, const PointCloud2& want) { EXPECT_EQ(got, want); });
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

// Topic names, QoS and the receive checks of the DDS transport: bad samples (written raw, with the
// generated C types, as a faulty or hostile peer would) are refused, counted by reason and never
// delivered; good ones on the same writer still are.
#include "onlinesurg/adapters/dds/transport.hpp"

#include <dds/dds.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/raw_topic.hpp"
#include "crtk_msgs.h"
#include "geometry_msgs.h"
#include "onlinesurg/core/error.hpp"
#include "sensor_msgs.h"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

TEST(DdsTopicName, RosMangling) {
  EXPECT_EQ(dds_topic_name("/PSM1/measured_cp"), "rt/PSM1/measured_cp");
  EXPECT_EQ(dds_topic_name("/chatter"), "rt/chatter");
  for (const char* bad :
       {"", "/", "PSM1/measured_cp", "/PSM1/", "//x", "/a//b", "/1abc", "/a/2b", "/a-b", "/a b"})
    EXPECT_THROW((void)dds_topic_name(bad), InvalidArgument) << bad;
}

TEST(DdsTypeName, RosDdsNames) {
  EXPECT_EQ(dds_type_name<PoseStamped>(), "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_EQ(dds_type_name<TwistStamped>(), "geometry_msgs::msg::dds_::TwistStamped_");
  EXPECT_EQ(dds_type_name<WrenchStamped>(), "geometry_msgs::msg::dds_::WrenchStamped_");
  EXPECT_EQ(dds_type_name<JointState>(), "sensor_msgs::msg::dds_::JointState_");
  EXPECT_EQ(dds_type_name<Image>(), "sensor_msgs::msg::dds_::Image_");
  EXPECT_EQ(dds_type_name<OperatingState>(), "crtk_msgs::msg::dds_::OperatingState_");
  // The generated descriptors carry the same names (what discovery announces).
  EXPECT_STREQ(geometry_msgs_msg_dds__PoseStamped__desc.m_typename,
               "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_STREQ(crtk_msgs_msg_dds__OperatingState__desc.m_typename,
               "crtk_msgs::msg::dds_::OperatingState_");
}

TEST(Time, FromSecondsRoundsToNanoseconds) {
  EXPECT_EQ(Time::from_seconds(1.5), (Time{1, 500000000}));
  EXPECT_EQ(Time::from_seconds(-0.25), (Time{-1, 750000000}));
  EXPECT_EQ(Time::from_seconds(2.9999999999), (Time{3, 0}));
  EXPECT_THROW((void)Time::from_seconds(std::nan("")), InvalidArgument);
  EXPECT_THROW((void)Time::from_seconds(1e10), InvalidArgument);
}

TEST(ReceiveLimits, DefaultsValidAndRangesChecked) {
  std::string why;
  EXPECT_TRUE(ReceiveLimits{}.is_valid(&why)) << why;
  ReceiveLimits limits;
  limits.quaternion_norm_tolerance = 0.5;
  EXPECT_FALSE(limits.is_valid(&why));
  EXPECT_NE(why.find("quaternion_norm_tolerance"), std::string::npos);
  limits = {};
  limits.max_joints = 0;
  EXPECT_FALSE(limits.is_valid(nullptr));
  EXPECT_TRUE(EndpointOptions{}.is_valid(nullptr));
}

TEST(Encoding, NamesRoundTrip) {
  for (auto e : {PixelEncoding::kMono8, PixelEncoding::kRgb8, PixelEncoding::kBgr8})
    EXPECT_EQ(parse_encoding(to_string(e)), e);
  EXPECT_FALSE(parse_encoding("16UC1").has_value());
  EXPECT_EQ(to_string(Refusal::kNonUnitQuaternion), "non_unit_quaternion");
}

/// Counts deliveries of a subscriber.
template <typename Message>
struct Counter {
  std::mutex mutex;
  std::vector<Message> values;
  typename Subscriber<Message>::Callback callback() {
    return [this](const Message& m) {
      std::lock_guard lock(mutex);
      values.push_back(m);
    };
  }
  std::size_t size() {
    std::lock_guard lock(mutex);
    return values.size();
  }
};

/// A raw reliable writer of a generated C type on the DDS topic of `ros_topic`.
class RawWriter {
 public:
  RawWriter(const Participant& participant, const dds_topic_descriptor_t* descriptor,
            const std::string& ros_topic, bool best_effort = false)
      : raw_(participant, descriptor, ros_topic, best_effort, false) {}
  bool write(const void* sample) {
    return raw_.writer() > 0 && dds_write(raw_.writer(), sample) == 0;
  }

 private:
  RawTopic raw_;
};

class DdsTransport : public ::testing::Test {
 protected:
  void SetUp() override { ensure_loopback_config(); }
  Participant participant_{((void)ensure_loopback_config(), test_domain())};
};

char kFrame[] = "PSM1_base";

geometry_msgs_msg_dds__PoseStamped_ raw_pose(double x, double qx, double qy, double qz, double qw) {
  geometry_msgs_msg_dds__PoseStamped_ p{};
  p.header.frame_id = kFrame;
  p.pose.position = {x, 0.2, 0.3};
  p.pose.orientation = {qx, qy, qz, qw};
  return p;
}

TEST_F(DdsTransport, PoseRefusesNanAndNonUnitQuaternion) {
  const std::string topic = unique_topic("measured_cp");
  Counter<PoseStamped> got;
  Subscriber<PoseStamped> sub(participant_, topic, got.callback());
  RawWriter raw(participant_, &geometry_msgs_msg_dds__PoseStamped__desc, topic);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto s = raw_pose(nan, 0, 0, 0, 1);
  ASSERT_TRUE(raw.write(&s));
  s = raw_pose(0.1, 0, 0, 0, std::numeric_limits<double>::infinity());
  ASSERT_TRUE(raw.write(&s));
  s = raw_pose(0.1, 0, 0, 0, 2.0);  // |q| = 2
  ASSERT_TRUE(raw.write(&s));
  s = raw_pose(0.1, 0, 0, 0, 0.0);  // |q| = 0
  ASSERT_TRUE(raw.write(&s));
  s = raw_pose(0.1, 0, 0, 0.6, 0.8 * (1 + 5e-4));  // within the 1e-3 tolerance: normalised
  ASSERT_TRUE(raw.write(&s));
  ASSERT_TRUE(wait_until([&] { return sub.stats().received == 5; }));
  const SubscriberStats stats = sub.stats();
  EXPECT_EQ(stats.count(Refusal::kNonFinite), 2u);
  EXPECT_EQ(stats.count(Refusal::kNonUnitQuaternion), 2u);
  EXPECT_EQ(stats.refused, 4u);
  EXPECT_EQ(stats.delivered, 1u);
  ASSERT_EQ(got.size(), 1u);
  const Eigen::Matrix3d R = got.values[0].pose.rotation();
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_EQ(got.values[0].header.frame_id, "PSM1_base");
}

TEST_F(DdsTransport, JointStateRefusesLengthMismatchAndNan) {
  const std::string topic = unique_topic("measured_js");
  Counter<JointState> got;
  Subscriber<JointState> sub(participant_, topic, got.callback());
  RawWriter raw(participant_, &sensor_msgs_msg_dds__JointState__desc, topic);
  char a[] = "a";
  char b[] = "b";
  char* names[] = {a, b};
  double two[] = {0.1, 0.2};
  double three[] = {0.1, 0.2, 0.3};
  double with_nan[] = {0.1, std::numeric_limits<double>::quiet_NaN()};
  sensor_msgs_msg_dds__JointState_ s{};
  s.header.frame_id = kFrame;
  s.name = {2, 2, names, false};
  s.position = {3, 3, three, false};  // 3 positions for 2 names
  ASSERT_TRUE(raw.write(&s));
  s.position = {2, 2, two, false};
  s.effort = {1, 1, two, false};  // 1 effort for 2 names
  ASSERT_TRUE(raw.write(&s));
  s.effort = {2, 2, with_nan, false};
  ASSERT_TRUE(raw.write(&s));
  s.effort = {0, 0, nullptr, false};  // empty: allowed
  ASSERT_TRUE(raw.write(&s));
  ASSERT_TRUE(wait_until([&] { return sub.stats().received == 4; }));
  EXPECT_EQ(sub.stats().count(Refusal::kLengthMismatch), 2u);
  EXPECT_EQ(sub.stats().count(Refusal::kNonFinite), 1u);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got.values[0].position, Eigen::Vector2d(0.1, 0.2));
  EXPECT_EQ(got.values[0].effort.size(), 0);
}

TEST_F(DdsTransport, ImageRefusesSizeMismatchOversizeAndUnknownEncoding) {
  const std::string topic = unique_topic("image_raw");
  Counter<Image> got;
  EndpointOptions options;
  options.qos = QosProfile::kSensorData;
  options.limits.max_image_bytes = 100;
  Subscriber<Image> sub(participant_, topic, got.callback(), options);
  RawWriter raw(participant_, &sensor_msgs_msg_dds__Image__desc, topic, /*best_effort=*/true);
  std::vector<std::uint8_t> pixels(400, 9);
  char mono8[] = "mono8";
  char rgb8[] = "rgb8";
  char depth[] = "16UC1";
  auto image = [&](std::uint32_t h, std::uint32_t w, char* enc, std::uint32_t step,
                   std::uint32_t bytes) {
    sensor_msgs_msg_dds__Image_ s{};
    s.header.frame_id = kFrame;
    s = {s.header, h, w, enc, 0, step, {bytes, bytes, pixels.data(), false}};
    return s;
  };
  std::vector<sensor_msgs_msg_dds__Image_> samples = {
      image(4, 4, mono8, 4, 15),      // step * height = 16 != 15
      image(4, 4, rgb8, 4, 16),       // step < 3 * width
      image(20, 20, mono8, 20, 400),  // over max_image_bytes
      image(2, 2, depth, 4, 8),       // not an 8-bit encoding
      image(0, 4, mono8, 4, 0),       // empty
      image(2, 3, rgb8, 12, 24),      // step with 3 bytes of row padding: accepted
  };
  for (const auto& s : samples) ASSERT_TRUE(raw.write(&s));
  // Best effort on loopback inside one process is lossless (local delivery).
  ASSERT_TRUE(wait_until([&] { return sub.stats().received == samples.size(); }));
  const SubscriberStats stats = sub.stats();
  EXPECT_EQ(stats.count(Refusal::kImageSizeMismatch), 3u);
  EXPECT_EQ(stats.count(Refusal::kTooLarge), 1u);
  EXPECT_EQ(stats.count(Refusal::kUnsupportedEncoding), 1u);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got.values[0].image.size(), cv::Size(3, 2));
  EXPECT_EQ(got.values[0].image.type(), CV_8UC3);
  EXPECT_TRUE(got.values[0].image.isContinuous());  // row padding dropped
}

TEST_F(DdsTransport, HeaderRefusesBadNanosecondsAndLongFrame) {
  const std::string topic = unique_topic("operating_state");
  Counter<OperatingState> got;
  EndpointOptions options;
  options.limits.max_string_bytes = 16;
  Subscriber<OperatingState> sub(participant_, topic, got.callback(), options);
  RawWriter raw(participant_, &crtk_msgs_msg_dds__OperatingState__desc, topic);
  char enabled[] = "ENABLED";
  char long_frame[] = "a_frame_name_longer_than_16";
  crtk_msgs_msg_dds__OperatingState_ s{};
  s.header.frame_id = kFrame;
  s.state = enabled;
  s.header.stamp.nanosec = 1'000'000'000;
  ASSERT_TRUE(raw.write(&s));
  s.header.stamp.nanosec = 5;
  s.header.frame_id = long_frame;
  ASSERT_TRUE(raw.write(&s));
  s.header.frame_id = kFrame;
  ASSERT_TRUE(raw.write(&s));
  ASSERT_TRUE(wait_until([&] { return sub.stats().received == 3; }));
  EXPECT_EQ(sub.stats().count(Refusal::kInvalidTime), 1u);
  EXPECT_EQ(sub.stats().count(Refusal::kTooLarge), 1u);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got.values[0].state, "ENABLED");
}

TEST_F(DdsTransport, OversizedSampleRefusedBeforeDecoding) {
  const std::string topic = unique_topic("measured_js");
  Counter<JointState> got;
  EndpointOptions options;
  options.limits.max_sample_bytes = 64;  // the empty JointState is 36 bytes, the big one 168
  Subscriber<JointState> sub(participant_, topic, got.callback(), options);
  Publisher<JointState> pub(participant_, topic);
  JointState big;
  big.name.assign(8, "j");
  big.position = Eigen::VectorXd::LinSpaced(8, 0, 1);
  JointState small;
  ASSERT_TRUE(pub.publish(big));
  ASSERT_TRUE(pub.publish(small));
  ASSERT_TRUE(wait_until([&] { return sub.stats().received == 2; }));
  EXPECT_EQ(sub.stats().count(Refusal::kTooLarge), 1u);
  EXPECT_EQ(got.size(), 1u);
}

TEST_F(DdsTransport, QosMatchesAsRos2) {
  const std::string topic = unique_topic("image_raw");
  Counter<Image> reliable_got;
  Counter<Image> best_effort_got;
  EndpointOptions sensor;
  sensor.qos = QosProfile::kSensorData;
  EndpointOptions reliable_qos;
  reliable_qos.qos = QosProfile::kDefault;
  // A reliable reader does not match a best-effort (sensor data) writer: RxO.
  Subscriber<Image> reliable(participant_, topic, reliable_got.callback(), reliable_qos);
  Publisher<Image> best_effort_pub(participant_, topic, sensor);
  EXPECT_EQ(best_effort_pub.matched_readers(), 0u);
  EXPECT_EQ(reliable.matched_writers(), 0u);
  // A best-effort reader matches both a reliable and a best-effort writer.
  Subscriber<Image> best_effort(participant_, topic, best_effort_got.callback(), sensor);
  Publisher<Image> reliable_pub(participant_, topic, reliable_qos);
  ASSERT_TRUE(wait_until([&] { return best_effort.matched_writers() == 2; }));
  EXPECT_EQ(reliable_pub.matched_readers(), 2u);
  EXPECT_EQ(best_effort_pub.matched_readers(), 1u);
  Image frame;
  frame.image = cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(best_effort_pub.publish(frame));
  ASSERT_TRUE(wait_until([&] { return best_effort_got.size() == 1; }));
  EXPECT_EQ(reliable_got.size(), 0u);
}

TEST_F(DdsTransport, ImagesDefaultToSensorDataQos) {
  // Default options: an Image writer is best effort (a reliable Image reader does not match it),
  // a PoseStamped writer reliable (a reliable reader matches).
  const std::string images = unique_topic("image_raw");
  EndpointOptions reliable_qos;
  reliable_qos.qos = QosProfile::kDefault;
  Counter<Image> got;
  Subscriber<Image> reliable_reader(participant_, images, got.callback(), reliable_qos);
  Publisher<Image> image_pub(participant_, images);
  EXPECT_EQ(image_pub.matched_readers(), 0u);
  Subscriber<Image> default_reader(participant_, images, got.callback());
  EXPECT_EQ(image_pub.matched_readers(), 1u);
  const std::string poses = unique_topic("measured_cp");
  Counter<PoseStamped> pose_got;
  Subscriber<PoseStamped> pose_reader(participant_, poses, pose_got.callback(), reliable_qos);
  Publisher<PoseStamped> pose_pub(participant_, poses);
  EXPECT_EQ(pose_pub.matched_readers(), 1u);
}

TEST_F(DdsTransport, KeepLastTenUnderReliableQos) {
  // ROS 2 default history: a reader that is not taking keeps the last 10 of a burst. Our
  // subscriber takes in its listener, so a burst of 100 reliable samples all arrive, in order.
  const std::string topic = unique_topic("measured_cp");
  Counter<PoseStamped> got;
  Subscriber<PoseStamped> sub(participant_, topic, got.callback());
  Publisher<PoseStamped> pub(participant_, topic);
  for (int i = 0; i < 100; ++i) {
    PoseStamped p;
    p.header.stamp.sec = i;
    p.pose.translation().x() = 0.001 * i;
    ASSERT_TRUE(pub.publish(p));
  }
  ASSERT_TRUE(wait_until([&] { return got.size() == 100; }));
  for (int i = 0; i < 100; ++i)
    EXPECT_EQ(got.values[static_cast<std::size_t>(i)].header.stamp.sec, i);
}

TEST_F(DdsTransport, ImageFromStridedViewAndTypeChecks) {
  const std::string topic = unique_topic("left/image_raw");
  Counter<Image> got;
  EndpointOptions sensor;
  sensor.qos = QosProfile::kSensorData;
  Subscriber<Image> sub(participant_, topic, got.callback(), sensor);
  Publisher<Image> pub(participant_, topic, sensor);
  cv::Mat big(10, 12, CV_8UC3);
  cv::randu(big, 0, 255);
  Image view;
  view.encoding = PixelEncoding::kBgr8;
  view.image = big(cv::Rect(2, 3, 5, 4));  // not continuous
  ASSERT_FALSE(view.image.isContinuous());
  ASSERT_TRUE(pub.publish(view));
  ASSERT_TRUE(wait_until([&] { return got.size() == 1; }));
  EXPECT_EQ(cv::norm(got.values[0].image, view.image, cv::NORM_INF), 0.0);
  EXPECT_EQ(got.values[0].encoding, PixelEncoding::kBgr8);
  Image wrong;
  wrong.encoding = PixelEncoding::kMono8;
  wrong.image = cv::Mat(2, 2, CV_8UC3);
  EXPECT_THROW(pub.publish(wrong), InvalidArgument);
  wrong.image = cv::Mat(2, 2, CV_16UC1);
  EXPECT_THROW(pub.publish(wrong), InvalidArgument);
}

TEST_F(DdsTransport, CallbackExceptionsAreCountedNotPropagated) {
  const std::string topic = unique_topic("servo_cf");
  std::atomic<int> calls{0};
  Subscriber<WrenchStamped> sub(participant_, topic, [&](const WrenchStamped& w) {
    ++calls;
    if (w.wrench[0] > 0) throw std::runtime_error("user callback failed");
  });
  Publisher<WrenchStamped> pub(participant_, topic);
  WrenchStamped w;
  w.wrench[0] = 1.0;
  ASSERT_TRUE(pub.publish(w));
  w.wrench[0] = -1.0;
  ASSERT_TRUE(pub.publish(w));
  ASSERT_TRUE(wait_until([&] { return calls == 2; }));
  EXPECT_EQ(sub.stats().callback_exceptions, 1u);
  EXPECT_EQ(sub.stats().delivered, 2u);
}

TEST_F(DdsTransport, ConstructorsCheckArguments) {
  EXPECT_THROW(Publisher<PoseStamped>(participant_, "no_slash"), InvalidArgument);
  EXPECT_THROW(Subscriber<PoseStamped>(participant_, unique_topic("x"), nullptr), InvalidArgument);
  EndpointOptions bad;
  bad.limits.max_sample_bytes = 1;
  EXPECT_THROW(Publisher<PoseStamped>(participant_, unique_topic("x"), bad), InvalidArgument);
  EXPECT_THROW(Participant(233), InvalidArgument);
}

TEST(DdsLoopback, ConfigIsLoopbackOnly) {
  // The tests never use Cyclone's default (all interfaces, multicast): CTest or the helper set it.
  const std::string uri = ensure_loopback_config();
  const char* env = std::getenv("CYCLONEDDS_URI");
  ASSERT_NE(env, nullptr);
  EXPECT_EQ(uri, env);
  if (uri.rfind("file://", 0) != 0) {
    EXPECT_NE(uri.find("<NetworkInterface name=\"lo\"/>"), std::string::npos);
    EXPECT_NE(uri.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  }
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

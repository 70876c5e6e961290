// StereoNode in one process (Cyclone delivers locally): the test publishes a rectified pair of a
// fronto-parallel plane (the right image is the left shifted by a constant disparity D), the node
// pairs, matches and publishes the disparity (32FC1) and the point cloud (PointCloud2, m), which
// are checked against the closed form z = f·b/D (2.10), x = (u − cx)·z/f, y = (v − cy)·z/f. Bad
// input (a float image, an oversized frame, a frame of the wrong size, a pair of two encodings, a
// frame without partner) is refused or dropped and counted, never matched. Also
// points_from_disparity on its own (the principal points' offset), and make_xyz_cloud/xyz_points.
#include "onlinesurg/adapters/dds/stereo_node.hpp"

#include <gtest/gtest.h>

#include <dds/dds.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/node_fixture.hpp"
#include "adapters_dds/raw_topic.hpp"
#include "adapters_dds/stereo_outputs.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/testing/images.hpp"
#include "sensor_msgs.h"

namespace onlinesurg::adapters_dds {
namespace {

using namespace std::chrono_literals;
using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

constexpr int kWidth = 96;
constexpr int kHeight = 64;
constexpr double kFocalPx = 100.0;
constexpr double kBaselineMm = 5.0;
constexpr int kShiftPx = 8;  // the plane's disparity D

camera::StereoRig plane_rig(double right_cx_offset_px = 0.0) {
  const camera::Intrinsics K{kFocalPx, kFocalPx, 47.5, 31.5, 0.0};
  camera::Intrinsics K_right = K;
  K_right.cx -= right_cx_offset_px;
  camera::StereoRig rig{camera::PinholeCamera(kWidth, kHeight, K),
                        camera::PinholeCamera(kWidth, kHeight, K_right)};
  rig.T_right_left.translation() = Eigen::Vector3d(-kBaselineMm, 0.0, 0.0);
  return rig;
}

/// A textured fronto-parallel plane seen by the rectified rig: right(u) = left(u + D), i.e.
/// x_r = x_l − D for every pixel.
std::pair<cv::Mat, cv::Mat> plane_pair(unsigned seed) {
  cv::Mat noise;
  onlinesurg::testing::smooth_noise(kWidth + kShiftPx, kHeight, seed, 1.0).convertTo(noise, CV_8U);
  return {noise(cv::Rect(0, 0, kWidth, kHeight)).clone(),
          noise(cv::Rect(kShiftPx, 0, kWidth, kHeight)).clone()};
}

TEST(StereoNodeOptions, Checked) {
  StereoNodeOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  EXPECT_EQ(o.left_topic, "/ECM/left/image_raw");  // what `node robot --laparoscope` publishes
  EXPECT_EQ(o.right_topic, "/ECM/right/image_raw");
  EXPECT_EQ(o.disparity_topic, "/ECM/disparity");
  EXPECT_EQ(o.points_topic, "/ECM/points");
  EXPECT_EQ(o.max_pair_skew, 5ms);
  EXPECT_EQ(o.output_qos, QosProfile::kDefault);  // reliable: every reader matches
  o.points_topic = "ECM/points";
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("points_topic"), std::string::npos);
  o = {};
  o.right_topic = o.left_topic;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("differ"), std::string::npos);
  o = {};
  o.max_pair_skew = -1us;
  EXPECT_FALSE(o.is_valid(nullptr));
  o.max_pair_skew = 2s;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.duration = -1us;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.matcher.threads = -1;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("matcher"), std::string::npos);
  o = {};
  o.limits.max_point_fields = 0;
  EXPECT_FALSE(o.is_valid(nullptr));
}

TEST(StereoNodePoints, ClosedFormWithPrincipalPointOffset) {
  // cx_l − cx_r = 2 px: a measured x_l − x_r of 10 px is the disparity 8 of a rectified pair.
  const camera::StereoRig rig = plane_rig(2.0);
  cv::Mat d(kHeight, kWidth, CV_32FC1, cv::Scalar(10.0f));
  d.at<float>(3, 4) = std::nanf("");
  d.at<float>(5, 6) = 1.5f;  // 1.5 − 2 ≤ 0: no depth
  const cv::Mat points = points_from_disparity(rig, d);
  ASSERT_EQ(points.type(), CV_32FC3);
  ASSERT_EQ(points.size(), d.size());
  const double z_m = 1e-3 * kFocalPx * kBaselineMm / 8.0;  // (2.10): 62.5 mm
  for (int v = 0; v < kHeight; ++v)
    for (int u = 0; u < kWidth; ++u) {
      const cv::Vec3f p = points.at<cv::Vec3f>(v, u);
      if ((v == 3 && u == 4) || (v == 5 && u == 6)) {
        EXPECT_TRUE(std::isnan(d.at<float>(v, u)));
        EXPECT_TRUE(std::isnan(p[0]) && std::isnan(p[1]) && std::isnan(p[2]));
        continue;
      }
      ASSERT_FLOAT_EQ(d.at<float>(v, u), 8.0f);
      ASSERT_NEAR(p[2], z_m, 1e-7);
      ASSERT_NEAR(p[0], (u - 47.5) * z_m / kFocalPx, 1e-7);
      ASSERT_NEAR(p[1], (v - 31.5) * z_m / kFocalPx, 1e-7);
    }
  cv::Mat wrong(kHeight, kWidth + 1, CV_32FC1, cv::Scalar(1.0f));
  EXPECT_THROW((void)points_from_disparity(rig, wrong), InvalidArgument);
}

TEST(PointCloud2Values, XyzCloudOrganizedDenseAndBack) {
  cv::Mat points(2, 2, CV_32FC3, cv::Scalar::all(std::nanf("")));
  points.at<cv::Vec3f>(0, 1) = {1.0f, 2.0f, 3.0f};
  points.at<cv::Vec3f>(1, 0) = {-1.0f, 0.5f, 4.0f};
  const PointCloud2 organized = make_xyz_cloud({{1, 2}, "c"}, points);
  EXPECT_EQ(organized.height, 2u);
  EXPECT_EQ(organized.width, 2u);
  EXPECT_EQ(organized.row_step, 24u);
  EXPECT_EQ(organized.data.size(), 48u);
  EXPECT_FALSE(organized.is_dense);
  const auto back = xyz_points(organized);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(std::memcmp(back->data, points.data, 48), 0);
  const PointCloud2 dense = make_xyz_cloud({{1, 2}, "c"}, points, /*organized=*/false);
  EXPECT_EQ(dense.height, 1u);
  EXPECT_EQ(dense.width, 2u);
  EXPECT_TRUE(dense.is_dense);
  const auto kept = xyz_points(dense);
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(kept->at<cv::Vec3f>(0, 0), cv::Vec3f(1.0f, 2.0f, 3.0f));  // row-major order
  EXPECT_EQ(kept->at<cv::Vec3f>(0, 1), cv::Vec3f(-1.0f, 0.5f, 4.0f));
  PointCloud2 other = organized;
  other.is_bigendian = true;
  EXPECT_FALSE(xyz_points(other).has_value());
  other = organized;
  other.fields[2].name = "depth";
  EXPECT_FALSE(xyz_points(other).has_value());
  EXPECT_THROW((void)make_xyz_cloud({}, cv::Mat(2, 2, CV_32FC1)), InvalidArgument);
}

TEST(PointCloud2Values, RosTypeNames) {
  // ROS 2's name mangling (rosidl_generator_dds_idl): what rmw_cyclonedds matches on.
  EXPECT_EQ(dds_type_name<PointCloud2>(), "sensor_msgs::msg::dds_::PointCloud2_");
  EXPECT_EQ(dds_type_name<FloatImage>(), "sensor_msgs::msg::dds_::Image_");
  EXPECT_STREQ(sensor_msgs_msg_dds__PointCloud2__desc.m_typename,
               "sensor_msgs::msg::dds_::PointCloud2_");
  EXPECT_EQ(size_of(PointFieldType::kFloat32), 4u);
  EXPECT_EQ(size_of(PointFieldType::kFloat64), 8u);
  EXPECT_EQ(size_of(PointFieldType::kUint16), 2u);
  EXPECT_EQ(size_of(PointFieldType::kInt8), 1u);
  EXPECT_EQ(static_cast<int>(PointFieldType::kFloat32), 7);  // sensor_msgs/PointField FLOAT32
}

class PointCloudTransport : public ::testing::Test {
 protected:
  const Participant participant_{((void)ensure_loopback_config(), test_domain())};
};

TEST_F(PointCloudTransport, RefusesBadLayoutsAndDatatypes) {
  const std::string topic = unique_topic("points");
  std::atomic<int> delivered{0};
  EndpointOptions options;
  options.limits.max_point_fields = 3;
  Subscriber<PointCloud2> sub(
      participant_, topic, [&](const PointCloud2&) { ++delivered; }, options);
  RawTopic raw(participant_, &sensor_msgs_msg_dds__PointCloud2__desc, topic, true, false);
  ASSERT_TRUE(raw.created(false));
  ASSERT_TRUE(wait_until([&] { return sub.matched_writers() > 0; }));
  std::vector<std::uint8_t> bytes(64, 1);
  char x[] = "x", y[] = "y", z[] = "z", w[] = "w";
  std::vector<sensor_msgs_msg_dds__PointField_> fields = {
      {x, 0, 7, 1}, {y, 4, 7, 1}, {z, 8, 7, 1}, {w, 12, 7, 1}};
  auto cloud = [&](std::uint32_t h, std::uint32_t wd, std::uint32_t nfields,
                   std::uint32_t point_step, std::uint32_t row_step, std::uint32_t n) {
    sensor_msgs_msg_dds__PointCloud2_ c{};
    c.header.frame_id = x;
    c.height = h;
    c.width = wd;
    c.fields = {nfields, nfields, fields.data(), false};
    c.point_step = point_step;
    c.row_step = row_step;
    c.data = {n, n, bytes.data(), false};
    return c;
  };
  std::vector<sensor_msgs_msg_dds__PointCloud2_> samples = {
      cloud(1, 2, 3, 12, 24, 23),  // row_step · height = 24 != 23 bytes
      cloud(1, 2, 3, 12, 20, 20),  // row_step < width · point_step
      cloud(1, 2, 3, 10, 20, 20),  // field z (offset 8, 4 bytes) outside point_step 10
      cloud(1, 1, 4, 16, 16, 16),  // four fields, over max_point_fields
      cloud(2, 2, 3, 12, 28, 56),  // 4 bytes of row padding: accepted
  };
  for (const auto& s : samples) ASSERT_EQ(dds_write(raw.writer(), &s), DDS_RETCODE_OK);
  fields[1].datatype = 9;  // not a PointField datatype
  const auto bad_type = cloud(1, 1, 3, 12, 12, 12);
  ASSERT_EQ(dds_write(raw.writer(), &bad_type), DDS_RETCODE_OK);
  ASSERT_TRUE(wait_until([&] { return sub.stats().received == samples.size() + 1; }));
  const SubscriberStats stats = sub.stats();
  EXPECT_EQ(stats.count(Refusal::kImageSizeMismatch), 3u);
  EXPECT_EQ(stats.count(Refusal::kTooLarge), 1u);
  EXPECT_EQ(stats.count(Refusal::kUnsupportedEncoding), 1u);
  EXPECT_EQ(delivered.load(), 1);
}

class StereoNodeTest : public ::testing::Test {
 protected:
  void start(StereoNodeOptions options = {}) {
    const std::string ns = unique_namespace();
    options.left_topic = ns + "/ECM/left/image_raw";
    options.right_topic = ns + "/ECM/right/image_raw";
    options.disparity_topic = ns + "/ECM/disparity";
    options.points_topic = ns + "/ECM/points";
    options.matcher.cost.num_disparities = 16;
    options_ = options;
    node_ = std::make_unique<StereoNode>(participant_, plane_rig(), options_);
    left_pub_ = std::make_unique<Publisher<Image>>(participant_, options_.left_topic);
    right_pub_ = std::make_unique<Publisher<Image>>(participant_, options_.right_topic);
    float_pub_ = std::make_unique<Publisher<FloatImage>>(participant_, options_.left_topic);
    readers_ = std::make_unique<StereoOutputReaders>(participant_, options_.disparity_topic,
                                                     options_.points_topic, out_);
    ASSERT_TRUE(wait_until([&] {
      return left_pub_->matched_readers() > 0 && right_pub_->matched_readers() > 0 &&
             float_pub_->matched_readers() > 0 && readers_->disparity.matched_writers() > 0 &&
             readers_->points.matched_writers() > 0;
    }));
    runner_.start(*node_);
  }

  StereoNodeResult finish() { return runner_.finish(); }
  void publish(Publisher<Image>& pub, const cv::Mat& image, PixelEncoding encoding, double t_s) {
    Image m;
    m.header = {Time::from_seconds(t_s), "ECM_left"};
    m.image = image;
    m.encoding = encoding;
    ASSERT_TRUE(pub.publish(m));
  }

  const Participant participant_{((void)ensure_loopback_config(), test_domain())};
  StereoNodeOptions options_;
  std::unique_ptr<StereoNode> node_;
  std::unique_ptr<Publisher<Image>> left_pub_, right_pub_;
  std::unique_ptr<Publisher<FloatImage>> float_pub_;
  StereoOutputs out_;
  std::unique_ptr<StereoOutputReaders> readers_;
  NodeRunner<StereoNode> runner_;  // last: the run returns before the node is destroyed
};

TEST_F(StereoNodeTest, PublishesThePlanesDisparityAndDepth) {
  start();
  const auto [left, right] = plane_pair(7);
  // The right frame 2 ms after the left (within the 5 ms skew): paired.
  publish(*left_pub_, left, PixelEncoding::kMono8, 100.0);
  publish(*right_pub_, right, PixelEncoding::kMono8, 100.002);
  ASSERT_TRUE(wait_until([&] { return out_.size() >= 1; }, 10s));
  const StereoNodeResult r = finish();
  EXPECT_EQ(r.left_received, 1u);
  EXPECT_EQ(r.right_received, 1u);
  EXPECT_EQ(r.pairs_formed, 1u);
  EXPECT_EQ(r.pairs_matched, 1u);
  EXPECT_EQ(r.disparities_published, 1u);
  EXPECT_EQ(r.clouds_published, 1u);
  EXPECT_EQ(r.frames_unpaired + r.frames_wrong_size + r.pairs_encoding_mismatch, 0u);
  EXPECT_EQ(r.last_status, "ok");
  const std::scoped_lock lock(out_.mutex);
  const FloatImage& d = out_.disparities.at(0);
  const PointCloud2& cloud = out_.clouds.at(0);
  EXPECT_EQ(d.header.stamp, Time::from_seconds(100.0));  // the left frame's header
  EXPECT_EQ(d.header.frame_id, "ECM_left");
  EXPECT_EQ(cloud.header, d.header);
  ASSERT_EQ(d.image.size(), cv::Size(kWidth, kHeight));
  ASSERT_EQ(cloud.height, static_cast<std::uint32_t>(kHeight));  // organized
  ASSERT_EQ(cloud.width, static_cast<std::uint32_t>(kWidth));
  EXPECT_FALSE(cloud.is_dense);
  const auto points = xyz_points(cloud);
  ASSERT_TRUE(points.has_value());
  // Scored away from the left border, where the left sees what the right does not (u < D).
  const double z_true_m = 1e-3 * kFocalPx * kBaselineMm / kShiftPx;  // (2.10): 62.5 mm
  int scored = 0, valid = 0, near = 0;
  double worst_z_rel = 0.0;
  for (int v = 2; v < kHeight - 2; ++v)
    for (int u = kShiftPx + 4; u < kWidth - 2; ++u) {
      ++scored;
      const float disparity = d.image.at<float>(v, u);
      const cv::Vec3f p = points->at<cv::Vec3f>(v, u);
      if (std::isnan(disparity)) {
        EXPECT_TRUE(std::isnan(p[2]));
        continue;
      }
      ++valid;
      if (std::abs(disparity - kShiftPx) < 0.25) ++near;
      // The cloud is the disparity's (2.10) exactly, and the plane's closed form to the
      // disparity's error.
      EXPECT_NEAR(p[2], 1e-3 * kFocalPx * kBaselineMm / disparity, 1e-6);
      EXPECT_NEAR(p[0], (u - 47.5) * p[2] / kFocalPx, 1e-6);
      EXPECT_NEAR(p[1], (v - 31.5) * p[2] / kFocalPx, 1e-6);
      worst_z_rel = std::max(worst_z_rel, std::abs(p[2] - z_true_m) / z_true_m);
    }
  std::printf(
      "stereo node: %d of %d scored pixels valid, %d within 0.25 px of D = %d; worst "
      "|z - f b / D| / z %.4f; %.1f ms per pair\n",
      valid, scored, near, kShiftPx, worst_z_rel, r.mean_match_ms);
  EXPECT_GT(valid, 0.9 * scored);
  EXPECT_GT(near, 0.95 * valid);
}

TEST_F(StereoNodeTest, RefusesAndCountsBadInput) {
  StereoNodeOptions options;
  options.limits.max_image_bytes = kWidth * kHeight * 3;  // a bgr8 frame of the rig's size fits
  start(options);
  const auto [left, right] = plane_pair(11);
  // A float image on the left topic: refused by the transport (unsupported encoding).
  FloatImage depth{{Time::from_seconds(1.0), "ECM_left"}, cv::Mat(kHeight, kWidth, CV_32FC1)};
  depth.image = 1.0f;
  ASSERT_TRUE(float_pub_->publish(depth));
  // An oversized frame: refused by the transport (too large).
  publish(*right_pub_, cv::Mat(2 * kHeight, 2 * kWidth, CV_8UC1, cv::Scalar(3)),
          PixelEncoding::kMono8, 2.0);
  // A right frame narrower than the rig's: refused by the node; its left waits in vain.
  publish(*left_pub_, left, PixelEncoding::kMono8, 3.0);
  publish(*right_pub_, right.colRange(0, kWidth - 6).clone(), PixelEncoding::kMono8, 3.0);
  // Left mono8, right bgr8 of the same instant: refused as a pair.
  cv::Mat right_bgr;
  cv::cvtColor(right, right_bgr, cv::COLOR_GRAY2BGR);
  publish(*left_pub_, left, PixelEncoding::kMono8, 4.0);
  publish(*right_pub_, right_bgr, PixelEncoding::kBgr8, 4.0);
  // A right frame 20 ms after the left: no pair at the default 5 ms skew.
  publish(*left_pub_, left, PixelEncoding::kMono8, 5.0);
  publish(*right_pub_, right, PixelEncoding::kMono8, 5.02);
  // Then a good pair, which is matched.
  publish(*left_pub_, left, PixelEncoding::kMono8, 6.0);
  publish(*right_pub_, right, PixelEncoding::kMono8, 6.0);
  ASSERT_TRUE(wait_until([&] { return out_.size() >= 1; }, 10s));
  std::this_thread::sleep_for(100ms);
  const StereoNodeResult r = finish();
  EXPECT_EQ(r.transport_refused, 2u);
  EXPECT_EQ(r.left_received, 4u);
  EXPECT_EQ(r.right_received, 4u);
  EXPECT_EQ(r.frames_wrong_size, 1u);
  EXPECT_EQ(r.pairs_encoding_mismatch, 1u);
  EXPECT_EQ(r.frames_unpaired, 3u);  // the left of 3.0 s, both frames of 5.0 s
  EXPECT_EQ(r.pairs_formed, 1u);
  EXPECT_EQ(r.pairs_matched, 1u);
  EXPECT_EQ(r.disparities_published, 1u);
  const std::scoped_lock lock(out_.mutex);
  ASSERT_EQ(out_.disparities.size(), 1u);
  EXPECT_EQ(out_.disparities[0].header.stamp, Time::from_seconds(6.0));
}

TEST(StereoNode, RefusesRigsItCannotMatch) {
  ensure_loopback_config();
  const Participant participant(test_domain());
  camera::StereoRig rig = plane_rig();
  StereoNodeOptions o;
  o.left_topic = unique_topic("left");
  o.right_topic = unique_topic("right");
  o.disparity_topic = unique_topic("disparity");
  o.points_topic = unique_topic("points");
  o.matcher.cost.num_disparities = kWidth;  // not < the width
  EXPECT_THROW((void)StereoNode(participant, rig, o), InvalidArgument);
  o.matcher.cost.num_disparities = 16;
  o.matcher.max_cost_volume = kWidth * kHeight;  // 16 labels do not fit
  EXPECT_THROW((void)StereoNode(participant, rig, o), InvalidArgument);
  o.matcher.max_cost_volume = StereoNodeOptions{}.matcher.max_cost_volume;
  rig.T_right_left.translation().setZero();  // no baseline
  EXPECT_THROW((void)StereoNode(participant, rig, o), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

// TrackingNode in one process (Cyclone delivers locally): the test publishes both arms' joint
// readings and the frames the rig renders at them (what `node robot --laparoscope` does), the
// node tracks and publishes the tool pose. The node's robot description believes a base-to-base
// calibration 1.5° and 4 mm off (as the program's and the sequence's predictions do), so that
// the kinematic prediction misses the tip by many pixels. Reference: the renderer's truth — the
// jaw tip it drew, in the undistorted image — against the published position projected into it,
// for an arm that moves between frames: the tracker's image correction, not the kinematics. Frames
// without joint readings near their stamp are not tracked; a JointState of the wrong length is
// refused and counted.
#include "onlinesurg/adapters/dds/tracking.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/node_fixture.hpp"
#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

TEST(TrackingNodeOptions, Checked) {
  TrackingNodeOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  EXPECT_EQ(o.image_topic, "/ECM/left/image_raw");
  EXPECT_EQ(o.tool_topic, "/PSM1/tool_cp");
  o.tool_topic = "PSM1/tool_cp";
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("tool_topic"), std::string::npos);
  o = {};
  o.camera_js_topic = "/ECM/1js";
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.max_joint_skew = 0us;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.duration = -1us;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.tracker.correction_frames = 0;
  EXPECT_FALSE(o.is_valid(nullptr));
}

/// The undistorted pixel of a camera-frame point (mm).
Eigen::Vector2d pixel(const camera::PinholeCamera& ideal, const Eigen::Vector3d& p) {
  const camera::Intrinsics& K = ideal.intrinsics();
  return {K.fx * p.x() / p.z() + K.cx, K.fy * p.y() / p.z() + K.cy};
}

struct ToolSample {
  Time stamp;
  Eigen::Vector3d position_mm;
};

class TrackingNodeTest : public ::testing::Test {
 protected:
  TrackingNodeTest() {
    const std::string ns = unique_namespace();
    options_.image_topic = ns + "/ECM/left/image_raw";
    options_.arm_js_topic = ns + "/PSM1/measured_js";
    options_.camera_js_topic = ns + "/ECM/measured_js";
    options_.tool_topic = ns + "/PSM1/tool_cp";
    LaparoscopeRigOptions r;
    r.render.threads = 2;
    r.prediction_rotation_error_deg = 1.5;
    r.prediction_translation_error_mm = 4.0;
    rig_ = std::make_shared<const LaparoscopeRig>(r);
    node_ = std::make_unique<TrackingNode>(participant_, rig_, options_);
    image_pub_ = std::make_unique<Publisher<Image>>(participant_, options_.image_topic);
    arm_pub_ = std::make_unique<Publisher<JointState>>(participant_, options_.arm_js_topic);
    camera_pub_ = std::make_unique<Publisher<JointState>>(participant_, options_.camera_js_topic);
    tool_sub_ = std::make_unique<Subscriber<PoseStamped>>(
        participant_, options_.tool_topic, [this](const PoseStamped& m) {
          const std::scoped_lock lock(mutex_);
          tools_.push_back({m.header.stamp, pose_from_ros(m.pose).translation()});
        });
    EXPECT_TRUE(wait_until([&] {
      return image_pub_->matched_readers() > 0 && arm_pub_->matched_readers() > 0 &&
             camera_pub_->matched_readers() > 0 && tool_sub_->matched_writers() > 0;
    }));
    runner_.start(*node_);
  }

  TrackingResult finish() { return runner_.finish(); }
  void publish_joints(JointState js, const Eigen::VectorXd& q, const Time& stamp,
                      Publisher<JointState>& pub) {
    js.header.stamp = stamp;
    js.name.clear();
    for (Eigen::Index i = 1; i <= q.size(); ++i) js.name.push_back("joint_" + std::to_string(i));
    js.position = q;
    ASSERT_TRUE(pub.publish(js));
  }
  std::size_t tools() {
    const std::scoped_lock lock(mutex_);
    return tools_.size();
  }

  const Participant participant_{((void)ensure_loopback_config(), test_domain())};
  TrackingNodeOptions options_;
  std::shared_ptr<const LaparoscopeRig> rig_;
  std::unique_ptr<TrackingNode> node_;
  std::unique_ptr<Publisher<Image>> image_pub_;
  std::unique_ptr<Publisher<JointState>> arm_pub_, camera_pub_;
  std::mutex mutex_;
  std::vector<ToolSample> tools_;
  std::unique_ptr<Subscriber<PoseStamped>> tool_sub_;
  NodeRunner<TrackingNode> runner_;  // last: the run returns before the node is destroyed
};

TEST_F(TrackingNodeTest, PublishesTheTrackedToolWhereTheRendererDrewIt) {
  const LaparoscopeRigOptions& o = rig_->options();
  const Time t0 = Time::from_seconds(1000.0);
  Image frame;
  frame.header.frame_id = "ECM";
  // A frame before any joint reading: not tracked, counted.
  frame.header.stamp = t0;
  frame.image = rig_->render(o.arm_home, o.camera_home, 0.0).image;
  ASSERT_TRUE(image_pub_->publish(frame));
  std::this_thread::sleep_for(300ms);
  // A JointState of five joints: refused.
  publish_joints({}, Eigen::VectorXd::Zero(5), t0, *arm_pub_);
  constexpr int kFrames = 8;
  std::vector<Eigen::Vector2d> truth;
  double prediction_error_px = 0.0;  // smallest over the frames
  for (int k = 0; k < kFrames; ++k) {
    Eigen::VectorXd q_arm = o.arm_home;
    q_arm(0) += 0.004 * k;  // the instrument sweeps across the view
    q_arm(4) -= 0.003 * k;
    const double t = 0.1 * (k + 1);
    const Time stamp = Time::from_seconds(t0.seconds() + t);
    publish_joints({}, q_arm, stamp, *arm_pub_);
    publish_joints({}, o.camera_home, stamp, *camera_pub_);
    const sim::LaparoscopeFrame f = rig_->render(q_arm, o.camera_home, t);
    truth.push_back(f.truth.tip_ideal_px);
    const auto predicted = rig_->robot().predict(rig_->readings(q_arm, o.camera_home, t));
    ASSERT_TRUE(predicted.has_value());
    const double e = (predicted->tip - f.truth.tip_ideal_px).norm();
    prediction_error_px = k == 0 ? e : std::min(prediction_error_px, e);
    frame.header.stamp = stamp;
    frame.image = f.image;
    std::this_thread::sleep_for(20ms);  // the readings first
    ASSERT_TRUE(image_pub_->publish(frame));
    // One frame at a time: the loop tracks the newest, and every frame is to be scored.
    ASSERT_TRUE(wait_until([&] { return tools() >= static_cast<std::size_t>(k + 1); }, 10s) ||
                k < 2)
        << "frame " << k << " not published";
  }
  std::this_thread::sleep_for(200ms);
  const TrackingResult r = finish();
  std::printf("tracking node: %llu received, %llu tracked, %llu lost, %.1f ms per frame\n",
              static_cast<unsigned long long>(r.frames_received),
              static_cast<unsigned long long>(r.frames_tracked),
              static_cast<unsigned long long>(r.frames_lost), r.mean_track_ms);
  EXPECT_EQ(r.frames_received, kFrames + 1u);
  EXPECT_EQ(r.frames_without_joints, 1u);
  EXPECT_EQ(r.joint_samples_refused, 1u);
  EXPECT_EQ(r.transport_refused, 0u);
  EXPECT_GE(r.frames_tracked, kFrames - 2u) << "the first frames may initialise";
  EXPECT_EQ(r.poses_published, r.frames_tracked);
  std::printf("kinematic prediction off by >= %.1f px\n", prediction_error_px);
  EXPECT_GT(prediction_error_px, 8.0) << "the calibration error must matter for this test";
  const std::scoped_lock lock(mutex_);
  ASSERT_EQ(tools_.size(), r.poses_published);
  double worst_px = 0.0;
  for (const ToolSample& s : tools_) {
    const auto k = static_cast<std::size_t>(std::lround((s.stamp.seconds() - t0.seconds()) * 10));
    ASSERT_GE(k, 1u);
    ASSERT_LE(k, static_cast<std::size_t>(kFrames));
    const double e = (pixel(rig_->robot().camera(), s.position_mm) - truth[k - 1]).norm();
    worst_px = std::max(worst_px, e);
    EXPECT_LT(e, 4.0) << "frame " << k;  // 2.8 px seen; the prediction is 17.5 px off
  }
  std::printf("published tool tip within %.2f px of the truth\n", worst_px);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

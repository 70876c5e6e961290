// LaparoscopeRig and LaparoscopeServer (the robot server's laparoscope): the frames rendered from
// the arms' joints show the instrument where the tracker's kinematics (3.3)–(3.5) put it — the
// renderer's truth (sim::instrument_frames and the lens model) against HybridKinematics::predict,
// two code paths — and the server publishes exactly what the rig renders at the arms' readings.
#include "onlinesurg/adapters/dds/laparoscope.hpp"

#include <gtest/gtest.h>

#include <mutex>
#include <optional>

#include "adapters_dds/dds_test_env.hpp"
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

/// A noiseless rig (the sensor noise is the only thing a frame's time changes), two threads.
std::shared_ptr<const LaparoscopeRig> noiseless_rig() {
  LaparoscopeRigOptions o;
  o.render.noise_sigma = 0.0;
  o.render.threads = 2;
  return std::make_shared<const LaparoscopeRig>(o);
}

TEST(LaparoscopeRigOptions, Checked) {
  LaparoscopeRigOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  o.arm_home = Eigen::VectorXd::Zero(5);
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.camera_home(2) = std::nan("");
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.clasper_rad = 2.0;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.render.width = 4;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("render"), std::string::npos);
  EXPECT_THROW(LaparoscopeRig{o}, InvalidArgument);
}

TEST(LaparoscopeRig, FramesShowTheInstrumentWhereTheKinematicsPredictIt) {
  const auto rig = noiseless_rig();
  const LaparoscopeRigOptions& o = rig->options();
  // At home the distal end is at the motion's centre, the shaft through the trocar.
  const tracking::JointReadings home = rig->readings(o.arm_home, o.camera_home, 0.0);
  const auto pose = rig->robot().instrument_in_camera(home);
  ASSERT_TRUE(pose.has_value());
  EXPECT_LT((pose->axis.distal_end_mm - o.render.motion.centre_mm).norm(), 1e-6);
  const Eigen::Vector3d to_trocar = (o.render.motion.trocar_mm - o.render.motion.centre_mm);
  EXPECT_LT((pose->axis.direction - to_trocar.normalized()).norm(), 1e-9);
  // Home and two other postures of both arms: the renderer's tip (its own frames and lens) is
  // the kinematic prediction's tip, and the instrument is in view.
  for (const double d : {0.0, 0.03, -0.05}) {
    Eigen::VectorXd q_arm = o.arm_home, q_camera = o.camera_home;
    q_arm(0) += d;
    q_arm(4) -= d;
    q_camera(5) += 0.5 * d;
    const sim::LaparoscopeFrame frame = rig->render(q_arm, q_camera, 0.0);
    const auto predicted = rig->robot().predict(rig->readings(q_arm, q_camera, 0.0));
    ASSERT_TRUE(predicted.has_value());
    EXPECT_TRUE(frame.truth.visible) << d;
    EXPECT_LT((frame.truth.tip_ideal_px - predicted->tip).norm(), 1e-6) << d;
    EXPECT_EQ(frame.image.type(), CV_8UC3);
    EXPECT_EQ(frame.image.cols, 720);
    EXPECT_EQ(frame.image.rows, 576);
    EXPECT_GT(cv::countNonZero(frame.mask), 1000) << "the instrument covers some pixels";
  }
  // A believed calibration error moves the prediction, not the frames.
  LaparoscopeRigOptions off = o;
  off.prediction_rotation_error_deg = 1.5;
  off.prediction_translation_error_mm = 4.0;
  const LaparoscopeRig believed(off);
  const tracking::JointReadings q0 = rig->readings(o.arm_home, o.camera_home, 0.0);
  const auto p_true = believed.true_robot().predict(q0), p_believed = believed.robot().predict(q0);
  ASSERT_TRUE(p_true && p_believed);
  EXPECT_LT((p_true->tip - rig->robot().predict(q0)->tip).norm(), 1e-9);
  EXPECT_GT((p_believed->tip - p_true->tip).norm(), 5.0);
  EXPECT_THROW((void)rig->readings(Eigen::VectorXd::Zero(5), o.camera_home, 0.0), InvalidArgument);
  Eigen::VectorXd bad = o.arm_home;
  bad(1) = std::nan("");
  EXPECT_THROW((void)rig->render(bad, o.camera_home, 0.0), InvalidArgument);
}

TEST(LaparoscopeServer, PublishesWhatTheRigRendersAtTheArmsReadings) {
  const Participant participant(((void)ensure_loopback_config(), test_domain()));
  const auto rig = noiseless_rig();
  const LaparoscopeRigOptions& o = rig->options();
  adapters::SimulatedArmOptions a;
  a.initial_position = o.arm_home;
  a.initial_position(0) += 0.02;
  auto arm = std::make_shared<adapters::SimulatedArm>(rig->robot().instrument_arm(), a);
  a.name = "ECM";
  a.initial_position = o.camera_home;
  auto camera = std::make_shared<adapters::SimulatedArm>(rig->robot().camera_arm(), a);
  LaparoscopeServerOptions options;
  options.image_topic = unique_topic("ECM/left/image_raw");
  options.rate_hz = 20.0;
  options.frame_id = "ECM_camera";
  std::mutex mutex;
  std::optional<Image> received;
  int count = 0;
  Subscriber<Image> images(participant, options.image_topic, [&](const Image& m) {
    const std::scoped_lock lock(mutex);
    received = Image{m.header, m.image.clone(), m.encoding};
    ++count;
  });
  const double before_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  LaparoscopeServer server(participant, rig, arm, camera, options);
  ASSERT_TRUE(wait_until(
      [&] {
        const std::scoped_lock lock(mutex);
        return count >= 2;
      },
      60s));
  server.stop();
  const LaparoscopeServerStats stats = server.stats();
  EXPECT_GE(stats.published, 2u);
  EXPECT_EQ(stats.skipped, 0u);
  EXPECT_GT(stats.render_seconds, 0.0);
  EXPECT_EQ(server.stats().published, stats.published) << "stop() ends publishing";
  const std::scoped_lock lock(mutex);
  ASSERT_TRUE(received.has_value());
  EXPECT_EQ(received->header.frame_id, "ECM_camera");
  EXPECT_EQ(received->encoding, PixelEncoding::kBgr8);
  EXPECT_GE(received->header.stamp.seconds(), before_s - 1e-3);
  const cv::Mat expected =
      rig->render(arm->measured_js().value.position, camera->measured_js().value.position, 0.0)
          .image;
  ASSERT_EQ(received->image.size(), expected.size());
  EXPECT_EQ(cv::norm(received->image, expected, cv::NORM_INF), 0.0);
  // Arms that do not have six joints are refused.
  auto five = std::make_shared<adapters::SimulatedArm>(robot::SerialChain(
      {robot::DhJoint{}, robot::DhJoint{}, robot::DhJoint{}, robot::DhJoint{}, robot::DhJoint{}}));
  EXPECT_THROW(LaparoscopeServer(participant, rig, five, camera, options), InvalidArgument);
  EXPECT_THROW(LaparoscopeServer(participant, nullptr, arm, camera, options), InvalidArgument);
  options.rate_hz = 0.0;
  EXPECT_THROW(LaparoscopeServer(participant, rig, arm, camera, options), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

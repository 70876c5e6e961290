// DeviceServer on a SimulatedArm, seen through the library's ArmProxy in the same process (Cyclone
// delivers locally): the measured topics carry the arm in m, servo commands reach the arm in mm
// with their stamps' age intact, so a stale or unstamped command is refused, never executed.
#include "onlinesurg/adapters/dds/device_server.hpp"

#include <gtest/gtest.h>

#include "adapters_dds/dds_test_env.hpp"
#include "onlinesurg/adapters/dds/arm_proxy.hpp"
#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/arm.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

const Eigen::VectorXd kHome = (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();

/// The ROS stamp of "now minus `age`".
Time stamp_aged(adapters::Duration age) {
  const ClockPair now = ClockPair::now();
  return ros_time(now.steady - age, now);
}

class DeviceServerTest : public ::testing::Test {
 protected:
  DeviceServerTest() {
    adapters::SimulatedArmOptions options;
    options.initial_position = kHome;
    options.safety.command_timeout = 500ms;  // generous: a loaded machine delays delivery
    arm_ = std::make_shared<adapters::SimulatedArm>(robot::six_axis_arm(), options);
    server_options_.arm = unique_topic("PSM1").substr(1);
    proxy_options_.arm = server_options_.arm;
  }
  /// The server (no thread: the test publishes) and a proxy that sees it.
  void start(double rate_hz = 0.0) {
    server_options_.rate_hz = rate_hz;
    server_ = std::make_unique<DeviceServer>(participant_, arm_, server_options_);
    proxy_ = std::make_unique<ArmProxy>(participant_, proxy_options_);
    ASSERT_TRUE(wait_until([&] { return proxy_->servo_cp_readers() > 0; }, 20s));
    ASSERT_TRUE(wait_until([&] { return server_->measured_cp_readers() > 0; }, 20s));
  }

  Participant participant_{((void)ensure_loopback_config(), test_domain())};
  std::shared_ptr<adapters::SimulatedArm> arm_;
  DeviceServerOptions server_options_;
  ArmProxyOptions proxy_options_;
  std::unique_ptr<DeviceServer> server_;
  std::unique_ptr<ArmProxy> proxy_;
};

TEST(DeviceServerOptions, Checked) {
  DeviceServerOptions options;
  EXPECT_TRUE(options.is_valid(nullptr));
  options.rate_hz = -1.0;
  EXPECT_FALSE(options.is_valid(nullptr));
  options.rate_hz = 200.0;
  options.arm = "PSM 1";
  std::string why;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("arm"), std::string::npos);
}

TEST_F(DeviceServerTest, MeasuredTopicsCarryTheArmInMetres) {
  server_options_.frame_id = "PSM1_base";
  start();
  ASSERT_TRUE(wait_until(
      [&] {
        (void)server_->publish_once();
        return proxy_->latest_measured_cp() && proxy_->latest_measured_js() &&
               proxy_->latest_operating_state();
      },
      20s));
  const JointState js = proxy_->latest_measured_js()->value;
  const PoseStamped cp = proxy_->latest_measured_cp()->value;
  ASSERT_EQ(js.position.size(), 6);
  EXPECT_TRUE(js.position.isApprox(kHome, 1e-15)) << "revolute joints: rad on both sides";
  EXPECT_EQ(js.name.front(), "joint_1");
  // The arm is at rest: measured_cp is the forward kinematics of measured_js, in m.
  const Eigen::Isometry3d fk_mm = robot::six_axis_arm().forward_kinematics(js.position);
  EXPECT_TRUE(cp.pose.translation().isApprox(fk_mm.translation() / 1000.0, 1e-12));
  EXPECT_TRUE(cp.pose.linear().isApprox(fk_mm.linear(), 1e-12));
  EXPECT_GT(fk_mm.translation().norm(), 100.0) << "a pose far enough from 0 to see the scale";
  EXPECT_EQ(cp.header.frame_id, "PSM1_base");
  // The stamp is the system clock's now (within the generous delivery time of a loaded machine).
  const double age_s =
      ClockPair::now().system.time_since_epoch().count() * 1e-9 - cp.header.stamp.seconds();
  EXPECT_GE(age_s, 0.0);
  EXPECT_LT(age_s, 5.0);
  EXPECT_EQ(proxy_->latest_operating_state()->value.state, "ENABLED");
}

TEST_F(DeviceServerTest, FreshServoCpIsExecutedInMmStaleAndUnstampedAreNot) {
  start();
  Eigen::Isometry3d target = arm_->measured_cp().value;  // mm
  target.translation() += Eigen::Vector3d(5.0, -3.0, 2.0);
  ASSERT_TRUE(proxy_->servo_cp(pose_to_ros(target), stamp_aged(0s)));
  ASSERT_TRUE(wait_until([&] { return server_->stats().servo_cp == 1; }, 20s));
  EXPECT_EQ(server_->stats().executed, 1u);
  EXPECT_TRUE(arm_->setpoint_cp().value.isApprox(target, 1e-6));

  Eigen::Isometry3d stale_target = target;
  stale_target.translation().x() += 20.0;
  ASSERT_TRUE(proxy_->servo_cp(pose_to_ros(stale_target), stamp_aged(2s)));  // > 500 ms old
  ASSERT_TRUE(proxy_->servo_cp(pose_to_ros(stale_target), Time{}));          // never stamped
  ASSERT_TRUE(wait_until([&] { return server_->stats().servo_cp == 3; }, 20s));
  EXPECT_EQ(arm_->command_counters().stale, 2u);
  EXPECT_EQ(server_->stats().refused, 2u);
  EXPECT_TRUE(arm_->setpoint_cp().value.isApprox(target, 1e-6)) << "stale commands not executed";
}

TEST_F(DeviceServerTest, ServoJpAndServoCvReachTheArm) {
  start();
  JointState jp;
  jp.header.stamp = stamp_aged(0s);
  jp.name = {"j1", "j2", "j3", "j4", "j5", "j6"};
  jp.position = kHome.array() + 0.05;
  ASSERT_TRUE(proxy_->servo_jp(jp));
  ASSERT_TRUE(wait_until([&] { return server_->stats().servo_jp == 1; }, 20s));
  EXPECT_TRUE(arm_->setpoint_js().value.position.isApprox(jp.position, 1e-15));
  ASSERT_TRUE(wait_until([&] { return !arm_->operating_state().value.is_busy; }, 20s));

  // 0.01 m/s along x for the command timeout (500 ms from its stamp): 10 mm/s × ≤ 0.5 s.
  const Eigen::Vector3d p0 = arm_->measured_cp().value.translation();
  Vector6d twist = Vector6d::Zero();
  twist(0) = 0.01;
  ASSERT_TRUE(proxy_->servo_cv(twist, stamp_aged(0s)));
  ASSERT_TRUE(wait_until([&] { return server_->stats().servo_cv == 1; }, 20s));
  ASSERT_EQ(server_->stats().executed, 2u);
  std::this_thread::sleep_for(700ms);  // past the command's timeout: the arm has stopped
  const Eigen::Vector3d d = arm_->measured_cp().value.translation() - p0;
  EXPECT_GT(d.x(), 2.5) << "mm: 10 mm/s for most of 0.5 s";
  EXPECT_LE(d.x(), 5.0 + 1e-6);
  EXPECT_LT(d.tail<2>().norm(), 0.05 * d.x());
}

TEST_F(DeviceServerTest, WrongLengthServoJpIsRefusedByTheArm) {
  start();
  JointState jp;
  jp.header.stamp = stamp_aged(0s);
  jp.name = {"j1", "j2"};
  jp.position = Eigen::Vector2d(0.1, 0.2);
  ASSERT_TRUE(proxy_->servo_jp(jp));
  ASSERT_TRUE(wait_until([&] { return server_->stats().servo_jp == 1; }, 20s));
  EXPECT_EQ(arm_->command_counters().invalid, 1u);
  EXPECT_EQ(server_->stats().executed, 0u);
  EXPECT_TRUE(arm_->setpoint_js().value.position.isApprox(kHome, 1e-15));
}

TEST_F(DeviceServerTest, ADeviceThatStopsAnsweringIsNotPublished) {
  start();
  std::this_thread::sleep_for(2ms);
  EXPECT_TRUE(server_->publish_once());
  arm_->set_responding(false);  // takes its last sample, then is silent
  (void)server_->publish_once();
  const DeviceServerStats before = server_->stats();
  for (int k = 0; k < 3; ++k) {
    std::this_thread::sleep_for(2ms);
    EXPECT_FALSE(server_->publish_once()) << "no new sample: nothing sent";
  }
  EXPECT_EQ(server_->stats().published, before.published);
  EXPECT_EQ(server_->stats().skipped, before.skipped + 3);
  std::this_thread::sleep_for(110ms);  // the arm's own readings are stale now: still nothing
  EXPECT_FALSE(server_->publish_once());
  arm_->set_responding(true);
  std::this_thread::sleep_for(2ms);
  EXPECT_TRUE(server_->publish_once());
}

TEST_F(DeviceServerTest, ThePublishingThreadKeepsItsRate) {
  start(200.0);
  const std::uint64_t before = server_->stats().published;
  std::this_thread::sleep_for(1s);
  const std::uint64_t sent = server_->stats().published - before;
  EXPECT_GT(sent, 100u) << "200 Hz for 1 s (generous: a loaded machine)";
  EXPECT_LE(sent, 202u);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

// DdsArm (the ArmInterface over DDS) against a DeviceServer on a SimulatedArm in the same process:
// reads in mm with statuses by age, commands through the guard before anything is sent (a raw
// subscriber on the servo topic counts what left), and a server that goes away read as stale,
// then disconnected, with commands refused from then on.
#include "onlinesurg/adapters/dds/dds_arm.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>

#include "adapters_dds/dds_test_env.hpp"
#include "onlinesurg/adapters/dds/device_server.hpp"
#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/robot/trocar.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

/// `T` is `target`: position to 1e-6 mm and orientation to 1e-9 (the wrist turns after the
/// position is reached, so both are needed).
bool at(const Eigen::Isometry3d& T, const Eigen::Isometry3d& target) {
  return (T.translation() - target.translation()).norm() < 1e-6 &&
         (T.linear() - target.linear()).norm() < 1e-9;
}

const Eigen::VectorXd kHome = (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();

class DdsArmTest : public ::testing::Test {
 protected:
  DdsArmTest() {
    options_.arm = unique_topic("PSM1").substr(1);
    sent_ = std::make_unique<Subscriber<PoseStamped>>(
        participant_, "/" + options_.arm + "/servo_cp", [this](const PoseStamped&) { ++sent_cp_; });
  }
  /// A simulated arm served on the arm's topics at 200 Hz (joints at most `joint_speed` rad/s).
  void serve(bool enabled = true, double joint_speed = 2.0) {
    adapters::SimulatedArmOptions o;
    o.initial_position = kHome;
    o.start_enabled = enabled;
    o.max_joint_speed = joint_speed;
    o.safety.command_timeout = 500ms;  // the remote side: generous, a loaded machine delays
    sim_ = std::make_shared<adapters::SimulatedArm>(robot::six_axis_arm(), o);
    DeviceServerOptions s;
    s.arm = options_.arm;
    server_ = std::make_unique<DeviceServer>(participant_, sim_, s);
  }
  /// Samples arrive and the server's command readers are matched (only it subscribes servo_jp).
  static bool ready(DdsArm& arm) {
    return arm.measured_cp().ok() && arm.measured_js().ok() && arm.operating_state().ok() &&
           arm.proxy().servo_jp_readers() > 0 && arm.proxy().servo_cv_readers() > 0;
  }
  adapters::PoseCommand pose_now(const Eigen::Isometry3d& T) {
    return {T, adapters::SteadyClock::now()};
  }

  Participant participant_{((void)ensure_loopback_config(), test_domain())};
  DdsArmOptions options_;
  std::atomic<int> sent_cp_{0};
  std::unique_ptr<Subscriber<PoseStamped>> sent_;
  std::shared_ptr<adapters::SimulatedArm> sim_;
  std::unique_ptr<DeviceServer> server_;
};

TEST(DdsArmOptions, Checked) {
  DdsArmOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  o.dof = 0;
  EXPECT_FALSE(o.is_valid(nullptr));
  o.dof = 3;
  o.prismatic_joints = {false, true};
  EXPECT_FALSE(o.is_valid(nullptr));
  o.prismatic_joints = {false, false, true};
  o.joint_lower = Eigen::Vector3d(0, 0, 0);
  EXPECT_FALSE(o.is_valid(nullptr)) << "lower without upper";
  o.joint_upper = Eigen::Vector3d(1, -1, 1);
  EXPECT_FALSE(o.is_valid(nullptr)) << "lower > upper";
  o.joint_upper = Eigen::Vector3d(1, 1, 1);
  EXPECT_TRUE(o.is_valid(&why)) << why;
  o.arm = "PSM 1";
  EXPECT_FALSE(o.is_valid(nullptr));
}

TEST_F(DdsArmTest, NothingReceivedReadsDisconnectedAndSendsNothing) {
  DdsArm arm(participant_, options_);
  EXPECT_EQ(arm.measured_cp().status, ReadStatus::kDisconnected);
  EXPECT_EQ(arm.measured_js().sequence, 0u);
  EXPECT_EQ(arm.servo_cp(pose_now(Eigen::Isometry3d::Identity())), CommandStatus::kDisconnected);
  EXPECT_EQ(arm.state_command(adapters::StateCommand::kEnable), CommandStatus::kUnsupported);
  EXPECT_EQ(arm.command_counters().disconnected, 1u);
  EXPECT_EQ(arm.command_counters().unsupported, 1u);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(sent_cp_.load(), 0);
}

TEST_F(DdsArmTest, ReadsInMmAndServoCpMovesTheRemoteArm) {
  serve();
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(wait_until([&] { return ready(arm); }, 20s));
  EXPECT_EQ(arm.operating_state().value.state, adapters::OperatingStateKind::kEnabled);
  const adapters::Sample<adapters::JointState> js = arm.measured_js();
  const adapters::Sample<Eigen::Isometry3d> cp = arm.measured_cp();
  ASSERT_EQ(js.value.position.size(), 6);
  EXPECT_TRUE(js.value.position.isApprox(kHome, 1e-15));
  // At rest: the forward kinematics of measured_js, back in mm after the trip in m.
  EXPECT_TRUE(
      cp.value.isApprox(robot::six_axis_arm().forward_kinematics(js.value.position), 1e-12));
  EXPECT_LE(cp.stamp, adapters::SteadyClock::now());
  EXPECT_GT(cp.stamp, adapters::SteadyClock::now() - 5s);

  Eigen::Isometry3d target = cp.value;
  target.translation() += Eigen::Vector3d(4.0, 3.0, -2.0);
  ASSERT_EQ(arm.servo_cp(pose_now(target)), CommandStatus::kAccepted);
  ASSERT_TRUE(wait_until([&] { return at(arm.measured_cp().value, target); }, 20s));
  EXPECT_TRUE(sim_->measured_cp().value.isApprox(target, 1e-6))
      << sim_->measured_cp().value.matrix() << "\n"
      << target.matrix() << "\n"
      << arm.measured_cp().value.matrix();
  EXPECT_EQ(arm.command_counters().accepted, 1u);
}

TEST_F(DdsArmTest, SetpointsAndVelocityAreReadAsTheArmReportsThem) {
  serve(true, 0.1);  // slow joints: the move lasts many 5 ms publishing periods
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(wait_until(
      [&] {
        return ready(arm) && arm.setpoint_js().ok() && arm.setpoint_cp().ok() &&
               arm.measured_cv().ok();
      },
      20s));
  // At rest: the setpoint is the start, the velocity zero.
  EXPECT_TRUE(arm.setpoint_js().value.position.isApprox(kHome, 1e-15));
  EXPECT_TRUE(arm.setpoint_cp().value.isApprox(sim_->setpoint_cp().value, 1e-12));
  EXPECT_LT(arm.measured_cv().value.norm(), 1e-12);
  // Every measured_cv sample, not just the newest one a poll happens to see: the move can be
  // over between two polls of a loaded machine.
  std::atomic<double> fastest_m_s{0.0};
  const Subscriber<TwistStamped> velocities(participant_, "/" + options_.arm + "/measured_cv",
                                            [&](const TwistStamped& v) {
                                              const double speed = v.twist.head<3>().norm();
                                              if (speed > fastest_m_s.load()) fastest_m_s = speed;
                                            });
  ASSERT_TRUE(wait_until([&] { return velocities.stats().delivered > 0; }, 20s));
  Eigen::Isometry3d target = arm.measured_cp().value;
  target.translation() += Eigen::Vector3d(6.0, 0.0, -3.0);
  ASSERT_EQ(arm.servo_cp(pose_now(target)), CommandStatus::kAccepted);
  ASSERT_TRUE(wait_until([&] { return at(arm.setpoint_cp().value, target); }, 20s));
  // The setpoint on the topic in m, read back in mm: the simulated arm's own setpoint.
  EXPECT_TRUE(arm.proxy().latest_setpoint_cp()->value.pose.translation().isApprox(
      sim_->setpoint_cp().value.translation() / 1000.0, 1e-12));
  EXPECT_TRUE(arm.setpoint_js().value.position.isApprox(sim_->setpoint_js().value.position, 1e-12));
  EXPECT_GT(arm.setpoint_cp().sequence, 1u);
  ASSERT_TRUE(wait_until([&] { return at(arm.measured_cp().value, target); }, 20s));
  EXPECT_TRUE(wait_until([&] { return arm.measured_cv().value.norm() < 1e-9; }, 10s));
  // While it moved: the velocity read non-zero (the chain's Jacobian times q̇ on the far side),
  // over 1 mm/s on the topic (m/s).
  EXPECT_GT(fastest_m_s.load(), 1e-3);
}

TEST_F(DdsArmTest, StaleAndInvalidCommandsAreRefusedHereAndNeverSent) {
  serve();
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(wait_until([&] { return ready(arm); }, 20s));
  const Eigen::Isometry3d T = arm.measured_cp().value;
  EXPECT_EQ(arm.servo_cp({T, adapters::SteadyClock::now() - 1s}), CommandStatus::kStale);
  Eigen::Isometry3d nan = T;
  nan.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(arm.servo_cp(pose_now(nan)), CommandStatus::kInvalid);
  EXPECT_EQ(arm.servo_jp({Eigen::VectorXd::Zero(5), adapters::SteadyClock::now()}),
            CommandStatus::kInvalid);
  Vector6d fast = Vector6d::Zero();
  fast(0) = 5000.0;  // mm/s, over max_linear_speed
  EXPECT_EQ(arm.servo_cv({fast, adapters::SteadyClock::now()}), CommandStatus::kInvalid);
  const adapters::CommandCounters c = arm.command_counters();
  EXPECT_EQ(c.stale, 1u);
  EXPECT_EQ(c.invalid, 3u);
  EXPECT_EQ(c.accepted, 0u);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(sent_cp_.load(), 0);
  EXPECT_EQ(server_->stats().servo_cp + server_->stats().servo_jp + server_->stats().servo_cv, 0u);
}

TEST_F(DdsArmTest, ServoJpReachesTheRemoteArm) {
  serve();
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(
      wait_until([&] { return arm.measured_js().ok() && arm.operating_state().ok(); }, 20s));
  const Eigen::VectorXd q = kHome.array() - 0.02;
  ASSERT_EQ(arm.servo_jp({q, adapters::SteadyClock::now()}), CommandStatus::kAccepted);
  ASSERT_TRUE(wait_until([&] { return arm.measured_js().value.position.isApprox(q, 1e-12); }, 20s));
}

TEST_F(DdsArmTest, ACommandNobodyListensToIsNotSentAndCountedDisconnected) {
  // An arm that publishes its measured topics but does not subscribe servo_jp (the fixture's
  // subscriber listens to servo_cp only).
  DdsArm arm(participant_, options_);
  const std::string ns = "/" + options_.arm + "/";
  Publisher<JointState> js(participant_, ns + "measured_js");
  Publisher<OperatingState> state(participant_, ns + "operating_state");
  JointState m;
  m.name = {"a", "b", "c", "d", "e", "f"};
  m.position = kHome;
  OperatingState enabled;
  enabled.state = "ENABLED";
  ASSERT_TRUE(wait_until(
      [&] {
        m.header.stamp = enabled.header.stamp =
            ros_time(adapters::SteadyClock::now(), ClockPair::now());
        js.publish(m);
        state.publish(enabled);
        return arm.measured_js().ok() && arm.operating_state().ok();
      },
      20s));
  EXPECT_EQ(arm.servo_jp({kHome, adapters::SteadyClock::now()}), CommandStatus::kDisconnected);
  EXPECT_EQ(arm.stats().publish_failed, 1u);
  EXPECT_EQ(arm.command_counters().disconnected, 1u);
  EXPECT_EQ(arm.command_counters().accepted, 0u);
}

TEST_F(DdsArmTest, APrismaticJointIsMmHereAndMetresOnTheTopics) {
  // The RCM instrument: [pivot, pivot, insertion (mm), roll].
  const robot::SerialChain chain = robot::make_rcm_instrument(Eigen::Isometry3d::Identity());
  const std::vector<bool> prismatic{false, false, true, false};
  const Eigen::Vector4d q0(0.1, -0.2, 50.0, 0.3);
  adapters::SimulatedArmOptions o;
  o.initial_position = q0;
  o.max_joint_speed = 100.0;  // mm/s for the insertion
  sim_ = std::make_shared<adapters::SimulatedArm>(chain, o);
  DeviceServerOptions s;
  s.arm = options_.arm;
  s.prismatic_joints = prismatic;
  server_ = std::make_unique<DeviceServer>(participant_, sim_, s);
  options_.dof = 4;
  options_.prismatic_joints = prismatic;
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(wait_until([&] { return ready(arm); }, 20s));
  const Eigen::VectorXd on_topic = arm.proxy().latest_measured_js()->value.position;
  EXPECT_TRUE(on_topic.isApprox(Eigen::Vector4d(0.1, -0.2, 0.05, 0.3), 1e-15)) << on_topic;
  EXPECT_TRUE(arm.measured_js().value.position.isApprox(q0, 1e-15));
  EXPECT_TRUE(arm.measured_cp().value.isApprox(chain.forward_kinematics(q0), 1e-12));
  const Eigen::Vector4d q1(0.1, -0.2, 60.0, 0.3);
  ASSERT_EQ(arm.servo_jp({q1, adapters::SteadyClock::now()}), CommandStatus::kAccepted);
  ASSERT_TRUE(wait_until([&] { return sim_->setpoint_js().value.position.isApprox(q1); }, 20s));
  EXPECT_NEAR(sim_->setpoint_js().value.position(2), 60.0, 1e-12) << "mm at the arm";
}

TEST_F(DdsArmTest, ADisabledArmRefusesCommands) {
  serve(false);
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(wait_until([&] { return arm.operating_state().ok(); }, 20s));
  EXPECT_EQ(arm.operating_state().value.state, adapters::OperatingStateKind::kDisabled);
  EXPECT_EQ(arm.servo_cp(pose_now(arm.measured_cp().value)), CommandStatus::kNotEnabled);
  EXPECT_EQ(arm.command_counters().not_enabled, 1u);
}

TEST_F(DdsArmTest, AJointStateOfTheWrongLengthIsRefusedAndCounted) {
  serve();
  options_.dof = 5;
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(wait_until([&] { return arm.stats().wrong_dof >= 3; }, 20s));
  EXPECT_EQ(arm.measured_js().status, ReadStatus::kDisconnected);
  EXPECT_EQ(arm.measured_js().sequence, 0u);
}

TEST_F(DdsArmTest, AServerThatGoesAwayReadsStaleThenDisconnectedAndCommandsAreRefused) {
  serve();
  DdsArm arm(participant_, options_);
  ASSERT_TRUE(wait_until([&] { return ready(arm); }, 20s));
  server_.reset();  // no more samples
  const auto gone = adapters::SteadyClock::now();
  const adapters::SafetyOptions& safety = options_.safety;
  ASSERT_TRUE(wait_until([&] { return arm.measured_cp().status == ReadStatus::kStale; }, 5s));
  const auto stale_at = adapters::SteadyClock::now();
  ASSERT_TRUE(
      wait_until([&] { return arm.measured_cp().status == ReadStatus::kDisconnected; }, 5s));
  const auto disconnected_at = adapters::SteadyClock::now();
  // The age that counts is that of the last arrival, which came before `gone` (the server's
  // teardown can take a while on a loaded machine, so `gone` itself is only an upper bound).
  const auto last_arrival = arm.proxy().latest_measured_cp()->received_at;
  ASSERT_LE(last_arrival, gone);
  EXPECT_GE(stale_at - last_arrival, safety.stale_after);
  EXPECT_GE(disconnected_at - last_arrival, safety.disconnect_after);
  // Stale and disconnected no later than their thresholds after `gone` (plus the polling and
  // scheduling of a loaded machine).
  EXPECT_LE(stale_at - gone, safety.stale_after + 200ms);
  EXPECT_LE(disconnected_at - gone, safety.disconnect_after + 200ms);
  const int sent_before = sent_cp_.load();
  EXPECT_EQ(arm.servo_cp(pose_now(arm.measured_cp().value)), CommandStatus::kDisconnected);
  EXPECT_EQ(arm.command_counters().disconnected, 1u);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(sent_cp_.load(), sent_before) << "a refused command is never sent";
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

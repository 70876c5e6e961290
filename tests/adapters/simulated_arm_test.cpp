#include "onlinesurg/adapters/simulated_arm.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/robot/trocar.hpp"

namespace onlinesurg::adapters {
namespace {

using namespace std::chrono_literals;

/// Forward kinematics composed by hand from the DH links (independent of forward_kinematics()).
Eigen::Isometry3d dh_product(const robot::SerialChain& chain, const Eigen::VectorXd& q) {
  Eigen::Isometry3d T = chain.base();
  for (int i = 0; i < chain.dof(); ++i) {
    const robot::DhJoint& j = chain.joint(i);
    const double theta = j.theta + (j.type == robot::JointType::kRevolute ? q(i) : 0.0);
    const double d = j.d + (j.type == robot::JointType::kPrismatic ? q(i) : 0.0);
    Eigen::Isometry3d L = Eigen::Isometry3d::Identity();
    L.linear() = (Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    L.translation() << j.a * std::cos(theta), j.a * std::sin(theta), d;
    T = T * L;
  }
  return T * chain.tool();
}

TEST(SimulatedArm, MeasuredCpIsTheChainsForwardKinematicsOfMeasuredJs) {
  auto clock = std::make_shared<ManualClock>();
  const Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.1, -0.4, 0.3, 0.2, -0.5, 0.7).finished();
  SimulatedArm arm(robot::six_axis_arm(), {.initial_position = q0}, clock);
  const Eigen::VectorXd target = q0.array() + 0.3;
  ASSERT_EQ(arm.servo_jp({target, clock->now()}), CommandStatus::kAccepted);
  for (int k = 0; k < 30; ++k) {  // through the motion and after it
    clock->advance(10ms);
    const Sample<JointState> js = arm.measured_js();
    const Sample<Eigen::Isometry3d> cp = arm.measured_cp();
    ASSERT_EQ(js.stamp, cp.stamp);
    EXPECT_TRUE(cp.value.isApprox(dh_product(arm.chain(), js.value.position), 1e-12)) << k;
    EXPECT_TRUE(cp.value.isApprox(arm.chain().forward_kinematics(js.value.position), 1e-15));
  }
  EXPECT_TRUE(arm.measured_js().value.position.isApprox(target, 1e-15));
  EXPECT_TRUE(arm.setpoint_cp().value.isApprox(dh_product(arm.chain(), target), 1e-12));
}

TEST(SimulatedArm, ServoJpIsRateLimited) {
  auto clock = std::make_shared<ManualClock>();
  SimulatedArm arm(robot::six_axis_arm(), {.max_joint_speed = 2.0}, clock);
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(6, 1.0);
  ASSERT_EQ(arm.servo_jp({target, clock->now()}), CommandStatus::kAccepted);
  clock->advance(100ms);
  const Sample<JointState> js = arm.measured_js();
  // 2 rad/s for 0.1 s: 0.2 rad of the 1 rad step, at 2 rad/s.
  EXPECT_TRUE(js.value.position.isApprox(Eigen::VectorXd::Constant(6, 0.2), 1e-12));
  EXPECT_TRUE(js.value.velocity.isApprox(Eigen::VectorXd::Constant(6, 2.0), 1e-9));
  EXPECT_EQ(js.status, ReadStatus::kOk);
  const std::uint64_t seq = js.sequence;
  EXPECT_EQ(arm.measured_js().sequence, seq) << "no time passed: the same sample";
  clock->advance(1ms);
  EXPECT_EQ(arm.measured_js().sequence, seq + 1);
  EXPECT_TRUE(arm.setpoint_js().value.position.isApprox(target));
}

TEST(SimulatedArm, ServoCvMovesTheToolAndStopsAtTheCommandTimeout) {
  auto clock = std::make_shared<ManualClock>();
  const Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();
  SimulatedArm arm(robot::six_axis_arm(), {.initial_position = q0}, clock);
  const Eigen::Vector3d p0 = arm.measured_cp().value.translation();
  Vector6d twist = Vector6d::Zero();
  twist(0) = 10.0;  // 10 mm/s along world x, no rotation
  ASSERT_EQ(arm.servo_cv({twist, clock->now()}), CommandStatus::kAccepted);
  clock->advance(20ms);
  const Sample<Vector6d> cv = arm.measured_cv();
  EXPECT_NEAR(cv.value(0), 10.0, 1e-3);
  EXPECT_NEAR(cv.value.tail<5>().norm(), 0.0, 1e-3);
  clock->advance(500ms);  // the command acted for command_timeout = 50 ms only
  const Eigen::Vector3d p1 = arm.measured_cp().value.translation();
  EXPECT_NEAR((p1 - p0).x(), 10.0 * 0.05, 1e-3);
  EXPECT_NEAR((p1 - p0).tail<2>().norm(), 0.0, 1e-3);
  EXPECT_NEAR(arm.measured_cv().value.norm(), 0.0, 1e-12) << "stopped";
}

TEST(SimulatedArm, ServoCpReachesAPoseAndRefusesAnUnreachableOne) {
  auto clock = std::make_shared<ManualClock>();
  const Eigen::VectorXd q0 = (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();
  SimulatedArm arm(robot::six_axis_arm(), {.initial_position = q0}, clock);
  Eigen::Isometry3d target = arm.measured_cp().value;
  target.translation() += Eigen::Vector3d(5.0, -3.0, 2.0);
  ASSERT_EQ(arm.servo_cp({target, clock->now()}), CommandStatus::kAccepted);
  clock->advance(2s);
  EXPECT_TRUE(arm.measured_cp().value.isApprox(target, 1e-9));
  Eigen::Isometry3d far = target;
  far.translation() *= 9.0;  // far outside the workspace (still under max_position_mm)
  ASSERT_LT(far.translation().norm(), 1e4);
  EXPECT_EQ(arm.servo_cp({far, clock->now()}), CommandStatus::kInvalid);
  const CommandCounters c = arm.command_counters();
  EXPECT_EQ(c.accepted, 1u);
  EXPECT_EQ(c.invalid, 1u);
}

TEST(SimulatedArm, ServoCpOnAnRcmInstrumentWithItsOwnInverseKinematics) {
  auto clock = std::make_shared<ManualClock>();
  const Eigen::Isometry3d T_world_rcm(Eigen::Translation3d(10.0, -5.0, 40.0));
  SimulatedArmOptions o;
  o.initial_position = (Eigen::VectorXd(4) << 0.0, 0.0, 60.0, 0.0).finished();
  o.max_joint_speed = 100.0;  // rad/s and mm/s: the insertion moves fast enough
  o.inverse_kinematics = [](const robot::SerialChain& chain, const Eigen::Isometry3d& target,
                            const robot::JointVector&) {
    return robot::rcm_inverse_kinematics(chain, target.translation(), 0.0);
  };
  SimulatedArm arm(robot::make_rcm_instrument(T_world_rcm), o, clock);
  const Eigen::VectorXd q_star = (Eigen::VectorXd(4) << 0.2, -0.15, 80.0, 0.0).finished();
  const Eigen::Isometry3d target = dh_product(arm.chain(), q_star);
  ASSERT_EQ(arm.servo_cp({target, clock->now()}), CommandStatus::kAccepted);
  clock->advance(1s);
  const Sample<Eigen::Isometry3d> cp = arm.measured_cp();
  EXPECT_NEAR((cp.value.translation() - target.translation()).norm(), 0.0, 1e-9);
  // Every configuration keeps the trocar point on the shaft axis (the RCM).
  EXPECT_NEAR(robot::rcm_distance(cp.value, T_world_rcm.translation()), 0.0, 1e-9);
}

TEST(SimulatedArm, DisabledArmRefusesCommandsAndReportsItsState) {
  auto clock = std::make_shared<ManualClock>();
  SimulatedArm arm(robot::make_rcm_instrument(Eigen::Isometry3d::Identity()),
                   {.name = "PSM2", .start_enabled = false}, clock);
  EXPECT_EQ(arm.name(), "PSM2");
  EXPECT_EQ(arm.dof(), 4);
  EXPECT_EQ(arm.operating_state().value.state, OperatingStateKind::kDisabled);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(4);
  q(2) = 50.0;  // insertion, mm
  EXPECT_EQ(arm.servo_jp({q, clock->now()}), CommandStatus::kNotEnabled);
  EXPECT_EQ(arm.state_command(StateCommand::kEnable), CommandStatus::kAccepted);
  EXPECT_STREQ(to_string(arm.operating_state().value.state), "ENABLED");
  q(2) = 1000.0;  // beyond the instrument's insertion limit (300 mm)
  EXPECT_EQ(arm.servo_jp({q, clock->now()}), CommandStatus::kInvalid);
  EXPECT_EQ(arm.command_counters().not_enabled, 1u);
}

TEST(SimulatedArm, RefusesAnInitialPositionOfTheWrongSize) {
  const SimulatedArmOptions o{.initial_position = Eigen::VectorXd::Zero(3)};
  EXPECT_THROW(SimulatedArm(robot::six_axis_arm(), o), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::adapters

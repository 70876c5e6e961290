#include "onlinesurg/robot/serial_chain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::robot {
namespace {

constexpr double kPi = std::numbers::pi;

SerialChain planar_two_link(double l1, double l2) {
  return SerialChain({DhJoint{.a = l1}, DhJoint{.a = l2}});
}

/// A 6-joint arm with a prismatic joint, an offset base and a tool: exercises every code path.
SerialChain mixed_arm() {
  Eigen::Isometry3d base = make_transform(rotation_from_rodrigues(Eigen::Vector3d(0.1, -0.2, 0.3)),
                                          Eigen::Vector3d(10, -20, 30));
  Eigen::Isometry3d tool = make_transform(rotation_from_rodrigues(Eigen::Vector3d(0.0, 0.4, 0.0)),
                                          Eigen::Vector3d(0, 5, 40));
  return SerialChain({DhJoint{.alpha = kPi / 2, .d = 100}, DhJoint{.a = 200},
                      DhJoint{.type = JointType::kPrismatic, .alpha = -kPi / 2},
                      DhJoint{.alpha = kPi / 2, .d = 50}, DhJoint{.alpha = -kPi / 2, .theta = 0.3},
                      DhJoint{.a = 7, .d = 20}},
                     base, tool);
}

TEST(SerialChain, PlanarTwoLinkMatchesClosedForm) {
  const SerialChain chain = planar_two_link(300.0, 200.0);
  JointVector q(2);
  q << 0.4, -1.1;
  const Eigen::Vector3d p = chain.forward_kinematics(q).translation();
  EXPECT_NEAR(p.x(), 300 * std::cos(0.4) + 200 * std::cos(0.4 - 1.1), 1e-12);
  EXPECT_NEAR(p.y(), 300 * std::sin(0.4) + 200 * std::sin(0.4 - 1.1), 1e-12);
  EXPECT_NEAR(p.z(), 0.0, 1e-12);
  // Closed-form planar Jacobian.
  const Jacobian J = chain.jacobian_world(q);
  EXPECT_NEAR(J(0, 0), -300 * std::sin(0.4) - 200 * std::sin(-0.7), 1e-12);
  EXPECT_NEAR(J(1, 1), 200 * std::cos(-0.7), 1e-12);
  EXPECT_NEAR(J(5, 0), 1.0, 1e-15);
  EXPECT_NEAR(J(5, 1), 1.0, 1e-15);
}

TEST(SerialChain, JacobianMatchesFiniteDifferences) {
  const SerialChain chain = mixed_arm();
  Random rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    JointVector q(6);
    for (int i = 0; i < 6; ++i) q(i) = rng.uniform(-1.5, 1.5) * (i == 2 ? 50.0 : 1.0);
    const Jacobian J = chain.jacobian_world(q);
    const Eigen::Isometry3d T0 = chain.forward_kinematics(q);
    for (int i = 0; i < 6; ++i) {
      const double h = 1e-6;
      JointVector qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const Eigen::Isometry3d Tp = chain.forward_kinematics(qp), Tm = chain.forward_kinematics(qm);
      const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
      // ω from the rotation difference: skew(ω) ≈ Ṙ Rᵀ.
      const Eigen::Matrix3d W = (Tp.linear() - Tm.linear()) / (2 * h) * T0.linear().transpose();
      const Eigen::Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_LT((J.col(i).head<3>() - v).norm(), 1e-5 * (1 + v.norm())) << "joint " << i;
      EXPECT_LT((J.col(i).tail<3>() - w).norm(), 1e-6) << "joint " << i;
    }
  }
}

TEST(SerialChain, ToolJacobianIsWorldJacobianRotated) {
  const SerialChain chain = mixed_arm();
  JointVector q(6);
  q << 0.1, 0.2, 30, -0.4, 0.5, 0.6;
  const Eigen::Matrix3d R = chain.forward_kinematics(q).linear();
  const Jacobian Jw = chain.jacobian_world(q), Jt = chain.jacobian_tool(q);
  EXPECT_LT((R * Jt.topRows<3>() - Jw.topRows<3>()).norm(), 1e-9);
  EXPECT_LT((R * Jt.bottomRows<3>() - Jw.bottomRows<3>()).norm(), 1e-12);
}

TEST(SerialChain, JointRatesReproduceReachableTwist) {
  const SerialChain chain = mixed_arm();
  JointVector q(6);
  q << 0.3, -0.2, 40, 0.7, -0.5, 0.2;
  const Jacobian J = chain.jacobian_world(q);
  JointVector qdot(6);
  qdot << 0.01, -0.02, 0.5, 0.03, 0.04, -0.05;
  const Vector6d twist = J * qdot;
  EXPECT_LT((joint_rates(J, twist) - qdot).norm(), 1e-9);
  // Damped: smaller norm, still close for small damping.
  const JointVector damped = joint_rates(J, twist, 1e-3);
  EXPECT_LT((J * damped - twist).norm(), 1e-3 * twist.norm());
  EXPECT_THROW((void)joint_rates(J, twist, -1.0), InvalidArgument);
}

TEST(SerialChain, RejectsBadInput) {
  const SerialChain chain = planar_two_link(1, 1);
  JointVector q3(3);
  q3.setZero();
  EXPECT_THROW((void)chain.forward_kinematics(q3), InvalidArgument);
  JointVector qn(2);
  qn << 0.0, std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)chain.jacobian_world(qn), InvalidArgument);
  EXPECT_THROW(SerialChain(std::span<const DhJoint>{}), InvalidArgument);
  EXPECT_THROW(SerialChain({DhJoint{.a = std::numeric_limits<double>::infinity()}}),
               InvalidArgument);
  EXPECT_THROW(SerialChain({DhJoint{.lower = 1.0, .upper = 0.0}}), InvalidArgument);
  EXPECT_THROW((void)chain.joint(2), InvalidArgument);
}

TEST(SerialChain, ClampRespectsLimits) {
  const SerialChain chain({DhJoint{.lower = -1, .upper = 1},
                           DhJoint{.type = JointType::kPrismatic, .lower = 0, .upper = 5}});
  JointVector q(2);
  q << 2.0, -3.0;
  const JointVector c = chain.clamp(q);
  EXPECT_EQ(c(0), 1.0);
  EXPECT_EQ(c(1), 0.0);
}

}  // namespace
}  // namespace onlinesurg::robot

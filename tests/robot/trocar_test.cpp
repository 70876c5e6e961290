#include "onlinesurg/robot/trocar.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::robot {
namespace {

Eigen::Isometry3d some_rcm() {
  return make_transform(rotation_from_rodrigues(Eigen::Vector3d(0.3, 0.2, -0.1)),
                        Eigen::Vector3d(100, 50, -20));
}

TEST(Trocar, ConstrainedTwistHasNoLateralVelocityAtTrocar) {
  // Independent reference: rigid-body velocity of the point P = E − d·z_E, v_P = v_E + ω × (P − E).
  const double d = 80.0;
  const Eigen::Vector3d v(3.0, -2.0, 1.5);
  const auto twist = trocar_constrained_twist(v, 0.2, d);
  ASSERT_TRUE(twist.has_value());
  const Eigen::Vector3d w = twist->tail<3>();
  const Eigen::Vector3d v_P = v + w.cross(Eigen::Vector3d(0, 0, -d));
  EXPECT_NEAR(v_P.x(), 0.0, 1e-12);
  EXPECT_NEAR(v_P.y(), 0.0, 1e-12);
  EXPECT_NEAR(v_P.z(), v.z(), 1e-12);
  // (4.16): the same through the twist transform.
  const Vector6d twist_P = trocar_twist_transform(d) * *twist;
  EXPECT_LT((twist_P.head<3>() - v_P).norm(), 1e-12);
  EXPECT_DOUBLE_EQ((*twist)(3), -v.y() / d);  // ERRATA (4.18)
  EXPECT_DOUBLE_EQ((*twist)(4), v.x() / d);
}

TEST(Trocar, ConstrainedTwistRejectsZeroDepthAndNaN) {
  EXPECT_FALSE(trocar_constrained_twist({1, 0, 0}, 0, 0.0).has_value());
  EXPECT_FALSE(trocar_constrained_twist({1, 0, 0}, 0, -5.0).has_value());
  EXPECT_FALSE(trocar_constrained_twist({std::numeric_limits<double>::quiet_NaN(), 0, 0}, 0, 10)
                   .has_value());
  EXPECT_FALSE(
      trocar_constrained_twist({1, 0, 0}, 0, std::numeric_limits<double>::infinity()).has_value());
}

TEST(TrocarProperty, ConstrainedTwistIsFiniteAndBoundedOrRefused) {
  constexpr double kMax = std::numeric_limits<double>::max();
  const double hostile[] = {
      std::numeric_limits<double>::quiet_NaN(), 1e300, -1e300, kMax, 0.0, 1e-300, 1e-3, -1.0};
  Random rng(1411);
  for (int k = 0; k < 100000; ++k) {
    Eigen::Vector3d v(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
    if (rng.uniform() < 0.2) v(static_cast<int>(rng.index(3))) = hostile[rng.index(8)];
    const double d = rng.uniform() < 0.3 ? hostile[rng.index(8)] : rng.uniform(0, 200);
    const double min_depth = rng.uniform() < 0.5 ? 1e-3 : 1.0;
    const auto twist = trocar_constrained_twist(v, 0.1, d, min_depth);
    if (!twist) continue;
    ASSERT_TRUE(twist->allFinite()) << k;
    ASSERT_GT(d, min_depth);
    ASSERT_LE(twist->segment<2>(3).norm(), v.head<2>().norm() / min_depth * (1 + 1e-12)) << k;
  }
  // Regression: v/d overflowed to inf just above the minimum depth.
  EXPECT_FALSE(trocar_constrained_twist({1e306, 0, 0}, 0, 2e-3).has_value());
  // Zero insertion depth: refused.
  EXPECT_FALSE(trocar_constrained_twist({1, 0, 0}, 0, 0.0, 0.0).has_value());
}

TEST(RcmInstrument, InverseKinematicsRefusesUnreachableTips) {
  const SerialChain chain = make_rcm_instrument(some_rcm());
  constexpr double kMax = std::numeric_limits<double>::max();
  // Regression: a tip whose distance overflowed gave an infinite insertion joint.
  EXPECT_FALSE(rcm_inverse_kinematics(chain, {kMax, kMax, 0}).has_value());
  EXPECT_FALSE(rcm_inverse_kinematics(chain, some_rcm().translation()).has_value());
  const auto q = rcm_inverse_kinematics(chain, some_rcm() * Eigen::Vector3d(1, 2, 50));
  ASSERT_TRUE(q.has_value());
  EXPECT_TRUE(q->allFinite());
}

TEST(Trocar, DepthAndRcmDistanceOfKnownPose) {
  const Eigen::Vector3d trocar(1, 2, 3);
  Eigen::Isometry3d T =
      make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1 + 0.5, 2, 3 + 40));
  EXPECT_NEAR(insertion_depth(T, trocar), 40.0, 1e-12);
  EXPECT_NEAR(rcm_distance(T, trocar), 0.5, 1e-12);
}

TEST(RcmInstrument, KeepsTrocarPointForAnyJoints) {
  const Eigen::Isometry3d T_world_rcm = some_rcm();
  const SerialChain chain = make_rcm_instrument(T_world_rcm);
  ASSERT_EQ(chain.dof(), 4);
  Random rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    JointVector q(4);
    q << rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(10, 200), rng.uniform(-3, 3);
    const Eigen::Isometry3d T = chain.forward_kinematics(q);
    EXPECT_LT(rcm_distance(T, T_world_rcm.translation()), 1e-9);
    EXPECT_NEAR(insertion_depth(T, T_world_rcm.translation()), q(2), 1e-9);
  }
  JointVector zero = JointVector::Zero(4);
  zero(2) = 50;
  const Eigen::Isometry3d T0 = chain.forward_kinematics(zero);
  EXPECT_LT((T0.linear() - T_world_rcm.linear()).norm(),
            1e-12);  // aligned with the RCM frame at q = 0
}

TEST(RcmInstrument, ConstrainedTwistIsRealisableAndFreeTwistIsNot) {
  const SerialChain chain = make_rcm_instrument(some_rcm());
  JointVector q(4);
  q << 0.2, -0.3, 70, 0.5;
  const Jacobian J = chain.jacobian_tool(q);  // twists of E in E
  const auto twist = trocar_constrained_twist({2.0, -1.0, 0.5}, 0.1, q(2));
  ASSERT_TRUE(twist.has_value());
  EXPECT_LT((J * joint_rates(J, *twist) - *twist).norm(), 1e-9);
  Vector6d free_twist = *twist;
  free_twist(3) = 0.0;  // violates (4.18)
  EXPECT_GT((J * joint_rates(J, free_twist) - free_twist).norm(), 1e-3);
}

TEST(RcmInstrument, InverseKinematicsRoundTrip) {
  const SerialChain chain = make_rcm_instrument(some_rcm());
  Random rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    JointVector q(4);
    q << rng.uniform(-2, 2), rng.uniform(-1.2, 1.2), rng.uniform(10, 200), 0.3;
    const Eigen::Vector3d tip = chain.forward_kinematics(q).translation();
    const auto back = rcm_inverse_kinematics(chain, tip, 0.3);
    ASSERT_TRUE(back.has_value());
    EXPECT_LT((chain.forward_kinematics(*back).translation() - tip).norm(), 1e-9);
  }
  EXPECT_FALSE(rcm_inverse_kinematics(chain, some_rcm().translation()).has_value());
}

TEST(RcmInstrument, WristChainJacobianMatchesFiniteDifferences) {
  const SerialChain chain =
      make_rcm_instrument(some_rcm(), {.wrist_length_mm = 9.0, .jaw_length_mm = 10.0}, true);
  ASSERT_EQ(chain.dof(), 6);
  JointVector q(6);
  q << 0.2, -0.3, 70, 0.5, 0.4, -0.6;
  const Jacobian J = chain.jacobian_world(q);
  for (int i = 0; i < 6; ++i) {
    JointVector qp = q, qm = q;
    qp(i) += 1e-6;
    qm(i) -= 1e-6;
    const Eigen::Vector3d v =
        (chain.forward_kinematics(qp).translation() - chain.forward_kinematics(qm).translation()) /
        2e-6;
    EXPECT_LT((J.col(i).head<3>() - v).norm(), 1e-5);
  }
  // The shaft still passes through the trocar: frame 4 is the shaft end.
  EXPECT_LT(rcm_distance(chain.frame(q, 3), some_rcm().translation()), 1e-9);
  EXPECT_THROW((void)make_rcm_instrument(some_rcm(), {.min_depth_mm = 0.0}), InvalidArgument);
}

TEST(RcmFrameTowards, PutsTheOriginAtTheTrocarAndZTowardsThePoint) {
  const Eigen::Vector3d trocar(10, -5, 20), towards(13, -1, 32);
  const Eigen::Isometry3d T = rcm_frame_towards(trocar, towards);
  EXPECT_TRUE(T.translation().isApprox(trocar));
  EXPECT_TRUE(T.linear().col(2).isApprox((towards - trocar).normalized()));
  EXPECT_NEAR((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
  EXPECT_NEAR(T.linear().col(0).dot(Eigen::Vector3d::UnitY()), 0.0, 1e-12);
  // The RCM chain built on it has its shaft end on the line through both points.
  const SerialChain chain = make_rcm_instrument(T);
  const auto q = rcm_inverse_kinematics(chain, towards);
  ASSERT_TRUE(q.has_value());
  EXPECT_LT((chain.forward_kinematics(*q).translation() - towards).norm(), 1e-9);
}

TEST(RcmFrameTowards, ShaftAlongWorldYStillGivesARotation) {
  const Eigen::Isometry3d T = rcm_frame_towards({0, 0, 0}, {0, 7, 0});
  EXPECT_TRUE(T.linear().col(2).isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
}

TEST(RcmFrameTowards, RefusesCoincidentOrNonFinitePoints) {
  EXPECT_THROW((void)rcm_frame_towards({1, 2, 3}, {1, 2, 3}), InvalidArgument);
  EXPECT_THROW((void)rcm_frame_towards({std::numeric_limits<double>::quiet_NaN(), 0, 0}, {1, 2, 3}),
               InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::robot

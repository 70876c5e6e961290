#include "onlinesurg/robot/arm.hpp"

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/testing/arms.hpp"

namespace onlinesurg::robot {
namespace {

constexpr double kPi = std::numbers::pi;

using testing::hand_composed_puma;
using testing::random_q;
using testing::translation;

TEST(SixAxisArm, MatchesHandComposedDhProductAndClosedFormZeroPose) {
  const Eigen::Isometry3d tool = translation(0, 0, 80);
  const SerialChain arm = six_axis_arm(tool);
  // q = 0: every link twist cancels (R = I); p = (a2 + a3, −d3, d4) + tool, the PUMA "qz" pose.
  const Eigen::Isometry3d T0 = arm.forward_kinematics(JointVector::Zero(6));
  EXPECT_LT((T0.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((T0.translation() - Eigen::Vector3d(452.1, -150.05, 431.8 + 80.0)).norm(), 1e-9);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = random_q(rng, 6, kPi);
    const Eigen::Isometry3d expected = hand_composed_puma(q, tool);
    EXPECT_LT((arm.forward_kinematics(q).matrix() - expected.matrix()).norm(), 1e-9) << trial;
  }
}

TEST(ArmInverseKinematics, ReachesPoseFromNearbySeedAndFailsOutOfReach) {
  const SerialChain arm = six_axis_arm(translation(0, 0, 80));
  std::mt19937 rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    JointVector q(6);
    q << 0.0, kPi / 4, kPi, 0.0, kPi / 4, 0.0;
    q += random_q(rng, 6, 0.4);
    const Eigen::Isometry3d target = arm.forward_kinematics(q);
    const auto sol = arm_inverse_kinematics(arm, target, q + random_q(rng, 6, 0.15));
    ASSERT_TRUE(sol) << trial;
    const Eigen::Isometry3d T = arm.forward_kinematics(*sol);
    EXPECT_LT((T.translation() - target.translation()).norm(), 1e-8);
    EXPECT_LT((T.linear() - target.linear()).norm(), 1e-9);
  }
  const Eigen::Isometry3d far = translation(3000, 0, 0);
  JointVector seed = JointVector::Zero(6);
  EXPECT_FALSE(arm_inverse_kinematics(arm, far, seed, 100));
  EXPECT_THROW((void)arm_inverse_kinematics(arm, far, JointVector::Zero(3)), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::robot

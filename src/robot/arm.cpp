#include "onlinesurg/robot/arm.hpp"

#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::robot {

SerialChain six_axis_arm(const Eigen::Isometry3d& T_flange_tool) {
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  // PUMA 560 standard DH (Corke), metres → mm.
  const DhJoint joints[] = {
      {.type = JointType::kRevolute, .a = 0.0, .alpha = kHalfPi, .d = 0.0},
      {.type = JointType::kRevolute, .a = 431.8, .alpha = 0.0, .d = 0.0},
      {.type = JointType::kRevolute, .a = 20.3, .alpha = -kHalfPi, .d = 150.05},
      {.type = JointType::kRevolute, .a = 0.0, .alpha = kHalfPi, .d = 431.8},
      {.type = JointType::kRevolute, .a = 0.0, .alpha = -kHalfPi, .d = 0.0},
      {.type = JointType::kRevolute, .a = 0.0, .alpha = 0.0, .d = 0.0},
  };
  return SerialChain(std::span<const DhJoint>(joints, 6), Eigen::Isometry3d::Identity(),
                     T_flange_tool);
}

std::optional<JointVector> arm_inverse_kinematics(const SerialChain& chain,
                                                  const Eigen::Isometry3d& target,
                                                  const JointVector& seed, int max_iterations) {
  check_argument(seed.size() == chain.dof(), "arm_inverse_kinematics: seed has ", seed.size(),
                 " values, the chain ", chain.dof(), " joints");
  check_argument(max_iterations >= 1, "arm_inverse_kinematics: max_iterations must be >= 1");
  if (!seed.allFinite() || !target.matrix().allFinite()) return std::nullopt;
  JointVector q = seed;
  for (int it = 0; it < max_iterations; ++it) {
    const Eigen::Isometry3d T = chain.forward_kinematics(q);
    Vector6d e;
    e.head<3>() = target.translation() - T.translation();
    e.tail<3>() = rodrigues_from_rotation(target.linear() * T.linear().transpose());
    if (e.head<3>().norm() < 1e-9 && e.tail<3>().norm() < 1e-9) return q;
    JointVector dq = joint_rates(chain.jacobian_world(q), e, 1e-4);
    const double step = dq.norm();
    if (step > 0.3) dq *= 0.3 / step;  // trust region against wild steps far from the solution
    q += dq;
  }
  return std::nullopt;
}

}  // namespace onlinesurg::robot

#include "onlinesurg/robot/serial_chain.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::robot {

bool DhJoint::is_valid(std::string* why) const {
  if (!(std::isfinite(a) && std::isfinite(alpha) && std::isfinite(d) && std::isfinite(theta))) {
    return invalid(why, "DH parameters must be finite");
  }
  if (std::isnan(lower) || std::isnan(upper) || !(lower <= upper)) {
    return invalid(why, detail::concat("joint limits must satisfy lower <= upper, got [", lower,
                                       ", ", upper, "]"));
  }
  return true;
}

SerialChain::SerialChain(std::span<const DhJoint> joints, const Eigen::Isometry3d& T_world_base,
                         const Eigen::Isometry3d& T_last_tool)
    : T_world_base_(T_world_base), T_last_tool_(T_last_tool) {
  check_argument(!joints.empty() && joints.size() <= static_cast<std::size_t>(kMaxJoints),
                 "SerialChain: needs 1..", kMaxJoints, " joints, got ", joints.size());
  check_argument(T_world_base.matrix().allFinite() && T_last_tool.matrix().allFinite(),
                 "SerialChain: base and tool transforms must be finite");
  for (std::size_t i = 0; i < joints.size(); ++i) {
    std::string why;
    check_argument(joints[i].is_valid(&why), "SerialChain: joint ", i, ": ", why);
    joints_[i] = joints[i];
  }
  dof_ = static_cast<int>(joints.size());
}

SerialChain::SerialChain(std::initializer_list<DhJoint> joints,
                         const Eigen::Isometry3d& T_world_base,
                         const Eigen::Isometry3d& T_last_tool)
    : SerialChain(std::span<const DhJoint>(joints.begin(), joints.size()), T_world_base,
                  T_last_tool) {}

const DhJoint& SerialChain::joint(int i) const {
  check_argument(i >= 0 && i < dof_, "SerialChain::joint: index ", i, " out of range [0, ", dof_,
                 ")");
  return joints_[static_cast<std::size_t>(i)];
}

Eigen::Isometry3d SerialChain::link_transform(const DhJoint& joint, double q) {
  const double theta = joint.theta + (joint.type == JointType::kRevolute ? q : 0.0);
  const double d = joint.d + (joint.type == JointType::kPrismatic ? q : 0.0);
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(joint.alpha), sa = std::sin(joint.alpha);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca;
  T.translation() << joint.a * ct, joint.a * st, d;
  return T;
}

void SerialChain::check_q(const JointVector& q) const {
  check_argument(q.size() == dof_, "SerialChain: expected ", dof_, " joint values, got ", q.size());
  check_argument(q.allFinite(), "SerialChain: joint values must be finite");
}

Eigen::Isometry3d SerialChain::frame(const JointVector& q, int k) const {
  check_q(q);
  check_argument(k >= 0 && k <= dof_, "SerialChain::frame: index ", k, " out of range [0, ", dof_,
                 "]");
  Eigen::Isometry3d T = T_world_base_;
  for (int i = 0; i < k; ++i) T = T * link_transform(joints_[static_cast<std::size_t>(i)], q(i));
  return T;
}

Eigen::Isometry3d SerialChain::forward_kinematics(const JointVector& q) const {
  return frame(q, dof_) * T_last_tool_;
}

Jacobian SerialChain::jacobian_world(const JointVector& q) const {
  check_q(q);
  std::array<Eigen::Isometry3d, kMaxJoints + 1> frames;
  frames[0] = T_world_base_;
  for (int i = 0; i < dof_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    frames[k + 1] = frames[k] * link_transform(joints_[k], q(i));
  }
  const Eigen::Vector3d o_tool =
      (frames[static_cast<std::size_t>(dof_)] * T_last_tool_).translation();
  Jacobian J(6, dof_);
  for (int i = 0; i < dof_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3d z = frames[k].linear().col(2);
    if (joints_[k].type == JointType::kRevolute) {
      J.col(i) << z.cross(o_tool - frames[k].translation()), z;
    } else {
      J.col(i) << z, Eigen::Vector3d::Zero();
    }
  }
  return J;
}

Jacobian SerialChain::jacobian_tool(const JointVector& q) const {
  Jacobian J = jacobian_world(q);
  const Eigen::Matrix3d Rt = forward_kinematics(q).linear().transpose();
  J.topRows<3>() = (Rt * J.topRows<3>()).eval();
  J.bottomRows<3>() = (Rt * J.bottomRows<3>()).eval();
  return J;
}

JointVector SerialChain::clamp(const JointVector& q) const {
  check_argument(q.size() == dof_, "SerialChain::clamp: expected ", dof_, " joint values, got ",
                 q.size());
  JointVector out = q;
  for (int i = 0; i < dof_; ++i) {
    const DhJoint& j = joints_[static_cast<std::size_t>(i)];
    out(i) = std::clamp(q(i), j.lower, j.upper);
  }
  return out;
}

JointVector joint_rates(const Jacobian& J, const Vector6d& twist, double damping) {
  check_argument(damping >= 0.0 && std::isfinite(damping),
                 "joint_rates: damping must be >= 0, got ", damping);
  if (damping > 0.0) {
    const Matrix6d A = J * J.transpose() + damping * damping * Matrix6d::Identity();
    return J.transpose() * A.ldlt().solve(twist);
  }
  const Eigen::CompleteOrthogonalDecomposition<Jacobian> cod(J);
  return cod.solve(twist);
}

}  // namespace onlinesurg::robot

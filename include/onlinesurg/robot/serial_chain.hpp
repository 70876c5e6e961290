#pragma once
/// Serial-chain kinematics with standard Denavit–Hartenberg parameters: forward kinematics and
/// the geometric Jacobian (dissertation (4.26) uses it to map a velocity screw onto joint rates).
///
/// Convention: link i maps frame i−1 to frame i as Rz(θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i); a revolute
/// joint adds q_i to θ_i, a prismatic joint adds q_i to d_i. Lengths in mm, angles in rad.
/// Twists are [v; ω] (linear first, core/se3.hpp).
///
/// Real-time: joint vectors and Jacobians have a fixed capacity (kMaxJoints) and live on the stack;
/// forward_kinematics() and jacobian() allocate nothing. Thread safety: a chain is an immutable
/// value, safe for concurrent reads.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <initializer_list>
#include <span>
#include <string>

#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::robot {

/// Largest number of joints a chain may have (fixed capacity, no heap).
inline constexpr int kMaxJoints = 8;

/// Joint values (rad or mm), at most kMaxJoints entries, never heap allocated.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
/// 6×n geometric Jacobian, rows [v; ω], at most kMaxJoints columns, never heap allocated.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxJoints>;

enum class JointType { kRevolute, kPrismatic };

/// One link in standard DH form; `offset` is added to the joint variable (θ or d).
struct DhJoint {
  JointType type = JointType::kRevolute;
  double a = 0.0;       ///< link length along x_i, mm
  double alpha = 0.0;   ///< link twist about x_i, rad
  double d = 0.0;       ///< link offset along z_{i-1}, mm (prismatic: added to q)
  double theta = 0.0;   ///< joint angle about z_{i-1}, rad (revolute: added to q)
  double lower = -1e9;  ///< joint limit (rad or mm), used by clamp()
  double upper = 1e9;   ///< joint limit (rad or mm), used by clamp()

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A serial manipulator: base pose, DH links, fixed tool transform.
class SerialChain {
 public:
  /// Throws InvalidArgument for 0 or more than kMaxJoints joints, or non-finite parameters.
  SerialChain(std::span<const DhJoint> joints,
              const Eigen::Isometry3d& T_world_base = Eigen::Isometry3d::Identity(),
              const Eigen::Isometry3d& T_last_tool = Eigen::Isometry3d::Identity());
  SerialChain(std::initializer_list<DhJoint> joints,
              const Eigen::Isometry3d& T_world_base = Eigen::Isometry3d::Identity(),
              const Eigen::Isometry3d& T_last_tool = Eigen::Isometry3d::Identity());

  [[nodiscard]] int dof() const noexcept { return dof_; }
  [[nodiscard]] const DhJoint& joint(int i) const;
  [[nodiscard]] const Eigen::Isometry3d& base() const noexcept { return T_world_base_; }
  [[nodiscard]] const Eigen::Isometry3d& tool() const noexcept { return T_last_tool_; }

  /// Transform of one DH link, frame i−1 → frame i, for joint value q.
  [[nodiscard]] static Eigen::Isometry3d link_transform(const DhJoint& joint, double q);

  /// Tool pose T_world_tool(q). Throws InvalidArgument when q.size() != dof() or q is not finite.
  [[nodiscard]] Eigen::Isometry3d forward_kinematics(const JointVector& q) const;
  /// Pose of DH frame `k` (0 = base, dof() = last link, before the tool transform).
  [[nodiscard]] Eigen::Isometry3d frame(const JointVector& q, int k) const;

  /// Geometric Jacobian at the tool origin, expressed in the world frame:
  /// [v; ω]_world = J q̇; column i is [z×(o_tool−o); z] (revolute) or [z; 0] (prismatic).
  [[nodiscard]] Jacobian jacobian_world(const JointVector& q) const;
  /// The same twist expressed in the tool frame (R_toolᵀ applied to both halves).
  [[nodiscard]] Jacobian jacobian_tool(const JointVector& q) const;

  /// q clamped into each joint's [lower, upper].
  [[nodiscard]] JointVector clamp(const JointVector& q) const;

 private:
  void check_q(const JointVector& q) const;

  std::array<DhJoint, kMaxJoints> joints_{};
  int dof_ = 0;
  Eigen::Isometry3d T_world_base_;
  Eigen::Isometry3d T_last_tool_;
};

/// Joint rates for a tool twist (4.26): q̇ = J⁺ξ with the damped least-squares inverse
/// Jᵀ(JJᵀ + μ²I)⁻¹ (μ = 0: the Moore–Penrose pseudo-inverse via complete orthogonal decomposition).
/// `J` and `twist` in the same frame. Allocation free.
[[nodiscard]] JointVector joint_rates(const Jacobian& J, const Vector6d& twist,
                                      double damping = 0.0);

}  // namespace onlinesurg::robot

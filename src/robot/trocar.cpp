#include "onlinesurg/robot/trocar.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::robot {

double insertion_depth(const Eigen::Isometry3d& T_world_E, const Eigen::Vector3d& trocar_world) {
  const Eigen::Vector3d z = T_world_E.linear().col(2);
  return z.dot(T_world_E.translation() - trocar_world);
}

double rcm_distance(const Eigen::Isometry3d& T_world_E, const Eigen::Vector3d& trocar_world) {
  const Eigen::Vector3d z = T_world_E.linear().col(2);
  const Eigen::Vector3d r = trocar_world - T_world_E.translation();
  return (r - r.dot(z) * z).norm();
}

Matrix6d trocar_twist_transform(double depth) {
  return adjoint(make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.0, 0.0, depth)));
}

std::optional<Vector6d> trocar_constrained_twist(const Eigen::Vector3d& v_E, double omega_z,
                                                 double depth, double min_depth) {
  if (!v_E.allFinite() || !std::isfinite(omega_z) || !std::isfinite(depth) ||
      !(depth > min_depth)) {
    return std::nullopt;
  }
  Vector6d twist;
  twist << v_E, -v_E.y() / depth, v_E.x() / depth, omega_z;  // (4.18), ERRATA
  if (!twist.allFinite()) return std::nullopt;               // v/d overflowed
  return twist;
}

Eigen::Isometry3d rcm_frame_towards(const Eigen::Vector3d& trocar, const Eigen::Vector3d& towards) {
  const Eigen::Vector3d axis = towards - trocar;
  if (!trocar.allFinite() || !towards.allFinite() || !(axis.norm() > 0.0))
    throw InvalidArgument(
        "rcm_frame_towards: the trocar and the point it faces must be finite and "
        "distinct");
  const Eigen::Vector3d z = axis.normalized();
  Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z);
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();  // z along world y: any x ⟂ z will do
  x.normalize();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return make_transform(R, trocar);
}

SerialChain make_rcm_instrument(const Eigen::Isometry3d& T_world_rcm,
                                const InstrumentGeometry& geometry, bool with_wrist) {
  check_options(geometry, "InstrumentGeometry");
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  std::array<DhJoint, 6> joints{};
  // Two pivots through P (z0 ⟂ z1 ⟂ z2, the θ offset keeps q = 0 away from the z0 ∥ z2
  // singularity), insertion along z2 = shaft, roll about the shaft.
  joints[0] = {.type = JointType::kRevolute, .alpha = -kHalfPi};
  joints[1] = {.type = JointType::kRevolute,
               .alpha = kHalfPi,
               .theta = kHalfPi,
               .lower = -1.5,
               .upper = 1.5};
  joints[2] = {.type = JointType::kPrismatic,
               .lower = geometry.min_depth_mm,
               .upper = geometry.max_depth_mm};
  joints[3] = {.type = JointType::kRevolute, .alpha = with_wrist ? -kHalfPi : 0.0};
  joints[4] = {.type = JointType::kRevolute,
               .a = geometry.wrist_length_mm,
               .alpha = kHalfPi,
               .lower = -kHalfPi,
               .upper = kHalfPi};
  joints[5] = {.type = JointType::kRevolute,
               .a = geometry.jaw_length_mm,
               .lower = -kHalfPi,
               .upper = kHalfPi};
  const std::size_t n = with_wrist ? 6 : 4;
  // Base rotation C so that the shaft frame (DH frame 3) equals T_world_rcm at q = 0.
  Eigen::Isometry3d R_0_3 = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < 3; ++i) R_0_3 = R_0_3 * SerialChain::link_transform(joints[i], 0.0);
  Eigen::Isometry3d C = Eigen::Isometry3d::Identity();
  C.linear() = R_0_3.linear().transpose();
  return SerialChain(std::span<const DhJoint>(joints.data(), n), T_world_rcm * C);
}

std::optional<JointVector> rcm_inverse_kinematics(const SerialChain& rcm_chain,
                                                  const Eigen::Vector3d& tip_world, double roll) {
  check_argument(rcm_chain.dof() == 4, "rcm_inverse_kinematics: needs the 4-joint RCM chain, got ",
                 rcm_chain.dof(), " joints");
  if (!tip_world.allFinite() || !std::isfinite(roll)) return std::nullopt;
  // In DH frame 0 the shaft direction is (cos q1 cos q2, sin q1 cos q2, −sin q2) (see
  // make_rcm_instrument).
  const Eigen::Vector3d p = rcm_chain.base().inverse() * tip_world;
  const double depth = p.norm();
  if (!(depth > 1e-12) || !std::isfinite(depth)) return std::nullopt;
  const Eigen::Vector3d u = p / depth;
  JointVector q(4);
  q << std::atan2(u.y(), u.x()), -std::asin(std::clamp(u.z(), -1.0, 1.0)), depth, roll;
  return q;
}

}  // namespace onlinesurg::robot

#pragma once
/// Six-axis arms that carry the instrument and the laparoscope (Sec. 3.2.2) and their inverse
/// kinematics.
///
/// Thread safety: pure functions; the returned chains are immutable values.

#include <Eigen/Geometry>
#include <optional>

#include "onlinesurg/robot/serial_chain.hpp"

namespace onlinesurg::robot {

/// A PUMA-560-like six-axis arm in standard DH (mm) with the given flange → tool transform.
[[nodiscard]] SerialChain six_axis_arm(
    const Eigen::Isometry3d& T_flange_tool = Eigen::Isometry3d::Identity());

/// Damped least-squares inverse kinematics of a chain's tool pose (position and orientation),
/// started at `seed`: Levenberg–Marquardt iterations q ← q + Jᵀ(JJᵀ + μ²I)⁻¹ e on the world-frame
/// pose error e = [p* − p; log(R* Rᵀ)]. nullopt when the error is not below 1e-9 mm / rad within
/// `max_iterations`. Throws InvalidArgument when the seed does not fit the chain or
/// max_iterations < 1.
[[nodiscard]] std::optional<JointVector> arm_inverse_kinematics(const SerialChain& chain,
                                                                const Eigen::Isometry3d& target,
                                                                const JointVector& seed,
                                                                int max_iterations = 200);

}  // namespace onlinesurg::robot

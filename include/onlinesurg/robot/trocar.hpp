#pragma once
/// Trocar / remote-centre-of-motion (RCM) geometry, dissertation (4.15)–(4.18), and an
/// EndoWrist-like instrument on an RCM mechanism as a SerialChain.
///
/// Frame E is the distal end of the instrument shaft with z along the shaft, pointing from the
/// trocar point P into the patient; P lies at −d·z_E, d the insertion depth (mm).
/// All functions are allocation free; thread safe (pure functions).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/robot/instrument.hpp"
#include "onlinesurg/robot/serial_chain.hpp"

namespace onlinesurg::robot {

/// Insertion depth d: signed distance of E beyond the trocar point along the shaft, mm.
[[nodiscard]] double insertion_depth(const Eigen::Isometry3d& T_world_E,
                                     const Eigen::Vector3d& trocar_world);

/// Distance of the trocar point from the shaft axis (the RCM error), mm.
[[nodiscard]] double rcm_distance(const Eigen::Isometry3d& T_world_E,
                                  const Eigen::Vector3d& trocar_world);

/// Twist transform from E to the trocar frame P (R = I, ᴱt = [0, 0, d]), (4.16):
/// ᴾξ = V ᴱξ, i.e. ᴾv = ᴱv + ᴱt × ᴱω.
[[nodiscard]] Matrix6d trocar_twist_transform(double depth);

/// Completes a linear velocity of E into a twist that keeps the trocar point on the shaft axis,
/// (4.17)–(4.18) as corrected in ERRATA: ω_x = −v_y/d, ω_y = v_x/d, ω_z = `omega_z` (free roll).
/// nullopt when d ≤ `min_depth`, any input is not finite (the constraint is undefined at d = 0) or
/// v/d overflows; otherwise finite with |ω_x|, |ω_y| ≤ ‖v‖ / min_depth.
[[nodiscard]] std::optional<Vector6d> trocar_constrained_twist(const Eigen::Vector3d& v_E,
                                                               double omega_z, double depth,
                                                               double min_depth = 1e-3);

/// The RCM frame a mechanism is set up with: origin at `trocar`, z pointing at `towards` (the
/// shaft direction at q = 0), x perpendicular to world y (world x when z is parallel to y).
/// Throws InvalidArgument when the points coincide or are not finite.
[[nodiscard]] Eigen::Isometry3d rcm_frame_towards(const Eigen::Vector3d& trocar,
                                                  const Eigen::Vector3d& towards);

/// An instrument held by a remote-centre-of-motion mechanism at the trocar frame `T_world_rcm`
/// (origin at the trocar point P, z = shaft direction at q = 0).
/// Joints: [pivot 1 (rad), pivot 2 (rad), insertion d (mm), roll (rad)] and, with `with_wrist`,
/// [wrist pitch (rad), wrist yaw (rad)]. Both pivot axes pass through P, so every configuration
/// keeps the RCM. The tool frame is E (shaft end) without wrist, the jaw tip with it; at q = 0
/// (insertion 0) it is aligned with T_world_rcm. Pivots are singular when |pivot 2| = π/2.
/// Of the geometry the chain uses the insertion limits and, with the wrist, wrist_length_mm
/// (pitch → yaw axis) and jaw_length_mm (yaw axis → tip).
[[nodiscard]] SerialChain make_rcm_instrument(const Eigen::Isometry3d& T_world_rcm,
                                              const InstrumentGeometry& geometry = {},
                                              bool with_wrist = false);

/// Joint values of the 4-joint RCM chain that put the shaft end E at `tip_world` (outside the
/// trocar, depth > 0) with roll `roll`. nullopt when the tip coincides with the trocar point or
/// is so far away that its distance overflows.
[[nodiscard]] std::optional<JointVector> rcm_inverse_kinematics(const SerialChain& rcm_chain,
                                                                const Eigen::Vector3d& tip_world,
                                                                double roll = 0.0);

}  // namespace onlinesurg::robot

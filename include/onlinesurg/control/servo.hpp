#pragma once
/// Image-based visual servoing under the trocar constraint, dissertation Sec. 4.3, (4.9)–(4.26).
///
/// Features are normalised image coordinates (x = X/Z, y = Y/Z, camera frame x right, y down,
/// z forward); lengths in mm, time in s, twists [v; ω] (core/se3.hpp).
/// Real-time: every function and the servo classes use fixed-size Eigen types and allocate nothing.
/// Thread safety: pure functions; one servo object per thread.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::control {

/// Interaction matrix of one point feature (x, y) at depth z (4.14), [Chaumette & Hutchinson 2006].
[[nodiscard]] Eigen::Matrix<double, 2, 6> point_interaction_matrix(double x, double y, double z);

/// Stereo interaction matrix L_E = [L_l; L_r·V] (4.19)–(4.20), ERRATA: s = [ᶜˡx, ᶜʳx];
/// V = adjoint(T_right_left) maps a left-camera twist into the right camera frame.
[[nodiscard]] Eigen::Matrix<double, 4, 6> stereo_interaction_matrix(
    const Eigen::Vector2d& x_left, double z_left, const Eigen::Vector2d& x_right, double z_right,
    const Eigen::Isometry3d& T_right_left);

/// Laparoscope interaction matrix L_C,v (4.24) for a camera moving under the trocar constraint
/// (no insertion, ω_x = −v_y/d, ω_y = v_x/d): ṡ = L_C,v [v_x, v_y]ᵀ; d = insertion depth, mm.
[[nodiscard]] Eigen::Matrix2d camera_interaction_matrix(double x, double y, double z, double depth);

/// Adaptive gain, ERRATA (4.25): λ = λ0 / max(‖L⁺e‖, a), so ‖λL⁺e‖ ≤ λ0 (speed saturation far away)
/// and λ = λ0/a (exponential decay) near the goal.
[[nodiscard]] double adaptive_gain(double lambda0, double threshold, double correction_norm);

/// Damped least-squares pseudo-inverse of a fixed-size matrix: (AᵀA + μ²I)⁻¹Aᵀ (tall) or
/// Aᵀ(AAᵀ + μ²I)⁻¹ (wide); μ = 0 gives the Moore–Penrose inverse of a full-rank A. Allocation free.
template <int R, int C>
[[nodiscard]] Eigen::Matrix<double, C, R> damped_pseudo_inverse(
    const Eigen::Matrix<double, R, C>& A, double mu) {
  if constexpr (R >= C) {  // (AᵀA + μ²I)⁻¹Aᵀ: the small Gram matrix for tall A
    const Eigen::Matrix<double, C, C> G =
        A.transpose() * A + mu * mu * Eigen::Matrix<double, C, C>::Identity();
    return G.ldlt().solve(A.transpose());
  } else {
    const Eigen::Matrix<double, R, R> G =
        A * A.transpose() + mu * mu * Eigen::Matrix<double, R, R>::Identity();
    return A.transpose() * G.ldlt().solve(Eigen::Matrix<double, R, R>::Identity());
  }
}

/// Why a servo step produced the command it did.
enum class ServoStatus {
  kOk,            ///< image-based (or position-based) law applied
  kConverged,     ///< error below the stop threshold: zero command
  kInvalidInput,  ///< NaN/Inf or out-of-range (max_feature) features, NaN depths, rotations that
                  ///< are not rotations: zero command (hold)
  kZeroDepth,     ///< insertion depth d too small for the trocar constraint: zero command
  kBadDepth,      ///< feature depth z ≤ min_feature_depth: zero command
  kSingular,      ///< interaction matrix ill-conditioned: damped, speed-limited command
};
[[nodiscard]] const char* to_string(ServoStatus status);

/// Gains and limits shared by both servo laws.
struct ServoOptions {
  double lambda0 = 5.0;    ///< default 5; maximum Cartesian speed λ0 of (4.25), mm/s, > 0
  double threshold = 2.0;  ///< default 2; switching threshold a of (4.25), mm, > 0
  double damping =
      1e-5;  ///< default 1e-5; damping μ of the pseudo-inverse (normalised units, 1/mm), ≥ 0
  double min_depth = 1.0;  ///< default 1; smallest insertion depth d for (4.18), mm, > 0
  double stop_error_px =
      0.0;  ///< default 0 (never stop); stop when the pixel error is below, px, ≥ 0
  double focal_px = 800.0;  ///< default 800; focal length converting normalised errors to px, > 0
  double max_condition = 1e6;  ///< default 1e6; condition number of L above which kSingular, > 1
  /// default 100; largest |coordinate| of a normalised feature (and of its goal) taken as a
  /// measurement (100 = 89.4° off the optical axis); beyond it kInvalidInput, unitless, > 0
  double max_feature = 100.0;
  /// default 1e-3; smallest feature depth z used in (4.14)/(4.24) (1/z bounds L); z ≤ this gives
  /// kBadDepth, mm, > 0
  double min_feature_depth = 1e-3;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A servo command: twist of the controlled frame plus the diagnostics of the step. Always finite
/// and saturated, whatever the input: ‖v‖ ≤ lambda0 and, through the trocar (4.18), ‖ω‖ ≤
/// lambda0 / min_depth.
struct ServoCommand {
  ServoStatus status = ServoStatus::kOk;
  Vector6d twist = Vector6d::Zero();  ///< twist of E (instrument) or C (laparoscope), in that frame
  double error_px = 0.0;  ///< feature error norm, px (left and right stacked for stereo)
  double gain = 0.0;      ///< λ actually used, 1/s
};

/// Instrument alignment with the stereo laparoscope (4.19)–(4.20) and the trocar constraint (4.18).
/// The tracked point is the origin of E (the instrument's distal shaft end), seen in both cameras;
/// the translational half of L_E gives the point velocity, the trocar gives ω_x, ω_y; ω_z = 0.
class InstrumentServo {
 public:
  explicit InstrumentServo(const ServoOptions& options = {});

  /// One image-based step. `s`, `s_desired`: [x_l, y_l, x_r, y_r] normalised; `z_left`, `z_right`:
  /// depths of the point in each camera, mm; `R_E_left`: rotation left camera → E; `depth`: d, mm.
  /// R_E_left and the rotation of T_right_left must be rotations (‖RᵀR − I‖ ≤ 1e-6), else
  /// kInvalidInput.
  [[nodiscard]] ServoCommand step(const Eigen::Vector4d& s, const Eigen::Vector4d& s_desired,
                                  double z_left, double z_right,
                                  const Eigen::Isometry3d& T_right_left,
                                  const Eigen::Matrix3d& R_E_left, double depth) const;

  /// Position-based step (before the instrument is in view): drive the kinematically estimated
  /// point `p_left` towards the triangulated target `target_left` (both in the left camera, mm).
  [[nodiscard]] ServoCommand step_position(const Eigen::Vector3d& p_left,
                                           const Eigen::Vector3d& target_left,
                                           const Eigen::Matrix3d& R_E_left, double depth) const;

  [[nodiscard]] const ServoOptions& options() const noexcept { return options_; }

 private:
  [[nodiscard]] ServoCommand finish(const Eigen::Vector3d& u_left, double correction_norm,
                                    const Eigen::Matrix3d& R_E_left, double depth,
                                    ServoCommand command) const;
  ServoOptions options_;
};

/// Laparoscope alignment with the instrument, (4.21)–(4.24): drives the feature to `s_desired`
/// (the image centre (0, 0) by default) with camera velocities [v_x, v_y, 0, −v_y/d, v_x/d, 0].
class CameraServo {
 public:
  explicit CameraServo(const ServoOptions& options = {});
  /// `s`: normalised feature, `z`: its depth, mm; `depth`: insertion depth d of the laparoscope,
  /// mm.
  [[nodiscard]] ServoCommand step(const Eigen::Vector2d& s, double z, double depth,
                                  const Eigen::Vector2d& s_desired = Eigen::Vector2d::Zero()) const;
  [[nodiscard]] const ServoOptions& options() const noexcept { return options_; }

 private:
  ServoOptions options_;
};

}  // namespace onlinesurg::control

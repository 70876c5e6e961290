#include "onlinesurg/control/servo.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/trocar.hpp"

namespace onlinesurg::control {

Eigen::Matrix<double, 2, 6> point_interaction_matrix(double x, double y, double z) {
  Eigen::Matrix<double, 2, 6> L;
  L << -1.0 / z, 0.0, x / z, x * y, -(1.0 + x * x), y,  //
      0.0, -1.0 / z, y / z, 1.0 + y * y, -x * y, -x;    // (4.14)
  return L;
}

Eigen::Matrix<double, 4, 6> stereo_interaction_matrix(const Eigen::Vector2d& x_left, double z_left,
                                                      const Eigen::Vector2d& x_right,
                                                      double z_right,
                                                      const Eigen::Isometry3d& T_right_left) {
  Eigen::Matrix<double, 4, 6> L;
  L.topRows<2>() = point_interaction_matrix(x_left.x(), x_left.y(), z_left);
  L.bottomRows<2>() =
      point_interaction_matrix(x_right.x(), x_right.y(), z_right) * adjoint(T_right_left);
  return L;
}

Eigen::Matrix2d camera_interaction_matrix(double x, double y, double z, double depth) {
  Eigen::Matrix2d L;                                      // (4.24)
  L << -1.0 / z - (1.0 + x * x) / depth, -x * y / depth,  //
      -x * y / depth, -1.0 / z - (1.0 + y * y) / depth;
  return L;
}

double adaptive_gain(double lambda0, double threshold, double correction_norm) {
  const double n = std::isfinite(correction_norm) ? correction_norm : threshold;
  return lambda0 / std::max(n, threshold);  // ERRATA (4.25)
}

const char* to_string(ServoStatus status) {
  return enum_name(status,
                   {"ok", "converged", "invalid_input", "zero_depth", "bad_depth", "singular"});
}

bool ServoOptions::is_valid(std::string* why) const {
  if (!(lambda0 > 0.0 && std::isfinite(lambda0)))
    return invalid(why, detail::concat("lambda0 must be > 0, got ", lambda0));
  if (!(threshold > 0.0 && std::isfinite(threshold)))
    return invalid(why, detail::concat("threshold must be > 0, got ", threshold));
  if (!(damping >= 0.0 && std::isfinite(damping)))
    return invalid(why, detail::concat("damping must be >= 0, got ", damping));
  if (!(min_depth > 0.0 && std::isfinite(min_depth)))
    return invalid(why, detail::concat("min_depth must be > 0, got ", min_depth));
  if (!(stop_error_px >= 0.0 && std::isfinite(stop_error_px)))
    return invalid(why, "stop_error_px must be >= 0");
  if (!(focal_px > 0.0 && std::isfinite(focal_px)))
    return invalid(why, detail::concat("focal_px must be > 0, got ", focal_px));
  if (!(max_condition > 1.0)) return invalid(why, "max_condition must be > 1");
  if (!(max_feature > 0.0 && std::isfinite(max_feature)))
    return invalid(why, detail::concat("max_feature must be > 0, got ", max_feature));
  if (!(min_feature_depth > 0.0 && std::isfinite(min_feature_depth)))
    return invalid(why, detail::concat("min_feature_depth must be > 0, got ", min_feature_depth));
  return true;
}

namespace {
/// Condition number of a small matrix from its Gram matrix (σ_max/σ_min).
template <int R, int C>
double condition(const Eigen::Matrix<double, R, C>& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, C, C>> eig(A.transpose() * A,
                                                                       Eigen::EigenvaluesOnly);
  const double lo = std::max(eig.eigenvalues()(0), 0.0), hi = eig.eigenvalues()(C - 1);
  return lo > 0.0 ? std::sqrt(hi / lo) : INFINITY;
}

/// Finite features (and goals) within ±limit, normalised units.
template <int N>
bool plausible_features(const Eigen::Matrix<double, N, 1>& s, double limit) {
  return s.allFinite() && s.cwiseAbs().maxCoeff() <= limit;
}

/// A finite rotation matrix: ‖RᵀR − I‖ ≤ 1e-6 (so ‖R u‖ = ‖u‖ and the speed limit holds after it).
bool is_rotation(const Eigen::Matrix3d& R) {
  return R.allFinite() &&
         (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6;
}
}  // namespace

InstrumentServo::InstrumentServo(const ServoOptions& options) : options_(options) {
  check_options(options, "ServoOptions");
}

ServoCommand InstrumentServo::finish(const Eigen::Vector3d& u_left, double correction_norm,
                                     const Eigen::Matrix3d& R_E_left, double depth,
                                     ServoCommand command) const {
  command.gain = adaptive_gain(options_.lambda0, options_.threshold, correction_norm);
  Eigen::Vector3d u = command.gain * u_left;
  const double speed = u.norm();
  if (speed > options_.lambda0) u *= options_.lambda0 / speed;  // guards the damped/singular case
  const auto twist = robot::trocar_constrained_twist(R_E_left * u, 0.0, depth, options_.min_depth);
  if (!twist || !twist->allFinite()) {
    command.status = ServoStatus::kZeroDepth;
    command.twist.setZero();
    return command;
  }
  command.twist = *twist;
  return command;
}

ServoCommand InstrumentServo::step(const Eigen::Vector4d& s, const Eigen::Vector4d& s_desired,
                                   double z_left, double z_right,
                                   const Eigen::Isometry3d& T_right_left,
                                   const Eigen::Matrix3d& R_E_left, double depth) const {
  ServoCommand command;
  const double f = options_.max_feature;
  if (!plausible_features(s, f) || !plausible_features(s_desired, f) || !std::isfinite(z_left) ||
      !std::isfinite(z_right) || !T_right_left.matrix().allFinite() ||
      !is_rotation(T_right_left.linear()) || !is_rotation(R_E_left) || !std::isfinite(depth)) {
    command.status = ServoStatus::kInvalidInput;
    return command;
  }
  if (!(z_left > options_.min_feature_depth && z_right > options_.min_feature_depth)) {
    command.status = ServoStatus::kBadDepth;
    return command;
  }
  if (!(depth > options_.min_depth)) {
    command.status = ServoStatus::kZeroDepth;
    return command;
  }
  const Eigen::Vector4d e = s - s_desired;  // (4.9)
  command.error_px = e.norm() * options_.focal_px;
  if (command.error_px < options_.stop_error_px) {
    command.status = ServoStatus::kConverged;
    return command;
  }
  // The point moves with u (left camera): ṡ = −L_v u, L_v the translational half of L_E (4.20).
  const Eigen::Matrix<double, 4, 3> Lv =
      stereo_interaction_matrix(s.head<2>(), z_left, s.tail<2>(), z_right, T_right_left)
          .leftCols<3>();
  const bool singular = condition(Lv) > options_.max_condition;
  const Eigen::Vector3d correction =
      damped_pseudo_inverse<4, 3>(Lv, singular ? 1e-4 : options_.damping) * e;
  if (singular) command.status = ServoStatus::kSingular;
  return finish(correction, correction.norm(), R_E_left, depth, command);  // u = λ L⁺ e, (4.13)
}

ServoCommand InstrumentServo::step_position(const Eigen::Vector3d& p_left,
                                            const Eigen::Vector3d& target_left,
                                            const Eigen::Matrix3d& R_E_left, double depth) const {
  ServoCommand command;
  if (!p_left.allFinite() || !target_left.allFinite() || !is_rotation(R_E_left) ||
      !std::isfinite(depth)) {
    command.status = ServoStatus::kInvalidInput;
    return command;
  }
  const Eigen::Vector3d correction = target_left - p_left;
  if (!std::isfinite(correction.norm())) {  // points so far apart that the distance overflows
    command.status = ServoStatus::kInvalidInput;
    return command;
  }
  command.error_px = 0.0;  // no image measurement in position-based mode
  return finish(correction, correction.norm(), R_E_left, depth, command);
}

CameraServo::CameraServo(const ServoOptions& options) : options_(options) {
  check_options(options, "ServoOptions");
}

ServoCommand CameraServo::step(const Eigen::Vector2d& s, double z, double depth,
                               const Eigen::Vector2d& s_desired) const {
  ServoCommand command;
  const double f = options_.max_feature;
  if (!plausible_features(s, f) || !plausible_features(s_desired, f) || !std::isfinite(z) ||
      !std::isfinite(depth)) {
    command.status = ServoStatus::kInvalidInput;
    return command;
  }
  if (!(z > options_.min_feature_depth)) {
    command.status = ServoStatus::kBadDepth;
    return command;
  }
  if (!(depth > options_.min_depth)) {
    command.status = ServoStatus::kZeroDepth;
    return command;
  }
  const Eigen::Vector2d e = s - s_desired;
  command.error_px = e.norm() * options_.focal_px;
  if (command.error_px < options_.stop_error_px) {
    command.status = ServoStatus::kConverged;
    return command;
  }
  const Eigen::Matrix2d L = camera_interaction_matrix(s.x(), s.y(), z, depth);
  const bool singular = condition(L) > options_.max_condition;
  const Eigen::Vector2d correction =
      damped_pseudo_inverse<2, 2>(L, singular ? 1e-4 : options_.damping) * e;
  if (singular) command.status = ServoStatus::kSingular;
  command.gain = adaptive_gain(options_.lambda0, options_.threshold, correction.norm());
  Eigen::Vector2d v = -command.gain * correction;  // (4.13) with L_C,v
  if (!v.allFinite()) {  // not reached for inputs within the limits; a last guard
    command.status = ServoStatus::kInvalidInput;
    command.gain = 0.0;
    return command;
  }
  if (v.norm() > options_.lambda0) v *= options_.lambda0 / v.norm();
  command.twist << v.x(), v.y(), 0.0, -v.y() / depth, v.x() / depth, 0.0;  // (4.17)–(4.18)
  return command;
}

}  // namespace onlinesurg::control

#pragma once
/// Rigid transforms and twists, dissertation Sec. 2.1, (2.1)-(2.3).
///
/// Convention: `T_a_b` maps coordinates of a point given in frame b into frame a,
/// `x_a = T_a_b * x_b` (the text's ^a_b T); composition `T_a_c = T_a_b * T_b_c`.
/// A twist is `xi = [v; w]` (linear first, (2.1)), `twist_b` expressed in frame b.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace onlinesurg {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Skew-symmetric matrix S(t) with S(t) x = t × x, (2.3).
template <typename Derived>
[[nodiscard]] Eigen::Matrix<typename Derived::Scalar, 3, 3> skew(
    const Eigen::MatrixBase<Derived>& t) {
  using Scalar = typename Derived::Scalar;
  Eigen::Matrix<Scalar, 3, 3> s;
  s << Scalar(0), -t.z(), t.y(), t.z(), Scalar(0), -t.x(), -t.y(), t.x(), Scalar(0);
  return s;
}

/// Builds T = [R | t] (2.1).
[[nodiscard]] inline Eigen::Isometry3d make_transform(const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

/// Rotation from a Rodrigues (axis × angle) vector, as in OpenCV's `cv::Rodrigues`.
[[nodiscard]] inline Eigen::Matrix3d rotation_from_rodrigues(const Eigen::Vector3d& r) {
  const double angle = r.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
}

/// Rodrigues vector of a rotation matrix (inverse of rotation_from_rodrigues).
[[nodiscard]] inline Eigen::Vector3d rodrigues_from_rotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

/// Twist transform (adjoint) for rigidly attached frames, (2.2):
/// `twist_a = adjoint(T_a_b) * twist_b`, i.e. [v_a; w_a] = [R, S(t) R; 0, R] [v_b; w_b].
[[nodiscard]] inline Matrix6d adjoint(const Eigen::Isometry3d& T_a_b) {
  const Eigen::Matrix3d R = T_a_b.linear();
  Matrix6d V = Matrix6d::Zero();
  V.topLeftCorner<3, 3>() = R;
  V.topRightCorner<3, 3>() = skew(T_a_b.translation()) * R;
  V.bottomRightCorner<3, 3>() = R;
  return V;
}

/// Exponential map of a twist [v; w] (applied for unit time) to a rigid transform.
[[nodiscard]] inline Eigen::Isometry3d exp_se3(const Vector6d& twist) {
  const Eigen::Vector3d v = twist.head<3>();
  const Eigen::Vector3d w = twist.tail<3>();
  const double theta = w.norm();
  const Eigen::Matrix3d W = skew(w);
  Eigen::Matrix3d R;
  Eigen::Matrix3d V;
  if (theta < 1e-8) {  // second-order Taylor expansion avoids 0/0
    R = Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
    V = Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  } else {
    const double a = std::sin(theta) / theta;
    const double b = (1.0 - std::cos(theta)) / (theta * theta);
    const double c = (1.0 - a) / (theta * theta);
    R = Eigen::Matrix3d::Identity() + a * W + b * W * W;
    V = Eigen::Matrix3d::Identity() + b * W + c * W * W;
  }
  return make_transform(R, V * v);
}

/// Logarithm of a rigid transform: the twist [v; w] with exp_se3(log_se3(T)) == T (|w| < pi).
[[nodiscard]] inline Vector6d log_se3(const Eigen::Isometry3d& T) {
  const Eigen::AngleAxisd aa(T.linear());
  const double theta = aa.angle();
  const Eigen::Vector3d w = aa.axis() * theta;
  const Eigen::Matrix3d W = skew(w);
  Eigen::Matrix3d V_inv;
  if (theta < 1e-8) {
    V_inv = Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 12.0;
  } else {
    const double half = 0.5 * theta;
    const double k = (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
    V_inv = Eigen::Matrix3d::Identity() - 0.5 * W + k * W * W;
  }
  Vector6d twist;
  twist << V_inv * T.translation(), w;
  return twist;
}

}  // namespace onlinesurg

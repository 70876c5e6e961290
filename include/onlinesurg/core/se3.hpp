#pragma once
/// Rigid transforms and twists, dissertation Sec. 2.1, (2.1)-(2.3).
///
/// Convention: `T_a_b` maps coordinates of a point given in frame b into frame a,
/// `x_a = T_a_b * x_b` (the text's ^a_b T); composition `T_a_c = T_a_b * T_b_c`.
/// A twist is `xi = [v; w]` (linear first, (2.1)), `twist_b` expressed in frame b.
///
/// Scalar types: make_transform, adjoint, exp_se3 and log_se3 are templates on the scalar (float,
/// double, ceres::Jet for automatic differentiation); the double overloads keep double call sites
/// (including Eigen expressions as arguments) as they were and give the same bits as the template.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace onlinesurg {

template <typename Scalar>
using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
template <typename Scalar>
using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;
template <typename Scalar>
using Isometry3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;
using Vector6d = Vector6<double>;
using Matrix6d = Matrix6<double>;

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
template <typename Scalar>
[[nodiscard]] Isometry3<Scalar> make_transform(const Eigen::Matrix<Scalar, 3, 3>& R,
                                               const Eigen::Matrix<Scalar, 3, 1>& t) {
  Isometry3<Scalar> T = Isometry3<Scalar>::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}
[[nodiscard]] inline Eigen::Isometry3d make_transform(const Eigen::Matrix3d& R,
                                                      const Eigen::Vector3d& t) {
  return make_transform<double>(R, t);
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
template <typename Scalar>
[[nodiscard]] Matrix6<Scalar> adjoint(const Isometry3<Scalar>& T_a_b) {
  const Eigen::Matrix<Scalar, 3, 3> R = T_a_b.linear();
  Matrix6<Scalar> V = Matrix6<Scalar>::Zero();
  V.template topLeftCorner<3, 3>() = R;
  V.template topRightCorner<3, 3>() = skew(T_a_b.translation()) * R;
  V.template bottomRightCorner<3, 3>() = R;
  return V;
}
[[nodiscard]] inline Matrix6d adjoint(const Eigen::Isometry3d& T_a_b) {
  return adjoint<double>(T_a_b);
}

/// Exponential map of a twist [v; w] (applied for unit time) to a rigid transform.
template <typename Scalar>
[[nodiscard]] Isometry3<Scalar> exp_se3(const Vector6<Scalar>& twist) {
  using std::cos;
  using std::sin;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  const Eigen::Matrix<Scalar, 3, 1> v = twist.template head<3>();
  const Eigen::Matrix<Scalar, 3, 1> w = twist.template tail<3>();
  const Scalar theta = w.norm();
  const Matrix3 W = skew(w);
  Matrix3 R;
  Matrix3 V;
  if (theta < Scalar(1e-8)) {  // second-order Taylor expansion avoids 0/0
    R = Matrix3::Identity() + W + Scalar(0.5) * W * W;
    V = Matrix3::Identity() + Scalar(0.5) * W + W * W / Scalar(6.0);
  } else {
    const Scalar a = sin(theta) / theta;
    const Scalar b = (Scalar(1.0) - cos(theta)) / (theta * theta);
    const Scalar c = (Scalar(1.0) - a) / (theta * theta);
    R = Matrix3::Identity() + a * W + b * W * W;
    V = Matrix3::Identity() + b * W + c * W * W;
  }
  return make_transform<Scalar>(R, V * v);
}
[[nodiscard]] inline Eigen::Isometry3d exp_se3(const Vector6d& twist) {
  return exp_se3<double>(twist);
}

/// Logarithm of a rigid transform: the twist [v; w] with exp_se3(log_se3(T)) == T (|w| < pi).
/// The rotation part goes through Eigen::AngleAxis, whose derivative (for Jets) is lost at the
/// exact identity rotation; away from it Jets differentiate it correctly.
template <typename Scalar>
[[nodiscard]] Vector6<Scalar> log_se3(const Isometry3<Scalar>& T) {
  using std::cos;
  using std::sin;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  const Eigen::AngleAxis<Scalar> aa(Matrix3(T.linear()));
  const Scalar theta = aa.angle();
  const Eigen::Matrix<Scalar, 3, 1> w = aa.axis() * theta;
  const Matrix3 W = skew(w);
  Matrix3 V_inv;
  if (theta < Scalar(1e-8)) {
    V_inv = Matrix3::Identity() - Scalar(0.5) * W + W * W / Scalar(12.0);
  } else {
    const Scalar half = Scalar(0.5) * theta;
    const Scalar k = (Scalar(1.0) - half * cos(half) / sin(half)) / (theta * theta);
    V_inv = Matrix3::Identity() - Scalar(0.5) * W + k * W * W;
  }
  Vector6<Scalar> twist;  // (head/tail, not <<: GCC 12 misreads the float comma initialiser)
  twist.template head<3>() = V_inv * T.translation();
  twist.template tail<3>() = w;
  return twist;
}
[[nodiscard]] inline Vector6d log_se3(const Eigen::Isometry3d& T) { return log_se3<double>(T); }

}  // namespace onlinesurg

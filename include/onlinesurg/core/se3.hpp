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

namespace detail {
/// I + a W + b W², the form every series of exp_se3 and log_se3 takes (R, V and V⁻¹ of the
/// rotation vector w, W = S(w)); near θ = 0 the callers pass the Taylor coefficients.
template <typename Scalar>
[[nodiscard]] Eigen::Matrix<Scalar, 3, 3> so3_series(const Eigen::Matrix<Scalar, 3, 3>& W,
                                                     const Scalar& a, const Scalar& b) {
  return Eigen::Matrix<Scalar, 3, 3>::Identity() + a * W + b * W * W;
}

/// Rotation vector w = θ·axis of R and its angle θ ∈ [0, π], by the unit quaternion as
/// Eigen::AngleAxis does (the same bits for double unless |vec(q)| < machine epsilon). Within
/// machine epsilon of the identity w = 2·vec(q), the first-order form, so ceres::Jet derivatives
/// survive there (Eigen's AngleAxis returns a constant zero at the identity;
/// ceres::RotationMatrixToAngleAxis does as here); θ = 2|vec(q)| there, for its value only.
template <typename Scalar>
[[nodiscard]] Eigen::Matrix<Scalar, 3, 1> rotation_vector(const Eigen::Matrix<Scalar, 3, 3>& R,
                                                          Scalar* angle) {
  using std::abs;
  using std::atan2;
  const Eigen::Quaternion<Scalar> q(R);
  Scalar n = q.vec().norm();
  if (n < Eigen::NumTraits<Scalar>::epsilon()) {
    *angle = Scalar(2.0) * n;
    return Scalar(2.0) * q.vec();
  }
  *angle = Scalar(2.0) * atan2(n, abs(q.w()));
  if (q.w() < Scalar(0)) n = -n;
  return Eigen::Matrix<Scalar, 3, 1>(q.vec() / n) * *angle;
}
}  // namespace detail

/// Exponential map of a twist [v; w] (applied for unit time) to a rigid transform:
/// R = I + a W + b W², t = (I + b W + c W²) v, a = sin θ/θ, b = (1 − cos θ)/θ², c = (1 − a)/θ²
/// (second-order Taylor coefficients below θ = 1e-8, which avoid 0/0).
template <typename Scalar>
[[nodiscard]] Isometry3<Scalar> exp_se3(const Vector6<Scalar>& twist) {
  using std::cos;
  using std::sin;
  const Eigen::Matrix<Scalar, 3, 1> w = twist.template tail<3>();
  const Scalar theta = w.norm();
  const Eigen::Matrix<Scalar, 3, 3> W = skew(w);
  const bool small = theta < Scalar(1e-8);
  const Scalar a = small ? Scalar(1.0) : Scalar(sin(theta) / theta);
  const Scalar b = small ? Scalar(0.5) : Scalar((Scalar(1.0) - cos(theta)) / (theta * theta));
  const Scalar c = small ? Scalar(1.0 / 6.0) : Scalar((Scalar(1.0) - a) / (theta * theta));
  return make_transform<Scalar>(detail::so3_series(W, a, b),
                                detail::so3_series(W, b, c) * twist.template head<3>());
}
[[nodiscard]] inline Eigen::Isometry3d exp_se3(const Vector6d& twist) {
  return exp_se3<double>(twist);
}

/// Logarithm of a rigid transform: the twist [v; w] with exp_se3(log_se3(T)) == T (|w| < pi);
/// v = V⁻¹ t, V⁻¹ = I − W/2 + k W², k = (1 − (θ/2) cot(θ/2))/θ² (1/12 below θ = 1e-8).
/// ceres::Jet derivatives are correct everywhere, the identity included (rotation_vector).
template <typename Scalar>
[[nodiscard]] Vector6<Scalar> log_se3(const Isometry3<Scalar>& T) {
  using std::cos;
  using std::sin;
  Scalar theta;
  const Eigen::Matrix<Scalar, 3, 1> w =
      detail::rotation_vector(Eigen::Matrix<Scalar, 3, 3>(T.linear()), &theta);
  const Scalar half = Scalar(0.5) * theta;
  const Scalar k = theta < Scalar(1e-8)
                       ? Scalar(1.0 / 12.0)
                       : Scalar((Scalar(1.0) - half * cos(half) / sin(half)) / (theta * theta));
  Vector6<Scalar> twist;  // (head/tail, not <<: GCC 12 misreads the float comma initialiser)
  twist.template head<3>() = detail::so3_series(skew(w), Scalar(-0.5), k) * T.translation();
  twist.template tail<3>() = w;
  return twist;
}
[[nodiscard]] inline Vector6d log_se3(const Eigen::Isometry3d& T) { return log_se3<double>(T); }

}  // namespace onlinesurg

#pragma once
/// Bouguet lens distortion (dissertation A.1, (A.1)-(A.2)) and its inversion (A.4).
///
/// Coefficients are in Bouguet/OpenCV order (k1, k2, p1, p2, k3); the text's k1..k5 are
/// (k1, k2, p1, p2, k3) = (k1, k2, k3, k4, k5). They act on normalised coordinates (x/z, y/z), so
/// they do not depend on the image resolution.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <span>
#include <string>

#include "onlinesurg/core/enum_names.hpp"

namespace onlinesurg::camera {

/// Radial (k1, k2, k3) and tangential (p1, p2) coefficients, OpenCV order.
struct Distortion {
  double k1 = 0.0;  ///< r² radial coefficient
  double k2 = 0.0;  ///< r⁴ radial coefficient
  double p1 = 0.0;  ///< tangential (the text's k3)
  double p2 = 0.0;  ///< tangential (the text's k4)
  double k3 = 0.0;  ///< r⁶ radial coefficient (the text's k5)

  [[nodiscard]] std::array<double, 5> coefficients() const { return {k1, k2, p1, p2, k3}; }
  [[nodiscard]] static Distortion from_coefficients(const std::array<double, 5>& c) {
    return {c[0], c[1], c[2], c[3], c[4]};
  }
  [[nodiscard]] bool is_zero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
  [[nodiscard]] bool all_finite() const;

  /// Largest radius r ≤ r_limit up to which the radial map r·(1 + k1 r² + k2 r⁴ + k3 r⁶) is
  /// strictly increasing (so invertible); r_limit when it never turns back before.
  [[nodiscard]] double monotonic_radius(double r_limit = 10.0) const;
};

/// Distorts normalised coordinates, (A.1)-(A.2). Templated on the scalar for autodiff.
template <typename T>
[[nodiscard]] Eigen::Matrix<T, 2, 1> distort(const Distortion& d,
                                             const Eigen::Matrix<T, 2, 1>& xn) {
  const T x = xn.x();
  const T y = xn.y();
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (T(d.k1) + r2 * (T(d.k2) + r2 * T(d.k3)));
  const T xy2 = T(2) * x * y;
  return {radial * x + T(d.p1) * xy2 + T(d.p2) * (r2 + T(2) * x * x),
          radial * y + T(d.p1) * (r2 + T(2) * y * y) + T(d.p2) * xy2};
}

/// ∂distort/∂xn (2×2), analytic.
[[nodiscard]] Eigen::Matrix2d distort_jacobian(const Distortion& d, const Eigen::Vector2d& xn);

enum class UndistortMethod {
  kFixedPoint,  ///< the fixed-point iteration (A.4) of the text; stalls on strong wide-angle lenses
  kNewton,      ///< damped Newton on distort(x) = x_d with the analytic 2×2 Jacobian (default)
};

struct UndistortOptions {
  UndistortMethod method = UndistortMethod::kNewton;  ///< default kNewton
  int max_iterations = 50;                            ///< default 50; range [1, 10000]
  double tolerance =
      1e-13;  ///< default 1e-13; residual ‖distort(x) − x_d‖ (normalised) to stop at, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class UndistortStatus {
  kConverged,      ///< residual ≤ tolerance
  kMaxIterations,  ///< iterations ran out; `point` is the best iterate and `residual` says how good
  kFailed,  ///< non-finite input or iterate, or a singular Jacobian (outside the invertible region)
};

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(UndistortStatus status) {
  return enum_name(status, {"converged", "max_iterations", "failed"});
}

struct UndistortResult {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  ///< undistorted normalised coordinates
  UndistortStatus status = UndistortStatus::kFailed;
  int iterations = 0;
  double residual = 0.0;  ///< ‖distort(point) − x_d‖ in normalised units
  [[nodiscard]] bool converged() const { return status == UndistortStatus::kConverged; }
};

/// Inverts the distortion for one point: x with distort(x) = x_d, (A.4).
[[nodiscard]] UndistortResult undistort(const Distortion& d, const Eigen::Vector2d& xd,
                                        const UndistortOptions& options = {});

/// Summary of a batch inversion.
struct UndistortSummary {
  std::size_t points = 0;
  std::size_t converged = 0;
  std::size_t failed = 0;     ///< points whose status is not kConverged
  double max_residual = 0.0;  ///< over converged points, normalised units
  int max_iterations = 0;
};

/// Inverts many points. Uses a vectorised Newton pass (AVX2 where the CPU has it, chosen at run
/// time, scalar otherwise) and falls back to undistort() for points it does not settle.
/// Points that do not converge (outside the invertible region, non-finite) are NaN in `xn`, so a
/// wrong answer is never silent. `xn` must have the size of `xd`. Thread safety: reentrant.
UndistortSummary undistort_points(const Distortion& d, std::span<const Eigen::Vector2d> xd,
                                  std::span<Eigen::Vector2d> xn,
                                  const UndistortOptions& options = {});

/// Summary of a batch distortion.
struct DistortSummary {
  std::size_t points = 0;
  std::size_t failed = 0;         ///< points written as NaN (see distort_points)
  std::size_t first_failure = 0;  ///< index + 1 of the first failed point, 0 = none
};

/// Normalised radius beyond which distort_points refuses a point (89.99994° off the axis): the
/// r⁶ term is meaningless there and r² overflows soon after.
inline constexpr double kMaxDistortRadius = 1e6;

/// Distorts many points, (A.1)-(A.2). A point is NaN in `xd` (and counted in `failed`) when it is
/// not finite, its radius exceeds kMaxDistortRadius or the lens's monotonic radius (beyond it the
/// radial map turns back, so the result is not the image of the point and undistort_points could
/// not return it), or its result is not finite: a wrong answer is never silent, as in
/// undistort_points. `xd` must have the size of `xn`. Thread safety: reentrant.
DistortSummary distort_points(const Distortion& d, std::span<const Eigen::Vector2d> xn,
                              std::span<Eigen::Vector2d> xd);

}  // namespace onlinesurg::camera

#include "onlinesurg/camera/distortion.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::camera {

bool Distortion::all_finite() const {
  return std::isfinite(k1) && std::isfinite(k2) && std::isfinite(p1) && std::isfinite(p2) &&
         std::isfinite(k3);
}

double Distortion::monotonic_radius(double r_limit) const {
  // g(r) = r (1 + k1 r² + k2 r⁴ + k3 r⁶) is increasing while g'(r) = 1 + 3k1 r² + 5k2 r⁴ + 7k3 r⁶ >
  // 0.
  const auto slope = [&](double r) {
    const double r2 = r * r;
    return 1.0 + r2 * (3.0 * k1 + r2 * (5.0 * k2 + r2 * 7.0 * k3));
  };
  constexpr int kSamples = 20000;
  double previous = 0.0;
  for (int i = 1; i <= kSamples; ++i) {
    const double r = r_limit * i / kSamples;
    if (slope(r) <= 0.0) {
      double lo = previous;
      double hi = r;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi);
        (slope(mid) > 0.0 ? lo : hi) = mid;
      }
      return lo;
    }
    previous = r;
  }
  return r_limit;
}

Eigen::Matrix2d distort_jacobian(const Distortion& d, const Eigen::Vector2d& xn) {
  const double x = xn.x();
  const double y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
  const double dradial = d.k1 + r2 * (2.0 * d.k2 + r2 * 3.0 * d.k3);  // ∂radial/∂(r²)
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2.0 * x * x * dradial + 2.0 * d.p1 * y + 6.0 * d.p2 * x;
  J(0, 1) = 2.0 * x * y * dradial + 2.0 * d.p1 * x + 2.0 * d.p2 * y;
  J(1, 0) = J(0, 1);
  J(1, 1) = radial + 2.0 * y * y * dradial + 6.0 * d.p1 * y + 2.0 * d.p2 * x;
  return J;
}

bool UndistortOptions::is_valid(std::string* why) const {
  if (max_iterations < 1 || max_iterations > 10000)
    return invalid(why, "max_iterations must be in [1, 10000]");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return invalid(why, "tolerance must be > 0");
  return true;
}

namespace {

UndistortResult undistort_fixed_point(const Distortion& d, const Eigen::Vector2d& xd,
                                      const UndistortOptions& o) {
  // (A.4): x ← (x_d − dx(x)) / (1 + k1 r² + k2 r⁴ + k3 r⁶), starting at x_d.
  UndistortResult result;
  Eigen::Vector2d x = xd;
  for (int it = 0; it <= o.max_iterations; ++it) {
    result.residual = (distort(d, x) - xd).norm();
    result.point = x;
    result.iterations = it;
    if (!std::isfinite(result.residual)) {
      result.status = UndistortStatus::kFailed;
      return result;
    }
    if (result.residual <= o.tolerance) {
      result.status = UndistortStatus::kConverged;
      return result;
    }
    if (it == o.max_iterations) break;
    const double r2 = x.squaredNorm();
    const double radial = 1.0 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    const double xy2 = 2.0 * x.x() * x.y();
    const Eigen::Vector2d dx(d.p1 * xy2 + d.p2 * (r2 + 2.0 * x.x() * x.x()),
                             d.p1 * (r2 + 2.0 * x.y() * x.y()) + d.p2 * xy2);
    x = (xd - dx) / radial;
  }
  result.status = UndistortStatus::kMaxIterations;
  return result;
}

UndistortResult undistort_newton(const Distortion& d, const Eigen::Vector2d& xd,
                                 const UndistortOptions& o) {
  // Damped Newton: halve the step while it does not reduce the residual, so iterates stay in the
  // basin even where the radial polynomial is almost flat (wide-angle lenses).
  UndistortResult result;
  Eigen::Vector2d x = xd;
  Eigen::Vector2d f = distort(d, x) - xd;
  double residual = f.norm();
  for (int it = 0;; ++it) {
    result.point = x;
    result.residual = residual;
    result.iterations = it;
    if (!std::isfinite(residual)) {
      result.status = UndistortStatus::kFailed;
      return result;
    }
    if (residual <= o.tolerance) {
      result.status = UndistortStatus::kConverged;
      return result;
    }
    if (it == o.max_iterations) break;
    const Eigen::Matrix2d J = distort_jacobian(d, x);
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-300) || !std::isfinite(det)) {
      result.status = UndistortStatus::kFailed;
      return result;
    }
    const Eigen::Vector2d step((J(1, 1) * f.x() - J(0, 1) * f.y()) / det,
                               (-J(1, 0) * f.x() + J(0, 0) * f.y()) / det);
    double scale = 1.0;
    Eigen::Vector2d candidate;
    Eigen::Vector2d candidate_f;
    double candidate_residual = 0.0;
    for (int halving = 0; halving < 40; ++halving, scale *= 0.5) {
      candidate = x - scale * step;
      candidate_f = distort(d, candidate) - xd;
      candidate_residual = candidate_f.norm();
      if (candidate_residual < residual) break;
    }
    if (!(candidate_residual < residual)) {  // no descent possible: stuck at a fold of the lens map
      result.status = residual <= 1e3 * o.tolerance ? UndistortStatus::kMaxIterations
                                                    : UndistortStatus::kFailed;
      return result;
    }
    x = candidate;
    f = candidate_f;
    residual = candidate_residual;
  }
  result.status = UndistortStatus::kMaxIterations;
  return result;
}

// Vectorisable Newton pass over a block of points in structure-of-arrays form: plain undamped
// steps until every residual of the block is below the tolerance (or the step budget is spent);
// `residual2` holds the squared residual at the returned iterate. Compiled for AVX2 and a generic
// target, the loader picks by CPU at run time (GCC function multiversioning).
constexpr int kBlock = 64;

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define ONLINESURG_TARGET_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define ONLINESURG_TARGET_CLONES
#endif

ONLINESURG_TARGET_CLONES
int newton_block(const Distortion& d, int count, int max_steps, double tolerance2,
                 const double* __restrict xd, const double* __restrict yd, double* __restrict x,
                 double* __restrict y, double* __restrict residual2) {
  const double k1 = d.k1, k2 = d.k2, k3 = d.k3, p1 = d.p1, p2 = d.p2;
  for (int i = 0; i < count; ++i) {
    x[i] = xd[i];
    y[i] = yd[i];
  }
  alignas(64) double fx[kBlock];
  alignas(64) double fy[kBlock];
  for (int step = 0;; ++step) {
    int pending = 0;  // an integer count vectorises where a floating-point max would not
    for (int i = 0; i < count; ++i) {
      const double px = x[i];
      const double py = y[i];
      const double r2 = px * px + py * py;
      const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
      const double xy = px * py;
      fx[i] = radial * px + 2.0 * p1 * xy + p2 * (r2 + 2.0 * px * px) - xd[i];
      fy[i] = radial * py + p1 * (r2 + 2.0 * py * py) + 2.0 * p2 * xy - yd[i];
      residual2[i] = fx[i] * fx[i] + fy[i] * fy[i];
      pending += residual2[i] > tolerance2 ? 1 : 0;  // NaN counts as settled: the caller re-checks
    }
    if (pending == 0 || step == max_steps) return step;
    for (int i = 0; i < count; ++i) {
      const double px = x[i];
      const double py = y[i];
      const double r2 = px * px + py * py;
      const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
      const double dradial = k1 + r2 * (2.0 * k2 + r2 * 3.0 * k3);
      const double j00 = radial + 2.0 * px * px * dradial + 2.0 * p1 * py + 6.0 * p2 * px;
      const double j01 = 2.0 * px * py * dradial + 2.0 * p1 * px + 2.0 * p2 * py;
      const double j11 = radial + 2.0 * py * py * dradial + 6.0 * p1 * py + 2.0 * p2 * px;
      const double inv_det = 1.0 / (j00 * j11 - j01 * j01);
      x[i] = px - (j11 * fx[i] - j01 * fy[i]) * inv_det;
      y[i] = py - (j00 * fy[i] - j01 * fx[i]) * inv_det;
    }
  }
}

}  // namespace

UndistortResult undistort(const Distortion& d, const Eigen::Vector2d& xd,
                          const UndistortOptions& options) {
  check_options(options, "UndistortOptions");
  if (!xd.allFinite() || !d.all_finite())
    return UndistortResult{xd, UndistortStatus::kFailed, 0, NAN};
  return options.method == UndistortMethod::kFixedPoint ? undistort_fixed_point(d, xd, options)
                                                        : undistort_newton(d, xd, options);
}

UndistortSummary undistort_points(const Distortion& d, std::span<const Eigen::Vector2d> xd,
                                  std::span<Eigen::Vector2d> xn, const UndistortOptions& options) {
  check_options(options, "UndistortOptions");
  check_argument(xd.size() == xn.size(), "undistort_points: ", xd.size(), " inputs but ", xn.size(),
                 " outputs");
  UndistortSummary summary;
  summary.points = xd.size();
  const auto account = [&](const UndistortResult& r, Eigen::Vector2d& out) {
    out = r.converged() ? r.point
                        : Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
    if (r.converged()) {
      ++summary.converged;
      summary.max_residual = std::max(summary.max_residual, r.residual);
    } else {
      ++summary.failed;
    }
    summary.max_iterations = std::max(summary.max_iterations, r.iterations);
  };
  if (options.method == UndistortMethod::kFixedPoint || !d.all_finite()) {
    for (std::size_t i = 0; i < xd.size(); ++i) account(undistort(d, xd[i], options), xn[i]);
    return summary;
  }
  // Newton converges quadratically: a few undamped steps settle almost every point of a calibrated
  // lens; the rest (and anything non-finite) goes through the damped scalar solver.
  const int max_fast_steps = std::min(options.max_iterations, 8);
  const double tolerance2 = options.tolerance * options.tolerance;
  alignas(64) double bx[kBlock], by[kBlock], x[kBlock], y[kBlock], res2[kBlock];
  for (std::size_t start = 0; start < xd.size(); start += kBlock) {
    const int count = static_cast<int>(std::min<std::size_t>(kBlock, xd.size() - start));
    for (int i = 0; i < count; ++i) {
      bx[i] = xd[start + i].x();
      by[i] = xd[start + i].y();
    }
    const int steps = newton_block(d, count, max_fast_steps, tolerance2, bx, by, x, y, res2);
    for (int i = 0; i < count; ++i) {
      Eigen::Vector2d& out = xn[start + i];
      if (res2[i] <= tolerance2) {  // false for NaN as well
        account(
            UndistortResult{{x[i], y[i]}, UndistortStatus::kConverged, steps, std::sqrt(res2[i])},
            out);
      } else {
        account(undistort(d, xd[start + i], options), out);
      }
    }
  }
  return summary;
}

namespace {

/// Monotonic radius searched up to r_max (> 10): the fine search of monotonic_radius() to 10, then
/// radii growing by 0.1 % up to r_max (a uniform grid that coarse could step over a turn).
double monotonic_radius_up_to(const Distortion& d, double r_max) {
  const double r0 = d.monotonic_radius(10.0);
  if (r0 < 10.0) return r0;
  double previous = 10.0;
  for (double r = 10.0; previous < r_max; r *= 1.001) {
    const double r2 = r * r;
    if (1.0 + r2 * (3.0 * d.k1 + r2 * (5.0 * d.k2 + r2 * 7.0 * d.k3)) <= 0.0) return previous;
    previous = r;
  }
  return previous;
}

}  // namespace

DistortSummary distort_points(const Distortion& d, std::span<const Eigen::Vector2d> xn,
                              std::span<Eigen::Vector2d> xd) {
  check_argument(xn.size() == xd.size(), "distort_points: ", xn.size(), " inputs but ", xd.size(),
                 " outputs");
  const auto radius_ok = [](const Eigen::Vector2d& p) {
    return p.allFinite() && std::hypot(p.x(), p.y()) <= kMaxDistortRadius;
  };
  // One monotonic radius for the batch, sampled up to the largest radius asked for.
  double r_max = 10.0;
  for (const Eigen::Vector2d& p : xn)
    if (radius_ok(p)) r_max = std::max(r_max, std::hypot(p.x(), p.y()));
  const double r_mono = d.all_finite() ? monotonic_radius_up_to(d, r_max) : 0.0;
  DistortSummary summary;
  summary.points = xn.size();
  for (std::size_t i = 0; i < xn.size(); ++i) {
    const bool inside = radius_ok(xn[i]) && std::hypot(xn[i].x(), xn[i].y()) <= r_mono;
    xd[i] = inside ? distort(d, xn[i]) : Eigen::Vector2d(Eigen::Vector2d::Constant(NAN));
    if (xd[i].allFinite()) continue;
    xd[i].setConstant(std::numeric_limits<double>::quiet_NaN());
    ++summary.failed;
    if (summary.first_failure == 0) summary.first_failure = i + 1;
  }
  return summary;
}

}  // namespace onlinesurg::camera

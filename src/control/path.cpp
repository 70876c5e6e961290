#include "onlinesurg/control/path.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {

double wrap_angle(double angle) {
  if (!std::isfinite(angle)) return angle;
  double a = std::fmod(angle + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a <= 0.0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

double PathPoint::tangent_angle() const { return std::atan2(d1.y(), d1.x()); }

double PathPoint::curvature() const {
  const double n2 = d1.squaredNorm();
  return (d1.x() * d2.y() - d1.y() * d2.x()) / (n2 * std::sqrt(n2));
}

PlanarPath::PlanarPath(std::span<const Eigen::Vector2d> points) {
  check_argument(points.size() >= 3, "PlanarPath: needs at least 3 points, got ", points.size());
  const std::size_t n = points.size();
  knots_.resize(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    check_argument(points[i].allFinite(), "PlanarPath: point ", i, " is not finite");
    if (i > 0) {
      const double h = (points[i] - points[i - 1]).norm();
      check_argument(h > 1e-12, "PlanarPath: points ", i - 1, " and ", i, " coincide");
      knots_[i] = knots_[i - 1] + h;
      check_argument(std::isfinite(knots_[i]), "PlanarPath: path length overflows at point ", i);
    }
  }
  // Natural cubic spline: solve the tridiagonal system for the second derivatives M_i (Thomas
  // algorithm).
  std::vector<Eigen::Vector2d> M(n, Eigen::Vector2d::Zero()), rhs(n, Eigen::Vector2d::Zero());
  std::vector<double> diag(n, 1.0), upper(n, 0.0), lower(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = knots_[i] - knots_[i - 1], h1 = knots_[i + 1] - knots_[i];
    lower[i] = h0;
    diag[i] = 2.0 * (h0 + h1);
    upper[i] = h1;
    rhs[i] = 6.0 * ((points[i + 1] - points[i]) / h1 - (points[i] - points[i - 1]) / h0);
  }
  for (std::size_t i = 1; i < n; ++i) {
    const double m = lower[i] / diag[i - 1];
    diag[i] -= m * upper[i - 1];
    rhs[i] -= m * rhs[i - 1];
  }
  M[n - 1] = rhs[n - 1] / diag[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) M[i] = (rhs[i] - upper[i] * M[i + 1]) / diag[i];
  a_.resize(n - 1);
  b_.resize(n - 1);
  c_.resize(n - 1);
  d_.resize(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = knots_[i + 1] - knots_[i];
    a_[i] = points[i];
    b_[i] = (points[i + 1] - points[i]) / h - h * (2.0 * M[i] + M[i + 1]) / 6.0;
    c_[i] = M[i] / 2.0;
    d_[i] = (M[i + 1] - M[i]) / (6.0 * h);
  }
}

PathPoint PlanarPath::evaluate(double r) const {
  const double rc = std::isfinite(r) ? std::clamp(r, 0.0, length()) : 0.0;
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), rc);
  std::size_t i = it == knots_.begin() ? 0 : static_cast<std::size_t>(it - knots_.begin()) - 1;
  i = std::min(i, a_.size() - 1);
  const double t = rc - knots_[i];
  PathPoint p;
  p.position = a_[i] + t * (b_[i] + t * (c_[i] + t * d_[i]));
  p.d1 = b_[i] + t * (2.0 * c_[i] + 3.0 * t * d_[i]);
  p.d2 = 2.0 * c_[i] + 6.0 * t * d_[i];
  return p;
}

double PlanarPath::closest_local(const Eigen::Vector2d& q, double r_hint) const {
  if (!q.allFinite()) return std::isfinite(r_hint) ? std::clamp(r_hint, 0.0, length()) : 0.0;
  double r = std::isfinite(r_hint) ? std::clamp(r_hint, 0.0, length()) : 0.0;
  for (int it = 0; it < 8; ++it) {  // Newton on f(r) = ½‖c(r) − q‖²
    const PathPoint p = evaluate(r);
    const Eigen::Vector2d e = p.position - q;
    const double g = e.dot(p.d1);
    double h = p.d1.squaredNorm() + e.dot(p.d2);
    if (!(h > 1e-9)) h = p.d1.squaredNorm();  // far on the concave side: gradient step
    const double step = std::clamp(-g / h, -2.0, 2.0);
    r = std::clamp(r + step, 0.0, length());
    if (std::abs(step) < 1e-12) break;
  }
  return r;
}

double PlanarPath::closest(const Eigen::Vector2d& q) const {
  double best_r = 0.0, best = INFINITY;
  for (std::size_t i = 0; i < a_.size(); ++i) {
    for (int k = 0; k < 4; ++k) {
      const double r = knots_[i] + (knots_[i + 1] - knots_[i]) * k / 4.0;
      const double dist = (evaluate(r).position - q).squaredNorm();
      if (dist < best) {
        best = dist;
        best_r = r;
      }
    }
  }
  const double end = (evaluate(length()).position - q).squaredNorm();
  if (end < best) best_r = length();
  return closest_local(q, best_r);
}

PathErrors PlanarPath::errors(const Eigen::Vector2d& q, double theta_m, double r) const {
  const PathPoint p = evaluate(r);
  const Eigen::Vector2d t = p.d1.normalized();
  const Eigen::Vector2d n(-t.y(), t.x());
  const Eigen::Vector2d e = q - p.position;  // (4.31)
  PathErrors out;
  out.r = std::clamp(r, 0.0, length());
  out.s1 = e.dot(t);
  out.y1 = e.dot(n);
  out.theta_c = p.tangent_angle();
  out.theta = wrap_angle(theta_m - out.theta_c);  // (4.32)
  out.kappa = p.curvature();
  return out;
}

PlanarPath make_sine_path(double amplitude, double wavelength, double length, int samples) {
  check_argument(std::isfinite(amplitude) && wavelength > 0.0 && length > 0.0 && samples >= 3,
                 "make_sine_path: need finite amplitude, wavelength > 0, length > 0, samples >= 3");
  std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(samples));
  for (int i = 0; i < samples; ++i) {
    const double x = length * i / (samples - 1);
    pts[static_cast<std::size_t>(i)] = {
        x, amplitude * std::sin(2.0 * std::numbers::pi * x / wavelength)};
  }
  return PlanarPath(pts);
}

}  // namespace onlinesurg::control

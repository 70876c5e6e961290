#pragma once
/// A planar cut path c(r) (4.27) as a natural cubic spline through sample points, parametrised by
/// cumulative chord length r ∈ [0, length()] (mm; close to arc length for dense samples), with the
/// closest point (4.28), tangent angle (4.29)–(4.30), signed curvature (A.11, general parametric
/// form κ = (x'y'' − y'x'')/(x'² + y'²)^{3/2}) and the Serret–Frenet errors (4.31)–(4.32), (A.6).
///
/// Real-time: construction allocates; every query afterwards is allocation free.
/// Thread safety: immutable after construction, safe for concurrent reads.

#include <Eigen/Core>
#include <span>
#include <vector>

namespace onlinesurg::control {

/// A path point with its derivatives with respect to r.
struct PathPoint {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  Eigen::Vector2d d1 = Eigen::Vector2d::UnitX();  ///< dc/dr
  Eigen::Vector2d d2 = Eigen::Vector2d::Zero();   ///< d²c/dr²
  [[nodiscard]] double tangent_angle() const;     ///< θ_c, rad (4.29)
  [[nodiscard]] double curvature() const;         ///< signed κ, 1/mm (positive: turning left)
};

/// Errors of a blade at q with orientation θ_m with respect to the path point at r, in the
/// Serret–Frenet frame F of that point (A.6): s1 along the tangent, y1 along the left normal.
struct PathErrors {
  double r = 0.0;        ///< path parameter of the frame origin, mm
  double s1 = 0.0;       ///< ᶠq_s1, mm
  double y1 = 0.0;       ///< ᶠq_y1 (lateral deviation, positive left of the path), mm
  double theta = 0.0;    ///< θ = θ_m − θ_c wrapped to (−π, π], rad (4.32)
  double kappa = 0.0;    ///< curvature at r, 1/mm
  double theta_c = 0.0;  ///< tangent angle at r, rad
};

class PlanarPath {
 public:
  /// Throws InvalidArgument for fewer than 3 points (an empty path), non-finite points, repeated
  /// consecutive points or points so far apart that the length overflows.
  explicit PlanarPath(std::span<const Eigen::Vector2d> points);

  [[nodiscard]] double length() const noexcept { return knots_.back(); }
  /// Point and derivatives at r (clamped into [0, length()]).
  [[nodiscard]] PathPoint evaluate(double r) const;
  /// Closest path parameter (4.28): global search (coarse samples + Newton), allocation free.
  [[nodiscard]] double closest(const Eigen::Vector2d& q) const;
  /// Closest parameter by Newton iterations from `r_hint` (the previous answer): the 1 kHz form.
  [[nodiscard]] double closest_local(const Eigen::Vector2d& q, double r_hint) const;
  /// Serret–Frenet errors of a blade at q with orientation θ_m relative to the path point at r.
  [[nodiscard]] PathErrors errors(const Eigen::Vector2d& q, double theta_m, double r) const;

 private:
  std::vector<double> knots_;                   // chord-length parameter of each sample
  std::vector<Eigen::Vector2d> a_, b_, c_, d_;  // per-segment cubic coefficients
};

/// The sinusoidal test path of Fig. 4.11: y = amplitude·sin(2π x / wavelength), x ∈ [0, length],
/// mm.
[[nodiscard]] PlanarPath make_sine_path(double amplitude = 7.0, double wavelength = 60.0,
                                        double length = 120.0, int samples = 241);

/// Wraps an angle to (−π, π].
[[nodiscard]] double wrap_angle(double angle);

}  // namespace onlinesurg::control

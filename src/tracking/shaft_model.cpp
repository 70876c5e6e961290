#include "onlinesurg/tracking/shaft_model.hpp"

#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::tracking {

Eigen::Vector2d ShaftState::axis() const { return {std::cos(theta), std::sin(theta)}; }
Eigen::Vector2d ShaftState::side() const { return {-std::sin(theta), std::cos(theta)}; }
bool ShaftState::finite() const { return vector().allFinite() && std::isfinite(taper); }

double wrap_angle(double angle) {
  if (!std::isfinite(angle)) return angle;
  double a = std::remainder(angle, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

bool KinematicPrediction::finite() const {
  return std::isfinite(time_s) && k1.allFinite() && k2.allFinite() && k3.allFinite() &&
         tip.allFinite() && position_mm.allFinite();
}

std::optional<KinematicPrediction> project_axis(const ShaftAxis& axis,
                                                const camera::PinholeCamera& camera,
                                                double time_s) {
  check_argument(!(axis.radius_mm <= 0.0), "project_axis: radius_mm must be > 0, got ",
                 axis.radius_mm);
  check_argument(!(axis.model_length_mm <= 0.0), "project_axis: model_length_mm must be > 0, got ",
                 axis.model_length_mm);
  check_argument(!(axis.direction.norm() <= 0.0), "project_axis: direction must not be zero");
  if (!axis.distal_end_mm.allFinite() || !axis.direction.allFinite() || !axis.tip_mm.allFinite() ||
      !std::isfinite(axis.radius_mm) || !std::isfinite(axis.model_length_mm) ||
      !std::isfinite(time_s)) {
    return std::nullopt;
  }
  const Eigen::Vector3d d = axis.direction.normalized();
  // The silhouette corners: ± radius along the direction perpendicular to the axis and the
  // viewing ray through the distal end (the visible width of the cylinder).
  Eigen::Vector3d perp = d.cross(axis.distal_end_mm);
  if (perp.norm() < 1e-12) return std::nullopt;  // axis along the viewing ray: no width
  perp.normalize();
  const auto p1 = camera.project(axis.distal_end_mm + axis.radius_mm * perp);
  const auto p2 = camera.project(axis.distal_end_mm - axis.radius_mm * perp);
  const auto p3 = camera.project(axis.distal_end_mm + axis.model_length_mm * d);
  const auto tip = camera.project(axis.tip_mm);
  if (!p1 || !p2 || !p3 || !tip) return std::nullopt;
  KinematicPrediction out;
  out.time_s = time_s;
  out.k1 = *p1;
  out.k2 = *p2;
  out.k3 = *p3;
  out.tip = *tip;
  out.position_mm = axis.distal_end_mm;
  // k1 on the +n side of the axis by convention.
  const ShaftState s = state_from_prediction(out);
  if ((out.k1 - s.end()).dot(s.side()) < 0.0) std::swap(out.k1, out.k2);
  return out;
}

ShaftState state_from_prediction(const KinematicPrediction& p) {
  const Eigen::Vector2d t = 0.5 * (p.k1 + p.k2);
  const Eigen::Vector2d up = p.k3 - t;
  ShaftState s;
  s.tx = t.x();
  s.ty = t.y();
  s.hx = 0.5 * (p.k1 - p.k2).norm();
  s.hy = up.norm();
  s.theta = std::atan2(up.y(), up.x());
  return s;
}

double visible_fraction(const ShaftState& s, int width, int height, double length_px) {
  if (!s.finite() || width <= 0 || height <= 0) return 0.0;
  const double len = std::min(length_px, s.hy);
  if (!(len > 0.0)) return 0.0;
  constexpr int kSteps = 32;
  int inside = 0;
  const Eigen::Vector2d a = s.axis();
  for (int i = 0; i < kSteps; ++i) {
    const Eigen::Vector2d p = s.end() + (len * (i + 0.5) / kSteps) * a;
    if (p.x() >= 0 && p.y() >= 0 && p.x() <= width - 1 && p.y() <= height - 1) ++inside;
  }
  return static_cast<double>(inside) / kSteps;
}

}  // namespace onlinesurg::tracking

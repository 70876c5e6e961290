#include "onlinesurg/tracking/ccd.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::tracking {
namespace {

// BGR (0..255) -> OpenCV 8-bit HSV convention as doubles: H in [0, 180), S, V in [0, 255].
Eigen::Vector3d bgr_to_hsv(const Eigen::Vector3d& bgr) {
  const double b = bgr[0], g = bgr[1], r = bgr[2];
  const double v = std::max({r, g, b});
  const double mn = std::min({r, g, b});
  const double delta = v - mn;
  const double s = v > 0.0 ? 255.0 * delta / v : 0.0;
  double h = 0.0;
  if (delta > 0.0) {
    if (v == r) {
      h = 60.0 * (g - b) / delta;
    } else if (v == g) {
      h = 120.0 + 60.0 * (b - r) / delta;
    } else {
      h = 240.0 + 60.0 * (r - g) / delta;
    }
    if (h < 0.0) h += 360.0;
  }
  return {h / 2.0, s, v};
}

}  // namespace

bool CcdOptions::is_valid(std::string* why) const {
  if (points_per_edge < 2 || points_per_edge > 256)
    return invalid(why, "points_per_edge must be in [2, 256]");
  if (samples_per_side < 1 || samples_per_side > 64)
    return invalid(why, "samples_per_side must be in [1, 64]");
  if (!(initial_length_px > 0.0) || !std::isfinite(initial_length_px))
    return invalid(why, "initial_length_px must be > 0");
  if (!(min_length_px > 0.0) || min_length_px > initial_length_px)
    return invalid(why, "min_length_px must be in (0, initial_length_px]");
  if (!(contraction > 0.0) || contraction > 1.0)
    return invalid(why, "contraction must be in (0, 1]");
  if (!(max_length_to_width > 0.0)) return invalid(why, "max_length_to_width must be > 0");
  if (!(weight_decay >= 0.0)) return invalid(why, "weight_decay must be >= 0");
  if (!(blur_lambda >= 0.0)) return invalid(why, "blur_lambda must be >= 0");
  if (!(sigma > 0.0)) return invalid(why, "sigma must be > 0");
  if (!(covariance_floor > 0.0)) return invalid(why, "covariance_floor must be > 0");
  if (!(edge_start_px >= 0.0)) return invalid(why, "edge_start_px must be >= 0");
  if (!(max_edge_length_px > 0.0)) return invalid(why, "max_edge_length_px must be > 0");
  if (max_iterations < 1) return invalid(why, "max_iterations must be >= 1");
  if (!(step_tolerance > 0.0)) return invalid(why, "step_tolerance must be > 0");
  if (!(damping >= 0.0)) return invalid(why, "damping must be >= 0");
  if (!(initial_edge_length_px > 0.0) || initial_edge_length_px > max_edge_length_px) {
    return invalid(why, "initial_edge_length_px must be in (0, max_edge_length_px]");
  }
  if (!(edge_growth >= 1.0)) return invalid(why, "edge_growth must be >= 1");
  if (rigid_iterations < 0) return invalid(why, "rigid_iterations must be >= 0");
  if (!(width_prior_px >= 0.0)) return invalid(why, "width_prior_px must be >= 0");
  if (!(max_taper_per_px > 0.0) || !std::isfinite(max_taper_per_px))
    return invalid(why, "max_taper_per_px must be > 0");
  if (!(taper_prior_per_px >= 0.0)) return invalid(why, "taper_prior_per_px must be >= 0");
  return true;
}

Eigen::Vector3d sample_bilinear(const cv::Mat& image, double x, double y) {
  const int x0 = static_cast<int>(x);
  const int y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const auto* r0 = image.ptr<cv::Vec3b>(y0) + x0;
  const auto* r1 = image.ptr<cv::Vec3b>(y0 + 1) + x0;
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    const double top = r0[0][c] + fx * (r0[1][c] - r0[0][c]);
    const double bottom = r1[0][c] + fx * (r1[1][c] - r1[0][c]);
    out[c] = top + fy * (bottom - top);
  }
  return out;
}

CcdProblem::CcdProblem(const CcdOptions& options) : options_(options) {
  check_options(options_, "CcdOptions");
  points_.reserve(2 * static_cast<std::size_t>(options_.points_per_edge));
  samples_.reserve(4 *
                   static_cast<std::size_t>(options_.points_per_edge * options_.samples_per_side));
}

namespace {

/// The image minus a one-pixel border, where bilinear sampling is defined.
struct SampleBounds {
  double xmax, ymax;
  explicit SampleBounds(const cv::Mat& image)
      : xmax(image.cols - 1.001), ymax(image.rows - 1.001) {}
  [[nodiscard]] bool contains(const Eigen::Vector2d& p) const {
    return p.x() >= 0.0 && p.y() >= 0.0 && p.x() < xmax && p.y() < ymax;
  }
};

/// The part of the edges u ∈ [u_lo, u_hi] (px from the distal end) whose normals of length L lie
/// inside the image, probed at 65 positions, as {lo, hi}; lo ≥ hi when there is none. Restricting
/// the contour points to it lets a shaft entering from the border keep its full number of points.
std::pair<double, double> visible_edge_span(const SampleBounds& bounds, const ShaftState& s,
                                            double u_lo, double u_hi, double length_px) {
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  const int probe = 64;
  double vis_lo = u_hi, vis_hi = u_lo;
  for (int k = 0; k <= probe; ++k) {
    const double u = u_lo + (u_hi - u_lo) * k / probe;
    bool ok = true;
    for (const double e : {1.0, -1.0}) {
      const Eigen::Vector2d c = t + u * a + e * s.half_width(u) * n;
      ok = ok && bounds.contains(c + e * length_px * n) && bounds.contains(c - e * length_px * n);
    }
    if (ok) {
      vis_lo = std::min(vis_lo, u);
      vis_hi = std::max(vis_hi, u);
    }
  }
  return {vis_lo, vis_hi};
}

}  // namespace

int CcdProblem::collect(const cv::Mat& image, const ShaftState& s, double length_px,
                        double edge_length_px) {
  check_argument(image.type() == CV_8UC3, "CcdProblem: image must be CV_8UC3, got type ",
                 image.type());
  check_argument(length_px > 0.0 && std::isfinite(length_px),
                 "CcdProblem: length must be > 0, got ", length_px);
  points_.clear();
  samples_.clear();
  length_ = length_px;
  if (!s.finite() || !(s.hx > 0.0) || !(s.hy > 0.0) || image.empty()) return 0;
  const double u_lo = std::min(options_.edge_start_px, 0.5 * s.hy);
  const double u_hi =
      std::min(s.hy, edge_length_px > 0.0 ? edge_length_px : options_.max_edge_length_px);
  if (!(u_hi > u_lo)) return 0;
  const SampleBounds bounds(image);
  const auto [vis_lo, vis_hi] = visible_edge_span(bounds, s, u_lo, u_hi, length_px);
  if (!(vis_hi > vis_lo)) return 0;
  for (const double e : {1.0, -1.0}) {
    const std::size_t first = points_.size();
    collect_edge(image, s, e, vis_lo, vis_hi, length_px);
    smooth_edge_statistics(s, first, points_.size());
  }
  return point_count();
}

void CcdProblem::collect_edge(const cv::Mat& image, const ShaftState& s, double e, double vis_lo,
                              double vis_hi, double length_px) {
  const SampleBounds bounds(image);
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  const int D = options_.samples_per_side;
  const int P = options_.points_per_edge;
  for (int i = 0; i < P; ++i) {
    const double u = vis_lo + (vis_hi - vis_lo) * (i + 0.5) / P;
    const Eigen::Vector2d c = t + u * a + e * s.half_width(u) * n;
    const Eigen::Vector2d out_n = e * n;
    if (!bounds.contains(c + length_px * out_n) || !bounds.contains(c - length_px * out_n))
      continue;
    Point pt;
    pt.fraction = u / s.hy;
    pt.edge = e;
    const int index = static_cast<int>(points_.size());
    for (int side = 0; side < 2; ++side) {  // 0: foreground (inside, −n_out), 1: background
      pt.m0[side] = 0.0;
      pt.m1[side].setZero();
      pt.m2[side].setZero();
      const double sign = side == 0 ? -1.0 : 1.0;
      for (int d = 1; d <= D; ++d) {
        const double dbar = static_cast<double>(d) / D;
        const Eigen::Vector2d x = c + sign * dbar * length_px * out_n;
        Eigen::Vector3d color = sample_bilinear(image, x.x(), x.y());
        if (options_.color_space == CcdColorSpace::kHsv) color = bgr_to_hsv(color);
        const double w = std::exp(-options_.weight_decay * dbar);
        pt.m0[side] += w;                              // (3.12)
        pt.m1[side] += w * color;                      // (3.13)
        pt.m2[side] += w * color * color.transpose();  // (3.14)
        samples_.push_back({index, x, color, w});
      }
    }
    points_.push_back(pt);
  }
}

void CcdProblem::smooth_edge_statistics(const ShaftState& s, std::size_t first, std::size_t last) {
  const Eigen::Vector2d a = s.axis(), t = s.end();
  for (std::size_t i = first; i < last; ++i) {
    const Eigen::Vector2d ci = t + points_[i].fraction * s.hy * a;
    double m0[2] = {0.0, 0.0};
    Eigen::Vector3d m1[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    Eigen::Matrix3d m2[2] = {Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero()};
    for (std::size_t j = first; j < last; ++j) {
      const Eigen::Vector2d cj = t + points_[j].fraction * s.hy * a;
      const double k = std::exp(-options_.blur_lambda * (ci - cj).norm());
      for (int side = 0; side < 2; ++side) {
        m0[side] += k * points_[j].m0[side];
        m1[side] += k * points_[j].m1[side];
        m2[side] += k * points_[j].m2[side];
      }
    }
    Point& p = points_[i];
    const Eigen::Matrix3d floor = options_.covariance_floor * Eigen::Matrix3d::Identity();
    p.mean_f = m1[0] / m0[0];
    p.mean_b = m1[1] / m0[1];
    // (3.17) prints the raw second moment; the covariance is the central one.
    p.cov_f = m2[0] / m0[0] - p.mean_f * p.mean_f.transpose() + floor;
    p.cov_b = m2[1] / m0[1] - p.mean_b * p.mean_b.transpose() + floor;
  }
}

CcdProblem::Model CcdProblem::model(const Sample& sample, const ShaftState& s) const {
  const Point& p = points_[static_cast<std::size_t>(sample.point)];
  const Eigen::Vector2d a = s.axis(), n = s.side();
  const double u = p.fraction * s.hy;
  const double h = s.half_width(u);
  const Eigen::Vector2d c = s.end() + u * a + p.edge * h * n;
  const Eigen::Vector2d out_n = p.edge * n;
  const Eigen::Vector2d rel = c - sample.position;
  Model m;
  m.dbar = out_n.dot(rel) / length_;  // > 0 on the shaft side
  const double sigma = options_.sigma;
  const double alpha = 0.5 * (std::erf(m.dbar / (std::sqrt(2.0) * sigma)) + 1.0);  // (3.18)
  m.slope = std::exp(-0.5 * m.dbar * m.dbar / (sigma * sigma)) /
            (std::sqrt(2.0 * std::numbers::pi) * sigma);
  m.color = alpha * p.mean_f + (1.0 - alpha) * p.mean_b;     // (3.19)
  m.covariance = alpha * p.cov_f + (1.0 - alpha) * p.cov_b;  // (3.20)
  // ∂c/∂s: tx, ty, hx, hy, θ; a' = n, n' = −a.
  // The half width h = hx·(1 + taper·u) depends on hx, on hy through u and on the taper.
  const Eigen::Vector2d dc_dtheta = u * n - p.edge * h * a;
  const Eigen::Vector2d dn_dtheta = -p.edge * a;
  m.ddbar << out_n.x(), out_n.y(), 1.0 + s.taper * u,
      out_n.dot(p.fraction * a) + s.hx * s.taper * p.fraction,
      out_n.dot(dc_dtheta) + dn_dtheta.dot(rel);
  m.ddbar /= length_;
  m.ddtaper = s.hx * u / length_;
  return m;
}

Eigen::VectorXd CcdProblem::model_colors(const ShaftState& s) const {
  Eigen::VectorXd out(3 * samples_.size());
  for (std::size_t k = 0; k < samples_.size(); ++k)
    out.segment<3>(3 * static_cast<Eigen::Index>(k)) = model(samples_[k], s).color;
  return out;
}

Eigen::VectorXd CcdProblem::residuals(const ShaftState& s) const {
  Eigen::VectorXd out(3 * samples_.size());
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    out.segment<3>(3 * static_cast<Eigen::Index>(k)) =
        samples_[k].color - model(samples_[k], s).color;  // (3.21)
  }
  return out;
}

Eigen::MatrixXd CcdProblem::jacobian(const ShaftState& s) const {
  Eigen::MatrixXd J(3 * samples_.size(), 5);
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    const Model m = model(samples_[k], s);
    const Point& p = points_[static_cast<std::size_t>(samples_[k].point)];
    // (3.23): (Ī_F − Ī_B) ∂a/∂d̄ ∂d̄/∂s, with the 1/L inside ∂d̄/∂s.
    J.block<3, 5>(3 * static_cast<Eigen::Index>(k), 0) = (p.mean_f - p.mean_b) * m.slope * m.ddbar;
  }
  return J;
}

double CcdProblem::cost(const ShaftState& s) const {
  if (samples_.empty()) return 0.0;
  double total = 0.0;
  for (const Sample& sample : samples_) {
    const Model m = model(sample, s);
    const Eigen::Vector3d e = sample.color - m.color;
    total += sample.weight * e.dot(m.covariance.llt().solve(e));
  }
  return total / static_cast<double>(samples_.size());
}

namespace {
/// Removes parameter i from the normal equations H·x = g (its step becomes 0).
void fix_parameter(Eigen::Matrix4d& H, Eigen::Vector4d& g, int i) {
  H.row(i).setZero();
  H.col(i).setZero();
  H(i, i) = 1.0;
  g[i] = 0.0;
}
}  // namespace

ShaftState::Vector CcdProblem::step(const ShaftState& s, bool fix_width,
                                    Eigen::Vector2d width_prior, double* taper_step,
                                    double taper_prior) const {
  // Observable subspace: offset across the axis, hx, θ, and the taper.
  Eigen::Matrix<double, 5, 3> P = Eigen::Matrix<double, 5, 3>::Zero();
  const Eigen::Vector2d n = s.side();
  P(0, 0) = n.x();
  P(1, 0) = n.y();
  P(2, 1) = 1.0;
  P(4, 2) = 1.0;
  Eigen::Matrix4d H = Eigen::Matrix4d::Zero();
  Eigen::Vector4d g = Eigen::Vector4d::Zero();
  for (const Sample& sample : samples_) {
    const Model m = model(sample, s);
    const Point& p = points_[static_cast<std::size_t>(sample.point)];
    const Eigen::Vector3d df = (p.mean_f - p.mean_b) * m.slope;
    Eigen::Matrix<double, 3, 4> Jr;
    Jr.leftCols<3>() = df * (m.ddbar * P);
    Jr.col(3) = df * m.ddtaper;
    const Eigen::Matrix3d W = sample.weight * m.covariance.inverse();
    const Eigen::Vector3d e = sample.color - m.color;
    H.noalias() += Jr.transpose() * W * Jr;
    g.noalias() += Jr.transpose() * W * e;
  }
  if (width_prior[1] > 0.0) {
    const double info = 1.0 / (width_prior[1] * width_prior[1]);
    H(1, 1) += info;
    g[1] += info * (width_prior[0] - s.hx);
  }
  if (taper_step != nullptr && options_.taper_prior_per_px > 0.0) {
    const double info = 1.0 / (options_.taper_prior_per_px * options_.taper_prior_per_px);
    H(3, 3) += info;
    g[3] += info * (taper_prior - s.taper);
  }
  if (fix_width) fix_parameter(H, g, 1);
  if (taper_step == nullptr) fix_parameter(H, g, 3);
  Eigen::Matrix4d Hd = H;
  for (int i = 0; i < 4; ++i) Hd(i, i) += options_.damping * H(i, i) + 1e-12;
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(Hd);
  Eigen::Vector4d dr = ldlt.solve(g);  // ERRATA (3.25)
  if (!dr.allFinite()) dr.setZero();
  if (taper_step != nullptr) *taper_step = dr[3];
  return P * dr.head<3>();
}

double CcdProblem::contrast() const {
  if (points_.empty()) return 0.0;
  double total = 0.0;
  for (const Point& p : points_) {
    const Eigen::Vector3d d = p.mean_f - p.mean_b;
    total += std::sqrt(std::max(0.0, d.dot((p.cov_f + p.cov_b).llt().solve(d))));
  }
  return total / static_cast<double>(points_.size());
}

CcdFitter::CcdFitter(const CcdOptions& options) : options_(options), problem_(options) {}

CcdResult CcdFitter::fit(const cv::Mat& image, const ShaftState& initial) {
  check_argument(image.empty() || image.type() == CV_8UC3,
                 "CcdFitter: image must be CV_8UC3, got type ", image.type());
  CcdResult result;
  result.state = initial;
  if (image.empty() || !initial.finite() || !(initial.hx > 0.5) || !(initial.hy > 0.0)) {
    result.status =
        image.empty() || initial.finite() ? CcdStatus::kTooFewSamples : CcdStatus::kDiverged;
    return result;
  }
  ShaftState s = initial;
  double length = options_.initial_length_px;
  result.status = CcdStatus::kMaxIterations;
  for (int it = 0; it < options_.max_iterations; ++it) {
    const double L = std::min(length, options_.max_length_to_width * s.hx);
    const double edge =
        std::min(options_.max_edge_length_px,
                 options_.initial_edge_length_px * std::pow(options_.edge_growth, it));
    if (problem_.collect(image, s, std::max(L, 1.0), edge) < 4) {
      result.status = CcdStatus::kTooFewSamples;
      break;
    }
    if (it == 0) result.initial_cost = problem_.cost(s);
    const bool rigid = it < options_.rigid_iterations;
    double dk = 0.0;
    ShaftState::Vector ds =
        problem_.step(s, rigid, {initial.hx, options_.width_prior_px},
                      options_.estimate_taper && !rigid ? &dk : nullptr, initial.taper);
    // Trust region: at most half a normal length across, 30 % of the width, 0.15 rad, a width
    // change of 30 % over the edges by the taper.
    const double across = std::hypot(ds[0], ds[1]);
    if (across > 0.5 * L) ds.head<2>() *= 0.5 * L / across;
    ds[2] = std::clamp(ds[2], -0.3 * s.hx, 0.3 * s.hx);
    ds[4] = std::clamp(ds[4], -0.15, 0.15);
    dk = std::clamp(dk, -0.3 / edge, 0.3 / edge);
    const double taper =
        std::clamp(s.taper + dk, -options_.max_taper_per_px, options_.max_taper_per_px);
    dk = taper - s.taper;
    s = ShaftState::from_vector(s.vector() + ds);  // (3.24)
    s.theta = wrap_angle(s.theta);
    s.taper = taper;
    result.iterations = it + 1;
    result.contour_points = problem_.point_count();
    if (!s.finite() || !(s.hx > 0.5)) {
      result.status = CcdStatus::kDiverged;
      s = initial;
      break;
    }
    const double size = std::hypot(ds[0], ds[1]) + std::abs(ds[2]) + 100.0 * std::abs(ds[4]) +
                        100.0 * s.hx * std::abs(dk);  // width change at 100 px
    const bool contracted = length <= options_.min_length_px * 1.0001 || L < length;
    if (size < options_.step_tolerance && it >= options_.rigid_iterations &&
        (contracted || it >= 3)) {
      result.status = CcdStatus::kConverged;
      break;
    }
    length = std::max(options_.min_length_px, options_.contraction * length);
  }
  if (result.status != CcdStatus::kTooFewSamples || result.iterations > 0) {
    result.final_cost = problem_.cost(s);
    result.contrast = problem_.contrast();
  }
  result.state = s;
  return result;
}

}  // namespace onlinesurg::tracking

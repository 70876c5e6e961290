#include "onlinesurg/gesture/features.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/limits.hpp"

namespace onlinesurg::gesture {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

Vector6d stacked(const TrajectorySample& s) {
  Vector6d v;
  v << s.instrument[0].position_mm, s.instrument[1].position_mm;
  return v;
}

/// The point at fraction u of the segment a -> b (gripper from a).
TrajectorySample lerp(const TrajectorySample& a, const TrajectorySample& b, double u) {
  TrajectorySample s;
  s.time_s = a.time_s + u * (b.time_s - a.time_s);
  for (std::size_t i = 0; i < 2; ++i) {
    s.instrument[i].position_mm = a.instrument[i].position_mm +
                                  u * (b.instrument[i].position_mm - a.instrument[i].position_mm);
    s.instrument[i].force_n =
        a.instrument[i].force_n + u * (b.instrument[i].force_n - a.instrument[i].force_n);
    s.instrument[i].gripper = a.instrument[i].gripper;
  }
  return s;
}

void angle_features(const Eigen::Vector3d& u, const Eigen::Vector3d& v, double min_norm,
                    double* cos_out, double* sin_out) {
  const double nu = u.norm();
  const double nv = v.norm();
  if (nu <= min_norm || nv <= min_norm) {
    *cos_out = 0;
    *sin_out = 0;
    return;
  }
  const double denom = nu * nv;
  *cos_out = std::clamp(u.dot(v) / denom, -1.0, 1.0);          // (4.2), ERRATA: dot product
  *sin_out = std::clamp(u.cross(v).norm() / denom, 0.0, 1.0);  // (4.3), ERRATA: cross product
}

/// Each new point lies `spacing` (chord) past the previous along the polyline, so there are at
/// most path length / spacing + 1 of them: refuse more than max_items before allocating any.
void check_resampled_count(const Trajectory& trajectory, double spacing_mm) {
  double length = 0;
  for (std::size_t i = 1; i < trajectory.size(); ++i)
    length += (stacked(trajectory.samples[i]) - stacked(trajectory.samples[i - 1])).norm();
  const double points = length / spacing_mm + 1;
  const auto limit = input_limits().max_items;
  check_argument(points <= static_cast<double>(limit), "resample_equidistant: ", points,
                 " resampled points (path ", length, " mm / spacing ", spacing_mm,
                 " mm) exceed the limit max_items = ", limit);
}

}  // namespace

Trajectory resample_equidistant(const Trajectory& trajectory, double spacing_mm) {
  check_argument(spacing_mm >= kMinSpacingMm && spacing_mm <= kMaxSpacingMm,
                 "resample_equidistant: spacing_mm must be in [", kMinSpacingMm, ", ",
                 kMaxSpacingMm, "], got ", spacing_mm);
  check_trajectory(trajectory, "resample_equidistant");
  Trajectory out;
  if (trajectory.empty()) return out;
  check_resampled_count(trajectory, spacing_mm);
  out.samples.push_back(trajectory.samples.front());
  const double l2 = spacing_mm * spacing_mm;
  Vector6d q = stacked(out.samples.back());
  std::size_t segment = 0;
  double u_start = 0;  // position within the current segment
  const std::size_t n = trajectory.size();
  while (segment + 1 < n) {
    const TrajectorySample& sa = trajectory.samples[segment];
    const TrajectorySample& sb = trajectory.samples[segment + 1];
    const Vector6d a = stacked(sa);
    const Vector6d d = stacked(sb) - a;
    const double dd = d.squaredNorm();
    if (dd == 0 || (stacked(sb) - q).squaredNorm() < l2) {
      ++segment;  // the segment ends inside the sphere of radius l around q
      u_start = 0;
      continue;
    }
    // Exit point of the segment from the sphere ‖a + u d − q‖ = l: the larger root.
    const Vector6d aq = a - q;
    const double half_b = d.dot(aq);
    const double c = aq.squaredNorm() - l2;
    const double disc = std::max(0.0, half_b * half_b - dd * c);
    double u = (-half_b + std::sqrt(disc)) / dd;
    u = std::clamp(u, u_start, 1.0);
    out.samples.push_back(lerp(sa, sb, u));
    q = stacked(out.samples.back());
    u_start = u;
  }
  return out;
}

bool FeatureOptions::is_valid(std::string* why) const {
  if (!(spacing_mm >= kMinSpacingMm && spacing_mm <= kMaxSpacingMm)) {
    return invalid(why, detail::concat("spacing_mm must be in [", kMinSpacingMm, ", ",
                                       kMaxSpacingMm, "], got ", spacing_mm));
  }
  if (!(min_step_mm >= 0) || !std::isfinite(min_step_mm)) {
    return invalid(why, detail::concat("min_step_mm must be >= 0, got ", min_step_mm));
  }
  if (!(min_time_step_s > 0) || !std::isfinite(min_time_step_s)) {
    return invalid(why, detail::concat("min_time_step_s must be > 0, got ", min_time_step_s));
  }
  return true;
}

Eigen::MatrixXd compute_features(const Trajectory& resampled, const FeatureOptions& options) {
  check_options(options, "FeatureOptions");
  const auto& s = resampled.samples;
  if (s.size() < 3) return Eigen::MatrixXd(0, kFeatureCount);
  std::size_t i = kLeft;
  std::size_t j = kRight;
  if (options.order_by_activity) {
    double path[2] = {0, 0};
    for (std::size_t n = 1; n < s.size(); ++n) {
      for (std::size_t k = 0; k < 2; ++k) {
        path[k] += (s[n].instrument[k].position_mm - s[n - 1].instrument[k].position_mm).norm();
      }
    }
    if (!(path[kLeft] > path[kRight])) std::swap(i, j);  // i = dominant; a tie picks the right
  }
  const auto rows = static_cast<Eigen::Index>(s.size() - 2);
  Eigen::MatrixXd f(rows, kFeatureCount);
  for (std::size_t n = 1; n + 1 < s.size(); ++n) {
    const Eigen::Index r = static_cast<Eigen::Index>(n - 1);
    const Eigen::Vector3d& pi = s[n].instrument[i].position_mm;
    const Eigen::Vector3d& pj = s[n].instrument[j].position_mm;
    const Eigen::Vector3d dpi_prev = pi - s[n - 1].instrument[i].position_mm;
    const Eigen::Vector3d dpi = s[n + 1].instrument[i].position_mm - pi;
    const Eigen::Vector3d dpj_prev = pj - s[n - 1].instrument[j].position_mm;
    double c = 0;
    double sn = 0;
    angle_features(dpi_prev, dpi, options.min_step_mm, &c, &sn);  // f1, f2: angle α
    f(r, 0) = c;
    f(r, 1) = sn;
    angle_features(dpi, pj - pi, options.min_step_mm, &c, &sn);  // f3, f4: angle β
    f(r, 2) = c;
    f(r, 3) = sn;
    const double dt = std::max(options.min_time_step_s, s[n].time_s - s[n - 1].time_s);
    f(r, 4) = dpi_prev.norm() / dt;  // (4.4)
    f(r, 5) = dpj_prev.norm() / dt;
    const double distance = (pi - pj).norm();  // (4.5)
    f(r, 6) = distance;
    f(r, 7) =
        distance -
        (s[n - 1].instrument[i].position_mm - s[n - 1].instrument[j].position_mm).norm();  // (4.6)
    f(r, 8) = s[n].instrument[i].gripper >= 0.5 ? 1.0 : 0.0;                               // (4.7)
    f(r, 9) = s[n].instrument[j].gripper >= 0.5 ? 1.0 : 0.0;
    f(r, 10) = s[n].instrument[i].force_n.norm();  // (4.8)
    f(r, 11) = s[n].instrument[j].force_n.norm();
  }
  return f;
}

Eigen::MatrixXd extract_features(const Trajectory& raw, const FeatureOptions& options) {
  check_options(options, "FeatureOptions");
  return compute_features(resample_equidistant(raw, options.spacing_mm), options);
}

FeatureNormalizer::FeatureNormalizer()
    : minimum_(Eigen::VectorXd::Zero(kFeatureCount)),
      maximum_(Eigen::VectorXd::Ones(kFeatureCount)) {}

FeatureNormalizer FeatureNormalizer::fit(const std::vector<Eigen::MatrixXd>& features) {
  FeatureNormalizer n;
  n.minimum_.setConstant(std::numeric_limits<double>::infinity());
  n.maximum_.setConstant(-std::numeric_limits<double>::infinity());
  Eigen::Index total = 0;
  for (const auto& m : features) {
    check_argument(m.cols() == kFeatureCount, "FeatureNormalizer: ", kFeatureCount,
                   " columns expected, got ", m.cols());
    check_argument(m.allFinite(), "FeatureNormalizer: non-finite feature value");
    total += m.rows();
    if (m.rows() == 0) continue;
    n.minimum_ = n.minimum_.cwiseMin(m.colwise().minCoeff().transpose());
    n.maximum_ = n.maximum_.cwiseMax(m.colwise().maxCoeff().transpose());
  }
  check_argument(total > 0, "FeatureNormalizer: no feature rows to fit");
  return n;
}

Eigen::MatrixXd FeatureNormalizer::apply(const Eigen::MatrixXd& features) const {
  check_argument(features.cols() == kFeatureCount, "FeatureNormalizer: ", kFeatureCount,
                 " columns expected, got ", features.cols());
  Eigen::MatrixXd out(features.rows(), features.cols());
  for (Eigen::Index k = 0; k < features.cols(); ++k) {
    const double range = maximum_[k] - minimum_[k];
    if (range > 0) {
      out.col(k) = (features.col(k).array() - minimum_[k]) / range;
    } else {
      out.col(k).setZero();
    }
  }
  return out;
}

nlohmann::json FeatureNormalizer::to_json() const {
  return {{"minimum", std::vector<double>(minimum_.data(), minimum_.data() + minimum_.size())},
          {"maximum", std::vector<double>(maximum_.data(), maximum_.data() + maximum_.size())}};
}

FeatureNormalizer FeatureNormalizer::from_json(const nlohmann::json& json,
                                               const std::string& source) {
  FeatureNormalizer n;
  for (const char* key : {"minimum", "maximum"}) {
    if (!json.is_object() || !json.contains(key) || !json[key].is_array() ||
        json[key].size() != static_cast<std::size_t>(kFeatureCount)) {
      throw InputError(
          source, detail::concat("normalizer '", key, "' must hold ", kFeatureCount, " numbers"));
    }
    Eigen::VectorXd& v = std::string(key) == "minimum" ? n.minimum_ : n.maximum_;
    for (int k = 0; k < kFeatureCount; ++k) {
      const auto& x = json[key][static_cast<std::size_t>(k)];
      if (!x.is_number() || !std::isfinite(x.get<double>())) {
        throw InputError(source, detail::concat("normalizer '", key, "'[", k, "] is not a number"));
      }
      v[k] = x.get<double>();
    }
  }
  return n;
}

}  // namespace onlinesurg::gesture

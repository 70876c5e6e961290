#include "onlinesurg/control/haptics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {

bool PathFollowingOptions::is_valid(std::string* why) const {
  if (!(k1 > 0.0 && std::isfinite(k1)))
    return invalid(why, detail::concat("k1 must be > 0, got ", k1));
  if (!(k2 > 0.0 && std::isfinite(k2)))
    return invalid(why, detail::concat("k2 must be > 0, got ", k2));
  if (!(k3 > 0.0 && std::isfinite(k3)))
    return invalid(why, detail::concat("k3 must be > 0, got ", k3));
  if (!(gamma > 0.0 && std::isfinite(gamma)))
    return invalid(why, detail::concat("gamma must be > 0, got ", gamma));
  if (!(theta_a > 0.0 && theta_a < std::numbers::pi / 2)) {
    return invalid(why, detail::concat("theta_a must be in (0, pi/2), got ", theta_a));
  }
  if (!(max_omega > 0.0 && std::isfinite(max_omega))) return invalid(why, "max_omega must be > 0");
  if (!(max_s_dot > 0.0 && std::isfinite(max_s_dot)))
    return invalid(why, detail::concat("max_s_dot must be > 0, got ", max_s_dot));
  return true;
}

bool HapticForceOptions::is_valid(std::string* why) const {
  if (!(damping_max_force >= 0.0 && std::isfinite(damping_max_force)))
    return invalid(why, "damping_max_force must be >= 0");
  if (!(damping_speed > 0.0 && std::isfinite(damping_speed)))
    return invalid(why, "damping_speed must be > 0");
  if (!(kp >= 0.0 && std::isfinite(kp))) return invalid(why, "kp must be >= 0");
  if (!(kd >= 0.0 && std::isfinite(kd))) return invalid(why, "kd must be >= 0");
  if (!(max_force > 0.0 && std::isfinite(max_force))) return invalid(why, "max_force must be > 0");
  return true;
}

bool HapticGuideOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!law.is_valid(&inner)) return invalid(why, "law: " + inner);
  if (!force.is_valid(&inner)) return invalid(why, "force: " + inner);
  if (!predictor.is_valid(&inner)) return invalid(why, "predictor: " + inner);
  if (!(rate_hz > 0.0 && std::isfinite(rate_hz))) return invalid(why, "rate_hz must be > 0");
  TremorFilterOptions t = tremor;
  t.sample_rate_hz = rate_hz;
  if (!t.is_valid(&inner)) return invalid(why, "tremor: " + inner);
  if (!(max_speed > 0.0 && std::isfinite(max_speed))) return invalid(why, "max_speed must be > 0");
  if (!(stale_after > 0.0 && std::isfinite(stale_after)))
    return invalid(why, "stale_after must be > 0");
  if (!(motion_scale > 0.0 && std::isfinite(motion_scale)))
    return invalid(why, "motion_scale must be > 0");
  if (!(stale_fade > 0.0 && std::isfinite(stale_fade)))
    return invalid(why, detail::concat("stale_fade must be > 0, got ", stale_fade));
  if (!(max_position > 0.0 && std::isfinite(max_position)))
    return invalid(why, detail::concat("max_position must be > 0, got ", max_position));
  return true;
}

double approach_angle(double y1, const PathFollowingOptions& options) {
  return -options.theta_a * std::tanh(options.k3 * y1);
}

PathFollowingCommand path_following_law(const PathErrors& e, double v,
                                        const PathFollowingOptions& o) {
  PathFollowingCommand c;
  const double th = std::tanh(o.k3 * e.y1);
  c.delta = -o.theta_a * th;
  c.s_dot = v * std::cos(e.theta) + o.k1 * e.s1;                           // (4.39)
  const double y1_dot = v * std::sin(e.theta) - e.kappa * c.s_dot * e.s1;  // (4.34)
  const double delta_dot = -o.theta_a * o.k3 * (1.0 - th * th) * y1_dot;
  // (sin θ − sin δ)/(θ − δ) = cos((θ+δ)/2)·sinc((θ−δ)/2), finite at θ = δ.
  const double half = 0.5 * (e.theta - c.delta);
  const double sinc = std::abs(half) < 1e-8 ? 1.0 : std::sin(half) / half;
  const double ratio = std::cos(0.5 * (e.theta + c.delta)) * sinc;
  const double theta_dot =
      delta_dot - o.gamma * e.y1 * v * ratio - o.k2 * (e.theta - c.delta);  // (4.38)
  const double omega = theta_dot + e.kappa * c.s_dot;                       // (4.37), ERRATA
  c.omega = std::clamp(std::isfinite(omega) ? omega : 0.0, -o.max_omega, o.max_omega);
  c.saturated = c.omega != omega;
  c.s_dot = std::isnan(c.s_dot) ? 0.0 : std::clamp(c.s_dot, -o.max_s_dot, o.max_s_dot);
  return c;
}

Eigen::Vector2d damping_force(const Eigen::Vector2d& q_prev, const Eigen::Vector2d& q, double dt,
                              const HapticForceOptions& options) {
  const Eigen::Vector2d d = q_prev - q;
  const double l = d.norm();
  if (!(l > 1e-15) || !std::isfinite(l) || !(dt > 0.0)) return Eigen::Vector2d::Zero();
  const double a = 1.0 / std::pow(options.damping_speed * dt, 2);
  const double s_d = (1.0 - std::exp(-a * l * l)) * options.damping_max_force;  // (4.40)
  return d / l * s_d;                                                           // (4.41)
}

Eigen::Vector2d fixture_force(const Eigen::Vector2d& proxy, const Eigen::Vector2d& q,
                              const Eigen::Vector2d& proxy_velocity,
                              const Eigen::Vector2d& q_velocity,
                              const HapticForceOptions& options) {
  return options.kp * (proxy - q) + options.kd * (proxy_velocity - q_velocity);  // (4.42)
}

namespace {
TremorFilterOptions tremor_at(const HapticGuideOptions& o) {
  TremorFilterOptions t = o.tremor;
  t.sample_rate_hz = o.rate_hz;
  return t;
}

/// A device or vision sample the loop may use: finite and inside ±limit (mm).
bool plausible(const Eigen::Vector2d& p, double limit) {
  return p.allFinite() && p.cwiseAbs().maxCoeff() <= limit;
}
}  // namespace

HapticGuide::HapticGuide(const PlanarPath& path, const HapticGuideOptions& options)
    : path_(&path),
      options_((check_options(options, "HapticGuideOptions"), options)),
      predictor_(options.predictor),
      tremor_(tremor_at(options)),
      dt_(1.0 / options.rate_hz) {}

void HapticGuide::engage(const Eigen::Vector2d& blade, double blade_angle,
                         const Eigen::Vector2d& device) {
  check_argument(blade.allFinite() && std::isfinite(blade_angle) && device.allFinite(),
                 "HapticGuide::engage: blade, angle and device position must be finite");
  predictor_.reset();
  predictor_.correct(blade);
  held_ = blade;
  tremor_.reset(device);
  s_ = path_->closest(blade);  // (4.28): the virtual target starts at the closest point
  theta_m_ = blade_angle;
  fixture_weight_ = 1.0;
  device_prev_ = device;
  device_raw_ = device;
  device_origin_ = device;
  blade_origin_ = blade;
  engaged_ = true;
}

void HapticGuide::set_path(const PlanarPath& path) noexcept {
  path_ = &path;
  if (engaged_) s_ = path.closest(predictor_.position());
}

HapticOutput HapticGuide::step(const HapticInput& input) noexcept {
  HapticOutput out;
  if (!engaged_) {
    out.flags = kHapticNotEngaged;
    return out;
  }
  Eigen::Vector2d raw = input.device_position;
  if (!plausible(raw, options_.max_position)) {
    out.flags |= kHapticDeviceRejected;
    raw = device_raw_;
  }
  const Eigen::Vector2d raw_prev = device_raw_;
  device_raw_ = raw;
  const Eigen::Vector2d h = tremor_.step(raw);
  const Eigen::Vector2d h_dot = (h - device_prev_) / dt_;
  device_prev_ = h;

  predictor_.predict(dt_);
  if (input.has_vision) {
    if (plausible(input.vision_blade, options_.max_position) &&
        predictor_.correct(input.vision_blade)) {
      held_ = input.vision_blade;
    } else {
      out.flags |= kHapticVisionRejected;
    }
  }
  const bool stale = predictor_.time_since_measurement() > options_.stale_after;
  if (stale) out.flags |= kHapticVisionStale;
  const double fade_step = dt_ / options_.stale_fade;
  fixture_weight_ = std::clamp(fixture_weight_ + (stale ? -fade_step : fade_step), 0.0, 1.0);
  const bool predict = options_.predict_between_frames;
  const Eigen::Vector2d q = predict ? Eigen::Vector2d(predictor_.position()) : held_;

  const Eigen::Vector2d dir(std::cos(theta_m_), std::sin(theta_m_));
  double v = std::clamp(h_dot.dot(dir) / options_.motion_scale, 0.0, options_.max_speed);
  if (!std::isfinite(v) || stale) v = 0.0;
  if (s_ >= path_->length()) {
    out.flags |= kHapticEndOfPath;
    v = 0.0;
  }
  out.errors = path_->errors(q, theta_m_, s_);
  PathFollowingCommand cmd = path_following_law(out.errors, v, options_.law);
  if (stale) cmd = {};
  if (cmd.saturated) out.flags |= kHapticOmegaSaturated;
  s_ = std::clamp(s_ + cmd.s_dot * dt_, 0.0, path_->length());
  theta_m_ += cmd.omega * dt_;

  const Eigen::Vector2d proxy = device_origin_ + options_.motion_scale * (q - blade_origin_);
  const Eigen::Vector2d proxy_velocity =
      stale || !predict ? Eigen::Vector2d::Zero()
                        : Eigen::Vector2d(options_.motion_scale * predictor_.velocity());
  const Eigen::Vector2d raw_velocity = (raw - raw_prev) / dt_;
  Eigen::Vector2d f = damping_force(raw_prev, raw, dt_, options_.force) +
                      fixture_weight_ * fixture_force(proxy, raw, proxy_velocity, raw_velocity,
                                                      options_.force);  // (4.43)
  if (!f.allFinite()) f.setZero();
  const double fn = f.norm();
  if (fn > options_.force.max_force) {
    f *= options_.force.max_force / fn;
    out.flags |= kHapticForceSaturated;
  }
  out.force = f;
  out.v = v;
  out.omega = cmd.omega;
  out.blade_angle = theta_m_;
  out.blade_estimate = q;
  return out;
}

}  // namespace onlinesurg::control

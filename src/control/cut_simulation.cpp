#include "onlinesurg/control/cut_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <random>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {

bool OperatorOptions::is_valid(std::string* why) const {
  if (!(forward_speed > 0.0 && std::isfinite(forward_speed)))
    return invalid(why, "forward_speed must be > 0");
  if (!(tremor_amplitude >= 0.0 && std::isfinite(tremor_amplitude)))
    return invalid(why, "tremor_amplitude must be >= 0");
  if (!(tremor_hz > 0.0 && std::isfinite(tremor_hz))) return invalid(why, "tremor_hz must be > 0");
  if (!(drift_speed >= 0.0 && std::isfinite(drift_speed)))
    return invalid(why, "drift_speed must be >= 0");
  if (!(drift_time > 0.0 && std::isfinite(drift_time)))
    return invalid(why, "drift_time must be > 0");
  if (!(reaction_delay >= 0.0 && reaction_delay < 5.0))
    return invalid(why, "reaction_delay must be in [0, 5) s");
  if (!(lateral_gain >= 0.0 && angle_gain >= 0.0 && angle_noise >= 0.0 && hand_compliance >= 0.0)) {
    return invalid(why, "gains, noise and compliance must be >= 0");
  }
  return true;
}

bool CutSimulationOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!guide.is_valid(&inner)) return invalid(why, "guide: " + inner);
  if (!human.is_valid(&inner)) return invalid(why, "human: " + inner);
  if (!(std::isfinite(amplitude) && wavelength > 0.0 && length > 0.0))
    return invalid(why, "bad path geometry");
  if (!(duration > 0.0 && duration < 3600.0))
    return invalid(why, "duration must be in (0, 3600) s");
  if (!(std::isfinite(start_offset) && std::isfinite(start_angle)))
    return invalid(why, "start must be finite");
  if (!(approach_length >= 0.0)) return invalid(why, "approach_length must be >= 0");
  if (!(vision_rate_hz > 0.0 && vision_rate_hz <= guide.rate_hz))
    return invalid(why, "vision_rate_hz must be in (0, rate_hz]");
  if (!(vision_noise >= 0.0 && mm_per_px > 0.0 && structure_width > 0.0))
    return invalid(why, "noise/scale/width out of range");
  if (sample_every < 1) return invalid(why, "sample_every must be >= 1");
  return true;
}

CutSimulationResult simulate_cut(const CutSimulationOptions& o, const ProgressCallback& progress) {
  check_options(o, "CutSimulationOptions");
  const PlanarPath path = make_sine_path(o.amplitude, o.wavelength, o.length, 481);
  const double dt = 1.0 / o.guide.rate_hz;
  const auto steps = static_cast<std::size_t>(std::ceil(o.duration / dt));
  const auto vision_every = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::lround(o.guide.rate_hz / o.vision_rate_hz)));
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const OperatorOptions& op = o.human;

  // Start: a little along the path, offset to the left normal.
  const double r0 = 1.0;
  const PathPoint p0 = path.evaluate(r0);
  const Eigen::Vector2d t0 = p0.d1.normalized(), n0(-t0.y(), t0.x());
  Eigen::Vector2d blade = p0.position + o.start_offset * n0;
  double theta_m = p0.tangent_angle() + o.start_angle;
  Eigen::Vector2d hand = blade;  // device and blade frames coincide at engagement (motion scale 1)
  double stylus_angle = theta_m;
  double drift = 0.0, tremor_phase = 0.0;
  const double drift_decay = std::exp(-dt / op.drift_time);
  const double drift_kick = op.drift_speed * std::sqrt(1.0 - drift_decay * drift_decay);

  HapticGuide guide(path, o.guide);
  TremorFilter<2> manual_filter(TremorFilterOptions{o.guide.tremor.cutoff_hz, o.guide.rate_hz});
  const Eigen::Vector2d tremor0(0.0, op.tremor_amplitude);  // the tremor term below at phase 0
  if (o.mode == CutMode::kGuided) guide.engage(blade, theta_m, hand + tremor0);
  manual_filter.reset(hand + tremor0);
  // What the manual operator saw, delayed: (lateral error, tangent angle, normal).
  struct Seen {
    double y = 0.0, theta_c = 0.0, theta_m = 0.0;
  };
  std::deque<Seen> seen;
  const auto delay_steps = static_cast<std::size_t>(std::lround(op.reaction_delay / dt));

  CutSimulationResult result;
  Stopwatch watch;
  double r_track = path.closest(blade);
  double sum_y2 = 0, sum_a2 = 0, on = 0;
  std::size_t n_after = 0;
  Eigen::Vector2d force = Eigen::Vector2d::Zero();
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    // Ground truth errors at the closest point (4.28).
    r_track = path.closest_local(blade, r_track);
    const PathErrors truth = path.errors(blade, theta_m, r_track);
    const double lateral = truth.y1;
    // Operator intent.
    drift = drift_decay * drift + drift_kick * gauss(rng);
    tremor_phase += 2.0 * std::numbers::pi * op.tremor_hz * dt;
    const Eigen::Vector2d tremor =
        op.tremor_amplitude *
        Eigen::Vector2d(0.6 * std::sin(tremor_phase), std::cos(1.07 * tremor_phase));
    Eigen::Vector2d device;
    if (o.mode == CutMode::kGuided) {
      // The operator pushes forward along the blade and follows the fixture force with the hand.
      const Eigen::Vector2d dir(std::cos(theta_m), std::sin(theta_m));
      const Eigen::Vector2d nrm(-dir.y(), dir.x());
      hand += dt * (op.forward_speed * dir + drift * nrm + op.hand_compliance * force);
      device = hand + tremor;
      HapticInput in;
      in.device_position = device;
      if (k % vision_every == 0) {
        in.has_vision = true;
        in.vision_blade = blade + o.vision_noise * Eigen::Vector2d(gauss(rng), gauss(rng));
      }
      const HapticOutput out = guide.step(in);
      force = out.force;
      blade += dt * out.v * Eigen::Vector2d(std::cos(theta_m), std::sin(theta_m));
      theta_m = out.blade_angle;
      result.max_force = std::max(result.max_force, force.norm());
      if (k % static_cast<std::size_t>(o.sample_every) == 0) {
        result.samples.push_back({t, blade, device, lateral, wrap_angle(theta_m - truth.theta_c),
                                  force.norm(), out.v, false});
      }
    } else {
      seen.push_back({lateral, truth.theta_c, theta_m});
      const Seen s = seen.size() > delay_steps ? seen[seen.size() - 1 - delay_steps] : seen.front();
      if (seen.size() > delay_steps + 2) seen.pop_front();
      const Eigen::Vector2d tangent(std::cos(s.theta_c), std::sin(s.theta_c));
      const Eigen::Vector2d normal(-tangent.y(), tangent.x());
      hand += dt * (op.forward_speed * tangent + (-op.lateral_gain * s.y + drift) * normal);
      stylus_angle += dt * op.angle_gain * wrap_angle(s.theta_c - s.theta_m) +
                      std::sqrt(dt) * op.angle_noise * gauss(rng);
      device = hand + tremor;
      const Eigen::Vector2d filtered = manual_filter.step(device);
      const Eigen::Vector2d move = filtered - blade;
      blade = filtered;
      theta_m = stylus_angle;
      if (k % static_cast<std::size_t>(o.sample_every) == 0) {
        result.samples.push_back({t, blade, device, lateral, wrap_angle(theta_m - truth.theta_c),
                                  0.0, move.norm() / dt, false});
      }
    }
    const bool after = r_track > r0 + o.approach_length;
    if (after) {
      sum_y2 += lateral * lateral;
      const double ae = wrap_angle(theta_m - truth.theta_c);
      sum_a2 += ae * ae;
      on += std::abs(lateral) <= 0.5 * o.structure_width ? 1.0 : 0.0;
      result.lateral_max = std::max(result.lateral_max, std::abs(lateral));
      ++n_after;
      if (!result.samples.empty()) result.samples.back().after_approach = true;
    }
    result.completed_length = r_track;
    ++result.steps;
    if (r_track >= path.length() - 0.5) {
      result.status = CutStatus::kCompleted;
      break;
    }
    if (k % 1000 == 0) report_progress(progress, k, steps, "cut");
  }
  if (n_after > 0) {
    result.lateral_rms = std::sqrt(sum_y2 / static_cast<double>(n_after));
    result.angle_rms_deg =
        std::sqrt(sum_a2 / static_cast<double>(n_after)) * 180.0 / std::numbers::pi;
    result.time_on_structure = on / static_cast<double>(n_after);
  }
  result.lateral_rms_px = result.lateral_rms / o.mm_per_px;
  if (result.status != CutStatus::kCompleted && result.time_on_structure < 0.5 && n_after > 0) {
    result.status = CutStatus::kLeftStructure;
  }
  result.elapsed_s = watch.seconds();
  return result;
}

}  // namespace onlinesurg::control

#include "onlinesurg/control/cut_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <numbers>
#include <opencv2/imgproc.hpp>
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
  if (path_from_image) {
    if (image_width < 32 || image_height < 32 || image_width > 4096 || image_height > 4096)
      return invalid(why, "image_width and image_height must be in [32, 4096]");
    if (!(image_noise >= 0.0 && std::isfinite(image_noise)))
      return invalid(why, "image_noise must be >= 0");
    if (!image_extraction.is_valid(&inner)) return invalid(why, "image_extraction: " + inner);
    if (structure_width / mm_per_px > 0.5 * image_height)
      return invalid(why, "the structure is wider than half the micro-camera window");
  }
  return true;
}

namespace {

/// The micro-camera of path_from_image: renders a window (axes parallel to the path frame,
/// centred at `centre`, mm) with the structure drawn along the true path, extracts the path
/// (extract_cut_path), and returns it as path-frame points; accumulates the deviation from the
/// truth in px. Empty when no usable structure was found.
class MicroCamera {
 public:
  MicroCamera(const PlanarPath& truth, const CutSimulationOptions& o) : truth_(truth), o_(o) {}

  std::vector<Eigen::Vector2d> extract(const Eigen::Vector2d& centre, std::mt19937_64& rng) {
    const double s = o_.mm_per_px;
    const Eigen::Vector2d origin =
        centre - 0.5 * s * Eigen::Vector2d(o_.image_width, o_.image_height);
    image_.create(o_.image_height, o_.image_width, CV_8UC1);
    image_.setTo(cv::Scalar(190));
    // Draw the structure: the true path around the window, fixed point with 4 fractional bits.
    const double r_c = truth_.closest(centre);
    const double reach = 0.5 * s * std::hypot(o_.image_width, o_.image_height) + o_.structure_width;
    poly_.clear();
    for (double r = std::max(0.0, r_c - reach); r <= std::min(truth_.length(), r_c + reach);
         r += 4 * s) {  // 0.1 mm chords: sagitta < 0.01 px
      const Eigen::Vector2d px = (truth_.evaluate(r).position - origin) / s;
      poly_.emplace_back(static_cast<int>(std::lround(16 * px.x())),
                         static_cast<int>(std::lround(16 * px.y())));
    }
    const int thickness = std::max(1, static_cast<int>(std::lround(o_.structure_width / s)));
    if (poly_.size() >= 2)
      cv::polylines(image_, poly_, false, cv::Scalar(60), thickness, cv::LINE_AA, 4);
    if (o_.image_noise > 0.0) {
      noise_.create(image_.size(), CV_16SC1);
      cv::RNG cv_rng(rng());
      cv_rng.fill(noise_, cv::RNG::NORMAL, 0.0, o_.image_noise);
      cv::Mat grey;
      image_.convertTo(grey, CV_16SC1);
      grey += noise_;
      grey.convertTo(image_, CV_8UC1);  // saturating
    }
    ++frames_;
    std::vector<Eigen::Vector2d> out;
    const CutPathResult cut = extract_cut_path(image_, o_.image_extraction);
    if (cut.status != CutPathStatus::kOk) {
      ++failures_;
      return out;
    }
    // The skeleton forks where the band meets the window border or ends: drop half a width.
    double x0 = INFINITY, x1 = -INFINITY;
    for (const Eigen::Vector2d& p : cut.skeleton)
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
    const double margin = 0.5 * thickness + 3.0;
    trimmed_.clear();
    for (const Eigen::Vector2d& p : cut.skeleton) {
      if (p.x() >= x0 + margin && p.x() <= x1 - margin) trimmed_.push_back(p);
    }
    if (trimmed_.size() < 20 || x1 - x0 - 2 * margin < 0.25 * o_.image_width) {
      ++failures_;
      return out;
    }
    const PSpline spline = PSpline::fit(trimmed_, o_.image_extraction.spline);
    constexpr int kPoints = 25;
    double r_hint = r_c;
    for (int i = 0; i < kPoints; ++i) {
      const double u = spline.x_min() + (spline.x_max() - spline.x_min()) * i / (kPoints - 1);
      const Eigen::Vector2d p = origin + s * Eigen::Vector2d(u, spline(u));
      r_hint = truth_.closest_local(p, r_hint);
      const double d = (p - truth_.evaluate(r_hint).position).norm() / s;
      dev2_ += d * d;
      ++dev_n_;
      dev_max_ = std::max(dev_max_, d);
      out.push_back(p);
    }
    return out;
  }

  void summarise(CutSimulationResult& r) const {
    r.image_frames = frames_;
    r.image_failures = failures_;
    r.path_deviation_rms_px = dev_n_ > 0 ? std::sqrt(dev2_ / static_cast<double>(dev_n_)) : 0.0;
    r.path_deviation_max_px = dev_max_;
  }

 private:
  const PlanarPath& truth_;
  const CutSimulationOptions& o_;
  cv::Mat image_, noise_;
  std::vector<cv::Point> poly_;
  std::vector<Eigen::Vector2d> trimmed_;
  std::size_t frames_ = 0, failures_ = 0, dev_n_ = 0;
  double dev2_ = 0.0, dev_max_ = 0.0;
};

}  // namespace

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

  // path_from_image: the guide follows the path seen by the micro-camera, re-extracted each
  // vision frame (two slots: the guide points at the current one while the next is built).
  const bool from_image = o.mode == CutMode::kGuided && o.path_from_image;
  MicroCamera camera(path, o);
  std::unique_ptr<PlanarPath> seen_path[2];
  int slot = 0;
  if (from_image) {
    const std::vector<Eigen::Vector2d> pts = camera.extract(blade, rng);
    check_argument(pts.size() >= 3, "simulate_cut: no structure in the first micro-camera image");
    seen_path[0] = std::make_unique<PlanarPath>(pts);
  }
  HapticGuide guide(from_image ? *seen_path[0] : path, o.guide);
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
        if (from_image && k > 0) {
          const std::vector<Eigen::Vector2d> pts = camera.extract(in.vision_blade, rng);
          if (pts.size() >= 3) {
            slot ^= 1;
            seen_path[slot] = std::make_unique<PlanarPath>(pts);
            guide.set_path(*seen_path[slot]);
          }
        }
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
  if (from_image) camera.summarise(result);
  if (result.status != CutStatus::kCompleted && result.time_on_structure < 0.5 && n_after > 0) {
    result.status = CutStatus::kLeftStructure;
  }
  result.elapsed_s = watch.seconds();
  return result;
}

}  // namespace onlinesurg::control

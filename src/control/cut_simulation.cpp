#include "onlinesurg/control/cut_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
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

/// One run of the cutting simulation: the blade, the operator (hand, drift, tremor, delayed
/// perception), the haptic guide or the manual tremor filter, and the error statistics after the
/// approach. One random stream feeds the operator, the vision noise and the micro-camera.
class CutRun {
 public:
  explicit CutRun(const CutSimulationOptions& o)
      : o_(o),
        op_(o.human),
        path_(make_sine_path(o.amplitude, o.wavelength, o.length, 481)),
        dt_(1.0 / o.guide.rate_hz),
        steps_(static_cast<std::size_t>(std::ceil(o.duration / dt_))),
        vision_every_(std::max<std::size_t>(
            1, static_cast<std::size_t>(std::lround(o.guide.rate_hz / o.vision_rate_hz)))),
        rng_(o.seed),
        drift_decay_(std::exp(-dt_ / op_.drift_time)),
        drift_kick_(op_.drift_speed * std::sqrt(1.0 - drift_decay_ * drift_decay_)),
        from_image_(o.mode == CutMode::kGuided && o.path_from_image),
        camera_(path_, o),
        manual_filter_(TremorFilterOptions{o.guide.tremor.cutoff_hz, o.guide.rate_hz}),
        delay_steps_(static_cast<std::size_t>(std::lround(op_.reaction_delay / dt_))) {
    // Start: a little along the path, offset to the left normal.
    const PathPoint p0 = path_.evaluate(kStartR);
    const Eigen::Vector2d t0 = p0.d1.normalized(), n0(-t0.y(), t0.x());
    blade_ = p0.position + o.start_offset * n0;
    theta_m_ = p0.tangent_angle() + o.start_angle;
    hand_ = blade_;  // device and blade frames coincide at engagement (motion scale 1)
    stylus_angle_ = theta_m_;
    // path_from_image: the guide follows the path seen by the micro-camera, re-extracted each
    // vision frame (two slots: the guide points at the current one while the next is built).
    if (from_image_) {
      const std::vector<Eigen::Vector2d> pts = camera_.extract(blade_, rng_);
      check_argument(pts.size() >= 3, "simulate_cut: no structure in the first micro-camera image");
      seen_path_[0] = std::make_unique<PlanarPath>(pts);
    }
    guide_.emplace(from_image_ ? *seen_path_[0] : path_, o.guide);
    const Eigen::Vector2d tremor0(0.0, op_.tremor_amplitude);  // the tremor term at phase 0
    if (o.mode == CutMode::kGuided) guide_->engage(blade_, theta_m_, hand_ + tremor0);
    manual_filter_.reset(hand_ + tremor0);
    r_track_ = path_.closest(blade_);
  }
  CutRun(const CutRun&) = delete;
  CutRun& operator=(const CutRun&) = delete;

  [[nodiscard]] std::size_t steps() const { return steps_; }

  /// Control period k; false when the blade reached the end of the path.
  bool step(std::size_t k) {
    const double t = static_cast<double>(k) * dt_;
    // Ground truth errors at the closest point (4.28).
    r_track_ = path_.closest_local(blade_, r_track_);
    const PathErrors truth = path_.errors(blade_, theta_m_, r_track_);
    // Operator intent.
    drift_ = drift_decay_ * drift_ + drift_kick_ * gauss_(rng_);
    tremor_phase_ += 2.0 * std::numbers::pi * op_.tremor_hz * dt_;
    const Eigen::Vector2d tremor =
        op_.tremor_amplitude *
        Eigen::Vector2d(0.6 * std::sin(tremor_phase_), std::cos(1.07 * tremor_phase_));
    if (o_.mode == CutMode::kGuided) {
      guided_step(k, t, truth, tremor);
    } else {
      manual_step(k, t, truth, tremor);
    }
    score(truth);
    result_.completed_length = r_track_;
    ++result_.steps;
    if (r_track_ >= path_.length() - 0.5) {
      result_.status = CutStatus::kOk;
      return false;
    }
    return true;
  }

  /// RMS errors, time on the structure and the final status.
  CutSimulationResult finish(double seconds);

 private:
  static constexpr double kStartR = 1.0;  // mm along the path where the blade starts
  /// What the manual operator saw, delayed: lateral error, tangent angle, blade angle.
  struct Seen {
    double y = 0.0, theta_c = 0.0, theta_m = 0.0;
  };

  void guided_step(std::size_t k, double t, const PathErrors& truth, const Eigen::Vector2d& tremor);
  void see(std::size_t k, HapticInput& in);
  void manual_step(std::size_t k, double t, const PathErrors& truth, const Eigen::Vector2d& tremor);
  void score(const PathErrors& truth);

  const CutSimulationOptions& o_;
  const OperatorOptions& op_;
  const PlanarPath path_;
  const double dt_;
  const std::size_t steps_, vision_every_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  const double drift_decay_, drift_kick_;
  double drift_ = 0.0, tremor_phase_ = 0.0;
  Eigen::Vector2d blade_, hand_;
  double theta_m_ = 0.0, stylus_angle_ = 0.0;
  const bool from_image_;
  MicroCamera camera_;
  std::unique_ptr<PlanarPath> seen_path_[2];
  int slot_ = 0;
  std::optional<HapticGuide> guide_;
  TremorFilter<2> manual_filter_;
  std::deque<Seen> seen_;
  const std::size_t delay_steps_;
  CutSimulationResult result_;
  double r_track_ = 0.0;
  double sum_y2_ = 0, sum_a2_ = 0, on_ = 0;
  std::size_t n_after_ = 0;
  Eigen::Vector2d force_ = Eigen::Vector2d::Zero();
};

/// The operator pushes forward along the blade and follows the fixture force with the hand.
void CutRun::guided_step(std::size_t k, double t, const PathErrors& truth,
                         const Eigen::Vector2d& tremor) {
  const Eigen::Vector2d dir(std::cos(theta_m_), std::sin(theta_m_));
  const Eigen::Vector2d nrm(-dir.y(), dir.x());
  hand_ += dt_ * (op_.forward_speed * dir + drift_ * nrm + op_.hand_compliance * force_);
  const Eigen::Vector2d device = hand_ + tremor;
  HapticInput in;
  in.device_position = device;
  if (k % vision_every_ == 0) see(k, in);
  const HapticOutput out = guide_->step(in);
  force_ = out.force;
  blade_ += dt_ * out.v * Eigen::Vector2d(std::cos(theta_m_), std::sin(theta_m_));
  theta_m_ = out.blade_angle;
  result_.max_force = std::max(result_.max_force, force_.norm());
  if (k % static_cast<std::size_t>(o_.sample_every) == 0) {
    result_.samples.push_back({t, blade_, device, truth.y1, wrap_angle(theta_m_ - truth.theta_c),
                               force_.norm(), out.v, false});
  }
}

/// A vision frame: the noisy blade position, and with path_from_image a new path to follow.
void CutRun::see(std::size_t k, HapticInput& in) {
  in.has_vision = true;
  in.vision_blade = blade_ + o_.vision_noise * Eigen::Vector2d(gauss_(rng_), gauss_(rng_));
  if (from_image_ && k > 0) {
    const std::vector<Eigen::Vector2d> pts = camera_.extract(in.vision_blade, rng_);
    if (pts.size() >= 3) {
      slot_ ^= 1;
      seen_path_[slot_] = std::make_unique<PlanarPath>(pts);
      guide_->set_path(*seen_path_[slot_]);
    }
  }
}

/// The manual operator steers by what it saw reaction_delay ago; the blade follows the
/// tremor-filtered stylus.
void CutRun::manual_step(std::size_t k, double t, const PathErrors& truth,
                         const Eigen::Vector2d& tremor) {
  seen_.push_back({truth.y1, truth.theta_c, theta_m_});
  const Seen s =
      seen_.size() > delay_steps_ ? seen_[seen_.size() - 1 - delay_steps_] : seen_.front();
  if (seen_.size() > delay_steps_ + 2) seen_.pop_front();
  const Eigen::Vector2d tangent(std::cos(s.theta_c), std::sin(s.theta_c));
  const Eigen::Vector2d normal(-tangent.y(), tangent.x());
  hand_ += dt_ * (op_.forward_speed * tangent + (-op_.lateral_gain * s.y + drift_) * normal);
  stylus_angle_ += dt_ * op_.angle_gain * wrap_angle(s.theta_c - s.theta_m) +
                   std::sqrt(dt_) * op_.angle_noise * gauss_(rng_);
  const Eigen::Vector2d device = hand_ + tremor;
  const Eigen::Vector2d filtered = manual_filter_.step(device);
  const Eigen::Vector2d move = filtered - blade_;
  blade_ = filtered;
  theta_m_ = stylus_angle_;
  if (k % static_cast<std::size_t>(o_.sample_every) == 0) {
    result_.samples.push_back({t, blade_, device, truth.y1, wrap_angle(theta_m_ - truth.theta_c),
                               0.0, move.norm() / dt_, false});
  }
}

/// Error sums once the blade is past the approach.
void CutRun::score(const PathErrors& truth) {
  if (!(r_track_ > kStartR + o_.approach_length)) return;
  const double lateral = truth.y1;
  sum_y2_ += lateral * lateral;
  const double ae = wrap_angle(theta_m_ - truth.theta_c);
  sum_a2_ += ae * ae;
  on_ += std::abs(lateral) <= 0.5 * o_.structure_width ? 1.0 : 0.0;
  result_.lateral_max = std::max(result_.lateral_max, std::abs(lateral));
  ++n_after_;
  if (!result_.samples.empty()) result_.samples.back().after_approach = true;
}

CutSimulationResult CutRun::finish(double seconds) {
  CutSimulationResult& result = result_;
  if (n_after_ > 0) {
    result.lateral_rms = std::sqrt(sum_y2_ / static_cast<double>(n_after_));
    result.angle_rms_deg =
        std::sqrt(sum_a2_ / static_cast<double>(n_after_)) * 180.0 / std::numbers::pi;
    result.time_on_structure = on_ / static_cast<double>(n_after_);
  }
  result.lateral_rms_px = result.lateral_rms / o_.mm_per_px;
  if (from_image_) camera_.summarise(result);
  if (result.status != CutStatus::kOk && result.time_on_structure < 0.5 && n_after_ > 0) {
    result.status = CutStatus::kLeftStructure;
  }
  result.seconds = seconds;
  return std::move(result_);
}

}  // namespace

CutSimulationResult simulate_cut(const CutSimulationOptions& o, const ProgressCallback& progress) {
  check_options(o, "CutSimulationOptions");
  CutRun run(o);
  Stopwatch watch;
  for (std::size_t k = 0; k < run.steps(); ++k) {
    if (!run.step(k)) break;
    if (k % 1000 == 0) report_progress(progress, k, run.steps(), "cut");
  }
  return run.finish(watch.seconds());
}

}  // namespace onlinesurg::control

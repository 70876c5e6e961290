#include "onlinesurg/control/gaze_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/serial_chain.hpp"
#include "onlinesurg/robot/trocar.hpp"

namespace onlinesurg::control {

bool GazeSimulationOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!filter.is_valid(&inner)) return invalid(why, "filter: " + inner);
  if (!servo.is_valid(&inner)) return invalid(why, "servo: " + inner);
  if (!(sample_rate_hz > 0.0 && sample_rate_hz <= 1e4))
    return invalid(why, "sample_rate_hz must be in (0, 1e4]");
  if (!(focal_px > 0.0 && std::isfinite(focal_px))) return invalid(why, "focal_px must be > 0");
  if (width < 2 || height < 2) return invalid(why, "width and height must be >= 2");
  if (!(camera_depth > servo.min_depth && std::isfinite(camera_depth)))
    return invalid(why, "camera_depth must be > servo.min_depth");
  if (!(tissue_distance > camera_depth && std::isfinite(tissue_distance)))
    return invalid(why, "tissue_distance must be > camera_depth");
  if (fixations.empty()) return invalid(why, "fixations must not be empty");
  for (const Eigen::Vector2d& f : fixations) {
    if (!f.allFinite()) return invalid(why, "fixations must be finite");
  }
  if (!(fixation_duration > 0.0 && fixation_duration <= 600.0))
    return invalid(why, "fixation_duration must be in (0, 600] s");
  if (!(saccade_duration >= 0.0 && saccade_duration < fixation_duration))
    return invalid(why, "saccade_duration must be in [0, fixation_duration)");
  if (!(jitter_px >= 0.0 && drift_px >= 0.0 && std::isfinite(jitter_px) && std::isfinite(drift_px)))
    return invalid(why, "jitter_px and drift_px must be >= 0");
  if (!(drift_time > 0.0 && std::isfinite(drift_time)))
    return invalid(why, "drift_time must be > 0");
  if (!(blink_interval >= 0.0 && blink_duration >= 0.0 && std::isfinite(blink_interval) &&
        (blink_interval == 0.0 || blink_duration < blink_interval))) {
    return invalid(why, "blinks: need 0 <= blink_duration < blink_interval (or interval 0)");
  }
  if (!(max_gap > 0.0 && std::isfinite(max_gap))) return invalid(why, "max_gap must be > 0");
  if (!(settle_px > 0.0 && std::isfinite(settle_px))) return invalid(why, "settle_px must be > 0");
  if (sample_every < 1) return invalid(why, "sample_every must be >= 1");
  return true;
}

namespace {

struct Camera {
  double f, cx, cy;
  /// Pixel of a camera-frame point (z > 0).
  [[nodiscard]] Eigen::Vector2d pixel(const Eigen::Vector3d& p) const {
    return {f * p.x() / p.z() + cx, f * p.y() / p.z() + cy};
  }
};

/// The eye tracker's error model: white jitter, an Ornstein-Uhlenbeck drift of stationary σ
/// drift_px, and NaN during blinks. Owns the random stream (the only one of the simulation).
class EyeTracker {
 public:
  EyeTracker(const GazeSimulationOptions& o, double dt)
      : o_(o),
        rng_(o.seed),
        gauss_(0.0, 1.0),
        drift_decay_(std::exp(-dt / o.drift_time)),
        drift_kick_(o.drift_px * std::sqrt(1.0 - drift_decay_ * drift_decay_)),
        drift_(o.drift_px * gauss_(rng_), o.drift_px * gauss_(rng_)) {}

  /// The reported gaze pixel at time `t` when the eye looks at `true_px`.
  Eigen::Vector2d measure(const Eigen::Vector2d& true_px, double t) {
    drift_ = drift_decay_ * drift_ + drift_kick_ * Eigen::Vector2d(gauss_(rng_), gauss_(rng_));
    const Eigen::Vector2d jitter = o_.jitter_px * Eigen::Vector2d(gauss_(rng_), gauss_(rng_));
    const bool blink = o_.blink_interval > 0.0 &&
                       std::fmod(t, o_.blink_interval) >= o_.blink_interval - o_.blink_duration;
    return blink ? Eigen::Vector2d::Constant(NAN) : Eigen::Vector2d(true_px + drift_ + jitter);
  }

 private:
  const GazeSimulationOptions& o_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_;
  double drift_decay_, drift_kick_;
  Eigen::Vector2d drift_;
};

/// Squared pixel errors per fixation, summed over its steady part (after the filter settled).
struct JitterSums {
  std::vector<double> raw2, filt2;
  std::vector<std::size_t> n_raw, n_filt;
  explicit JitterSums(std::size_t n) : raw2(n, 0.0), filt2(n, 0.0), n_raw(n, 0), n_filt(n, 0) {}
};

ServoOptions servo_options(const GazeSimulationOptions& o) {
  ServoOptions so = o.servo;
  so.focal_px = o.focal_px;
  return so;
}

/// One run of the closed loop: scripted fixations → eye tracker → tissue-plane filter → camera
/// servo on the RCM laparoscope (trocar at the origin, tissue plane z = tissue_distance).
class GazeRun {
 public:
  explicit GazeRun(const GazeSimulationOptions& o)
      : o_(o),
        servo_(servo_options(o)),
        cam_{o.focal_px, 0.5 * (o.width - 1), 0.5 * (o.height - 1)},
        centre_(cam_.cx, cam_.cy),
        chain_(robot::make_rcm_instrument(Eigen::Isometry3d::Identity())),
        q_(4),
        dt_(1.0 / o.sample_rate_hz),
        n_fix_(o.fixations.size()),
        steps_(static_cast<std::size_t>(
            std::floor(static_cast<double>(n_fix_) * o.fixation_duration / dt_))),
        eye_(o, dt_),
        filter_(o.filter),
        sums_(n_fix_),
        steady_after_(o.saccade_duration + 8.0 * o.filter.tau) {
    q_ << 0.0, 0.0, o.camera_depth, 0.0;
    result_.fixations.resize(n_fix_);
    const double k_steady = 1.0 - std::exp(-dt_ / o.filter.tau);
    result_.white_noise_reduction = std::sqrt((2.0 - k_steady) / k_steady);
  }

  [[nodiscard]] std::size_t steps() const { return steps_; }

  /// Simulates sample k: where the eye looks, what the tracker reports, the filter, the servo.
  void step(std::size_t k) {
    const double t = static_cast<double>(k) * dt_;
    const auto i = std::min(n_fix_ - 1, static_cast<std::size_t>(t / o_.fixation_duration));
    const double since_onset = t - static_cast<double>(i) * o_.fixation_duration;
    const Eigen::Isometry3d T = chain_.forward_kinematics(q_);  // world ← camera
    const Eigen::Isometry3d Ti = T.inverse();
    GazeSample sample;
    sample.time = t;
    sample.fixation = static_cast<int>(i);
    sample.in_saccade = since_onset < o_.saccade_duration;
    sample.true_px = true_gaze_px(Ti, i, since_onset);
    const double initial_centre_error = centre_error(Ti * on_tissue(o_.fixations[i]));
    sample.raw_px = eye_.measure(sample.true_px, t);
    if (filter_on_tissue(T, sample.raw_px, t)) {
      last_valid_ = t;
    } else {
      ++result_.invalid_samples;
    }
    servo_camera(T, Ti, t, sample);
    const Eigen::Isometry3d T1 = chain_.forward_kinematics(q_);
    sample.rcm_distance = robot::rcm_distance(T1, kTrocar);
    sample.centre_error_px = centre_error(T1.inverse() * on_tissue(o_.fixations[i]));
    result_.max_rcm_distance = std::max(result_.max_rcm_distance, sample.rcm_distance);
    record_fixation(k, i, since_onset, initial_centre_error, sample);
    if (k % static_cast<std::size_t>(o_.sample_every) == 0) result_.samples.push_back(sample);
  }

  /// Per-fixation and overall jitter, reaction and alignment.
  GazeSimulationResult finish(double seconds);

 private:
  inline static const Eigen::Vector3d kTrocar = Eigen::Vector3d::Zero();

  [[nodiscard]] Eigen::Vector3d on_tissue(const Eigen::Vector2d& xy) const {
    return Eigen::Vector3d(xy.x(), xy.y(), o_.tissue_distance);
  }
  /// Distance of a camera-frame point's pixel from the image centre (∞ behind the camera).
  [[nodiscard]] double centre_error(const Eigen::Vector3d& p_cam) const {
    return p_cam.z() > 0.0 ? (cam_.pixel(p_cam) - centre_).norm() : INFINITY;
  }
  /// Where the eye looks: on fixation i, or on the saccade from the previous one towards it.
  [[nodiscard]] Eigen::Vector2d true_gaze_px(const Eigen::Isometry3d& Ti, std::size_t i,
                                             double since_onset) const {
    const Eigen::Vector2d from = i == 0 ? Eigen::Vector2d::Zero() : o_.fixations[i - 1];
    const Eigen::Vector2d& target = o_.fixations[i];
    const double a = since_onset < o_.saccade_duration ? since_onset / o_.saccade_duration : 1.0;
    const Eigen::Vector3d eye_cam = Ti * on_tissue(from + a * (target - from));
    return eye_cam.z() > 0.0 ? cam_.pixel(eye_cam) : Eigen::Vector2d::Constant(NAN);
  }
  bool filter_on_tissue(const Eigen::Isometry3d& T, const Eigen::Vector2d& raw_px, double t);
  void servo_camera(const Eigen::Isometry3d& T, const Eigen::Isometry3d& Ti, double t,
                    GazeSample& sample);
  void record_fixation(std::size_t k, std::size_t i, double since_onset,
                       double initial_centre_error, const GazeSample& sample);

  const GazeSimulationOptions& o_;
  const CameraServo servo_;
  const Camera cam_;
  const Eigen::Vector2d centre_;
  const robot::SerialChain chain_;
  robot::JointVector q_;
  const double dt_;
  const std::size_t n_fix_, steps_;
  EyeTracker eye_;
  GazeFilter filter_;
  GazeSimulationResult result_;
  JitterSums sums_;
  double last_valid_ = -std::numeric_limits<double>::infinity();
  const double steady_after_;
  std::size_t previous_fixation_ = 0;
};

/// Back-projects the tracker's pixel onto the tissue plane and filters it there (A.28)-(A.29);
/// false when the sample is not used (blink, ray off the plane, rejected by the filter).
bool GazeRun::filter_on_tissue(const Eigen::Isometry3d& T, const Eigen::Vector2d& raw_px,
                               double t) {
  if (!raw_px.allFinite()) return false;
  const Eigen::Vector3d ray = T.linear() * Eigen::Vector3d((raw_px.x() - cam_.cx) / cam_.f,
                                                           (raw_px.y() - cam_.cy) / cam_.f, 1.0);
  const double s = ray.z() > 1e-9 ? (o_.tissue_distance - T.translation().z()) / ray.z() : -1.0;
  if (!(s > 0.0)) return false;
  const Eigen::Vector3d hit = T.translation() + s * ray;
  return filter_.add(t, hit.head<2>());
}

/// Camera servo on the filtered gaze point (4.24); holds without samples for max_gap. Moves q_.
void GazeRun::servo_camera(const Eigen::Isometry3d& T, const Eigen::Isometry3d& Ti, double t,
                           GazeSample& sample) {
  ServoCommand command;
  command.status = ServoStatus::kInvalidInput;
  Eigen::Vector2d filtered_px = Eigen::Vector2d::Constant(NAN);
  if (filter_.initialized()) {
    const Eigen::Vector3d g = Ti * on_tissue(filter_.value());
    if (g.z() > 0.0) {
      filtered_px = cam_.pixel(g);
      if (t - last_valid_ <= o_.max_gap) {
        command = servo_.step(Eigen::Vector2d(g.x() / g.z(), g.y() / g.z()), g.z(),
                              robot::insertion_depth(T, kTrocar));
      }
    }
  }
  sample.filtered_px = filtered_px;
  const bool moving =
      command.status == ServoStatus::kOk || command.status == ServoStatus::kSingular;
  sample.holding = !moving;
  if (!moving) {
    command.twist.setZero();
    ++result_.held_steps;
  }
  sample.twist = command.twist;
  const robot::Jacobian J = chain_.jacobian_tool(q_);
  q_ = chain_.clamp(q_ + robot::joint_rates(J, command.twist) * dt_);
}

/// Reaction, settling and final error of fixation i; jitter sums in its steady part.
void GazeRun::record_fixation(std::size_t k, std::size_t i, double since_onset,
                              double initial_centre_error, const GazeSample& sample) {
  FixationSummary& fx = result_.fixations[i];
  if (k == 0 || i != previous_fixation_) {
    previous_fixation_ = i;
    fx.onset = static_cast<double>(i) * o_.fixation_duration;
    fx.initial_error_px = initial_centre_error;
  }
  if (fx.reaction_time < 0.0 && sample.centre_error_px <= 0.5 * fx.initial_error_px)
    fx.reaction_time = since_onset + dt_;
  if (fx.settle_time < 0.0 && sample.centre_error_px <= o_.settle_px)
    fx.settle_time = since_onset + dt_;
  fx.final_error_px = sample.centre_error_px;
  if (since_onset >= steady_after_) {
    if (sample.raw_px.allFinite()) {
      sums_.raw2[i] += (sample.raw_px - sample.true_px).squaredNorm();
      ++sums_.n_raw[i];
    }
    if (sample.filtered_px.allFinite()) {
      sums_.filt2[i] += (sample.filtered_px - sample.true_px).squaredNorm();
      ++sums_.n_filt[i];
    }
  }
}

GazeSimulationResult GazeRun::finish(double seconds) {
  GazeSimulationResult& result = result_;
  const JitterSums& j = sums_;
  double sr = 0, sf = 0;
  std::size_t nr = 0, nf = 0;
  bool aligned = true;
  for (std::size_t i = 0; i < n_fix_; ++i) {
    FixationSummary& fx = result.fixations[i];
    if (j.n_raw[i] > 0) fx.raw_jitter_px = std::sqrt(j.raw2[i] / static_cast<double>(j.n_raw[i]));
    if (j.n_filt[i] > 0)
      fx.filtered_jitter_px = std::sqrt(j.filt2[i] / static_cast<double>(j.n_filt[i]));
    sr += j.raw2[i], sf += j.filt2[i], nr += j.n_raw[i], nf += j.n_filt[i];
    result.max_reaction_time =
        std::max(result.max_reaction_time, fx.reaction_time < 0 ? INFINITY : fx.reaction_time);
    result.max_final_error_px = std::max(result.max_final_error_px, fx.final_error_px);
    aligned = aligned && fx.settle_time >= 0.0 && fx.final_error_px <= o_.settle_px;
  }
  if (nr > 0 && nf > 0) {
    result.raw_jitter_px = std::sqrt(sr / static_cast<double>(nr));
    result.filtered_jitter_px = std::sqrt(sf / static_cast<double>(nf));
    result.jitter_reduction =
        result.filtered_jitter_px > 0.0 ? result.raw_jitter_px / result.filtered_jitter_px : 0.0;
  }
  result.status = aligned ? GazeSimulationStatus::kConverged : GazeSimulationStatus::kMaxIterations;
  result.seconds = seconds;
  return std::move(result_);
}

}  // namespace

GazeSimulationResult simulate_gaze(const GazeSimulationOptions& o,
                                   const ProgressCallback& progress) {
  check_options(o, "GazeSimulationOptions");
  GazeRun run(o);
  Stopwatch watch;
  for (std::size_t k = 0; k < run.steps(); ++k) {
    run.step(k);
    if (k % 220 == 0) report_progress(progress, k, run.steps(), "gaze");
  }
  return run.finish(watch.seconds());
}

}  // namespace onlinesurg::control

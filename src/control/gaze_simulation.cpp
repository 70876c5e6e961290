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

}  // namespace

GazeSimulationResult simulate_gaze(const GazeSimulationOptions& o,
                                   const ProgressCallback& progress) {
  check_options(o, "GazeSimulationOptions");
  ServoOptions so = o.servo;
  so.focal_px = o.focal_px;
  const CameraServo servo(so);
  const Camera cam{o.focal_px, 0.5 * (o.width - 1), 0.5 * (o.height - 1)};
  const Eigen::Vector2d centre(cam.cx, cam.cy);
  const Eigen::Vector3d trocar = Eigen::Vector3d::Zero();
  const robot::SerialChain chain = robot::make_rcm_instrument(Eigen::Isometry3d::Identity());
  robot::JointVector q(4);
  q << 0.0, 0.0, o.camera_depth, 0.0;
  const double Z = o.tissue_distance;
  auto on_tissue = [Z](const Eigen::Vector2d& xy) { return Eigen::Vector3d(xy.x(), xy.y(), Z); };

  const double dt = 1.0 / o.sample_rate_hz;
  const std::size_t n_fix = o.fixations.size();
  const auto steps =
      static_cast<std::size_t>(std::floor(static_cast<double>(n_fix) * o.fixation_duration / dt));
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double drift_decay = std::exp(-dt / o.drift_time);
  const double drift_kick = o.drift_px * std::sqrt(1.0 - drift_decay * drift_decay);
  Eigen::Vector2d drift(o.drift_px * gauss(rng), o.drift_px * gauss(rng));

  GazeFilter filter(o.filter);
  GazeSimulationResult result;
  result.fixations.resize(n_fix);
  const double k_steady = 1.0 - std::exp(-dt / o.filter.tau);
  result.white_noise_reduction = std::sqrt((2.0 - k_steady) / k_steady);
  std::vector<double> raw2(n_fix, 0.0), filt2(n_fix, 0.0);
  std::vector<std::size_t> n_raw(n_fix, 0), n_filt(n_fix, 0);
  double last_valid = -std::numeric_limits<double>::infinity();
  const double steady_after = o.saccade_duration + 8.0 * o.filter.tau;
  std::size_t previous_fixation = 0;
  Stopwatch watch;
  for (std::size_t k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const auto i = std::min(n_fix - 1, static_cast<std::size_t>(t / o.fixation_duration));
    const double since_onset = t - static_cast<double>(i) * o.fixation_duration;
    const Eigen::Vector2d from = i == 0 ? Eigen::Vector2d::Zero() : o.fixations[i - 1];
    const Eigen::Vector2d& target = o.fixations[i];
    const bool in_saccade = since_onset < o.saccade_duration;
    const double a = in_saccade ? since_onset / o.saccade_duration : 1.0;
    const Eigen::Vector3d eye_world = on_tissue(from + a * (target - from));

    const Eigen::Isometry3d T = chain.forward_kinematics(q);  // world ← camera
    const Eigen::Isometry3d Ti = T.inverse();
    const Eigen::Vector3d eye_cam = Ti * eye_world;
    GazeSample sample;
    sample.time = t;
    sample.fixation = static_cast<int>(i);
    sample.in_saccade = in_saccade;
    sample.true_px = eye_cam.z() > 0.0 ? cam.pixel(eye_cam) : Eigen::Vector2d::Constant(NAN);
    const Eigen::Vector3d target_cam = Ti * on_tissue(target);
    const double initial_centre_error =
        target_cam.z() > 0.0 ? (cam.pixel(target_cam) - centre).norm() : INFINITY;

    // The eye tracker: jitter + drift; NaN during a blink.
    drift = drift_decay * drift + drift_kick * Eigen::Vector2d(gauss(rng), gauss(rng));
    const Eigen::Vector2d jitter = o.jitter_px * Eigen::Vector2d(gauss(rng), gauss(rng));
    const bool blink = o.blink_interval > 0.0 &&
                       std::fmod(t, o.blink_interval) >= o.blink_interval - o.blink_duration;
    sample.raw_px =
        blink ? Eigen::Vector2d::Constant(NAN) : Eigen::Vector2d(sample.true_px + drift + jitter);

    // Back-project onto the tissue and filter there (A.28)–(A.29).
    bool used = false;
    if (sample.raw_px.allFinite()) {
      const Eigen::Vector3d ray =
          T.linear() * Eigen::Vector3d((sample.raw_px.x() - cam.cx) / cam.f,
                                       (sample.raw_px.y() - cam.cy) / cam.f, 1.0);
      const double s = ray.z() > 1e-9 ? (Z - T.translation().z()) / ray.z() : -1.0;
      if (s > 0.0) {
        const Eigen::Vector3d hit = T.translation() + s * ray;
        used = filter.add(t, hit.head<2>());
      }
    }
    if (used) {
      last_valid = t;
    } else {
      ++result.invalid_samples;
    }

    // Camera servo on the filtered gaze point (4.24); hold without recent samples.
    ServoCommand command;
    command.status = ServoStatus::kInvalidInput;
    Eigen::Vector2d filtered_px = Eigen::Vector2d::Constant(NAN);
    if (filter.initialized()) {
      const Eigen::Vector3d g = Ti * on_tissue(filter.value());
      if (g.z() > 0.0) {
        filtered_px = cam.pixel(g);
        if (t - last_valid <= o.max_gap) {
          command = servo.step(Eigen::Vector2d(g.x() / g.z(), g.y() / g.z()), g.z(),
                               robot::insertion_depth(T, trocar));
        }
      }
    }
    sample.filtered_px = filtered_px;
    const bool moving =
        command.status == ServoStatus::kOk || command.status == ServoStatus::kSingular;
    sample.holding = !moving;
    if (!moving) {
      command.twist.setZero();
      ++result.held_steps;
    }
    sample.twist = command.twist;
    const robot::Jacobian J = chain.jacobian_tool(q);
    q = chain.clamp(q + robot::joint_rates(J, command.twist) * dt);

    const Eigen::Isometry3d T1 = chain.forward_kinematics(q);
    sample.rcm_distance = robot::rcm_distance(T1, trocar);
    const Eigen::Vector3d target_after = T1.inverse() * on_tissue(target);
    sample.centre_error_px =
        target_after.z() > 0.0 ? (cam.pixel(target_after) - centre).norm() : INFINITY;
    result.max_rcm_distance = std::max(result.max_rcm_distance, sample.rcm_distance);

    FixationSummary& fx = result.fixations[i];
    if (k == 0 || i != previous_fixation) {
      previous_fixation = i;
      fx.onset = static_cast<double>(i) * o.fixation_duration;
      fx.initial_error_px = initial_centre_error;
    }
    if (fx.reaction_time < 0.0 && sample.centre_error_px <= 0.5 * fx.initial_error_px)
      fx.reaction_time = since_onset + dt;
    if (fx.settle_time < 0.0 && sample.centre_error_px <= o.settle_px)
      fx.settle_time = since_onset + dt;
    fx.final_error_px = sample.centre_error_px;
    if (since_onset >= steady_after) {
      if (sample.raw_px.allFinite()) {
        raw2[i] += (sample.raw_px - sample.true_px).squaredNorm();
        ++n_raw[i];
      }
      if (filtered_px.allFinite()) {
        filt2[i] += (filtered_px - sample.true_px).squaredNorm();
        ++n_filt[i];
      }
    }
    if (k % static_cast<std::size_t>(o.sample_every) == 0) result.samples.push_back(sample);
    if (k % 220 == 0) report_progress(progress, k, steps, "gaze");
  }

  double sr = 0, sf = 0;
  std::size_t nr = 0, nf = 0;
  bool aligned = true;
  for (std::size_t i = 0; i < n_fix; ++i) {
    FixationSummary& fx = result.fixations[i];
    if (n_raw[i] > 0) fx.raw_jitter_px = std::sqrt(raw2[i] / static_cast<double>(n_raw[i]));
    if (n_filt[i] > 0) fx.filtered_jitter_px = std::sqrt(filt2[i] / static_cast<double>(n_filt[i]));
    sr += raw2[i], sf += filt2[i], nr += n_raw[i], nf += n_filt[i];
    result.max_reaction_time =
        std::max(result.max_reaction_time, fx.reaction_time < 0 ? INFINITY : fx.reaction_time);
    result.max_final_error_px = std::max(result.max_final_error_px, fx.final_error_px);
    aligned = aligned && fx.settle_time >= 0.0 && fx.final_error_px <= o.settle_px;
  }
  if (nr > 0 && nf > 0) {
    result.raw_jitter_px = std::sqrt(sr / static_cast<double>(nr));
    result.filtered_jitter_px = std::sqrt(sf / static_cast<double>(nf));
    result.jitter_reduction =
        result.filtered_jitter_px > 0.0 ? result.raw_jitter_px / result.filtered_jitter_px : 0.0;
  }
  result.status = aligned ? GazeSimulationStatus::kAligned : GazeSimulationStatus::kNotAligned;
  result.elapsed_s = watch.seconds();
  return result;
}

}  // namespace onlinesurg::control

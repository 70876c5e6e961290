#include "onlinesurg/tracking/tracker.hpp"

#include <algorithm>
#include <cmath>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::tracking {
namespace {

using Matrix5 = Eigen::Matrix<double, 5, 5>;

Eigen::Vector3d pose_error(const ShaftState& predicted, const ShaftState& tracked) {
  return {predicted.tx - tracked.tx, predicted.ty - tracked.ty,
          wrap_angle(predicted.theta - tracked.theta)};
}

Matrix5 initial_covariance(const ShaftState& s) {
  Matrix5 P = Matrix5::Zero();
  P.diagonal() << 100.0, 100.0, 0.01 * s.hx * s.hx, 0.01 * s.hy * s.hy, 0.01;
  return P;
}

}  // namespace

bool MotionOptions::is_valid(std::string* why) const {
  for (const double v : {sigma_position_px, sigma_theta_rad, sigma_scale, measurement_px,
                         measurement_width_px, measurement_theta_rad}) {
    if (!(v > 0.0) || !std::isfinite(v))
      return invalid(why, "every MotionOptions sigma must be > 0 and finite");
  }
  return true;
}

bool TrackerOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!ccd.is_valid(&inner)) return invalid(why, "ccd: " + inner);
  if (!shaft_end.is_valid(&inner)) return invalid(why, "shaft_end: " + inner);
  if (!motion.is_valid(&inner)) return invalid(why, "motion: " + inner);
  if (!histogram.is_valid(&inner)) return invalid(why, "histogram: " + inner);
  if (!octree.is_valid(&inner)) return invalid(why, "octree: " + inner);
  if (!global_search.is_valid(&inner)) return invalid(why, "global_search: " + inner);
  if (correction_frames < 1) return invalid(why, "correction_frames must be >= 1");
  if (!(coherence_threshold > 0.0 && coherence_threshold <= 1.0))
    return invalid(why, "coherence_threshold must be in (0, 1]");
  if (!(min_contrast >= 0.0)) return invalid(why, "min_contrast must be >= 0");
  if (!(min_visible_fraction >= 0.0 && min_visible_fraction <= 1.0))
    return invalid(why, "min_visible_fraction must be in [0, 1]");
  if (!(max_axial_jump_px > 0.0)) return invalid(why, "max_axial_jump_px must be > 0");
  if (!(max_axial_innovation_px > 0.0)) return invalid(why, "max_axial_innovation_px must be > 0");
  if (axial_innovation_frames < 1) return invalid(why, "axial_innovation_frames must be >= 1");
  if (!(max_correction_px > 0.0)) return invalid(why, "max_correction_px must be > 0");
  if (!(max_prediction_px > 0.0)) return invalid(why, "max_prediction_px must be > 0");
  if (!(max_position_mm > 0.0)) return invalid(why, "max_position_mm must be > 0");
  if (time_reset_frames < 1) return invalid(why, "time_reset_frames must be >= 1");
  return true;
}

const char* to_string(TrackStatus status) {
  return enum_name(status, {"tracking", "recovered", "lost", "out_of_view", "invalid_input"});
}

const char* to_string(InitSource source) {
  return enum_name(source, {"prediction", "octree", "global-search"});
}

SpaceTimeCorrection::SpaceTimeCorrection(int frames) : frames_(frames) {
  check_argument(frames >= 1, "SpaceTimeCorrection: frames must be >= 1, got ", frames);
  errors_.resize(static_cast<std::size_t>(frames));
}

void SpaceTimeCorrection::push(const ShaftState& predicted, const ShaftState& tracked) {
  const Eigen::Vector3d e = pose_error(predicted, tracked);
  if (!e.allFinite()) return;
  errors_[static_cast<std::size_t>(next_)] = e;  // overwrites the oldest when full
  next_ = (next_ + 1) % frames_;
  count_ = std::min(count_ + 1, frames_);
}

Eigen::Vector3d SpaceTimeCorrection::error() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < count_; ++i) {
    sum += errors_[static_cast<std::size_t>((next_ - 1 - i + frames_) % frames_)];
  }
  return count_ == 0 ? sum : Eigen::Vector3d(sum / static_cast<double>(count_));  // (3.7), ERRATA
}

ShaftState SpaceTimeCorrection::correct(const ShaftState& predicted) const {
  const Eigen::Vector3d e = error();
  ShaftState s = predicted;  // (3.8)
  s.tx -= e[0];
  s.ty -= e[1];
  s.theta = wrap_angle(s.theta - e[2]);
  return s;
}

void SpaceTimeCorrection::reset(const Eigen::Vector3d& error) {
  clear();
  if (error.allFinite()) {
    errors_[0] = error;
    next_ = 1 % frames_;
    count_ = 1;
  }
}

InstrumentTracker::InstrumentTracker(const TrackerOptions& options)
    : options_(options),
      ccd_(options.ccd),
      octree_(options.octree),
      correction_(options.correction_frames),
      kalman_(Eigen::Matrix<double, 5, 1>::Zero(), Matrix5::Identity()),
      covariance_(Matrix5::Identity()) {
  check_options(options_, "TrackerOptions");
}

void InstrumentTracker::reset() {
  octree_.clear();
  correction_.clear();
  model_histogram_.release();
  lost_ = true;
  ever_tracked_ = false;
  has_time_ = false;
  has_scale_ = false;
  taper_ = 0.0;
  losses_ = recoveries_ = 0;
  rejected_run_ = 0;
}

bool InstrumentTracker::believe_end(double along, bool need_end, bool& reanchor) {
  const double distance = std::abs(along);
  if (distance > options_.max_axial_jump_px) return false;
  // The prior is only as good as the correction: not gated until it averages a full window
  // (after a (re-)initialisation it is one frame's error).
  const bool established = correction_.size() >= options_.correction_frames;
  if (need_end || !established || distance <= options_.max_axial_innovation_px) {
    rejected_run_ = 0;
    return true;
  }
  // A foreign edge (a second instrument across the distal end) moves with that instrument; a
  // prior that drifted gives the same innovation frame after frame.
  const bool same = rejected_run_ > 0 && std::abs(along - rejected_innovation_) <=
                                             0.5 * options_.max_axial_innovation_px;
  rejected_run_ = same ? rejected_run_ + 1 : 1;
  rejected_innovation_ = along;
  if (rejected_run_ < options_.axial_innovation_frames) return false;
  rejected_run_ = 0;
  reanchor = true;
  return true;
}

void InstrumentTracker::mark_lost() {
  if (!lost_) ++losses_;
  lost_ = true;
}

InstrumentTracker::Measurement InstrumentTracker::measure(const cv::Mat& frame,
                                                          const ShaftState& prior,
                                                          const Matrix5& covariance,
                                                          const ShaftState& predicted,
                                                          bool need_end) {
  Measurement m;
  const MotionOptions& mo = options_.motion;
  Matrix5 Q = Matrix5::Zero();  // (3.10)-(3.11): little position, more scale dynamics
  Q.diagonal() << mo.sigma_position_px * mo.sigma_position_px,
      mo.sigma_position_px * mo.sigma_position_px, std::pow(mo.sigma_scale * prior.hx, 2),
      std::pow(mo.sigma_scale * prior.hy, 2), mo.sigma_theta_rad * mo.sigma_theta_rad;
  Matrix5 R = Matrix5::Zero();
  R.diagonal() << mo.measurement_px * mo.measurement_px, mo.measurement_px * mo.measurement_px,
      mo.measurement_width_px * mo.measurement_width_px, 1e8,
      mo.measurement_theta_rad * mo.measurement_theta_rad;
  kalman_.reset(prior.vector(), covariance);
  kalman_.set_process_noise(Q);
  kalman_.set_measurement_noise(R);
  kalman_.predict();  // (3.9): s⁻ = ŝ + w
  ShaftState s_minus = ShaftState::from_vector(kalman_.state());
  s_minus.taper = prior.taper;  // not in the Kalman state: carried from frame to frame
  const CcdResult ccd = ccd_.fit(frame, s_minus);
  m.ccd = ccd.status;
  m.iterations = ccd.iterations;
  m.contrast = ccd.contrast;
  if (!ccd.ok()) {
    m.reason = "ccd did not converge";
    return m;
  }
  ShaftState z = ccd.state;
  const ShaftEndResult& end = detect_shaft_end(frame, z, options_.shaft_end, end_workspace_);
  // z.end() is the prior moved across the axis by the CCD: the end's offset from it is the
  // innovation along the axis.
  if (end.found && believe_end((end.end - z.end()).dot(z.axis()), need_end, m.reanchor)) {
    z.tx = end.end.x();
    z.ty = end.end.y();
    m.end_found = true;
  }
  z.hy = s_minus.hy;
  z.theta = s_minus.theta + wrap_angle(z.theta - s_minus.theta);
  const auto update = kalman_.update(z.vector());
  if (update.status != KalmanUpdateStatus::kOk) {
    m.reason = "kalman update rejected";
    return m;
  }
  m.state = ShaftState::from_vector(kalman_.state());
  m.state.theta = wrap_angle(m.state.theta);
  m.state.taper = ccd.state.taper;
  m.covariance = kalman_.covariance();
  shaft_histogram(frame, m.state, options_.histogram, observed_histogram_, histogram_workspace_);
  m.coherence = model_histogram_.empty()
                    ? 0.0
                    : bhattacharyya_distance(model_histogram_, observed_histogram_);
  if (ccd.contrast < options_.min_contrast) {
    m.reason = "no colour contrast across the contour";
  } else if (m.coherence > options_.coherence_threshold) {
    m.reason = "incoherent appearance (Bhattacharyya above threshold)";
  } else if (!(m.state.hx > 1.0) || !m.state.finite()) {
    m.reason = "degenerate state";
  } else if ((predicted.end() - m.state.end()).norm() > options_.max_correction_px) {
    m.reason = "implausibly large kinematic error";
  } else if (need_end && !m.end_found) {
    m.reason = "no shaft end found while re-initialising";
  } else {
    m.good = true;
  }
  return m;
}

namespace {
/// The reason of a frame refused for its time (compared by address to count such frames).
constexpr const char* kTimeNotIncreasing = "prediction time not increasing";
}  // namespace

const char* InstrumentTracker::input_problem(const cv::Mat& frame,
                                             const KinematicPrediction& prediction,
                                             const ShaftState& s_tilde) const {
  const bool frame_ok =
      !frame.empty() && frame.type() == CV_8UC3 && frame.cols >= 16 && frame.rows >= 16;
  const bool prediction_ok = prediction.finite();
  const double px = options_.max_prediction_px;
  const bool in_range = prediction_ok && prediction.k1.cwiseAbs().maxCoeff() <= px &&
                        prediction.k2.cwiseAbs().maxCoeff() <= px &&
                        prediction.k3.cwiseAbs().maxCoeff() <= px &&
                        prediction.tip.cwiseAbs().maxCoeff() <= px &&
                        prediction.position_mm.cwiseAbs().maxCoeff() <= options_.max_position_mm;
  const bool time_ok = prediction_ok && (!has_time_ || prediction.time_s > last_time_);
  if (frame_ok && in_range && time_ok && s_tilde.hx > 0.5 && s_tilde.hy > 0.5) return nullptr;
  return !frame_ok        ? "empty, too small or not CV_8UC3 frame"
         : !prediction_ok ? "prediction not finite"
         : !in_range      ? "prediction beyond max_prediction_px / max_position_mm"
         : !time_ok       ? kTimeNotIncreasing
                          : "degenerate prediction (zero width or length)";
}

const char* InstrumentTracker::check_input(const cv::Mat& frame,
                                           const KinematicPrediction& prediction,
                                           const ShaftState& s_tilde) {
  const char* problem = input_problem(frame, prediction, s_tilde);
  if (problem == kTimeNotIncreasing && ++stale_time_frames_ >= options_.time_reset_frames) {
    // Not one late frame but a clock that restarted, or one bogus time far ahead that was
    // accepted: take this frame's time as the new base and re-initialise from it.
    has_time_ = false;
    mark_lost();
    problem = input_problem(frame, prediction, s_tilde);
  }
  if (problem == nullptr) stale_time_frames_ = 0;
  return problem;
}

void InstrumentTracker::follow_scale(const ShaftState& s_tilde) {
  if (!has_scale_) {
    hx_ = s_tilde.hx;
    hy_ = s_tilde.hy;
    has_scale_ = true;
  } else {
    // The tracked scale follows the depth change the kinematics report; a change beyond ×4 in one
    // frame is no depth change but kinematics that jumped, and the scale restarts from them.
    const double rx = s_tilde.hx / predicted_hx_, ry = s_tilde.hy / predicted_hy_;
    if (rx > 0.25 && rx < 4.0 && ry > 0.25 && ry < 4.0) {
      hx_ *= rx;
      hy_ *= ry;
    } else {
      hx_ = s_tilde.hx;
      hy_ = s_tilde.hy;
    }
  }
  predicted_hx_ = s_tilde.hx;
  predicted_hy_ = s_tilde.hy;
}

InstrumentTracker::Measurement InstrumentTracker::reinitialise(
    const cv::Mat& frame, const KinematicPrediction& prediction, const ShaftState& s_hat,
    const ShaftState& s_tilde) {
  const Matrix5 P0 = initial_covariance(s_hat);
  Measurement m;
  if (const auto recall = octree_.recall(prediction.position_mm)) {
    ShaftState s = s_tilde;
    s.tx -= recall->correction[0];
    s.ty -= recall->correction[1];
    s.theta = wrap_angle(s.theta - recall->correction[2]);
    s.hx = hx_;
    s.hy = hy_;
    s.taper = taper_;
    m = measure(frame, s, P0, s_tilde, true);
    m.source = InitSource::kOctree;
  }
  if (!m.good && correction_.size() > 0) {
    m = measure(frame, s_hat, P0, s_tilde, true);
    m.source = InitSource::kPrediction;
  }
  if (!m.good) {
    const GlobalSearchResult global = global_search(frame, s_hat, options_.global_search);
    if (global.found) {
      m = measure(frame, global.state, P0, s_tilde, true);
      m.source = InitSource::kGlobalSearch;
    }
  }
  if (!m.good && correction_.size() == 0) {
    m = measure(frame, s_hat, P0, s_tilde, true);
    m.source = InitSource::kPrediction;
  }
  return m;
}

void InstrumentTracker::accept(const Measurement& m, const ShaftState& s_tilde,
                               const KinematicPrediction& prediction, FrameResult& result) {
  const bool first = !ever_tracked_;
  result.status = lost_ && !first ? TrackStatus::kRecovered : TrackStatus::kTracking;
  if (lost_ && !first) ++recoveries_;
  ever_tracked_ = true;
  result.state = m.state;
  if (lost_ || m.reanchor) {
    correction_.reset(pose_error(s_tilde, m.state));
  } else {
    correction_.push(s_tilde, m.state);
  }
  octree_.insert(prediction.position_mm, pose_error(s_tilde, m.state));
  observed_histogram_.copyTo(model_histogram_);  // H_M* = H_O (the last measurement's)
  covariance_ = m.covariance;
  hx_ = m.state.hx;
  hy_ = m.state.hy;
  taper_ = m.state.taper;
  lost_ = false;
  result.tip = prediction.tip - (s_tilde.end() - m.state.end());  // (3.30)
}

FrameResult InstrumentTracker::track(const cv::Mat& frame, const KinematicPrediction& prediction) {
  const Stopwatch watch;
  FrameResult result;
  const bool prediction_ok = prediction.finite();
  const ShaftState s_tilde = prediction_ok ? state_from_prediction(prediction) : ShaftState{};
  if (const char* problem = check_input(frame, prediction, s_tilde)) {
    // The last reported estimate is held: never the invalid prediction's values (NaN, 1e300).
    result.status = TrackStatus::kInvalidInput;
    result.reason = problem;
    result.predicted = result.corrected = result.state = last_state_;
    result.predicted_tip = result.tip = last_tip_;
    mark_lost();
    result.seconds = watch.seconds();
    return result;
  }
  has_time_ = true;
  last_time_ = prediction.time_s;
  follow_scale(s_tilde);

  ShaftState s_hat = correction_.correct(s_tilde);  // (3.7)-(3.8)
  s_hat.hx = hx_;
  s_hat.hy = hy_;
  s_hat.taper = taper_;
  result.predicted = s_tilde;
  result.corrected = s_hat;
  result.predicted_tip = prediction.tip;
  const Eigen::Vector3d ebar = correction_.error();
  result.tip = prediction.tip - ebar.head<2>();
  result.state = s_hat;
  if (visible_fraction(s_hat, frame.cols, frame.rows, 140.0) < options_.min_visible_fraction) {
    result.status = TrackStatus::kOutOfView;
    result.reason = "corrected prediction out of view";
    mark_lost();
    last_state_ = result.state;
    last_tip_ = result.tip;
    result.seconds = watch.seconds();
    return result;
  }

  // Tracking: from the corrected prediction; (re-)initialisation: octree recall, the current
  // correction, the global search.
  const Measurement m = lost_ ? reinitialise(frame, prediction, s_hat, s_tilde)
                              : measure(frame, s_hat, covariance_, s_tilde, false);
  result.coherence = m.coherence;
  result.contrast = m.contrast;
  result.ccd = m.ccd;
  result.ccd_iterations = m.iterations;
  result.shaft_end_found = m.end_found;
  result.init = m.source;
  if (m.good) {
    accept(m, s_tilde, prediction, result);
  } else {
    result.status = TrackStatus::kLost;
    result.reason = m.reason;
    mark_lost();
  }
  last_state_ = result.state;
  last_tip_ = result.tip;
  result.seconds = watch.seconds();
  return result;
}

}  // namespace onlinesurg::tracking

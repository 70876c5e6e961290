#pragma once
/// Constant-velocity Kalman predictor that bridges slow vision (25 frames/s) and a fast control
/// loop (1 kHz haptics, robot rate), dissertation Sec. 4.3 ("different update rates ... Kalman
/// filter") and 4.4.2; filter equations (2.18)–(2.26) from core/kalman.hpp.
///
/// State [p; ṗ] of M coordinates; white-acceleration process noise of spectral density q.
/// Real-time: fixed-size, predict() and correct() allocate nothing. Thread safety: one instance
/// per thread.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/kalman.hpp"

namespace onlinesurg::control {

struct PredictorOptions {
  double acceleration_noise =
      100.0;  ///< default 100; spectral density of the acceleration, unit²/s³, > 0
  double measurement_noise = 1e-4;  ///< default 1e-4; measurement variance, unit², > 0
  double initial_velocity_variance =
      1.0;  ///< default 1; variance of the initial velocity, (unit/s)², > 0
  double max_horizon =
      0.5;  ///< default 0.5; predictions beyond this time since the last measurement hold, s, > 0
  /// default 1e6; measurements with a coordinate beyond ±this are rejected like NaN: one such
  /// outlier would take hundreds of frames to forget (and two of opposite sign overflow), unit, > 0
  double max_measurement = 1e6;

  [[nodiscard]] bool is_valid(std::string* why) const {
    if (!(acceleration_noise > 0.0 && std::isfinite(acceleration_noise)))
      return invalid(why, "acceleration_noise must be > 0");
    if (!(measurement_noise > 0.0 && std::isfinite(measurement_noise)))
      return invalid(why, "measurement_noise must be > 0");
    if (!(initial_velocity_variance > 0.0 && std::isfinite(initial_velocity_variance))) {
      return invalid(why, "initial_velocity_variance must be > 0");
    }
    if (!(max_horizon > 0.0 && std::isfinite(max_horizon)))
      return invalid(why, "max_horizon must be > 0");
    if (!(max_measurement > 0.0 && std::isfinite(max_measurement)))
      return invalid(why, "max_measurement must be > 0");
    return true;
  }
};

/// Constant-velocity predictor for M coordinates.
template <int M>
class FeaturePredictor {
 public:
  using Vector = Eigen::Matrix<double, M, 1>;
  using Filter = KalmanFilter<2 * M, M>;

  explicit FeaturePredictor(const PredictorOptions& options = {})
      : options_(options), filter_(Filter::State::Zero(), Filter::StateMatrix::Identity()) {
    check_options(options, "PredictorOptions");
    typename Filter::MeasurementMatrix H = Filter::MeasurementMatrix::Zero();
    H.template leftCols<M>().setIdentity();
    filter_.set_measurement_model(H);
    filter_.set_measurement_noise(Filter::MeasurementCovariance::Identity() *
                                  options.measurement_noise);
  }

  /// Fuses a measurement; the first one initialises the position (velocity 0). Non-finite
  /// measurements and those beyond ±max_measurement are rejected (returns false) and the
  /// prediction continues.
  bool correct(const Vector& z) {
    if (!z.allFinite() || z.cwiseAbs().maxCoeff() > options_.max_measurement) return false;
    if (!initialized_) {
      typename Filter::State s = Filter::State::Zero();
      s.template head<M>() = z;
      typename Filter::StateMatrix P = Filter::StateMatrix::Zero();
      P.template topLeftCorner<M, M>().setIdentity();
      P.template topLeftCorner<M, M>() *= options_.measurement_noise;
      P.template bottomRightCorner<M, M>().setIdentity();
      P.template bottomRightCorner<M, M>() *= options_.initial_velocity_variance;
      filter_.reset(s, P);
      initialized_ = true;
      since_measurement_ = 0.0;
      return true;
    }
    const auto result = filter_.update(z);
    if (result.status != KalmanUpdateStatus::kOk) return false;
    since_measurement_ = 0.0;
    return true;
  }

  /// Advances the state by dt seconds (dt ≥ 0, finite; otherwise ignored). Past `max_horizon` since
  /// the last measurement the velocity is zeroed, so a stale track holds instead of drifting away;
  /// for the same reason one step integrates at most `max_horizon` (a huge gap, e.g. a clock jump,
  /// holds instead of overflowing the covariance). time_since_measurement() saturates at 1e9 s.
  void predict(double dt) {
    if (!initialized_ || !(dt >= 0.0) || !std::isfinite(dt)) return;
    since_measurement_ = std::min(since_measurement_ + dt, 1e9);
    dt = std::min(dt, options_.max_horizon);
    typename Filter::StateMatrix F = Filter::StateMatrix::Identity();
    F.template topRightCorner<M, M>().setIdentity();
    F.template topRightCorner<M, M>() *= dt;
    typename Filter::StateMatrix Q = Filter::StateMatrix::Zero();
    const double q = options_.acceleration_noise;
    for (int i = 0; i < M; ++i) {
      Q(i, i) = q * dt * dt * dt / 3.0;
      Q(i, i + M) = Q(i + M, i) = q * dt * dt / 2.0;
      Q(i + M, i + M) = q * dt;
    }
    if (since_measurement_ > options_.max_horizon) {
      typename Filter::State s = filter_.state();
      s.template tail<M>().setZero();
      filter_.reset(s, filter_.covariance());
    }
    filter_.set_transition(F);
    filter_.set_process_noise(Q);
    filter_.predict();
  }

  [[nodiscard]] bool initialized() const noexcept { return initialized_; }
  [[nodiscard]] Vector position() const { return filter_.state().template head<M>(); }
  [[nodiscard]] Vector velocity() const { return filter_.state().template tail<M>(); }
  [[nodiscard]] double time_since_measurement() const noexcept { return since_measurement_; }
  [[nodiscard]] const Filter& filter() const noexcept { return filter_; }
  void reset() {
    initialized_ = false;
    since_measurement_ = 0.0;
  }

 private:
  PredictorOptions options_;
  Filter filter_;
  bool initialized_ = false;
  double since_measurement_ = 0.0;
};

}  // namespace onlinesurg::control

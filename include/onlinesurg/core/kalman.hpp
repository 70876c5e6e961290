#pragma once
/// Linear Kalman filter, dissertation Sec. 2.4, (2.18)-(2.26), with the Joseph-form covariance
/// update (ERRATA (2.25)).
///
/// Real-time: fixed-size Eigen types only, nothing is allocated after construction.
/// Thread safety: a filter is a value; distinct instances may be used from distinct threads,
/// one instance must not be used concurrently.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg {

/// Noise settings shared by the filters built on KalmanFilter (tracking, control).
struct KalmanOptions {
  double process_noise = 1.0;  ///< default 1; variance per step of the process noise w (2.18), > 0
  double measurement_noise = 1.0;  ///< default 1; variance of the measurement noise v (2.19), > 0
  double initial_variance = 1e3;   ///< default 1e3; diagonal of the initial covariance Σ_0, > 0

  [[nodiscard]] bool is_valid(std::string* why) const {
    if (!(process_noise > 0.0)) return invalid(why, "process_noise must be > 0");
    if (!(measurement_noise > 0.0)) return invalid(why, "measurement_noise must be > 0");
    if (!(initial_variance > 0.0)) return invalid(why, "initial_variance must be > 0");
    return true;
  }
};

/// What a correction step did.
enum class KalmanUpdateStatus {
  kOk,                 ///< the measurement was fused
  kRejectedNonFinite,  ///< measurement, residual or corrected state not finite; state as predicted
  kRejectedSingular,   ///< the residual covariance (2.23) was not positive definite
};

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(KalmanUpdateStatus status) {
  return enum_name(status, {"ok", "rejected_non_finite", "rejected_singular"});
}

/// Result of one correction step.
template <int M>
struct KalmanUpdateResult {
  KalmanUpdateStatus status = KalmanUpdateStatus::kOk;
  Eigen::Matrix<double, M, 1> residual = Eigen::Matrix<double, M, 1>::Zero();  ///< r_t (2.22)
  double normalized_innovation_squared = 0.0;  ///< rᵀ Σ_r⁻¹ r, χ²(M) distributed when consistent
};

/// Kalman filter with N states and M measurements; F, H, Q, R may change every step.
template <int N, int M>
class KalmanFilter {
 public:
  using State = Eigen::Matrix<double, N, 1>;
  using StateMatrix = Eigen::Matrix<double, N, N>;
  using Measurement = Eigen::Matrix<double, M, 1>;
  using MeasurementMatrix = Eigen::Matrix<double, M, N>;
  using MeasurementCovariance = Eigen::Matrix<double, M, M>;

  /// A filter at state s0 with covariance Σ0; F = I, H = [I 0], Q = I, R = I until set.
  KalmanFilter(const State& s0, const StateMatrix& covariance0)
      : state_(s0), covariance_(covariance0) {
    check_argument(s0.allFinite() && covariance0.allFinite(),
                   "KalmanFilter: initial state and covariance must be finite");
  }

  /// A filter at s0 with Σ0 = initial_variance·I, Q = process_noise·I, R = measurement_noise·I.
  KalmanFilter(const State& s0, const KalmanOptions& options)
      : KalmanFilter(s0, StateMatrix::Identity() * options.initial_variance) {
    check_options(options, "KalmanOptions");
    Q_ = StateMatrix::Identity() * options.process_noise;
    R_ = MeasurementCovariance::Identity() * options.measurement_noise;
  }

  void set_transition(const StateMatrix& F) { F_ = F; }
  void set_process_noise(const StateMatrix& Q) { Q_ = Q; }
  void set_measurement_model(const MeasurementMatrix& H) { H_ = H; }
  void set_measurement_noise(const MeasurementCovariance& R) { R_ = R; }
  void reset(const State& s, const StateMatrix& covariance) {
    state_ = s;
    covariance_ = covariance;
  }

  /// Prediction (2.20)-(2.21). Returns false, state and covariance unchanged, when the result
  /// would not be finite (NaN/Inf in F or Q, or overflow): the filter never holds NaN.
  bool predict() {
    const State s = F_ * state_;
    const StateMatrix P = F_ * covariance_ * F_.transpose() + Q_;
    if (!s.allFinite() || !P.allFinite()) return false;
    state_ = s;
    covariance_ = P;
    return true;
  }

  /// Correction (2.22)-(2.26) with the Joseph form; non-finite measurements, and measurements so
  /// far off that the residual or the corrected state overflows, are rejected (kRejectedNonFinite,
  /// state left as predicted).
  KalmanUpdateResult<M> update(const Measurement& z) {
    KalmanUpdateResult<M> result;
    result.residual = z - H_ * state_;  // (2.22)
    if (!z.allFinite() || !result.residual.allFinite()) {
      result.residual.setZero();
      result.status = KalmanUpdateStatus::kRejectedNonFinite;
      return result;
    }
    const MeasurementCovariance S = H_ * covariance_ * H_.transpose() + R_;  // (2.23)
    const Eigen::LLT<MeasurementCovariance> llt(S);
    if (llt.info() != Eigen::Success) {
      result.status = KalmanUpdateStatus::kRejectedSingular;
      return result;
    }
    // K = Σ⁻ Hᵀ S⁻¹ (2.26), computed as (S⁻¹ H Σ⁻)ᵀ since S and Σ⁻ are symmetric.
    const Eigen::Matrix<double, N, M> K = llt.solve(H_ * covariance_).transpose();
    const State s = state_ + K * result.residual;  // (2.24)
    const StateMatrix I_KH = StateMatrix::Identity() - K * H_;
    const StateMatrix P = I_KH * covariance_ * I_KH.transpose() + K * R_ * K.transpose();  // (2.25)
    if (!s.allFinite() || !P.allFinite()) {
      result.status = KalmanUpdateStatus::kRejectedNonFinite;
      return result;
    }
    state_ = s;
    covariance_ = P;
    result.normalized_innovation_squared = result.residual.dot(llt.solve(result.residual));
    return result;
  }

  [[nodiscard]] const State& state() const noexcept { return state_; }
  [[nodiscard]] const StateMatrix& covariance() const noexcept { return covariance_; }
  [[nodiscard]] const StateMatrix& transition() const noexcept { return F_; }
  [[nodiscard]] const MeasurementMatrix& measurement_model() const noexcept { return H_; }

 private:
  State state_;
  StateMatrix covariance_;
  StateMatrix F_ = StateMatrix::Identity();
  StateMatrix Q_ = StateMatrix::Identity();
  MeasurementMatrix H_ = MeasurementMatrix::Identity();
  MeasurementCovariance R_ = MeasurementCovariance::Identity();
};

}  // namespace onlinesurg

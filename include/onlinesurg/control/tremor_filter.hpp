#pragma once
/// Tremor filter for the operator's input, dissertation Sec. 4.4.2 ([53]): a 4th-order Butterworth
/// low-pass (two biquads, bilinear transform with pre-warping) that removes physiological tremor
/// (8–12 Hz) while passing voluntary motion (< 2 Hz).
///
/// Real-time: fixed size, step() allocates nothing, ignores non-finite samples (holds) and never
/// outputs NaN/Inf.
/// Thread safety: one instance per thread.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {

struct TremorFilterOptions {
  double cutoff_hz = 2.0;          ///< default 2; −3 dB frequency, Hz, in (0, sample_rate_hz/2)
  double sample_rate_hz = 1000.0;  ///< default 1000; the haptic loop rate, Hz, > 0

  [[nodiscard]] bool is_valid(std::string* why) const {
    if (!(sample_rate_hz > 0.0 && std::isfinite(sample_rate_hz)))
      return invalid(why, "sample_rate_hz must be > 0");
    if (!(cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate_hz)) {
      return invalid(why,
                     detail::concat("cutoff_hz must be in (0, sample_rate_hz/2), got ", cutoff_hz));
    }
    return true;
  }
};

/// Low-pass filter of N-dimensional samples.
template <int N>
class TremorFilter {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;

  explicit TremorFilter(const TremorFilterOptions& options = {}) : options_(options) {
    check_options(options, "TremorFilterOptions");
    const double K = std::tan(std::numbers::pi * options.cutoff_hz / options.sample_rate_hz);
    const std::array<double, 2> Q = {1.0 / (2.0 * std::cos(std::numbers::pi / 8.0)),
                                     1.0 / (2.0 * std::cos(3.0 * std::numbers::pi / 8.0))};
    for (std::size_t s = 0; s < 2; ++s) {
      const double norm = 1.0 / (1.0 + K / Q[s] + K * K);
      Section& sec = sections_[s];
      sec.b0 = K * K * norm;
      sec.b1 = 2.0 * sec.b0;
      sec.b2 = sec.b0;
      sec.a1 = 2.0 * (K * K - 1.0) * norm;
      sec.a2 = (1.0 - K / Q[s] + K * K) * norm;
    }
  }

  /// Filters one sample; the first finite sample initialises the filter at steady state. The
  /// output is always finite: should a huge input (near DBL_MAX) overflow the state, the filter
  /// restarts at steady state on that sample instead of staying NaN for ever.
  Vector step(const Vector& x) {
    if (!x.allFinite()) return output_;
    if (!initialized_) reset(x);
    Vector y = x;
    for (Section& sec : sections_) {  // direct form II transposed
      const Vector out = sec.b0 * y + sec.z1;
      sec.z1 = sec.b1 * y - sec.a1 * out + sec.z2;
      sec.z2 = sec.b2 * y - sec.a2 * out;
      y = out;
    }
    if (!y.allFinite() || !sections_[0].z1.allFinite() || !sections_[1].z1.allFinite() ||
        !sections_[0].z2.allFinite() || !sections_[1].z2.allFinite()) {
      reset(x);
      return x;
    }
    output_ = y;
    return y;
  }

  /// Sets the filter to steady state at x (output = x for a constant input).
  void reset(const Vector& x) {
    for (Section& sec : sections_) {
      sec.z1 = (1.0 - sec.b0) * x;
      sec.z2 = (sec.b2 - sec.a2) * x;
    }
    output_ = x;
    initialized_ = true;
  }

  /// |H(f)| of the discrete filter at frequency f (Hz).
  [[nodiscard]] double gain(double f) const {
    const std::complex<double> z =
        std::polar(1.0, -2.0 * std::numbers::pi * f / options_.sample_rate_hz);
    std::complex<double> h = 1.0;
    for (const Section& sec : sections_) {
      h *= (sec.b0 + sec.b1 * z + sec.b2 * z * z) / (1.0 + sec.a1 * z + sec.a2 * z * z);
    }
    return std::abs(h);
  }

  [[nodiscard]] const Vector& output() const noexcept { return output_; }
  [[nodiscard]] bool initialized() const noexcept { return initialized_; }

 private:
  struct Section {
    double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
    Vector z1 = Vector::Zero(), z2 = Vector::Zero();
  };
  TremorFilterOptions options_;
  std::array<Section, 2> sections_{};
  Vector output_ = Vector::Zero();
  bool initialized_ = false;
};

}  // namespace onlinesurg::control

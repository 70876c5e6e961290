#pragma once
/// Gaze-contingent camera control, dissertation A.3: the recursive exponential filter (A.28)–(A.29)
/// for 220 Hz eye-tracker fixations and the laparoscope alignment with the filtered gaze point
/// through the camera servo law (4.24).
///
/// Real-time: fixed size, allocation free. Thread safety: one filter per thread.

#include <Eigen/Core>
#include <string>

#include "onlinesurg/control/servo.hpp"

namespace onlinesurg::control {

struct GazeFilterOptions {
  double tau = 0.5;  ///< default 0.5; time scale τ of (A.29), s, > 0 (large: continuous alignment;
                     ///< small: follow)
  /// default 1e6; samples with a coordinate beyond ±this are rejected (no eye tracker reports
  /// them; two near ±DBL_MAX would overflow (A.28)), px, > 0
  double max_sample = 1e6;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// x_{n+1} = x_n + k_{n+1}(z_{n+1} − x_n), k_{n+1} = k_n / (k_n + exp(−(t_{n+1} − t_n)/τ)), k_0 =
/// 1: the exponentially weighted mean of all samples, Σ_i w_i z_i / Σ_i w_i with w_i = exp(−(t_n −
/// t_i)/τ).
class GazeFilter {
 public:
  explicit GazeFilter(const GazeFilterOptions& options = {});
  /// Adds a sample at time t (s, non-decreasing); NaN/Inf samples, samples beyond max_sample, or
  /// times going back, are ignored (returns false). Returns true when the sample was used. The
  /// value stays inside the bounding box of the samples used; the gain in (0, 1].
  bool add(double t, const Eigen::Vector2d& z);
  [[nodiscard]] bool initialized() const noexcept { return initialized_; }
  [[nodiscard]] const Eigen::Vector2d& value() const noexcept { return x_; }
  [[nodiscard]] double gain() const noexcept { return k_; }
  void reset() { initialized_ = false; }

 private:
  GazeFilterOptions options_;
  Eigen::Vector2d x_ = Eigen::Vector2d::Zero();
  double k_ = 1.0;
  double t_ = 0.0;
  bool initialized_ = false;
};

/// Laparoscope twist that brings the filtered gaze pixel to the image centre: the gaze point is a
/// feature at depth z (from the stereo laparoscope) in the camera with focal length f and principal
/// point (cx, cy) px; d the insertion depth, mm. Uses CameraServo (4.24).
[[nodiscard]] ServoCommand gaze_camera_command(const CameraServo& servo,
                                               const Eigen::Vector2d& gaze_px, double focal_px,
                                               const Eigen::Vector2d& principal_px, double z,
                                               double depth);

}  // namespace onlinesurg::control

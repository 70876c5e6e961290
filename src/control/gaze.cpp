#include "onlinesurg/control/gaze.hpp"

#include <cmath>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::control {

bool GazeFilterOptions::is_valid(std::string* why) const {
  if (!(tau > 0.0 && std::isfinite(tau)))
    return invalid(why, detail::concat("tau must be > 0, got ", tau));
  if (!(max_sample > 0.0 && std::isfinite(max_sample)))
    return invalid(why, detail::concat("max_sample must be > 0, got ", max_sample));
  return true;
}

GazeFilter::GazeFilter(const GazeFilterOptions& options) : options_(options) {
  check_options(options, "GazeFilterOptions");
}

bool GazeFilter::add(double t, const Eigen::Vector2d& z) {
  if (!std::isfinite(t) || !z.allFinite() || z.cwiseAbs().maxCoeff() > options_.max_sample)
    return false;
  if (!initialized_) {
    x_ = z;
    k_ = 1.0;
    t_ = t;
    initialized_ = true;
    return true;
  }
  if (t < t_) return false;
  k_ = k_ / (k_ + std::exp(-(t - t_) / options_.tau));  // (A.29)
  x_ += k_ * (z - x_);                                  // (A.28)
  t_ = t;
  return true;
}

ServoCommand gaze_camera_command(const CameraServo& servo, const Eigen::Vector2d& gaze_px,
                                 double focal_px, const Eigen::Vector2d& principal_px, double z,
                                 double depth) {
  if (!(focal_px > 0.0) || !std::isfinite(focal_px)) {
    ServoCommand c;
    c.status = ServoStatus::kInvalidInput;
    return c;
  }
  return servo.step((gaze_px - principal_px) / focal_px, z, depth);
}

}  // namespace onlinesurg::control

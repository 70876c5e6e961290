#pragma once
/// Shared helpers of the gesture tests: hand-made trajectories with known geometry.
#include <Eigen/Core>
#include <cmath>

#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture::test {

/// One sample at time t with the two instrument tips at `left` and `right` (mm).
inline TrajectorySample sample_at(double t, const Eigen::Vector3d& left,
                                  const Eigen::Vector3d& right) {
  TrajectorySample s;
  s.time_s = t;
  s.instrument[kLeft].position_mm = left;
  s.instrument[kRight].position_mm = right;
  return s;
}

/// Right hand on a helix with varying speed, left hand still.
inline Trajectory helix(int samples, double dt) {
  Trajectory t;
  for (int n = 0; n < samples; ++n) {
    const double phase = 0.02 * n + 0.0002 * n * n;  // accelerating, ≤ 0.1 rad a step
    t.samples.push_back(
        sample_at(n * dt, {-30, 0, 0}, {20 * std::cos(phase), 20 * std::sin(phase), 0.5 * n}));
  }
  return t;
}

}  // namespace onlinesurg::gesture::test

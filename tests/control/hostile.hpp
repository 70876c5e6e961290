#pragma once
/// Shared helpers of the control property tests (issue 14): hostile values (NaN, ±Inf, ±1e300,
/// ±DBL_MAX, denormals) mixed into otherwise ordinary random input.
#include <Eigen/Core>
#include <array>
#include <limits>

#include "onlinesurg/core/random.hpp"
#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::control::test {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMax = std::numeric_limits<double>::max();
constexpr std::array<double, 11> kHostile = {kNaN,  kInf, -kInf,  1e300,   -1e300, kMax,
                                             -kMax, 0.0,  1e-300, -5e-324, 1e30};

/// A hostile value with probability `p_hostile`, otherwise uniform in [−scale, scale].
inline double draw(Random& rng, double scale, double p_hostile = 0.3) {
  if (rng.uniform() < p_hostile) return kHostile[rng.index(kHostile.size())];
  return rng.uniform(-scale, scale);
}

inline Eigen::Vector2d draw2(Random& rng, double scale, double p_hostile = 0.3) {
  return {draw(rng, scale, p_hostile), draw(rng, scale, p_hostile)};
}

inline Eigen::Matrix3d random_rotation(Random& rng) {
  return rotation_from_rodrigues(
      Eigen::Vector3d(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
}

}  // namespace onlinesurg::control::test

#pragma once
/// Arm fixtures shared by the robot and tracking tests: an independent PUMA 560 reference (the
/// Denavit–Hartenberg table typed again and composed from Eigen primitives, not robot::SerialChain)
/// and random joint vectors.
#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/robot/arm.hpp"

namespace onlinesurg::testing {

/// The PUMA 560 forward kinematics by hand: Rz(θ)·Tz(d)·Tx(a)·Rx(α) per link, then `tool`.
inline Eigen::Isometry3d hand_composed_puma(const robot::JointVector& q,
                                            const Eigen::Isometry3d& tool) {
  constexpr double kPi = std::numbers::pi;
  const double a[] = {0, 431.8, 20.3, 0, 0, 0};
  const double d[] = {0, 0, 150.05, 431.8, 0, 0};
  const double alpha[] = {kPi / 2, 0, -kPi / 2, kPi / 2, -kPi / 2, 0};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    T = T * Eigen::AngleAxisd(q(i), Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]) *
        Eigen::Translation3d(a[i], 0, 0) * Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
  }
  return T * tool;
}

/// n joint values uniform in [−range, range].
inline robot::JointVector random_q(std::mt19937& rng, int n, double range) {
  std::uniform_real_distribution<double> u(-range, range);
  robot::JointVector q(n);
  for (int i = 0; i < n; ++i) q(i) = u(rng);
  return q;
}

/// A pure translation by (x, y, z).
inline Eigen::Isometry3d translation(double x, double y, double z) {
  return make_transform(Eigen::Matrix3d::Identity(), Eigen::Vector3d(x, y, z));
}

}  // namespace onlinesurg::testing

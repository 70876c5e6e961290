#pragma once
/// The vision-to-haptics bridge experiment shared by the predictor test and bench_control: a blade
/// tip moving along the default sine cut at constant speed, seen by the camera at 25 frames/s with
/// Gaussian noise, read by the 1 kHz haptic loop either as the last measurement (hold) or as the
/// Kalman prediction of the HapticGuide predictor.
#include <Eigen/Core>
#include <cmath>
#include <random>

#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/control/predictor.hpp"

namespace onlinesurg::testing {

/// RMS distance (mm) between what the loop reads and the true tip over 19 s (after 1 s of
/// settling): `predict` = Kalman prediction, else zero-order hold; tip speed in mm/s, measurement
/// noise σ in mm per axis.
inline double bridge_rms(bool predict, double speed_mm_s, double sigma_mm) {
  const control::PlanarPath path = control::make_sine_path();
  control::FeaturePredictor<2> p(control::HapticGuideOptions{}.predictor);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, sigma_mm);
  Eigen::Vector2d held = Eigen::Vector2d::Zero();
  double sum2 = 0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {  // 20 s at 1 kHz
    const Eigen::Vector2d truth = path.evaluate(2.0 + speed_mm_s * k * 1e-3).position;
    if (k > 0) p.predict(1e-3);
    if (k % 40 == 0) {  // 25 frames/s
      const Eigen::Vector2d z = truth + Eigen::Vector2d(g(rng), g(rng));
      p.correct(z);
      held = z;
    }
    if (k >= 1000) {
      sum2 += ((predict ? Eigen::Vector2d(p.position()) : held) - truth).squaredNorm();
      ++n;
    }
  }
  return std::sqrt(sum2 / n);
}

}  // namespace onlinesurg::testing

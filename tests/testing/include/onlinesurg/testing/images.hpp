#pragma once
/// Synthetic images the stereo tests and benchmarks share.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace onlinesurg::testing {

/// Smooth random texture: uniform noise in [0, 255) from `seed`, blurred by a Gaussian of `blur`
/// px (none when 0), stretched back to [0, 255]; CV_32FC1, so warps of it are taken before the
/// 8-bit rounding.
inline cv::Mat smooth_noise(int w, int h, unsigned seed, double blur = 1.0) {
  cv::Mat noise(h, w, CV_32F);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 255.f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) noise.at<float>(y, x) = u(rng);
  if (blur > 0) cv::GaussianBlur(noise, noise, cv::Size(0, 0), blur);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return noise;
}

}  // namespace onlinesurg::testing

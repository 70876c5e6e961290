#pragma once
/// A pattern as the camera sees it, shared by the decoder tests and bench_pattern_decoder: the
/// cells at twice their resolution (α = 0.5), 8 bit, dark 30 / lit 220, optionally rotated,
/// blurred and with Gaussian noise.
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace onlinesurg::testing {

/// @param cells the pattern (CV_8UC1, 0/255)
/// @param blur_sigma Gaussian blur σ in camera px (0 = none)
/// @param noise_sigma Gaussian noise σ in grey levels (0 = none), drawn with cv::RNG(noise_seed)
/// @param angle_deg rotation about the image centre (0 = none)
inline cv::Mat camera_view(const cv::Mat& cells, double blur_sigma, double noise_sigma,
                           double angle_deg, std::uint64_t noise_seed) {
  cv::Mat big;
  cv::resize(cells, big, {}, 2.0, 2.0, cv::INTER_NEAREST);
  cv::Mat image;
  big.convertTo(image, CV_32F, 190.0 / 255.0, 30.0);
  if (angle_deg != 0.0) {
    const cv::Mat rot =
        cv::getRotationMatrix2D({image.cols / 2.0F, image.rows / 2.0F}, angle_deg, 1.0);
    cv::warpAffine(image, image, rot, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  }
  if (blur_sigma > 0) cv::GaussianBlur(image, image, {0, 0}, blur_sigma);
  if (noise_sigma > 0) {
    cv::Mat n(image.size(), CV_32F);
    cv::RNG rng(noise_seed);
    rng.fill(n, cv::RNG::NORMAL, 0.0, noise_sigma);
    image += n;
  }
  cv::Mat out;
  image.convertTo(out, CV_8U);
  return out;
}

}  // namespace onlinesurg::testing

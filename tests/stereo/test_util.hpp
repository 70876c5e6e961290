#pragma once
/// Shared helpers of the stereo tests: synthetic scenes with exactly known disparity.
#include <cmath>
#include <initializer_list>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "onlinesurg/testing/images.hpp"

namespace onlinesurg::stereo::test {

inline constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A one-row CV_32FC1 image of the given values.
inline cv::Mat row(std::initializer_list<float> v) {
  cv::Mat m(1, static_cast<int>(v.size()), CV_32FC1);
  int i = 0;
  for (float x : v) m.at<float>(0, i++) = x;
  return m;
}

/// Smooth random texture (blurred uniform noise, testing::smooth_noise), CV_8UC1.
inline cv::Mat texture(int w, int h, unsigned seed, double blur = 1.0) {
  cv::Mat out;
  testing::smooth_noise(w, h, seed, blur).convertTo(out, CV_8U);
  return out;
}

/// Right image of a left texture under disparity d(x, y) (linear interpolation): R(x - d) = L(x),
/// built by sampling L at x + d(x_r) for each right pixel x_r (exact for constant d, first-order
/// for slowly varying d).
template <typename Disparity>
cv::Mat warp_right(const cv::Mat& left, Disparity disparity) {
  cv::Mat mapx(left.size(), CV_32F), mapy(left.size(), CV_32F);
  for (int y = 0; y < left.rows; ++y) {
    for (int x = 0; x < left.cols; ++x) {
      mapx.at<float>(y, x) = static_cast<float>(x + disparity(x, y));
      mapy.at<float>(y, x) = static_cast<float>(y);
    }
  }
  cv::Mat right;
  cv::remap(left, right, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return right;
}

}  // namespace onlinesurg::stereo::test

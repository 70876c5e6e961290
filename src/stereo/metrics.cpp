#include "onlinesurg/stereo/metrics.hpp"

#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {

PooledDisparityMetrics pool_metrics(const std::vector<DisparityMetrics>& metrics) {
  PooledDisparityMetrics p;
  if (!metrics.empty()) p.threshold = metrics.front().threshold;
  std::int64_t bad = 0, bad_half = 0, invalid = 0, valid = 0;
  bool half_known = true;
  double sq = 0;
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    const DisparityMetrics& m = metrics[i];
    check_argument(m.threshold == p.threshold, "pool_metrics: entry ", i, " has threshold ",
                   m.threshold, " px, entry 0 ", p.threshold, " px");
    check_argument(m.evaluated >= 0 && m.bad_percent >= 0 && m.bad_percent <= 100 &&
                       m.invalid_percent >= 0 && m.invalid_percent <= m.bad_percent,
                   "pool_metrics: entry ", i, " is inconsistent (evaluated ", m.evaluated, ", bad ",
                   m.bad_percent, " %, invalid ", m.invalid_percent, " %)");
    if (m.evaluated == 0) continue;
    const auto count = [&](double percent) {
      return static_cast<std::int64_t>(std::llround(percent * m.evaluated / 100.0));
    };
    const std::int64_t n_invalid = count(m.invalid_percent), n_valid = m.evaluated - n_invalid;
    ++p.images;
    p.evaluated += m.evaluated;
    bad += count(m.bad_percent);
    if (std::isnan(m.bad_half_px_percent)) {
      half_known = false;
    } else {
      check_argument(m.bad_half_px_percent >= m.invalid_percent && m.bad_half_px_percent <= 100,
                     "pool_metrics: entry ", i, " has bad > 0.5 px ", m.bad_half_px_percent,
                     " % outside [invalid ", m.invalid_percent, " %, 100 %]");
      bad_half += count(m.bad_half_px_percent);
    }
    invalid += n_invalid;
    if (n_valid > 0) {
      check_argument(std::isfinite(m.rms) && m.rms >= 0, "pool_metrics: entry ", i, " has RMS ",
                     m.rms, " with ", n_valid, " valid pixels");
      sq += m.rms * m.rms * static_cast<double>(n_valid);
      valid += n_valid;
    }
  }
  if (p.evaluated > 0) {
    p.bad_percent = 100.0 * static_cast<double>(bad) / static_cast<double>(p.evaluated);
    p.invalid_percent = 100.0 * static_cast<double>(invalid) / static_cast<double>(p.evaluated);
    p.bad_half_px_percent =
        100.0 * static_cast<double>(bad_half) / static_cast<double>(p.evaluated);
  }
  if (!half_known) p.bad_half_px_percent = std::numeric_limits<double>::quiet_NaN();
  p.rms = valid > 0 ? std::sqrt(sq / static_cast<double>(valid))
                    : std::numeric_limits<double>::quiet_NaN();
  return p;
}

DisparityMetrics evaluate_disparity(const cv::Mat& disparity, const cv::Mat& ground_truth,
                                    double threshold, const cv::Mat& mask) {
  check_argument(!disparity.empty() && disparity.type() == CV_32FC1,
                 "disparity must be non-empty CV_32FC1");
  check_argument(ground_truth.type() == CV_32FC1, "ground truth must be CV_32FC1");
  check_argument(disparity.size() == ground_truth.size(), "disparity (", disparity.cols, "x",
                 disparity.rows, ") and ground truth (", ground_truth.cols, "x", ground_truth.rows,
                 ") differ in size");
  check_argument(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == disparity.size()),
                 "mask must be CV_8UC1 of the disparity's size");
  check_argument(std::isfinite(threshold) && threshold >= 0,
                 "bad-pixel threshold must be >= 0, got ", threshold);
  DisparityMetrics m;
  m.threshold = threshold;
  double sq = 0;
  int bad = 0, bad_half = 0, invalid = 0, valid = 0;
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    const float* g = ground_truth.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      if (!std::isfinite(g[x])) continue;
      if (!mask.empty() && mask.at<uint8_t>(y, x) == 0) continue;
      ++m.evaluated;
      if (!std::isfinite(d[x])) {
        ++invalid;
        ++bad;
        ++bad_half;
        continue;
      }
      const double e = static_cast<double>(d[x]) - g[x];
      sq += e * e;
      ++valid;
      if (std::abs(e) > threshold) ++bad;
      if (std::abs(e) > kHalfPixelThreshold) ++bad_half;
    }
  }
  if (m.evaluated > 0) {
    m.bad_percent = 100.0 * bad / m.evaluated;
    m.invalid_percent = 100.0 * invalid / m.evaluated;
    m.bad_half_px_percent = 100.0 * bad_half / m.evaluated;
  }
  m.rms = valid > 0 ? std::sqrt(sq / valid) : std::numeric_limits<double>::quiet_NaN();
  return m;
}

cv::Mat scaled_ground_truth(const cv::Mat& image, double scale, bool zero_is_unknown) {
  check_argument(std::isfinite(scale) && scale > 0, "ground-truth scale must be > 0, got ", scale);
  check_argument(!image.empty(), "ground-truth image is empty");
  check_argument(image.channels() == 1 && (image.depth() == CV_8U || image.depth() == CV_16U),
                 "ground truth must be one-channel 8 or 16 bit, got type ", image.type());
  cv::Mat out;
  image.convertTo(out, CV_32F, 1.0 / scale);
  if (zero_is_unknown) out.setTo(std::numeric_limits<float>::quiet_NaN(), image == 0);
  return out;
}

}  // namespace onlinesurg::stereo

#include "onlinesurg/tracking/coherence.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::tracking {

bool HistogramOptions::is_valid(std::string* why) const {
  if (hue_bins < 1 || hue_bins > 180) return invalid(why, "hue_bins must be in [1, 180]");
  if (saturation_bins < 1 || saturation_bins > 256)
    return invalid(why, "saturation_bins must be in [1, 256]");
  if (samples_along < 1 || samples_across < 1)
    return invalid(why, "samples_along and samples_across must be >= 1");
  if (!(width_fraction > 0.0 && width_fraction <= 1.0))
    return invalid(why, "width_fraction must be in (0, 1]");
  if (!(length_px > 0.0)) return invalid(why, "length_px must be > 0");
  return true;
}

cv::Mat shaft_histogram(const cv::Mat& image, const ShaftState& s,
                        const HistogramOptions& options) {
  cv::Mat hist;
  HistogramWorkspace workspace;
  shaft_histogram(image, s, options, hist, workspace);
  return hist;
}

void shaft_histogram(const cv::Mat& image, const ShaftState& s, const HistogramOptions& options,
                     cv::Mat& hist, HistogramWorkspace& workspace) {
  check_options(options, "HistogramOptions");
  check_argument(image.empty() || image.type() == CV_8UC3,
                 "shaft_histogram: image must be CV_8UC3, got type ", image.type());
  hist.create(options.hue_bins, options.saturation_bins, CV_32F);
  hist.setTo(cv::Scalar(0));
  if (image.empty() || !s.finite()) return;
  const Eigen::Vector2d a = s.axis(), n = s.side(), t = s.end();
  const double len = std::min(options.length_px, s.hy);
  const int total = options.samples_along * options.samples_across;
  workspace.pixels.create(1, total, CV_8UC3);
  int count = 0;
  for (int i = 0; i < options.samples_along; ++i) {
    const double u = len * (i + 0.5) / options.samples_along;
    for (int j = 0; j < options.samples_across; ++j) {
      const double v =
          options.width_fraction * s.hx * (2.0 * (j + 0.5) / options.samples_across - 1.0);
      const Eigen::Vector2d p = t + u * a + v * n;
      const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
      if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
      workspace.pixels.at<cv::Vec3b>(0, count++) = image.at<cv::Vec3b>(y, x);
    }
  }
  if (count == 0) return;
  // Converting the whole (fixed-size) row keeps the output buffer; only `count` are used.
  for (int k = count; k < total; ++k) workspace.pixels.at<cv::Vec3b>(0, k) = cv::Vec3b(0, 0, 0);
  cv::cvtColor(workspace.pixels, workspace.hsv, cv::COLOR_BGR2HSV);
  for (int k = 0; k < count; ++k) {
    const cv::Vec3b& c = workspace.hsv.at<cv::Vec3b>(0, k);
    const int hb = std::min(options.hue_bins - 1, c[0] * options.hue_bins / 180);
    const int sb = std::min(options.saturation_bins - 1, c[1] * options.saturation_bins / 256);
    hist.at<float>(hb, sb) += 1.0f;
  }
}

double bhattacharyya_distance(const cv::Mat& model, const cv::Mat& observed) {
  check_argument(model.type() == CV_32F && observed.type() == CV_32F,
                 "bhattacharyya_distance: histograms must be CV_32F");
  check_argument(model.size == observed.size, "bhattacharyya_distance: histograms differ in size");
  const cv::Mat m = model.isContinuous() ? model : model.clone();
  const cv::Mat o = observed.isContinuous() ? observed : observed.clone();
  const std::size_t N = m.total();
  const float* hm = m.ptr<float>();
  const float* ho = o.ptr<float>();
  double sum_m = 0.0, sum_o = 0.0, overlap = 0.0;
  for (std::size_t j = 0; j < N; ++j) {
    sum_m += hm[j];
    sum_o += ho[j];
    overlap += std::sqrt(static_cast<double>(hm[j]) * static_cast<double>(ho[j]));
  }
  if (!(sum_m > 0.0) || !(sum_o > 0.0)) return 1.0;
  const double mean_m = sum_m / static_cast<double>(N), mean_o = sum_o / static_cast<double>(N);
  // (3.31) with ERRATA: the square root over H̄_M·H̄_O·N².
  const double normaliser =
      std::sqrt(mean_m * mean_o * static_cast<double>(N) * static_cast<double>(N));
  return std::sqrt(std::max(0.0, 1.0 - overlap / normaliser));
}

}  // namespace onlinesurg::tracking

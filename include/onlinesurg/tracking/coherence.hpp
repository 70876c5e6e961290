#pragma once
/// Coherence check: H-S histograms of the pixels inside the shaft model and the Bhattacharyya
/// distance (3.31) in the form of ERRATA (3.31), which is OpenCV's HISTCMP_BHATTACHARYYA.

#include <opencv2/core.hpp>
#include <string>

#include "onlinesurg/tracking/shaft_model.hpp"

namespace onlinesurg::tracking {

struct HistogramOptions {
  int hue_bins = 12;            ///< default 12; bins over H ∈ [0, 180), in [1, 180]
  int saturation_bins = 8;      ///< default 8; bins over S ∈ [0, 256), in [1, 256]
  int samples_along = 32;       ///< default 32; sample rows along the axis, ≥ 1
  int samples_across = 8;       ///< default 8; samples across the shaft, ≥ 1
  double width_fraction = 0.8;  ///< default 0.8; samples within ±fraction·hx, (0, 1]
  double length_px = 140.0;     ///< default 140 px; sampled length from the distal end, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The H-S histogram (CV_32F, hue_bins × saturation_bins, raw counts) of pixels sampled on a
/// uniform grid inside the model rectangle of `s` (3.31); pixels outside the image are skipped.
/// Throws InvalidArgument for invalid options or a non-CV_8UC3 image.
[[nodiscard]] cv::Mat shaft_histogram(const cv::Mat& image, const ShaftState& s,
                                      const HistogramOptions& options = {});

/// Buffers of shaft_histogram (sampled pixels and their HSV), reused from call to call.
struct HistogramWorkspace {
  cv::Mat pixels;  ///< CV_8UC3, 1 × samples
  cv::Mat hsv;     ///< CV_8UC3, 1 × samples
};
/// The same histogram written into `hist` (reallocated only when its size or type differ); no
/// allocation once `hist` and the workspace are sized.
void shaft_histogram(const cv::Mat& image, const ShaftState& s, const HistogramOptions& options,
                     cv::Mat& hist, HistogramWorkspace& workspace);

/// D_BHA of (3.31) with ERRATA: sqrt(1 − Σ sqrt(H_M·H_O) / sqrt(H̄_M·H̄_O·N²)), clamped at 0.
/// Equal to cv::compareHist(.., HISTCMP_BHATTACHARYYA). 1 when either histogram is empty.
/// Throws InvalidArgument for histograms of different sizes or types other than CV_32F.
[[nodiscard]] double bhattacharyya_distance(const cv::Mat& model, const cv::Mat& observed);

}  // namespace onlinesurg::tracking

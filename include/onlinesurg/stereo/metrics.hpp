#pragma once
/// Disparity error metrics: RMS (3.36) and bad-pixel percentage (3.37) over pixels with known
/// ground truth (at the chosen threshold and at Middlebury's 0.5 px, which sub-pixel maps need),
/// and scaled ground-truth images (Middlebury: value / scale, 0 = unknown).

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace onlinesurg::stereo {

struct DisparityMetrics {
  double rms = 0.0;          ///< (3.36) over evaluated pixels with a valid estimate, px
  double bad_percent = 0.0;  ///< (3.37): |d - d_gt| > threshold or invalid, % of evaluated pixels
  double invalid_percent = 0.0;  ///< estimates that are NaN, % of evaluated pixels
  int evaluated = 0;             ///< pixels with known ground truth (inside the mask)
  double threshold = 1.0;        ///< δ_b in px
  /// (3.37) at δ_b = kHalfPixelThreshold whatever `threshold` is (Middlebury's "bad 0.5"), %.
  double bad_half_px_percent = 0.0;
};

/// The second, fixed bad-pixel threshold every report carries next to δ_b, px.
inline constexpr double kHalfPixelThreshold = 0.5;

/// Compares `disparity` (CV_32FC1, NaN invalid) with `ground_truth` (CV_32FC1, NaN or Inf =
/// unknown); `mask` (CV_8UC1, optional, nonzero = evaluate). Invalid estimates count as bad (and
/// not in RMS). Throws InvalidArgument on size/type mismatch or threshold < 0.
[[nodiscard]] DisparityMetrics evaluate_disparity(const cv::Mat& disparity,
                                                  const cv::Mat& ground_truth,
                                                  double threshold = 1.0,
                                                  const cv::Mat& mask = cv::Mat());

/// The metrics of a set of images pooled as one set of pixels (each evaluated pixel counts once,
/// not each image's percentage): what `stereo --pairs` and `merge` report over all pairs.
struct PooledDisparityMetrics {
  std::int64_t images = 0;     ///< entries with evaluated > 0
  std::int64_t evaluated = 0;  ///< pixels with known ground truth, summed
  double rms = 0.0;            ///< (3.36) over all valid evaluated pixels, px (NaN: none)
  double bad_percent = 0.0;    ///< (3.37) over all evaluated pixels, %
  double invalid_percent = 0.0;
  double threshold = 1.0;  ///< δ_b in px, the one of every entry
  /// bad > 0.5 px over all evaluated pixels, %; NaN when an entry's is NaN (not known).
  double bad_half_px_percent = 0.0;
};

/// Pools per-image metrics: each entry's bad and invalid pixel counts are recovered from its
/// percentages (exact: count = percent × evaluated / 100, rounded), its squared errors from
/// rms² × valid pixels; entries with evaluated = 0 add nothing. bad_half_px_percent is pooled the
/// same way (NaN in one entry, e.g. a result written before it existed, makes it NaN). The result
/// equals evaluate_disparity over all images' pixels at once (up to rounding of the sums). Throws
/// InvalidArgument when the thresholds differ or an entry is inconsistent (negative counts,
/// percentages outside [0, 100]).
[[nodiscard]] PooledDisparityMetrics pool_metrics(const std::vector<DisparityMetrics>& metrics);

/// Converts an integer ground-truth image (CV_8U/CV_16U, one channel) to px: value / scale, with
/// `zero_is_unknown` mapping 0 to NaN. Throws InvalidArgument for scale <= 0 or a wrong type.
[[nodiscard]] cv::Mat scaled_ground_truth(const cv::Mat& image, double scale,
                                          bool zero_is_unknown = true);

}  // namespace onlinesurg::stereo

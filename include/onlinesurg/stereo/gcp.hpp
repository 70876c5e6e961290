#pragma once
/// Ground-control-point prior (Sec. 3.3.5): sparse GCPs of known disparity, propagated to a dense
/// map G by distance-weighted k nearest neighbours (3.57)-(3.58, ERRATA: per pixel), a confidence
/// c_p from one bivariate Gaussian per GCP cluster (3.59, ERRATA: inverse covariance), and the
/// Student-t energy ψ_gcp (3.61)-(3.62, ERRATA: log(1 + c² (d - d̃)²)).

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/stereo/cost.hpp"

namespace onlinesurg::stereo {

/// A pixel of the reference (left) image with a known disparity, e.g. a decoded pattern word.
struct GroundControlPoint {
  double x = 0.0;           ///< column, px
  double y = 0.0;           ///< row, px
  double disparity = 0.0;   ///< px
  double confidence = 1.0;  ///< in (0, 1]; scales the pixel confidences it contributes to
};

struct GcpOptions {
  double lambda = 4.0;          ///< λ_g of (3.49), cost units per unit of ψ_gcp, >= 0
  int neighbours = 4;           ///< k of (3.57), [1, 64]
  double gamma = 0.1;           ///< γ of (3.61): confidence above which the prior applies, [0, 1)
  double cluster_radius = 3.0;  ///< GCPs closer than this (px) form one cluster, [1e-3, 1e6]
  int min_cluster_size = 3;  ///< smaller clusters give no Gaussian (their pixels keep c = 0), >= 1
  double ellipse_sigmas =
      2.0;  ///< Mahalanobis radius of the cluster ellipse inside which c = 1, > 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Dense prior: G (CV_32FC1, px; NaN without GCPs) and c (CV_32FC1 in [0, 1]).
struct GcpPrior {
  cv::Mat disparity;
  cv::Mat confidence;
  int clusters = 0;  ///< clusters with a Gaussian
};

/// (3.57)-(3.59) on a width × height grid. The k nearest GCPs of each pixel come from candidate
/// lists built once per small tile of pixels (exact; a k-d tree answers tiles with unusually
/// sparse or dense GCPs around them). Throws InvalidArgument for GCPs outside the image or
/// with non-finite values.
[[nodiscard]] GcpPrior propagate_gcps(const std::vector<GroundControlPoint>& gcps, int width,
                                      int height, const GcpOptions& options);

namespace detail {
/// propagate_gcps as first written (a k-d tree query per pixel): the reference the tiled search
/// is tested against. Equal to it up to the order of exactly equidistant GCPs.
[[nodiscard]] GcpPrior propagate_gcps_reference(const std::vector<GroundControlPoint>& gcps,
                                                int width, int height, const GcpOptions& options);
/// add_gcp_energy as first written (lround(λ ψ_gcp) per entry, a logarithm each): the reference
/// the threshold form is tested against.
void add_gcp_energy_reference(CostVolume& volume, const GcpPrior& prior, const GcpOptions& options);
}  // namespace detail

/// ψ_gcp of (3.61)-(3.62) for one pixel and label (without λ_g).
[[nodiscard]] double gcp_energy(double d, double prior, double confidence, double gamma,
                                int labels);

/// Adds round(λ_g ψ_gcp) to every entry of the volume (clamped to kMaxUnaryCost). The rounding is
/// done by thresholds on c² (d - d̃)² (no logarithm per entry); it equals lround(λ_g ψ_gcp) except
/// where λ_g ψ_gcp is within floating-point rounding of a half integer (then ±1 cost unit).
void add_gcp_energy(CostVolume& volume, const GcpPrior& prior, const GcpOptions& options);

}  // namespace onlinesurg::stereo

#pragma once
/// Fast contracting curve density (CCD) fit of the shaft's two long edges, dissertation
/// (3.12)-(3.25) (Hanek & Beetz 2004; the local-statistics variant of Panin et al., OpenTL), with
/// the weighted Gauss-Newton step of ERRATA (3.25).
///
/// The long edges observe the offset of the shaft across its axis, its width hx and its angle θ;
/// motion along the axis and hy are not observable from them (the Jacobian columns are rank
/// deficient there), so the step is solved in that observable subspace and t along the axis is
/// left to the shaft-end detection (3.26)-(3.29), as Sec. 3.2.2 says.
///
/// Thread safety: a CcdProblem / CcdFitter is a value with reusable buffers; use one per thread.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/tracking/shaft_model.hpp"

namespace onlinesurg::tracking {

/// Colour space the statistics are collected in.
enum class CcdColorSpace {
  kRgb,  ///< raw BGR values (the default of the text)
  kHsv,  ///< OpenCV 8-bit HSV of each sample (H in [0, 180), hue wrap-around not handled)
};

struct CcdOptions {
  int points_per_edge = 14;  ///< default 14; contour points c_i per long edge, in [2, 256]
  int samples_per_side = 6;  ///< default 6; D of (3.12), samples per side of a normal, [1, 64]
  double initial_length_px = 40.0;  ///< default 40 px; L at the first iteration, > 0
  double min_length_px = 6.0;       ///< default 6 px; L never contracts below this, in (0, initial]
  double contraction = 0.85;  ///< default 0.85; L ← max(min, contraction·L) per iteration, (0, 1]
  double max_length_to_width =
      1.8;                    ///< default 1.8; L ≤ this·hx so the inner side stays on the shaft
  double weight_decay = 2.0;  ///< default 2; w_d = exp(−decay·d̄) (3.12), ≥ 0
  double blur_lambda = 0.08;  ///< default 0.08 1/px; λ of (3.15), ≥ 0 (0: equal weights)
  double sigma = 0.35;  ///< default 0.35; σ of the fuzzy assignment (3.18) in units of L, > 0
  double covariance_floor = 25.0;  ///< default 25 (grey levels²); added to every covariance, > 0
  double edge_start_px = 4.0;  ///< default 4 px; edges start this far from the distal end, ≥ 0
  double max_edge_length_px =
      160.0;  ///< default 160 px; edge length used, from the distal end, > 0
  double initial_edge_length_px = 60.0;  ///< default 60 px; edge length of the first iteration,
                                         ///< growing by edge_growth per iteration (coarse to fine
                                         ///< in θ), in (0, max_edge_length_px]
  double edge_growth = 1.4;              ///< default 1.4; ≥ 1
  int max_iterations = 20;               ///< default 20; Gauss-Newton iterations, ≥ 1
  double step_tolerance = 0.05;          ///< default 0.05 px (θ: ×100 rad); Δs ≈ 0 test, > 0
  double damping = 1e-4;     ///< default 1e-4; Levenberg term relative to diag(JᵀΣ⁻¹J), ≥ 0
  int rigid_iterations = 3;  ///< default 3; first iterations keep hx fixed (only offset, θ), ≥ 0
  double width_prior_px = 2.0;  ///< default 2 px; σ of a Gaussian prior on hx at its start value
                                ///< (the Kalman scale prior (3.11)); 0 disables, ≥ 0
  CcdColorSpace color_space = CcdColorSpace::kRgb;  ///< default RGB
  /// default true: the fit also estimates ShaftState::taper (the perspective taper; a shaft
  /// pointing towards or away from the camera is a trapezoid, and a rectangle fitted to it
  /// takes the mean width for the width at the distal end); false keeps the start taper
  bool estimate_taper = true;
  double max_taper_per_px = 0.004;  ///< default 0.004 1/px (±64 % over 160 px); |taper| bound, > 0
  /// default 0.002 1/px; σ of a Gaussian prior on the taper at its start value; 0 disables, ≥ 0
  double taper_prior_per_px = 0.001;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class CcdStatus {
  kConverged,      ///< Δs ≈ 0
  kMaxIterations,  ///< stopped after max_iterations
  kTooFewSamples,  ///< fewer than 4 contour points inside the image
  kDiverged,       ///< the state became non-finite or the width collapsed
};

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(CcdStatus status) {
  return enum_name(status, {"converged", "max_iterations", "too_few_samples", "diverged"});
}

struct CcdResult {
  CcdStatus status = CcdStatus::kTooFewSamples;
  ShaftState state;  ///< the refined state (input state when nothing could be done)
  int iterations = 0;
  int contour_points = 0;     ///< used in the last iteration
  double initial_cost = 0.0;  ///< Eᵀ W E at the first hypothesis, per sample
  double final_cost = 0.0;    ///< Eᵀ W E at the last hypothesis, per sample
  double contrast = 0.0;      ///< mean Mahalanobis distance between the F and B statistics
  [[nodiscard]] bool ok() const {
    return status == CcdStatus::kConverged || status == CcdStatus::kMaxIterations;
  }
};

/// One linearisation of the CCD likelihood: samples and local statistics (3.12)-(3.17) collected
/// at a hypothesis, the model colours (3.19), residuals (3.21), their Jacobian (3.23) and the
/// Gauss-Newton step (ERRATA 3.25). The samples stay at the pixels chosen at collect() time;
/// model_colors(s) and jacobian(s) may be evaluated at any s (finite differences in the tests).
class CcdProblem {
 public:
  explicit CcdProblem(const CcdOptions& options = {});

  /// Collects statistics in `image` (CV_8UC3 BGR) around hypothesis `s` with normal length L.
  /// Returns the number of contour points used (those whose normal lies inside the image).
  /// `edge_length_px` (≤ 0: max_edge_length_px) limits the edges from the distal end.
  int collect(const cv::Mat& image, const ShaftState& s, double length_px,
              double edge_length_px = 0.0);

  [[nodiscard]] int sample_count() const { return static_cast<int>(samples_.size()); }
  [[nodiscard]] int point_count() const { return static_cast<int>(points_.size()); }
  /// Î (3.19) of every sample under s, 3 entries per sample.
  [[nodiscard]] Eigen::VectorXd model_colors(const ShaftState& s) const;
  /// E (3.21): observed minus model colour, 3 entries per sample.
  [[nodiscard]] Eigen::VectorXd residuals(const ShaftState& s) const;
  /// J = ∂Î/∂s (3.23), 3·samples × 5, including the rotation of the normal (zero at the
  /// hypothesis of collect(), where (3.23) is exact).
  [[nodiscard]] Eigen::MatrixXd jacobian(const ShaftState& s) const;
  /// Σ_id w_d e_idᵀ Σ̂_id⁻¹ e_id / samples, the negative log of (3.22) per sample.
  [[nodiscard]] double cost(const ShaftState& s) const;
  /// Δs = (JᵀWJ)⁻¹ JᵀWE (ERRATA 3.25) in the observable subspace (cross-axis offset, hx, θ),
  /// with Levenberg damping; W = blockdiag(w_d Σ̂_id⁻¹).
  /// `fix_width` keeps hx; `width_prior` = (hx₀, σ) adds (hx − hx₀)²/σ² to the cost (σ ≤ 0: none).
  /// `taper_step` non-null: the taper is estimated too (its step written there, with the prior
  /// taper_prior_per_px at `taper_prior`); null: the taper is kept.
  [[nodiscard]] ShaftState::Vector step(const ShaftState& s, bool fix_width = false,
                                        Eigen::Vector2d width_prior = {0.0, 0.0},
                                        double* taper_step = nullptr,
                                        double taper_prior = 0.0) const;
  /// Mean Mahalanobis distance between foreground and background statistics.
  [[nodiscard]] double contrast() const;

 private:
  struct Point {
    double fraction;  // u / hy of the contour point
    double edge;      // +1: edge at +hx·n, −1: at −hx·n (outward normal = edge·n)
    Eigen::Vector3d mean_f, mean_b;
    Eigen::Matrix3d cov_f, cov_b;
    double m0[2];
    Eigen::Vector3d m1[2];
    Eigen::Matrix3d m2[2];
  };
  struct Sample {
    int point;
    Eigen::Vector2d position;
    Eigen::Vector3d color;
    double weight;
  };
  struct Model {
    Eigen::Vector3d color;
    Eigen::Matrix3d covariance;
    double dbar, slope;                 // d̄ and ∂a/∂d̄
    Eigen::Matrix<double, 1, 5> ddbar;  // ∂d̄/∂s
    double ddtaper;                     // ∂d̄/∂taper
  };
  [[nodiscard]] Model model(const Sample& sample, const ShaftState& s) const;
  /// Contour points of edge `e` (±1) spread over u ∈ [vis_lo, vis_hi] with their samples and raw
  /// line statistics (3.12)-(3.14).
  void collect_edge(const cv::Mat& image, const ShaftState& s, double e, double vis_lo,
                    double vis_hi, double length_px);
  /// (3.15): blurs the line statistics of points [first, last) (one edge) with their neighbours,
  /// then the local means and covariances (3.16)-(3.17).
  void smooth_edge_statistics(const ShaftState& s, std::size_t first, std::size_t last);

  CcdOptions options_;
  double length_ = 1.0;
  std::vector<Point> points_;
  std::vector<Sample> samples_;
};

/// The CCD iteration: collect, step, contract L, until Δs ≈ 0 or max_iterations. Reuses its
/// buffers between frames. Throws InvalidArgument for invalid options or an image that is not
/// CV_8UC3; a frame the model does not fit into gives a status, not an exception.
class CcdFitter {
 public:
  explicit CcdFitter(const CcdOptions& options = {});
  [[nodiscard]] CcdResult fit(const cv::Mat& image, const ShaftState& initial);
  [[nodiscard]] const CcdOptions& options() const noexcept { return options_; }

 private:
  CcdOptions options_;
  CcdProblem problem_;
};

/// Samples a CV_8UC3 image bilinearly at (x, y) (caller guarantees 0 ≤ x < w−1, 0 ≤ y < h−1).
[[nodiscard]] Eigen::Vector3d sample_bilinear(const cv::Mat& image, double x, double y);

}  // namespace onlinesurg::tracking

#pragma once
/// The stereo MRF energy (3.49): E(D) = Σ_p ψ_p(d_p) + Σ_(i,j)∈N4 ψ_ij(d_i, d_j), with the data
/// and GCP terms folded into one unary cost volume (both are unary, (3.50), (3.60)) and the
/// truncated linear / quadratic smoothness (3.55)-(3.56) with per-edge weights.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/stereo/cost.hpp"

namespace onlinesurg::stereo {

enum class SmoothnessModel {
  kTruncatedLinear,     ///< a = 1 in (3.56)
  kTruncatedQuadratic,  ///< a = 2 in (3.56)
};

/// Largest per-edge slope or truncation; keeps the optimisers' 16-bit messages exact.
inline constexpr int kMaxPairwiseCost = 4000;

/// λ_s and Δ_s of (3.56) in cost units, and how the per-edge weight w_ij is chosen.
///
/// The edge term is ψ_ij = w_ij · min(λ_s |d_i - d_j|^a, Δ_s) (the weight scales the truncated
/// penalty, the Middlebury MRF convention; (3.56) as printed is the case w_ij = 1). w_ij is 1, or
/// `edge_factor` where the grey values of i and j differ by more than `edge_threshold`.
struct SmoothnessOptions {
  SmoothnessModel model = SmoothnessModel::kTruncatedLinear;
  /// λ_s, cost per label step (a = 1) or per squared step (a = 2), in [0, 4000]; default 12.
  /// Why 12 and Δ_s 48 (issue 16, BP accuracy; was 8 and 32, the same reach of 4 labels): with the
  /// census truncated at 16 (CostOptions::truncation) the data term's range is a third of what it
  /// was, and 1.5× the smoothness takes venus from 1.15 / 2.49 % to 0.96 / 2.22 % (bad > 1 px /
  /// > 0.5 px), tsukuba from 5.86 / 29.67 % to 5.84 / 29.47 %, the simulated tissue at 8 mm from
  /// RMS 0.111 to 0.108 px (with GCPs, at 12 mm and with noise 0.02 too). Tsukuba varies by ±0.8
  /// points between neighbouring settings (λ 10-14 × Δ_s 40-56: 5.39-6.98 %; venus 0.95-1.01 %):
  /// the ratio-keeping 1.5× was chosen, not the best cell.
  int lambda = 12;
  int truncation = 48;  ///< Δ_s in cost units, in [0, 4000]; default 48 (see λ_s); the 8-bit
                        ///< BP kernels are exact up to 63
  int edge_threshold =
      8;  ///< grey-level difference counting as an intensity edge; 0 = no edge weights
  double edge_factor = 0.5;  ///< w_ij across intensity edges, in [0, 1]

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Per-edge slope λ_s w_ij and truncation Δ_s w_ij (rounded), row-major pixels. `right[p]` is the
/// edge p–(x+1, y), `down[p]` the edge p–(x, y+1); entries of the last column / row are unused.
struct EdgeWeights {
  std::vector<int16_t> right_slope, right_trunc, down_slope, down_trunc;
};

/// A complete problem: unary costs, model and edge weights.
struct MrfProblem {
  CostVolume unary;
  SmoothnessModel model = SmoothnessModel::kTruncatedLinear;
  EdgeWeights edges;

  [[nodiscard]] int width() const { return unary.width; }
  [[nodiscard]] int height() const { return unary.height; }
  [[nodiscard]] int labels() const { return unary.labels; }
};

/// Pairwise cost of one edge with slope s and truncation t: min(s |a-b|^k, t).
[[nodiscard]] inline int pairwise_cost(SmoothnessModel model, int slope, int trunc, int a, int b) {
  const int diff = a > b ? a - b : b - a;
  const long long v =
      model == SmoothnessModel::kTruncatedLinear ? 1LL * slope * diff : 1LL * slope * diff * diff;
  return v < trunc ? static_cast<int>(v) : trunc;
}

/// Uniform edge weights (w_ij = 1 everywhere).
[[nodiscard]] EdgeWeights uniform_edge_weights(int width, int height,
                                               const SmoothnessOptions& options);
/// Edge weights from the reference image's grey values (CV_8UC1/3 of the volume's size).
[[nodiscard]] EdgeWeights image_edge_weights(const cv::Mat& reference,
                                             const SmoothnessOptions& options);

/// Builds a problem; checks that the weights match the volume.
[[nodiscard]] MrfProblem make_problem(CostVolume unary, SmoothnessModel model, EdgeWeights edges);

/// Energy (3.49) of a labelling (row-major, labels in [0, L)); throws InvalidArgument on a size
/// mismatch or out-of-range label.
[[nodiscard]] double energy(const MrfProblem& problem, const std::vector<int>& labels);

enum class OptimizerStatus {
  kConverged,      ///< no move lowered the energy any more (expansion) / messages stopped changing
  kMaxIterations,  ///< stopped after the requested iterations
};

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(OptimizerStatus status) {
  return enum_name(status, {"converged", "max_iterations"});
}

/// What an optimiser reached.
struct OptimizerResult {
  OptimizerStatus status = OptimizerStatus::kMaxIterations;
  std::vector<int> labels;  ///< row-major
  double energy = 0.0;      ///< (3.49) of `labels`
  std::vector<double>
      iteration_energies;  ///< energy after each iteration (BP: finest level) / cycle
  int iterations = 0;
  double seconds = 0.0;
};

/// Common interface of belief propagation and α-expansion. Implementations are stateless apart
/// from their options: one instance may be used from several threads.
class Optimizer {
 public:
  virtual ~Optimizer() = default;
  [[nodiscard]] virtual OptimizerResult minimize(const MrfProblem& problem) const = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

}  // namespace onlinesurg::stereo

#pragma once
/// Continuous-emission HMM: each state emits a diagonal-covariance Gaussian mixture,
/// b_j(o) = Σ_k c_jk N(o; μ_jk, diag σ²_jk) (Rabiner 1989, (49)-(54)). Forward, backward and
/// Viterbi run in log space (log-sum-exp), so neither long sequences nor far-away observations
/// underflow; Baum-Welch re-estimates π, A, c, μ, σ² over many sequences.
///
/// Thread safety: a GaussianHmm is immutable after construction; const members are reentrant.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/gesture/hmm.hpp"

namespace onlinesurg::gesture {

/// One state's emission: K components in D dimensions.
struct DiagonalMixture {
  Eigen::VectorXd weights;    ///< K mixture weights c_k, sum 1
  Eigen::MatrixXd means;      ///< K×D
  Eigen::MatrixXd variances;  ///< K×D, all > 0
};

/// Observations of one sequence: T×D, one row per frame.
using ObservationMatrix = Eigen::MatrixXd;

class GaussianHmm {
 public:
  /// One state, one standard-normal component in one dimension.
  GaussianHmm();
  /// Validates and stores λ. Throws InvalidArgument when a size disagrees, a probability row does
  /// not sum to 1 within 1e-6, an entry is negative or not finite, or a variance is not > 0.
  GaussianHmm(Eigen::VectorXd initial, Eigen::MatrixXd transition,
              std::vector<DiagonalMixture> emissions);

  [[nodiscard]] int states() const { return static_cast<int>(initial_.size()); }
  [[nodiscard]] int dimension() const { return static_cast<int>(emissions_[0].means.cols()); }
  [[nodiscard]] const Eigen::VectorXd& initial() const { return initial_; }
  [[nodiscard]] const Eigen::MatrixXd& transition() const { return transition_; }
  [[nodiscard]] const std::vector<DiagonalMixture>& emissions() const { return emissions_; }
  [[nodiscard]] const Eigen::MatrixXd& log_transition() const { return log_transition_; }

  /// ln b_j(o) for one frame (o of length D).
  [[nodiscard]] double log_emission(int state, const Eigen::Ref<const Eigen::VectorXd>& o) const;
  /// T×N matrix of ln b_j(o_t). Throws InvalidArgument for a wrong column count or no rows.
  [[nodiscard]] Eigen::MatrixXd log_emissions(const ObservationMatrix& observations) const;

  /// ln α_t(j) (T×N) and ln P(O|λ), log-space forward pass.
  struct Forward {
    Eigen::MatrixXd log_alpha;
    double log_likelihood = 0;
  };
  [[nodiscard]] Forward forward(const ObservationMatrix& observations) const;
  /// The same from precomputed ln b_j(o_t) (T×N, as log_emissions gives), so that training
  /// computes the emissions once per sequence and step.
  [[nodiscard]] Forward forward_from_emissions(const Eigen::MatrixXd& log_b) const;
  [[nodiscard]] Eigen::MatrixXd log_backward_from_emissions(const Eigen::MatrixXd& log_b) const;
  /// ln β_t(j) (T×N).
  [[nodiscard]] Eigen::MatrixXd log_backward(const ObservationMatrix& observations) const;
  [[nodiscard]] double log_likelihood(const ObservationMatrix& observations) const;
  /// Most likely state path, in log space (the same result type as the discrete model).
  [[nodiscard]] ViterbiResult viterbi(const ObservationMatrix& observations) const;

  /// Left-right model (max_jump successors, like DiscreteHmm::left_right) initialised from data:
  /// every sequence is cut into `states` equal parts in time; state j's components start at the
  /// mean of its part ± `spread`·σ along alternating signs, variances that part's variance
  /// (floored). Throws InvalidArgument for no sequences, a sequence with fewer rows than states,
  /// or differing column counts.
  [[nodiscard]] static GaussianHmm left_right_from_data(
      const std::vector<ObservationMatrix>& sequences, int states, int components, int max_jump = 1,
      double variance_floor = 1e-3, double spread = 0.5);
  /// Ergodic model (all transitions, self-loop `stay`) initialised by k-means-like splitting of
  /// all frames into `states` groups along the first principal direction of the data.
  [[nodiscard]] static GaussianHmm ergodic_from_data(
      const std::vector<ObservationMatrix>& sequences, int states, int components,
      double stay = 0.9, double variance_floor = 1e-3, double spread = 0.5);

 private:
  void build_caches();

  Eigen::VectorXd initial_;
  Eigen::MatrixXd transition_;
  std::vector<DiagonalMixture> emissions_;
  Eigen::VectorXd log_initial_;
  Eigen::MatrixXd log_transition_;
  /// Per state and component: ln c_k − ½ Σ_d ln(2π σ²_d), and 1/σ² (K×D per state).
  std::vector<Eigen::VectorXd> log_norm_;
  std::vector<Eigen::MatrixXd> inv_variances_;
};

struct GaussianBaumWelchOptions {
  int max_iterations = 30;        ///< default 30; [1, 100000]
  double tolerance = 1e-5;        ///< default 1e-5; relative gain below which training stops, ≥ 0
  double variance_floor = 1e-3;   ///< default 1e-3; lower bound of every σ² (data units²), > 0
  double weight_floor = 1e-4;     ///< default 1e-4; lower bound of mixture weights, [0, 0.1]
  bool update_initial = true;     ///< default true
  bool update_transition = true;  ///< default true; zeros of A stay zero
  bool update_emission = true;    ///< default true
  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct GaussianBaumWelchResult {
  GaussianHmm model;
  BaumWelchSummary summary;  ///< shared with the discrete model
};

/// Baum-Welch over many sequences (Rabiner (109)-(111), (52)-(54) for the mixtures). Sequences
/// with ln P = -inf under the current model are skipped. Throws InvalidArgument on invalid
/// options, no sequences or a column count that differs from the model's dimension.
[[nodiscard]] GaussianBaumWelchResult gaussian_baum_welch(
    const GaussianHmm& initial, const std::vector<ObservationMatrix>& sequences,
    const GaussianBaumWelchOptions& options = {}, const ProgressCallback& progress = {});

/// ln Σ exp(v), -inf for an empty or all -inf v.
[[nodiscard]] double log_sum_exp(const Eigen::Ref<const Eigen::VectorXd>& v);

}  // namespace onlinesurg::gesture

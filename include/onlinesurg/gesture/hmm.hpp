#pragma once
/// Discrete hidden Markov model λ = (A, B, N, M, π), dissertation Sec. 4.2.1 after Rabiner 1989:
/// scaled forward/backward, Viterbi in log space, Baum-Welch over many sequences.
///
/// Probabilities are stored densely (N×N, N×M); the recursions run over the non-zero transitions
/// only, so a left-right model costs O(T·N·k) for k allowed successors. Scaled recursions keep
/// sequences of 10^5 and more symbols in range. Logarithms are natural.
///
/// Thread safety: a DiscreteHmm is immutable after construction; all const members are reentrant.

#include <Eigen/Core>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::gesture {

/// One observation sequence: symbols 0…M-1.
using Sequence = std::vector<int>;

/// Result of the scaled forward pass (Rabiner (92)-(93)): α̂_t(i) = P(q_t = i | o_1..o_t).
struct ForwardResult {
  Eigen::MatrixXd alpha;      ///< T×N scaled forward variables, each row sums to 1
  Eigen::VectorXd scale;      ///< T scale factors c_t = P(o_t | o_1..o_{t-1})
  double log_likelihood = 0;  ///< ln P(O | λ) = Σ_t ln c_t; -inf when O is impossible under λ
};

/// Result of the Viterbi search (Rabiner (105a)-(105b)) in log space.
struct ViterbiResult {
  double log_probability = 0;  ///< ln max_Q P(O, Q | λ); -inf when O is impossible
  std::vector<int> path;       ///< best state sequence q_1..q_T; empty when O is impossible
};

/// A discrete HMM with N states and M symbols.
class DiscreteHmm {
 public:
  /// The trivial model: one state emitting one symbol.
  DiscreteHmm();
  /// Validates and stores λ. Throws InvalidArgument when a size disagrees, an entry is negative or
  /// not finite, or a row (π, each row of A and B) does not sum to 1 within 1e-6.
  DiscreteHmm(Eigen::VectorXd initial, Eigen::MatrixXd transition, Eigen::MatrixXd emission);

  /// Left-right (Bakis) topology: π = e_1, a_ij > 0 only for i ≤ j ≤ i + max_jump, no transition
  /// back; with max_jump = 1 every state is entered at least once on the way to the last one.
  /// Allowed transitions of a row are equiprobable, emissions uniform 1/M.
  [[nodiscard]] static DiscreteHmm left_right(int states, int symbols, int max_jump = 1);

  [[nodiscard]] int states() const { return static_cast<int>(initial_.size()); }
  [[nodiscard]] int symbols() const { return static_cast<int>(emission_.cols()); }
  [[nodiscard]] const Eigen::VectorXd& initial() const { return initial_; }
  [[nodiscard]] const Eigen::MatrixXd& transition() const { return transition_; }
  [[nodiscard]] const Eigen::MatrixXd& emission() const { return emission_; }

  /// Throws InvalidArgument naming the position unless the sequence is non-empty and every
  /// symbol lies in 0…M-1.
  void check_sequence(std::span<const int> sequence) const;

  /// Scaled forward pass, Rabiner (19)-(20) with scaling (91)-(93).
  [[nodiscard]] ForwardResult forward(std::span<const int> sequence) const;
  /// Scaled backward variables β̂ (T×N) with the forward scale factors `scale`.
  [[nodiscard]] Eigen::MatrixXd backward(std::span<const int> sequence,
                                         const Eigen::VectorXd& scale) const;
  /// ln P(O | λ) by the scaled forward pass without storing α (allocates two N-vectors).
  [[nodiscard]] double log_likelihood(std::span<const int> sequence) const;
  /// Most likely state path and its log-probability ρ(Π|λ), Viterbi in log space.
  [[nodiscard]] ViterbiResult viterbi(std::span<const int> sequence) const;

  /// The exact model format
  /// `{"states": N, "symbols": M, "initial": [N], "transition": [[N]×N], "emission": [[M]×N]}`.
  [[nodiscard]] nlohmann::json to_json() const;
  /// Parses that format; throws InputError naming `source` and the field when it is malformed.
  [[nodiscard]] static DiscreteHmm from_json(const nlohmann::json& json, const std::string& source);

  /// Sparse successor lists (non-zero a_ij) used by the recursions; exposed for tests.
  struct Arc {
    int from = 0;
    int to = 0;
    double probability = 0;
    double log_probability = 0;
  };
  [[nodiscard]] const std::vector<Arc>& arcs() const { return arcs_; }

 private:
  void build_caches();

  Eigen::VectorXd initial_;
  Eigen::MatrixXd transition_;
  Eigen::MatrixXd emission_;
  std::vector<Arc> arcs_;        ///< non-zero transitions, sorted by `to`
  std::vector<int> arcs_begin_;  ///< arcs into state j: [arcs_begin_[j], arcs_begin_[j+1])
  std::vector<double> emission_by_symbol_;  ///< M×N, b_j(k) at [k*N + j]
  std::vector<double> log_emission_by_symbol_;
  std::vector<double> log_initial_;
};

/// Options of Baum-Welch re-estimation.
struct BaumWelchOptions {
  int max_iterations = 100;         ///< default 100; range [1, 100000]
  double tolerance = 1e-6;          ///< default 1e-6; stop when the total log-likelihood gains less
                                    ///< than tolerance·(1 + |ln P|), ≥ 0
  double probability_floor = 1e-5;  ///< default 1e-5; lower bound of every entry that the initial
                                    ///< model allows (non-zero), so unseen symbols keep a chance;
                                    ///< [0, 0.01]; zeros of the initial model stay zero
  bool update_initial = true;       ///< default true; re-estimate π
  bool update_transition = true;    ///< default true; re-estimate A
  bool update_emission = true;      ///< default true; re-estimate B

  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class BaumWelchStatus {
  kConverged,      ///< the gain fell below the tolerance
  kMaxIterations,  ///< iterations ran out
  kNoUsableData,   ///< every sequence is impossible under the initial model; model unchanged
};

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(BaumWelchStatus status) {
  return enum_name(status, {"converged", "max_iterations", "no_usable_data"});
}

struct BaumWelchSummary {
  BaumWelchStatus status = BaumWelchStatus::kNoUsableData;
  std::string message;
  int iterations = 0;                 ///< re-estimation steps done
  double initial_log_likelihood = 0;  ///< Σ ln P(O_k | λ_0) over usable sequences
  double final_log_likelihood = 0;    ///< Σ ln P(O_k | λ) of the returned model
  std::vector<double> history;        ///< total log-likelihood before each step and at the end
  std::size_t skipped_sequences = 0;  ///< sequences impossible under the initial model
  double seconds = 0;
};

struct BaumWelchResult {
  DiscreteHmm model;
  BaumWelchSummary summary;
};

/// Baum-Welch (EM) re-estimation over many sequences (Rabiner (109)-(111) summed over sequences
/// as in Levinson, Rabiner & Sondhi 1983), with a probability floor that keeps topology zeros.
/// Throws InvalidArgument on invalid options, an empty set or a bad sequence.
[[nodiscard]] BaumWelchResult baum_welch(const DiscreteHmm& initial,
                                         const std::vector<Sequence>& sequences,
                                         const BaumWelchOptions& options = {},
                                         const ProgressCallback& progress = {});

/// Sequences file: one sequence a line, symbols separated by whitespace; blank lines and `#`
/// comments ignored. Throws InputError naming line and column for a non-integer token.
[[nodiscard]] std::vector<Sequence> parse_sequences(const std::string& text,
                                                    const std::string& source);

}  // namespace onlinesurg::gesture

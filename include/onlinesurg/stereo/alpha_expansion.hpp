#pragma once
/// α-expansion graph cuts (Boykov, Veksler & Zabih, PAMI 2001) on our Boykov–Kolmogorov max-flow,
/// with the Kolmogorov–Zabih construction of each binary move. For a metric pairwise term
/// (truncated linear) every move is an exact binary minimisation; for the truncated quadratic
/// (not a metric) non-submodular edges are truncated (Rother et al. 2005) and a move is kept only
/// when it lowers the true energy, so the energy never increases.

#include <string>

#include "onlinesurg/stereo/mrf.hpp"

namespace onlinesurg::stereo {

struct AlphaExpansionOptions {
  int max_cycles = 4;  ///< cycles over all labels, [1, 100]; stops earlier when none improves
  bool start_from_wta = true;   ///< start from the winner-takes-all labels (else all zero)
  bool record_energies = true;  ///< energy after every cycle in OptimizerResult::iteration_energies
  /// false (default): each move's graph is written in place into one GridMaxFlow allocated per
  /// call, the unary costs are read from a label-major copy (pixels × labels × 2 bytes more
  /// memory), and a label tried since the last accepted move is skipped (its move would be the
  /// same).
  /// true: the original path, a generic MaxFlow rebuilt per move and every label tried every
  /// cycle; kept as the reference the tests and the benchmark compare against.
  bool reference_path = false;
  /// false (default): each move switches the largest set of pixels among its minimum cuts (the
  /// reference path's choice, so both reach the same energies). true (fast path only): the
  /// smallest set, found by growing only the max-flow's sink tree. Each move is as good, but the
  /// runs diverge where cuts tie. Measured (CPU, loaded machine): synthetic 450×375×60 3.4 ->
  /// 2.4 s (one cycle fewer) at +0.012 % energy, venus 1.41 -> 1.26 s at +0.003 %, tsukuba
  /// unchanged (0.77 s) at +0.011 %; on small random problems with many ties up to +2.1 %
  /// (tested bound 3 %).
  bool fewest_switches = false;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// α-expansion; thread-safe (each call builds its own graph).
class AlphaExpansion final : public Optimizer {
 public:
  explicit AlphaExpansion(AlphaExpansionOptions options = {});
  [[nodiscard]] OptimizerResult minimize(const MrfProblem& problem) const override;
  /// Continues from a given labelling (e.g. a BP result).
  [[nodiscard]] OptimizerResult minimize_from(const MrfProblem& problem,
                                              std::vector<int> labels) const;
  [[nodiscard]] std::string name() const override { return "gc"; }

 private:
  AlphaExpansionOptions options_;
};

}  // namespace onlinesurg::stereo

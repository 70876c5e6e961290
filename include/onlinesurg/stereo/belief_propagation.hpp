#pragma once
/// Loopy min-sum belief propagation in the efficient form of Felzenszwalb & Huttenlocher (IJCV
/// 2006): O(L) messages by distance transforms of the truncated linear / quadratic penalty,
/// checkerboard schedule, coarse-to-fine message initialisation. Messages are 16-bit integers
/// (exact: the unary and pairwise bounds kMaxUnaryCost / kMaxPairwiseCost keep every sum in range).

#include <string>

#include "onlinesurg/stereo/mrf.hpp"

namespace onlinesurg::stereo {

struct BeliefPropagationOptions {
  int iterations =
      8;  ///< iterations per level, [1, 1000]; one iteration updates one checkerboard colour
  int levels = 4;  ///< pyramid levels, [1, 10]; 1 = single scale (plain checkerboard BP)
  /// Energy of the current labelling after each finest-level iteration (costs one extra pass).
  bool record_energies = true;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Min-sum BP. Thread-safe: the message buffers live in a per-thread workspace that is reused by
/// later calls on the same thread (a stream allocates once; the memory stays with the thread).
class BeliefPropagation final : public Optimizer {
 public:
  explicit BeliefPropagation(BeliefPropagationOptions options = {});
  [[nodiscard]] OptimizerResult minimize(const MrfProblem& problem) const override;
  [[nodiscard]] std::string name() const override { return "bp"; }
  [[nodiscard]] const BeliefPropagationOptions& options() const { return options_; }

 private:
  BeliefPropagationOptions options_;
};

namespace detail {
/// Message of one edge: out(d) = min_d' (h(d') + min(s |d-d'|^a, t)) - min, by the distance
/// transform (F&H); the reference brute force is O(L²). Exposed for the tests. `h` is modified.
void distance_transform(SmoothnessModel model, int slope, int trunc, int labels, int16_t* h,
                        int16_t* out);
}  // namespace detail

}  // namespace onlinesurg::stereo

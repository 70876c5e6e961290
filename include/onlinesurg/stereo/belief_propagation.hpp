#pragma once
/// Loopy min-sum belief propagation in the efficient form of Felzenszwalb & Huttenlocher (IJCV
/// 2006): O(L) messages by distance transforms of the truncated linear / quadratic penalty,
/// checkerboard schedule, coarse-to-fine message initialisation. Messages are 16-bit integers
/// (exact: the unary and pairwise bounds kMaxUnaryCost / kMaxPairwiseCost keep every sum in range).
///
/// Two implementations give identical messages and labels:
/// - the reference: int16 messages, labels innermost, one pixel at a time (any problem);
/// - the fast kernels: 8-bit saturating messages, SIMD across 16/32/64 pixels of one checkerboard
///   colour with the labels in the outer loop (so the truncated-linear distance transform is two
///   vector passes), the four messages of a pixel fused, and all iterations of a level run as one
///   wavefront over the rows (iteration j on row r - j), which touches each level's memory once
///   instead of once per iteration; the truncated quadratic uses the shift form over the labels it
///   can reach (<= 7 at t <= 63). Exact (equal to the reference) with every edge truncation <= 63
///   and <= 256 labels: per-pixel normalised unary costs saturated
///   at 255 and message sums saturated at 255 cannot change a message or an argmin then (a message
///   is <= t, a sum of three is <= 3t <= 255 - t). Runtime dispatch (SSE2 / AVX2 / AVX-512BW).

#include <cstddef>
#include <memory>
#include <string>

#include "onlinesurg/stereo/mrf.hpp"

namespace onlinesurg::stereo {

/// Implementation of the message updates (see above); kAuto picks the fastest exact one.
enum class BpKernel {
  kAuto,  ///< the fastest kernel the CPU supports if it is exact on the problem, else reference
  kReference,  ///< int16, labels innermost, scalar/auto-vectorised
  kSse2,       ///< 8-bit messages, 16 pixels per vector (x86-64 baseline)
  kAvx2,       ///< 8-bit messages, 32 pixels per vector
  kAvx512,     ///< 8-bit messages, 64 pixels per vector (AVX-512BW)
};
[[nodiscard]] std::string to_string(BpKernel kernel);
/// True if this CPU (and build) can run the kernel; kAuto and kReference always.
[[nodiscard]] bool bp_kernel_supported(BpKernel kernel);
/// True if the 8-bit kernels are exact on the problem (all edge truncations <= 63, <= 256 labels;
/// both smoothness models).
[[nodiscard]] bool bp_fast_kernels_exact(const MrfProblem& problem);

struct BeliefPropagationOptions {
  int iterations =
      8;  ///< iterations per level, [1, 1000]; one iteration updates one checkerboard colour
  int levels = 4;  ///< pyramid levels, [1, 10]; 1 = single scale (plain checkerboard BP)
  /// Energy of the current labelling after each finest-level iteration (costs one extra pass).
  /// (With the fast kernels the finest level then runs as one lag-2 wavefront on one thread that
  /// decodes each row after each iteration; threads still serve the coarser levels.)
  bool record_energies = true;
  /// Kernel; an explicit 8-bit kernel on a problem where it is not exact, or one the CPU lacks,
  /// makes minimize() throw InvalidArgument.
  BpKernel kernel = BpKernel::kAuto;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The pyramid and message buffers of BP (both implementations), kept between the minimize()
/// calls given it: a video loop or a batch worker holds one and allocates once (buffers only grow,
/// and are advised to transparent huge pages). One workspace serves one call at a time.
class BpWorkspace {
 public:
  BpWorkspace();
  ~BpWorkspace();
  BpWorkspace(BpWorkspace&&) noexcept;
  BpWorkspace& operator=(BpWorkspace&&) noexcept;
  /// Bytes its buffers hold now (capacities; constant once a frame size has been seen).
  [[nodiscard]] std::size_t reserved_bytes() const;

  struct Impl;

 private:
  friend class BeliefPropagation;
  std::unique_ptr<Impl> impl_;
};

/// Min-sum BP. Thread-safe: without a workspace argument the message buffers live in a per-thread
/// workspace that is reused by later calls on the same thread (the memory stays with the thread).
class BeliefPropagation final : public Optimizer {
 public:
  explicit BeliefPropagation(BeliefPropagationOptions options = {});
  [[nodiscard]] OptimizerResult minimize(const MrfProblem& problem) const override;
  /// The same in `workspace`, the 8-bit kernels' rows in bands on up to `threads` threads (<= 1:
  /// the caller's only; the reference kernel always runs on the caller's). Labels, energies and
  /// messages are identical for every thread count.
  [[nodiscard]] OptimizerResult minimize(const MrfProblem& problem, BpWorkspace& workspace,
                                         int threads = 1) const;
  [[nodiscard]] std::string name() const override { return "bp"; }
  [[nodiscard]] const BeliefPropagationOptions& options() const { return options_; }
  /// The kernel minimize() uses for this problem (kAuto resolved).
  [[nodiscard]] BpKernel kernel_for(const MrfProblem& problem) const;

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

#pragma once
/// Generator of a globally unique Hamming pattern (Sec. 3.3.4, Fig. 3.15): a random seed word at
/// the top-left, the first row grown by columns of n cells, the left margin by rows of n cells, the
/// interior by single cells; each new window must be at distance ≥ d from every earlier window
/// (ERRATA: "at least d"), checked with a CodewordIndex at radius d − 1 (Algorithm 1).
///
/// Beyond the text: chronological backtracking (a step with no valid value sends the generator back
/// to the previous step, which resumes with its next untried value), bounded: after every 64 dead
/// ends that do not get past the deepest dead end so far, it jumps back a random number of steps
/// (at most `max_backjump`) and redoes them with fresh random values; `max_backtracks` and
/// `time_limit_s` bound the total work. Deterministic for a seed.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/pattern/codeword_index.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
#include "onlinesurg/pattern/pseudo_random_array.hpp"

namespace onlinesurg::pattern {

enum class GeneratorMethod {
  /// Sec. 3.3.4 / Fig. 3.15: cell-by-cell search with backtracking (above). Any n ≤ 16.
  kSearch,
  /// A pseudo-random array (folded m-sequence, pseudo_random_array.hpp): the smallest degree k with
  /// 2^k − 1 ≥ windows and a coprime torus a × b that holds the window grid; primitive
  /// polynomials f of degree k are tried (from a seed-dependent start) until the window code has
  /// minimum weight ≥ d. n² ≤ 64. Reaches larger d than the search (d = 12 for 125² / 7×7).
  kPseudoRandomArray,
};

struct GeneratorOptions {
  int width = 125;         ///< default 125 cells; [n, 4096]
  int height = 125;        ///< default 125 cells; [n, 4096]
  int word_size = 7;       ///< default 7 (n); [1, 16]
  int min_distance = 8;    ///< default 8 (d); [1, n²], and (3.45) must allow the window count
  std::uint64_t seed = 1;  ///< default 1
  GeneratorMethod method = GeneratorMethod::kSearch;  ///< default kSearch (the text's method)
  IndexKind index = IndexKind::kMultiIndexHash;  ///< default multi-index hash (fastest, see bench)
  /// Substrings m of the multi-index hash; default 0 = automatic (substrings of about
  /// round(log2(windows)) − 5 bits, at least 4: m = 6 for 125² / 7×7, see the benchmark); [0, 64].
  int index_substrings = 0;
  int tries_per_step = 32;  ///< default 32; random values tried for a multi-cell step, ≥ 1
  int max_backjump = 0;     ///< default 0 = 2 rows of windows; largest random jump back, ≥ 0
  std::int64_t max_backtracks = 50'000'000;  ///< default 5e7 dead ends before giving up, ≥ 0
  double time_limit_s = 0.0;                 ///< default 0 = none; wall-clock limit in s, ≥ 0
  bool verify = false;  ///< default false; run check_pattern() for the achieved distance
  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class GeneratorStatus {
  kOk,              ///< every window placed; all pairwise distances ≥ d
  kBacktrackLimit,  ///< gave up after max_backtracks dead ends
  kTimeLimit,       ///< gave up at time_limit_s
  kNoCode,          ///< kPseudoRandomArray: no polynomial of the degree reaches d
};

[[nodiscard]] const char* to_string(GeneratorStatus status);

struct GeneratorResult {
  GeneratorStatus status = GeneratorStatus::kOk;
  std::string message;
  Pattern pattern;                 ///< complete on kOk (cells, info); partial otherwise
  std::size_t windows = 0;         ///< windows to place, (W−n+1)(H−n+1)
  std::size_t placed = 0;          ///< windows placed at the end (= windows on success)
  std::size_t max_placed = 0;      ///< most windows placed at any time
  std::uint64_t tries = 0;         ///< candidate words checked (kPseudoRandomArray: codes)
  std::uint64_t backtracks = 0;    ///< dead ends (steps with no valid value)
  std::uint64_t undone = 0;        ///< steps undone in total
  int achieved_min_distance = -1;  ///< exact, from check_pattern when verify; else -1
  double seconds = 0.0;            ///< generation time (without verification)
  FoldedSequence sequence;         ///< kPseudoRandomArray: the sequence used (degree 0 if none)
  int code_min_weight = -1;        ///< kPseudoRandomArray: its window code's minimum weight
  [[nodiscard]] bool ok() const { return status == GeneratorStatus::kOk; }
};

/// Generates a pattern. Throws InvalidArgument for invalid options or an impossible request
/// (check_pattern_request). `progress` gets (windows placed, windows, "generate").
[[nodiscard]] GeneratorResult generate_pattern(const GeneratorOptions& options,
                                               const ProgressCallback& progress = {});

}  // namespace onlinesurg::pattern

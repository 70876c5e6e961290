#pragma once
/// How many codewords with minimum Hamming distance d can exist: the sphere-packing bound
/// (3.42)–(3.45) with the packing radius t = ⌊(d−1)/2⌋ (ERRATA; the text prints d), used to reject
/// impossible pattern requests before any work, and tabulated over d as in Fig. 3.14(b).

#include <cstddef>
#include <string>
#include <vector>

namespace onlinesurg::pattern {

/// (3.43): |S_r| = Σ_{i=0..r} C(N, i)(m−1)^i, the number of words of length N over an m-ary
/// alphabet within distance r of a word. Throws InvalidArgument for N < 1, r < 0 or m < 2.
[[nodiscard]] double hamming_ball_volume(int length, int radius, int alphabet = 2);

/// Corrected (3.45): |C| ≤ m^N / |S_t| with t = ⌊(d−1)/2⌋, for d in [1, N].
[[nodiscard]] double sphere_packing_bound(int length, int min_distance, int alphabet = 2);

/// Number of n×n windows of a width×height pattern, (width−n+1)(height−n+1) (14,161 for 125², n =
/// 7).
[[nodiscard]] std::size_t window_count(int width, int height, int n);

/// One row of the bound table (Fig. 3.14(b)).
struct BoundRow {
  int min_distance = 0;   ///< d
  int radius = 0;         ///< t = ⌊(d−1)/2⌋
  double ball = 0.0;      ///< |S_t| (3.43)
  double bound = 0.0;     ///< (3.45) corrected
  bool feasible = false;  ///< bound ≥ required words
};

/// The bound for d = 1..N for n×n binary words, with `required` words (e.g. window_count()).
[[nodiscard]] std::vector<BoundRow> bound_table(int n, std::size_t required);

/// Throws InvalidArgument with a clear message when a width×height pattern of n×n words with
/// minimum distance d is impossible: sizes out of range, d outside [1, n²], or more windows than
/// (3.45) allows (e.g. 3×3 words: 512 words exist, a 125² pattern needs 15,129).
void check_pattern_request(int width, int height, int n, int min_distance);

}  // namespace onlinesurg::pattern

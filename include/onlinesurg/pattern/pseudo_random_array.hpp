#pragma once
/// Algebraic pattern construction: a pseudo-random array (folded m-sequence, MacWilliams & Sloane,
/// Proc. IEEE 1976), a second generator method beside the search of Sec. 3.3.4 for large d.
///
/// An m-sequence s of degree k (s_{i+k} = Σ_j f_j s_{i+j}, f primitive) has period N = 2^k − 1.
/// With N = a·b, gcd(a, b) = 1, the array A(y, x) = s_i, i ≡ y (mod a), i ≡ x (mod b) (Chinese
/// remainder folding) holds every index i exactly once in an a × b torus. The window at any
/// position is a linear function of the LFSR state there, s_{i+t} = c_t · state_i, so the n×n
/// windows are codewords of the binary linear code C = {(c_{t_r} · z)_r : z ∈ GF(2)^k} of length
/// n² and dimension ≤ k. When the code has dimension k, distinct positions (fewer than a rows, b
/// columns of windows) have distinct states, so all windows are distinct, and the difference of
/// two windows is a nonzero codeword: the pattern's minimum distance is at least the code's minimum
/// weight d_min(C), computed exactly by enumerating all 2^k − 1 nonzero codewords (Gray code).
/// The construction searches primitive polynomials f until d_min(C) ≥ d.

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace onlinesurg::pattern {

/// One folded m-sequence: the degree k, the feedback polynomial f (bit j = coefficient of x^j,
/// bit k set), the torus a (rows) × b (columns).
struct FoldedSequence {
  int degree = 0;
  std::uint32_t polynomial = 0;
  std::uint32_t rows = 0;     ///< a
  std::uint32_t columns = 0;  ///< b
};

/// Is `polynomial` (bit k = x^k, degree k ≤ 31) primitive over GF(2)? Checks that x has order
/// 2^k − 1 modulo f (which implies f irreducible).
[[nodiscard]] bool is_primitive_polynomial(std::uint32_t polynomial);

/// The generator rows of the window code of `seq` for n×n windows (n² ≤ 64): row j is the n²-bit
/// window of the state e_j (bit r = j·n + i is cell (i, j) of the window). Rank < degree means
/// the windows are not all distinct.
[[nodiscard]] std::vector<std::uint64_t> window_code_rows(const FoldedSequence& seq, int n);

/// Rank over GF(2) of a set of words.
[[nodiscard]] int gf2_rank(std::vector<std::uint64_t> rows);

/// Minimum weight of the nonzero codewords spanned by `rows` (Gray-code enumeration of all
/// 2^rows − 1 combinations); stops early and returns a value < `stop_below` as soon as one is
/// found below it (0 = never stop). Returns 0 when the rows are dependent.
[[nodiscard]] int code_min_weight(const std::vector<std::uint64_t>& rows, int stop_below = 0);

/// The width × height pattern (CV_8UC1, 0/255) of `seq` from the all-zero-but-s_0 state, with its
/// top-left at torus position (`shift` mod a, `shift` mod b).
[[nodiscard]] cv::Mat folded_sequence_cells(const FoldedSequence& seq, int width, int height,
                                            std::uint64_t shift = 0);

/// The torus splits a × b = 2^k − 1, gcd(a, b) = 1, with a ≥ `window_rows` and b ≥
/// `window_columns`, for the smallest k with 2^k − 1 ≥ window_rows · window_columns and k ≤
/// `max_degree`; empty when none.
[[nodiscard]] std::vector<FoldedSequence> folding_candidates(int window_columns, int window_rows,
                                                             int max_degree = 24);

}  // namespace onlinesurg::pattern

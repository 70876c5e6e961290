#include "onlinesurg/pattern/pseudo_random_array.hpp"

#include <algorithm>
#include <bit>
#include <numeric>
#include <utility>

#include "onlinesurg/core/error.hpp"
#include "popcount.hpp"

namespace onlinesurg::pattern {
namespace {

int degree_of(std::uint32_t polynomial) { return std::bit_width(polynomial) - 1; }

// a·b mod f over GF(2), a and b reduced (degree < k).
std::uint32_t mulmod(std::uint32_t a, std::uint32_t b, std::uint32_t f, int k) {
  std::uint64_t result = 0;
  for (int bit = k - 1; bit >= 0; --bit) {
    result <<= 1;
    if (((result >> k) & 1U) != 0) result ^= f;
    if (((b >> bit) & 1U) != 0) result ^= a;
  }
  return static_cast<std::uint32_t>(result);
}

// x^e mod f.
std::uint32_t x_power(std::uint64_t e, std::uint32_t f, int k) {
  std::uint32_t base = k == 1 ? 1U : 2U;  // x reduced mod f
  std::uint32_t result = 1;
  while (e > 0) {
    if ((e & 1U) != 0) result = mulmod(result, base, f, k);
    base = mulmod(base, base, f, k);
    e >>= 1;
  }
  return result;
}

std::vector<std::uint64_t> prime_factors(std::uint64_t n) {
  std::vector<std::uint64_t> primes;
  for (std::uint64_t p = 2; p * p <= n; ++p) {
    if (n % p != 0) continue;
    primes.push_back(p);
    while (n % p == 0) n /= p;
  }
  if (n > 1) primes.push_back(n);
  return primes;
}

// The inverse of a modulo m (gcd(a, m) = 1, m ≥ 1).
std::uint64_t inverse_mod(std::uint64_t a, std::uint64_t m) {
  if (m == 1) return 0;
  std::int64_t t = 0, new_t = 1;
  auto r = static_cast<std::int64_t>(m), new_r = static_cast<std::int64_t>(a % m);
  while (new_r != 0) {
    const std::int64_t q = r / new_r;
    t = std::exchange(new_t, t - q * new_t);
    r = std::exchange(new_r, r - q * new_r);
  }
  if (t < 0) t += static_cast<std::int64_t>(m);
  return static_cast<std::uint64_t>(t);
}

// Torus steps: e_rows ≡ 1 (mod a), ≡ 0 (mod b); e_columns ≡ 0 (mod a), ≡ 1 (mod b).
std::pair<std::uint64_t, std::uint64_t> torus_steps(const FoldedSequence& seq) {
  const std::uint64_t a = seq.rows;
  const std::uint64_t b = seq.columns;
  const std::uint64_t n = a * b;
  return {(b * inverse_mod(b, a)) % n, (a * inverse_mod(a, b)) % n};
}

void check_sequence(const FoldedSequence& seq) {
  check_argument(seq.degree >= 1 && seq.degree <= 31 && degree_of(seq.polynomial) == seq.degree,
                 "folded sequence: polynomial ", seq.polynomial, " must have degree ", seq.degree,
                 " in [1, 31]");
  check_argument(
      static_cast<std::uint64_t>(seq.rows) * seq.columns == (std::uint64_t{1} << seq.degree) - 1 &&
          std::gcd(seq.rows, seq.columns) == 1,
      "folded sequence: torus ", seq.rows, "x", seq.columns, " must be a coprime split of 2^",
      seq.degree, " - 1");
}

}  // namespace

bool is_primitive_polynomial(std::uint32_t polynomial) {
  const int k = degree_of(polynomial);
  if (k < 1 || k > 31 || (polynomial & 1U) == 0) return false;
  const std::uint64_t order = (std::uint64_t{1} << k) - 1;
  if (x_power(order, polynomial, k) != 1) return false;
  for (const std::uint64_t p : prime_factors(order)) {
    if (p != order && x_power(order / p, polynomial, k) == 1) return false;
  }
  return true;
}

std::vector<std::uint64_t> window_code_rows(const FoldedSequence& seq, int n) {
  check_sequence(seq);
  check_argument(n >= 1 && n * n <= 64, "window_code_rows: n*n must be in [1, 64], got n = ", n);
  const int k = seq.degree;
  const std::uint32_t f = seq.polynomial;
  const auto [e_rows, e_columns] = torus_steps(seq);
  const std::uint32_t step_down = x_power(e_rows, f, k);
  const std::uint32_t step_right = x_power(e_columns, f, k);
  std::vector<std::uint64_t> rows(static_cast<std::size_t>(k), 0);
  std::uint32_t row_start = 1;  // x^(j·e_rows)
  for (int j = 0; j < n; ++j) {
    std::uint32_t c = row_start;  // x^(j·e_rows + i·e_columns): s_{i0+t} = c · state_{i0}
    for (int i = 0; i < n; ++i) {
      const int r = j * n + i;
      for (int m = 0; m < k; ++m) {
        if (((c >> m) & 1U) != 0) rows[static_cast<std::size_t>(m)] |= std::uint64_t{1} << r;
      }
      c = mulmod(c, step_right, f, k);
    }
    row_start = mulmod(row_start, step_down, f, k);
  }
  return rows;
}

int gf2_rank(std::vector<std::uint64_t> rows) {
  int rank = 0;
  for (int bit = 63; bit >= 0; --bit) {
    const std::uint64_t mask = std::uint64_t{1} << bit;
    const auto pivot = std::find_if(rows.begin() + rank, rows.end(),
                                    [mask](std::uint64_t r) { return (r & mask) != 0; });
    if (pivot == rows.end()) continue;
    std::iter_swap(rows.begin() + rank, pivot);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (i != static_cast<std::size_t>(rank) && (rows[i] & mask) != 0)
        rows[i] ^= rows[static_cast<std::size_t>(rank)];
    }
    ++rank;
  }
  return rank;
}

ONLINESURG_POPCNT_CLONES
int code_min_weight(const std::vector<std::uint64_t>& rows, int stop_below) {
  check_argument(!rows.empty() && rows.size() <= 40, "code_min_weight: 1..40 rows, got ",
                 rows.size());
  const std::uint64_t combinations = std::uint64_t{1} << rows.size();
  std::uint64_t word = 0;
  int best = 65;
  for (std::uint64_t g = 1; g < combinations; ++g) {
    word ^= rows[static_cast<std::size_t>(std::countr_zero(g))];  // Gray code: one row changes
    const int w = std::popcount(word);
    if (w < best) {
      best = w;
      if (best == 0 || best < stop_below) return best;
    }
  }
  return best;
}

cv::Mat folded_sequence_cells(const FoldedSequence& seq, int width, int height,
                              std::uint64_t shift) {
  check_sequence(seq);
  check_argument(width >= 1 && height >= 1, "folded_sequence_cells: size ", width, "x", height,
                 " must be positive");
  check_argument(seq.degree <= 26, "folded_sequence_cells: degree ", seq.degree, " above 26");
  const int k = seq.degree;
  const std::uint64_t period = (std::uint64_t{1} << k) - 1;
  // s_0 = 1, s_1..s_{k-1} = 0, s_{i+k} = Σ_j f_j s_{i+j}.
  std::vector<std::uint8_t> s(period, 0);
  std::uint32_t state = 1;  // bit j = s_{i+j}
  const std::uint32_t taps = seq.polynomial & ((std::uint32_t{1} << k) - 1);
  for (std::uint64_t i = 0; i < period; ++i) {
    s[i] = static_cast<std::uint8_t>(state & 1U);
    const auto next = static_cast<std::uint32_t>(std::popcount(state & taps) & 1);
    state = (state >> 1) | (next << (k - 1));
  }
  const auto [e_rows, e_columns] = torus_steps(seq);
  cv::Mat cells(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    auto* row = cells.ptr<std::uint8_t>(y);
    std::uint64_t i = (shift % period + static_cast<std::uint64_t>(y) * e_rows) % period;
    for (int x = 0; x < width; ++x) {
      row[x] = s[i] != 0 ? 255 : 0;
      i += e_columns;
      if (i >= period) i -= period;
    }
  }
  return cells;
}

std::vector<FoldedSequence> folding_candidates(int window_columns, int window_rows,
                                               int max_degree) {
  check_argument(window_columns >= 1 && window_rows >= 1, "folding_candidates: window grid ",
                 window_columns, "x", window_rows, " must be positive");
  const auto windows =
      static_cast<std::uint64_t>(window_columns) * static_cast<std::uint64_t>(window_rows);
  std::vector<FoldedSequence> out;
  for (int k = std::bit_width(windows); k <= std::min(max_degree, 31) && out.empty(); ++k) {
    const std::uint64_t period = (std::uint64_t{1} << k) - 1;
    const std::vector<std::uint64_t> primes = prime_factors(period);
    // Unitary divisors: products of full prime powers, so that gcd(a, period / a) = 1.
    std::vector<std::uint64_t> powers;
    for (const std::uint64_t p : primes) {
      std::uint64_t q = 1;
      std::uint64_t rest = period;
      while (rest % p == 0) {
        rest /= p;
        q *= p;
      }
      powers.push_back(q);
    }
    for (std::uint64_t mask = 0; mask < (std::uint64_t{1} << powers.size()); ++mask) {
      std::uint64_t a = 1;
      for (std::size_t j = 0; j < powers.size(); ++j) {
        if (((mask >> j) & 1U) != 0) a *= powers[j];
      }
      const std::uint64_t b = period / a;
      if (a >= static_cast<std::uint64_t>(window_rows) &&
          b >= static_cast<std::uint64_t>(window_columns)) {
        out.push_back({k, 0, static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b)});
      }
    }
  }
  // Closest to the window grid first (the least unused torus).
  std::sort(out.begin(), out.end(),
            [](const FoldedSequence& l, const FoldedSequence& r) { return l.rows < r.rows; });
  return out;
}

}  // namespace onlinesurg::pattern

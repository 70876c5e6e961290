#include "onlinesurg/pattern/bound.hpp"

#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/codeword.hpp"

namespace onlinesurg::pattern {

double hamming_ball_volume(int length, int radius, int alphabet) {
  check_argument(length >= 1, "hamming_ball_volume: length must be >= 1, got ", length);
  check_argument(radius >= 0, "hamming_ball_volume: radius must be >= 0, got ", radius);
  check_argument(alphabet >= 2, "hamming_ball_volume: alphabet must be >= 2, got ", alphabet);
  double sum = 0.0;
  double binomial = 1.0;  // C(N, i)
  double power = 1.0;     // (m−1)^i
  for (int i = 0; i <= std::min(radius, length); ++i) {
    sum += binomial * power;
    binomial = binomial * (length - i) / (i + 1);
    power *= alphabet - 1;
  }
  return sum;
}

double sphere_packing_bound(int length, int min_distance, int alphabet) {
  check_argument(min_distance >= 1 && min_distance <= length, "minimum distance d must be in [1, ",
                 length, "] for ", length, "-letter words, got ", min_distance);
  const int t = (min_distance - 1) / 2;
  return std::pow(static_cast<double>(alphabet), length) / hamming_ball_volume(length, t, alphabet);
}

std::size_t window_count(int width, int height, int n) {
  check_argument(n >= 1 && width >= n && height >= n, "pattern ", width, "x", height,
                 " is smaller than the ", n, "x", n, " word");
  return static_cast<std::size_t>(width - n + 1) * static_cast<std::size_t>(height - n + 1);
}

std::vector<BoundRow> bound_table(int n, std::size_t required) {
  check_word_size(n);
  const int length = n * n;
  std::vector<BoundRow> rows;
  for (int d = 1; d <= length; ++d) {
    BoundRow row;
    row.min_distance = d;
    row.radius = (d - 1) / 2;
    row.ball = hamming_ball_volume(length, row.radius);
    row.bound = sphere_packing_bound(length, d);
    row.feasible = row.bound >= static_cast<double>(required);
    rows.push_back(row);
  }
  return rows;
}

void check_pattern_request(int width, int height, int n, int min_distance) {
  check_word_size(n);
  check_argument(width >= n && height >= n, "pattern size ", width, "x", height,
                 " must be at least the word size ", n, "x", n);
  check_argument(width <= 4096 && height <= 4096, "pattern size ", width, "x", height,
                 " is larger than the supported 4096x4096");
  const int length = n * n;
  check_argument(min_distance >= 1 && min_distance <= length, "minimum distance d must be in [1, ",
                 length, "] for ", n, "x", n, " words, got ", min_distance);
  const std::size_t required = window_count(width, height, n);
  const double bound = sphere_packing_bound(length, min_distance);
  if (bound < static_cast<double>(required)) {
    throw InvalidArgument(detail::concat(
        "impossible pattern: a ", width, "x", height, " pattern of ", n, "x", n, " words needs ",
        required, " distinct codewords, but at most ", std::floor(bound), " words of ", length,
        " bits have minimum distance ", min_distance,
        " (sphere-packing bound (3.45), t = ", (min_distance - 1) / 2, ")"));
  }
}

}  // namespace onlinesurg::pattern

#include "onlinesurg/stereo/mrf.hpp"

#include <cmath>
#include <cstdlib>
#include <utility>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {

bool SmoothnessOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (lambda < 0 || lambda > kMaxPairwiseCost)
    return fail(
        onlinesurg::detail::concat("lambda must be in [0, ", kMaxPairwiseCost, "], got ", lambda));
  if (truncation < 0 || truncation > kMaxPairwiseCost)
    return fail(onlinesurg::detail::concat("truncation must be in [0, ", kMaxPairwiseCost,
                                           "], got ", truncation));
  if (edge_threshold < 0 || edge_threshold > 255)
    return fail(
        onlinesurg::detail::concat("edge_threshold must be in [0, 255], got ", edge_threshold));
  if (!(edge_factor >= 0.0 && edge_factor <= 1.0))
    return fail(onlinesurg::detail::concat("edge_factor must be in [0, 1], got ", edge_factor));
  return true;
}

namespace {
void check_options(const SmoothnessOptions& o) {
  std::string why;
  if (!o.is_valid(&why)) throw InvalidArgument("SmoothnessOptions: " + why);
}
}  // namespace

EdgeWeights uniform_edge_weights(int width, int height, const SmoothnessOptions& options) {
  check_options(options);
  check_argument(width > 0 && height > 0, "edge weights need a non-empty grid, got ", width, "x",
                 height);
  const size_t n = static_cast<size_t>(width) * height;
  EdgeWeights e;
  e.right_slope.assign(n, static_cast<int16_t>(options.lambda));
  e.down_slope.assign(n, static_cast<int16_t>(options.lambda));
  e.right_trunc.assign(n, static_cast<int16_t>(options.truncation));
  e.down_trunc.assign(n, static_cast<int16_t>(options.truncation));
  return e;
}

EdgeWeights image_edge_weights(const cv::Mat& reference, const SmoothnessOptions& options) {
  const cv::Mat g = to_gray8(reference, "reference");
  EdgeWeights e = uniform_edge_weights(g.cols, g.rows, options);
  if (options.edge_threshold == 0) return e;
  const auto low_slope = static_cast<int16_t>(std::lround(options.lambda * options.edge_factor));
  const auto low_trunc =
      static_cast<int16_t>(std::lround(options.truncation * options.edge_factor));
  for (int y = 0; y < g.rows; ++y) {
    for (int x = 0; x < g.cols; ++x) {
      const size_t p = static_cast<size_t>(y) * g.cols + x;
      const int v = g.at<uint8_t>(y, x);
      if (x + 1 < g.cols && std::abs(v - g.at<uint8_t>(y, x + 1)) > options.edge_threshold) {
        e.right_slope[p] = low_slope;
        e.right_trunc[p] = low_trunc;
      }
      if (y + 1 < g.rows && std::abs(v - g.at<uint8_t>(y + 1, x)) > options.edge_threshold) {
        e.down_slope[p] = low_slope;
        e.down_trunc[p] = low_trunc;
      }
    }
  }
  return e;
}

MrfProblem make_problem(CostVolume unary, SmoothnessModel model, EdgeWeights edges) {
  const size_t n = static_cast<size_t>(unary.pixels());
  check_argument(n > 0 && unary.labels >= 1, "MRF needs a non-empty cost volume");
  check_argument(unary.cost.size() == n * static_cast<size_t>(unary.labels),
                 "cost volume storage has ", unary.cost.size(), " entries, expected ",
                 n * unary.labels);
  check_argument(edges.right_slope.size() == n && edges.right_trunc.size() == n &&
                     edges.down_slope.size() == n && edges.down_trunc.size() == n,
                 "edge weights must have one entry per pixel (", n, ")");
  // Range checks as min/max reductions (they vectorise; the volume has millions of entries).
  const auto range = [](const std::vector<int16_t>& v) {
    int16_t lo = 0, hi = 0;
    for (int16_t x : v) {
      lo = x < lo ? x : lo;
      hi = x > hi ? x : hi;
    }
    return std::pair<int16_t, int16_t>{lo, hi};
  };
  for (const auto* v :
       {&edges.right_slope, &edges.right_trunc, &edges.down_slope, &edges.down_trunc}) {
    const auto [lo, hi] = range(*v);
    check_argument(lo >= 0 && hi <= kMaxPairwiseCost, "edge weight out of [0, ", kMaxPairwiseCost,
                   "]: ", lo < 0 ? lo : hi);
  }
  const auto [lo, hi] = range(unary.cost);
  check_argument(lo >= 0 && hi <= kMaxUnaryCost, "unary cost out of [0, ", kMaxUnaryCost,
                 "]: ", lo < 0 ? lo : hi);
  return MrfProblem{std::move(unary), model, std::move(edges)};
}

double energy(const MrfProblem& problem, const std::vector<int>& labels) {
  const int w = problem.width(), h = problem.height(), L = problem.labels();
  check_argument(labels.size() == static_cast<size_t>(w) * h, "labelling has ", labels.size(),
                 " entries, expected ", static_cast<size_t>(w) * h);
  long long e = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = static_cast<size_t>(y) * w + x;
      const int d = labels[p];
      check_argument(d >= 0 && d < L, "label ", d, " at pixel ", p, " is outside [0, ", L, ")");
      e += problem.unary.cost[p * L + d];
      if (x + 1 < w)
        e += pairwise_cost(problem.model, problem.edges.right_slope[p],
                           problem.edges.right_trunc[p], d, labels[p + 1]);
      if (y + 1 < h)
        e += pairwise_cost(problem.model, problem.edges.down_slope[p], problem.edges.down_trunc[p],
                           d, labels[p + w]);
    }
  }
  return static_cast<double>(e);
}

}  // namespace onlinesurg::stereo

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/stereo/mrf.hpp"
#include "random_mrf.hpp"

namespace onlinesurg::stereo {
namespace {

TEST(PairwiseCost, TruncatedLinearAndQuadraticClosedForm) {
  // (3.56): min(s |a - b|^k, t) with k = 1 or 2.
  EXPECT_EQ(pairwise_cost(SmoothnessModel::kTruncatedLinear, 3, 10, 2, 5), 9);
  EXPECT_EQ(pairwise_cost(SmoothnessModel::kTruncatedLinear, 3, 10, 5, 1), 10);
  EXPECT_EQ(pairwise_cost(SmoothnessModel::kTruncatedQuadratic, 3, 100, 2, 5), 27);
  EXPECT_EQ(pairwise_cost(SmoothnessModel::kTruncatedQuadratic, 3, 20, 2, 5), 20);
  EXPECT_EQ(pairwise_cost(SmoothnessModel::kTruncatedQuadratic, 3, 20, 4, 4), 0);
  // Large slopes do not overflow before the truncation.
  EXPECT_EQ(pairwise_cost(SmoothnessModel::kTruncatedQuadratic, kMaxPairwiseCost, 7, 0, 40000), 7);
}

TEST(MrfEnergy, HandComputedTwoByTwo) {
  // Pixels 0 1 / 2 3, two labels, unary cost[p][d] = 10 p + d; uniform λ = 4, Δ = 6.
  CostVolume v(2, 2, 2);
  for (int p = 0; p < 4; ++p)
    for (int d = 0; d < 2; ++d)
      v.cost[static_cast<size_t>(p * 2 + d)] = static_cast<int16_t>(10 * p + d);
  SmoothnessOptions so;
  so.lambda = 4;
  so.truncation = 6;
  const MrfProblem p =
      make_problem(v, SmoothnessModel::kTruncatedLinear, uniform_edge_weights(2, 2, so));
  // Labels 0 1 / 1 1: unary 0 + 11 + 21 + 31 = 63; edges 0-1 and 0-2 differ (4 each), 1-3 and
  // 2-3 agree: E = 71.
  EXPECT_DOUBLE_EQ(energy(p, {0, 1, 1, 1}), 71.0);
  EXPECT_DOUBLE_EQ(energy(p, {0, 0, 0, 0}), 60.0);
  const MrfProblem q =
      make_problem(v, SmoothnessModel::kTruncatedQuadratic, uniform_edge_weights(2, 2, so));
  // Quadratic with one label step: 4 per differing edge (below Δ = 6).
  EXPECT_DOUBLE_EQ(energy(q, {0, 1, 1, 1}), 71.0);
}

TEST(MrfEnergy, EqualsPerTermSumOnRandomProblems) {
  // Independent re-summation of (3.49) over the unary and the N4 edges.
  std::mt19937 rng(3);
  for (unsigned seed = 0; seed < 6; ++seed) {
    const auto model =
        seed % 2 ? SmoothnessModel::kTruncatedQuadratic : SmoothnessModel::kTruncatedLinear;
    const MrfProblem p = test::random_problem(5, 4, 6, seed, model, 3, 11);
    std::uniform_int_distribution<int> label(0, p.labels() - 1);
    std::vector<int> l(20);
    for (int& d : l) d = label(rng);
    long long want = 0;
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 5; ++x) {
        const size_t i = static_cast<size_t>(y * 5 + x);
        want += p.unary.cost[i * 6 + static_cast<size_t>(l[i])];
        const auto edge = [&](int16_t s, int16_t t, int a, int b) {
          const int diff = std::abs(a - b);
          return std::min<long long>(
              model == SmoothnessModel::kTruncatedLinear ? s * diff : s * diff * diff, t);
        };
        if (x < 4) want += edge(p.edges.right_slope[i], p.edges.right_trunc[i], l[i], l[i + 1]);
        if (y < 3) want += edge(p.edges.down_slope[i], p.edges.down_trunc[i], l[i], l[i + 5]);
      }
    }
    EXPECT_DOUBLE_EQ(energy(p, l), static_cast<double>(want)) << "seed " << seed;
  }
}

TEST(MrfEnergy, RejectsBadLabellings) {
  const MrfProblem p = test::random_problem(3, 2, 3, 1, SmoothnessModel::kTruncatedLinear, 1, 2);
  EXPECT_THROW((void)energy(p, std::vector<int>(5, 0)), InvalidArgument);
  EXPECT_THROW((void)energy(p, std::vector<int>(6, 3)), InvalidArgument);
  EXPECT_THROW((void)energy(p, std::vector<int>(6, -1)), InvalidArgument);
}

TEST(EdgeWeights, ImageEdgesScaleSlopeAndTruncationByTheFactor) {
  // A vertical step between columns 1 and 2 (grey 10 | 200); a small ramp (+5) inside the left.
  cv::Mat img(2, 4, CV_8UC1);
  for (int y = 0; y < 2; ++y) {
    img.at<uint8_t>(y, 0) = 10;
    img.at<uint8_t>(y, 1) = 15;
    img.at<uint8_t>(y, 2) = 200;
    img.at<uint8_t>(y, 3) = 200;
  }
  SmoothnessOptions so;
  so.lambda = 9;
  so.truncation = 31;
  so.edge_threshold = 8;
  so.edge_factor = 0.5;
  const EdgeWeights e = image_edge_weights(img, so);
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 3; ++x) {
      const size_t p = static_cast<size_t>(y * 4 + x);
      const bool edge = x == 1;
      EXPECT_EQ(e.right_slope[p], edge ? 5 : 9) << x << "," << y;    // round(4.5) = 5
      EXPECT_EQ(e.right_trunc[p], edge ? 16 : 31) << x << "," << y;  // round(15.5) = 16
    }
  }
  for (size_t p = 0; p < 4; ++p) {  // rows are equal: no vertical edges
    EXPECT_EQ(e.down_slope[p], 9);
    EXPECT_EQ(e.down_trunc[p], 31);
  }
  so.edge_threshold = 0;  // edge weights off: uniform
  const EdgeWeights u = image_edge_weights(img, so);
  const EdgeWeights want = uniform_edge_weights(4, 2, so);
  EXPECT_EQ(u.right_slope, want.right_slope);
  EXPECT_EQ(u.right_trunc, want.right_trunc);
}

TEST(MakeProblem, RejectsMismatchedWeightsAndOutOfRangeCosts) {
  SmoothnessOptions so;
  CostVolume v(3, 2, 4);
  EXPECT_NO_THROW(
      (void)make_problem(v, SmoothnessModel::kTruncatedLinear, uniform_edge_weights(3, 2, so)));
  EXPECT_THROW(
      (void)make_problem(v, SmoothnessModel::kTruncatedLinear, uniform_edge_weights(2, 3 + 1, so)),
      InvalidArgument);
  EdgeWeights e = uniform_edge_weights(3, 2, so);
  e.down_trunc[2] = static_cast<int16_t>(kMaxPairwiseCost + 1);
  EXPECT_THROW((void)make_problem(v, SmoothnessModel::kTruncatedLinear, e), InvalidArgument);
  e = uniform_edge_weights(3, 2, so);
  v.cost[5] = -1;
  EXPECT_THROW((void)make_problem(v, SmoothnessModel::kTruncatedLinear, e), InvalidArgument);
}

TEST(SmoothnessOptions, RejectsOutOfRangeFields) {
  SmoothnessOptions so;
  std::string why;
  EXPECT_TRUE(so.is_valid(&why));
  so.lambda = 5000;
  EXPECT_FALSE(so.is_valid(&why));
  EXPECT_NE(why.find("lambda"), std::string::npos) << why;
  so = {};
  so.edge_factor = 1.5;
  EXPECT_FALSE(so.is_valid(&why));
  EXPECT_NE(why.find("edge_factor"), std::string::npos) << why;
  EXPECT_THROW((void)uniform_edge_weights(3, 3, so), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::stereo

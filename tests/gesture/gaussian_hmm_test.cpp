#include "onlinesurg/gesture/gaussian_hmm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "hmm_test_util.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::gesture {
namespace {

using test::BruteForce;
using test::random_distribution;

GaussianHmm random_model(Random& rng, int n, int k, int d) {
  Eigen::MatrixXd a(n, n);
  std::vector<DiagonalMixture> e;
  for (int i = 0; i < n; ++i) {
    a.row(i) = random_distribution(rng, n).transpose();
    DiagonalMixture m;
    m.weights = random_distribution(rng, k);
    m.means = Eigen::MatrixXd(k, d);
    m.variances = Eigen::MatrixXd(k, d);
    for (int c = 0; c < k; ++c) {
      for (int j = 0; j < d; ++j) {
        m.means(c, j) = rng.uniform(-2, 2);
        m.variances(c, j) = rng.uniform(0.2, 1.5);
      }
    }
    e.push_back(m);
  }
  return {random_distribution(rng, n), a, e};
}

ObservationMatrix random_observations(Random& rng, int t, int d) {
  ObservationMatrix o(t, d);
  for (int r = 0; r < t; ++r) {
    for (int j = 0; j < d; ++j) o(r, j) = rng.normal(0, 1.5);
  }
  return o;
}

/// Independent density: Σ_k c_k Π_d N(o_d; μ, σ²) in plain (not log) arithmetic.
double density(const DiagonalMixture& m, const Eigen::RowVectorXd& o) {
  double p = 0;
  for (Eigen::Index k = 0; k < m.weights.size(); ++k) {
    double g = m.weights[k];
    for (Eigen::Index d = 0; d < o.size(); ++d) {
      const double v = m.variances(k, d);
      const double z = o[d] - m.means(k, d);
      g *= std::exp(-0.5 * z * z / v) / std::sqrt(2 * std::numbers::pi * v);
    }
    p += g;
  }
  return p;
}

/// Reference: every one of the N^T state paths with its joint probability.
BruteForce enumerate_paths(const GaussianHmm& m, const ObservationMatrix& o) {
  return test::enumerate_paths(m.initial(), m.transition(), static_cast<std::size_t>(o.rows()),
                               [&](int j, std::size_t t) {
                                 return density(m.emissions()[static_cast<std::size_t>(j)],
                                                o.row(static_cast<Eigen::Index>(t)));
                               });
}

TEST(GaussianHmm, ForwardMatchesBruteForceEnumeration) {
  Random rng(17);
  for (int trial = 0; trial < 15; ++trial) {
    const GaussianHmm m = random_model(rng, 2 + trial % 3, 1 + trial % 3, 1 + trial % 2);
    const ObservationMatrix o = random_observations(rng, 2 + trial % 4, m.dimension());
    const BruteForce ref = enumerate_paths(m, o);
    EXPECT_NEAR(m.log_likelihood(o), std::log(ref.probability), 1e-9);
    // α_T·β_T and α_1·β_1 give the same P(O).
    const auto f = m.forward(o);
    const Eigen::MatrixXd beta = m.log_backward(o);
    const Eigen::VectorXd first = f.log_alpha.row(0).transpose() + beta.row(0).transpose();
    EXPECT_NEAR(log_sum_exp(first), std::log(ref.probability), 1e-9);
  }
}

TEST(GaussianHmm, ViterbiMatchesBruteForceEnumeration) {
  Random rng(23);
  for (int trial = 0; trial < 15; ++trial) {
    const GaussianHmm m = random_model(rng, 2 + trial % 3, 2, 2);
    const ObservationMatrix o = random_observations(rng, 2 + trial % 5, 2);
    const BruteForce ref = enumerate_paths(m, o);
    const ViterbiResult v = m.viterbi(o);
    EXPECT_NEAR(v.log_probability, std::log(ref.best), 1e-9);
    EXPECT_EQ(v.path, ref.best_path);
  }
}

TEST(GaussianHmm, BaumWelchStepMatchesBruteForcePosteriorsAndNeverDecreases) {
  Random rng(29);
  for (int trial = 0; trial < 6; ++trial) {
    const GaussianHmm m = random_model(rng, 3, 1, 2);
    std::vector<ObservationMatrix> seqs = {random_observations(rng, 4, 2),
                                           random_observations(rng, 5, 2)};
    const auto one = gaussian_baum_welch(
        m, seqs, {.max_iterations = 1, .tolerance = 0, .variance_floor = 1e-9, .weight_floor = 0});
    // Expected mean of state j: Σ γ_t(j) o_t / Σ γ_t(j) with γ from enumeration.
    for (int j = 0; j < 3; ++j) {
      Eigen::RowVectorXd num = Eigen::RowVectorXd::Zero(2);
      double den = 0;
      double pi = 0;
      for (const auto& o : seqs) {
        const BruteForce ref = enumerate_paths(m, o);
        for (Eigen::Index t = 0; t < o.rows(); ++t) {
          num += ref.posterior(t, j) * o.row(t);
          den += ref.posterior(t, j);
        }
        pi += ref.posterior(0, j) / 2;
      }
      EXPECT_LT((one.model.emissions()[static_cast<std::size_t>(j)].means - num / den)
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9);
      EXPECT_NEAR(one.model.initial()[j], pi, 1e-9);
    }
    double before = 0;
    double after = 0;
    for (const auto& o : seqs) {
      before += std::log(enumerate_paths(m, o).probability);
      after += std::log(enumerate_paths(one.model, o).probability);
    }
    EXPECT_NEAR(one.summary.initial_log_likelihood, before, 1e-9);
    EXPECT_GE(after, before - 1e-12);
    EXPECT_NEAR(one.summary.final_log_likelihood, after, 1e-9);
  }
}

TEST(GaussianHmm, BaumWelchHistoryIsMonotoneWithMixtures) {
  Random rng(31);
  std::vector<ObservationMatrix> seqs;
  for (int s = 0; s < 8; ++s) seqs.push_back(random_observations(rng, 30, 3));
  const GaussianHmm start = GaussianHmm::ergodic_from_data(seqs, 3, 2);
  const auto r = gaussian_baum_welch(start, seqs, {.max_iterations = 25, .variance_floor = 1e-6});
  ASSERT_GE(r.summary.history.size(), 2U);
  for (std::size_t k = 1; k < r.summary.history.size(); ++k) {
    EXPECT_GE(r.summary.history[k], r.summary.history[k - 1] - 1e-7) << k;
  }
  double total = 0;
  for (const auto& o : seqs) total += r.model.log_likelihood(o);
  EXPECT_NEAR(total, r.summary.final_log_likelihood, 1e-7 * std::abs(total));
}

TEST(GaussianHmm, LeftRightKeepsZerosAndRecoversSegmentMeans) {
  // Three plateaus at -3, 0, 3 (1-D, noise 0.3): a 3-state left-right model finds them.
  Random rng(37);
  std::vector<ObservationMatrix> seqs;
  for (int s = 0; s < 10; ++s) {
    const int a = 5 + static_cast<int>(rng.index(5));
    const int b = 5 + static_cast<int>(rng.index(5));
    const int c = 5 + static_cast<int>(rng.index(5));
    ObservationMatrix o(a + b + c, 1);
    for (int t = 0; t < o.rows(); ++t) {
      o(t, 0) = (t < a ? -3.0 : t < a + b ? 0.0 : 3.0) + rng.normal(0, 0.3);
    }
    seqs.push_back(o);
  }
  const GaussianHmm start = GaussianHmm::left_right_from_data(seqs, 3, 1);
  const auto r = gaussian_baum_welch(start, seqs);
  EXPECT_EQ(r.model.transition()(1, 0), 0.0);
  EXPECT_EQ(r.model.transition()(0, 2), 0.0);
  EXPECT_NEAR(r.model.emissions()[0].means(0, 0), -3, 0.2);
  EXPECT_NEAR(r.model.emissions()[1].means(0, 0), 0, 0.2);
  EXPECT_NEAR(r.model.emissions()[2].means(0, 0), 3, 0.2);
  EXPECT_NEAR(std::sqrt(r.model.emissions()[1].variances(0, 0)), 0.3, 0.1);
}

TEST(GaussianHmm, FarObservationsDoNotUnderflow) {
  // One state, one component: ln P = Σ_t ln N(o_t) in closed form, even 1000 σ away.
  const GaussianHmm m;
  ObservationMatrix o = ObservationMatrix::Constant(2000, 1, 1000.0);
  const double expected = 2000 * (-0.5 * std::log(2 * std::numbers::pi) - 0.5 * 1e6);
  EXPECT_NEAR(m.log_likelihood(o), expected, 1e-9 * std::abs(expected));
  EXPECT_NEAR(m.viterbi(o).log_probability, expected, 1e-9 * std::abs(expected));
}

TEST(GaussianHmm, RejectsBadModelsAndObservations) {
  const Eigen::VectorXd pi = Eigen::VectorXd::Ones(1);
  const Eigen::MatrixXd a = Eigen::MatrixXd::Ones(1, 1);
  DiagonalMixture bad{Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Zero(1, 2),
                      Eigen::MatrixXd::Zero(1, 2)};
  EXPECT_THROW(GaussianHmm(pi, a, {bad}), InvalidArgument);
  const GaussianHmm m;
  EXPECT_THROW((void)m.log_likelihood(ObservationMatrix::Zero(3, 2)), InvalidArgument);
  EXPECT_THROW((void)m.log_likelihood(ObservationMatrix::Zero(0, 1)), InvalidArgument);
  EXPECT_FALSE(GaussianBaumWelchOptions{.variance_floor = 0}.is_valid(nullptr));
}

}  // namespace
}  // namespace onlinesurg::gesture

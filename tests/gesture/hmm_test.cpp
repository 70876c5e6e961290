#include "onlinesurg/gesture/hmm.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include "hmm_test_util.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::gesture {
namespace {

using test::BruteForce;
using test::random_distribution;

DiscreteHmm random_model(Random& rng, int n, int m) {
  Eigen::MatrixXd a(n, n);
  Eigen::MatrixXd b(n, m);
  for (int i = 0; i < n; ++i) {
    a.row(i) = random_distribution(rng, n).transpose();
    b.row(i) = random_distribution(rng, m).transpose();
  }
  return {random_distribution(rng, n), a, b};
}

int draw(Random& rng, const Eigen::VectorXd& p) {
  double u = rng.uniform();
  for (Eigen::Index k = 0; k < p.size(); ++k) {
    u -= p[k];
    if (u < 0) return static_cast<int>(k);
  }
  return static_cast<int>(p.size() - 1);
}

Sequence sample(const DiscreteHmm& model, Random& rng, int length) {
  Sequence s;
  int state = draw(rng, model.initial());
  for (int t = 0; t < length; ++t) {
    s.push_back(draw(rng, model.emission().row(state).transpose()));
    state = draw(rng, model.transition().row(state).transpose());
  }
  return s;
}

/// Reference: P(O) and max_Q P(O,Q) by enumerating all N^T state paths.
BruteForce enumerate_paths(const DiscreteHmm& model, const Sequence& o) {
  return test::enumerate_paths(model.initial(), model.transition(), o.size(),
                               [&](int j, std::size_t t) { return model.emission()(j, o[t]); });
}

TEST(DiscreteHmm, ForwardMatchesBruteForceEnumeration) {
  Random rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + trial % 3;
    const DiscreteHmm model = random_model(rng, n, 4);
    const Sequence o = sample(model, rng, 3 + trial % 4);
    const BruteForce ref = enumerate_paths(model, o);
    EXPECT_NEAR(model.forward(o).log_likelihood, std::log(ref.probability), 1e-10);
    EXPECT_NEAR(model.log_likelihood(o), std::log(ref.probability), 1e-10);
  }
}

TEST(DiscreteHmm, ViterbiMatchesBruteForceEnumeration) {
  Random rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const DiscreteHmm model = random_model(rng, 2 + trial % 3, 3);
    const Sequence o = sample(model, rng, 2 + trial % 5);
    const BruteForce ref = enumerate_paths(model, o);
    const ViterbiResult v = model.viterbi(o);
    EXPECT_NEAR(v.log_probability, std::log(ref.best), 1e-10);
    EXPECT_EQ(v.path, ref.best_path);
  }
}

TEST(DiscreteHmm, ViterbiOnLeftRightMatchesBruteForceWithZeros) {
  Random rng(3);
  const DiscreteHmm lr = DiscreteHmm::left_right(4, 3);
  Eigen::MatrixXd b(4, 3);
  for (int i = 0; i < 4; ++i) b.row(i) = random_distribution(rng, 3).transpose();
  const DiscreteHmm model(lr.initial(), lr.transition(), b);
  const Sequence o = {0, 1, 2, 2, 1, 0};
  const BruteForce ref = enumerate_paths(model, o);
  const ViterbiResult v = model.viterbi(o);
  EXPECT_NEAR(v.log_probability, std::log(ref.best), 1e-10);
  EXPECT_EQ(v.path, ref.best_path);
  EXPECT_NEAR(model.log_likelihood(o), std::log(ref.probability), 1e-10);
}

TEST(DiscreteHmm, ScaledForwardMatchesUnscaledRecursion) {
  Random rng(5);
  const DiscreteHmm model = random_model(rng, 4, 5);
  const Sequence o = sample(model, rng, 60);
  Eigen::VectorXd alpha = model.initial().cwiseProduct(model.emission().col(o[0]));
  for (std::size_t t = 1; t < o.size(); ++t) {
    alpha = (model.transition().transpose() * alpha).cwiseProduct(model.emission().col(o[t]));
  }
  ASSERT_GT(alpha.sum(), 1e-300);  // no underflow at this length
  EXPECT_NEAR(model.forward(o).log_likelihood, std::log(alpha.sum()), 1e-9);
  // Scaled α̂ rows are filtering distributions: the last one is α_T / Σα_T.
  const ForwardResult f = model.forward(o);
  const Eigen::VectorXd last = f.alpha.row(f.alpha.rows() - 1).transpose();
  EXPECT_LT((last - alpha / alpha.sum()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DiscreteHmm, BackwardGivesPosteriorsThatSumToOne) {
  Random rng(9);
  const DiscreteHmm model = random_model(rng, 3, 4);
  const Sequence o = sample(model, rng, 40);
  const ForwardResult f = model.forward(o);
  const Eigen::MatrixXd beta = model.backward(o, f.scale);
  for (Eigen::Index t = 0; t < f.alpha.rows(); ++t) {
    EXPECT_NEAR(f.alpha.row(t).dot(beta.row(t)), 1.0, 1e-10);
  }
  // Σ_i π_i b_i(o_1) β̂_1(i) / c_1 = 1 as well.
  EXPECT_NEAR(
      (model.initial().cwiseProduct(model.emission().col(o[0]))).dot(beta.row(0).transpose()) /
          f.scale[0],
      1.0, 1e-10);
}

TEST(DiscreteHmm, LongSequencesDoNotUnderflow) {
  // All states share one emission distribution: P(O) = Π_t b(o_t) whatever A is (closed form).
  Random rng(13);
  const int n = 5;
  const int m = 6;
  const Eigen::VectorXd shared = random_distribution(rng, m);
  Eigen::MatrixXd b(n, m);
  for (int i = 0; i < n; ++i) b.row(i) = shared.transpose();
  const DiscreteHmm lr = DiscreteHmm::left_right(n, m, 2);
  const DiscreteHmm model(lr.initial(), lr.transition(), b);
  Sequence o(100000);
  double expected = 0;
  for (auto& s : o) {
    s = draw(rng, shared);
    expected += std::log(shared[s]);
  }
  const double ll = model.log_likelihood(o);
  ASSERT_TRUE(std::isfinite(ll));
  EXPECT_NEAR(ll, expected, 1e-8 * std::abs(expected));
  EXPECT_NEAR(model.forward(o).log_likelihood, expected, 1e-8 * std::abs(expected));
  const ViterbiResult v = model.viterbi(o);
  ASSERT_TRUE(std::isfinite(v.log_probability));
  EXPECT_EQ(v.path.size(), o.size());
  EXPECT_LT(v.log_probability, ll);
}

TEST(DiscreteHmm, ImpossibleSequenceGivesMinusInfinity) {
  Eigen::MatrixXd b(2, 2);
  b << 1, 0, 0, 1;
  const DiscreteHmm lr = DiscreteHmm::left_right(2, 2);
  const DiscreteHmm model(lr.initial(), lr.transition(), b);
  const Sequence o = {1, 0};  // state 1 cannot come first
  EXPECT_EQ(model.log_likelihood(o), -std::numeric_limits<double>::infinity());
  const ViterbiResult v = model.viterbi(o);
  EXPECT_EQ(v.log_probability, -std::numeric_limits<double>::infinity());
  EXPECT_TRUE(v.path.empty());
}

TEST(DiscreteHmm, LeftRightTopology) {
  const DiscreteHmm m = DiscreteHmm::left_right(5, 3, 1);
  EXPECT_EQ(m.initial()[0], 1.0);
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const bool allowed = j == i || j == i + 1;
      EXPECT_EQ(m.transition()(i, j) > 0, allowed) << i << "," << j;
    }
  }
  EXPECT_EQ(m.transition()(4, 4), 1.0);
  EXPECT_EQ(m.arcs().size(), 9U);
}

TEST(BaumWelch, NeverDecreasesTheLikelihood) {
  Random rng(17);
  const DiscreteHmm truth = random_model(rng, 3, 4);
  std::vector<Sequence> data;
  for (int k = 0; k < 8; ++k) data.push_back(sample(truth, rng, 30 + k));
  const DiscreteHmm init = random_model(rng, 3, 4);
  const BaumWelchResult r =
      baum_welch(init, data, {.max_iterations = 40, .tolerance = 0, .probability_floor = 0});
  ASSERT_GE(r.summary.history.size(), 2U);
  for (std::size_t k = 1; k < r.summary.history.size(); ++k) {
    EXPECT_GE(r.summary.history[k], r.summary.history[k - 1] - 1e-9) << "step " << k;
  }
  EXPECT_GT(r.summary.final_log_likelihood, r.summary.initial_log_likelihood);
  double total = 0;
  for (const auto& s : data) total += r.model.log_likelihood(s);
  EXPECT_NEAR(total, r.summary.final_log_likelihood, 1e-9);
}

TEST(BaumWelch, PreservesLeftRightZerosAndAppliesFloor) {
  Random rng(19);
  DiscreteHmm init = DiscreteHmm::left_right(4, 6);
  std::vector<Sequence> data;
  for (int k = 0; k < 10; ++k) {
    Sequence s;  // symbols 0..2 rise through the sequence, symbols 3..5 never occur
    for (int t = 0; t < 24; ++t) s.push_back(std::min(2, t / 8 + (rng.uniform() < 0.1 ? 1 : 0)));
    data.push_back(s);
  }
  const double floor = 1e-4;
  const BaumWelchResult r =
      baum_welch(init, data, {.max_iterations = 30, .probability_floor = floor});
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      if (init.transition()(i, j) == 0) {
        EXPECT_EQ(r.model.transition()(i, j), 0.0) << i << "," << j;
      }
    }
    for (int k = 0; k < 6; ++k) EXPECT_GE(r.model.emission()(i, k), floor * 0.99) << i << "," << k;
  }
  for (int i = 1; i < 4; ++i) EXPECT_EQ(r.model.initial()[i], 0.0);
  // An unseen symbol no longer zeroes the likelihood.
  EXPECT_TRUE(std::isfinite(r.model.log_likelihood(Sequence{0, 5, 1, 2})));
}

TEST(BaumWelch, ReachesAtLeastTheTrueModelLikelihood) {
  Random rng(23);
  const DiscreteHmm truth = random_model(rng, 2, 3);
  std::vector<Sequence> data;
  for (int k = 0; k < 20; ++k) data.push_back(sample(truth, rng, 50));
  const BaumWelchResult r =
      baum_welch(random_model(rng, 2, 3), data,
                 {.max_iterations = 300, .tolerance = 1e-10, .probability_floor = 0});
  double truth_ll = 0;
  for (const auto& s : data) truth_ll += truth.log_likelihood(s);
  // The maximum-likelihood estimate explains its own training data at least as well (up to EM
  // reaching a local optimum, which on 2 states is essentially always the global one).
  EXPECT_GT(r.summary.final_log_likelihood, truth_ll - 1.0);
}

TEST(BaumWelch, RejectsBadInput) {
  const DiscreteHmm m = DiscreteHmm::left_right(2, 3);
  EXPECT_THROW((void)baum_welch(m, {}), InvalidArgument);
  EXPECT_THROW((void)baum_welch(m, {{0, 1, 3}}), InvalidArgument);
  EXPECT_THROW((void)baum_welch(m, {{}}), InvalidArgument);
  EXPECT_THROW((void)baum_welch(m, {{0}}, {.max_iterations = 0}), InvalidArgument);
  EXPECT_THROW((void)baum_welch(m, {{0}}, {.probability_floor = 0.5}), InvalidArgument);
}

TEST(DiscreteHmm, RejectsInvalidParameters) {
  Eigen::Vector2d pi(0.5, 0.5);
  Eigen::Matrix2d a;
  a << 0.9, 0.1, 0.2, 0.8;
  Eigen::Matrix2d b;
  b << 0.5, 0.5, 0.3, 0.7;
  EXPECT_NO_THROW(DiscreteHmm(pi, a, b));
  Eigen::Matrix2d bad = a;
  bad(0, 1) = 0.2;  // row sums to 1.1
  EXPECT_THROW(DiscreteHmm(pi, bad, b), InvalidArgument);
  bad = a;
  bad(1, 0) = -0.2;
  bad(1, 1) = 1.2;
  EXPECT_THROW(DiscreteHmm(pi, bad, b), InvalidArgument);
  bad = b;
  bad(0, 0) = std::nan("");
  EXPECT_THROW(DiscreteHmm(pi, a, bad), InvalidArgument);
  EXPECT_THROW(DiscreteHmm(Eigen::Vector2d(0.7, 0.7), a, b), InvalidArgument);
  EXPECT_THROW(DiscreteHmm(Eigen::Vector3d(0.2, 0.3, 0.5), a, b), InvalidArgument);
  EXPECT_THROW((void)DiscreteHmm::left_right(0, 2), InvalidArgument);
  const DiscreteHmm m(pi, a, b);
  EXPECT_THROW((void)m.log_likelihood(Sequence{}), InvalidArgument);
  EXPECT_THROW((void)m.log_likelihood(Sequence{0, 2}), InvalidArgument);
  EXPECT_THROW((void)m.viterbi(Sequence{-1}), InvalidArgument);
}

TEST(DiscreteHmm, JsonHasExactFormatAndRoundTrips) {
  Random rng(29);
  const DiscreteHmm m = random_model(rng, 3, 2);
  const nlohmann::json j = m.to_json();
  ASSERT_EQ(j.size(), 5U);
  EXPECT_EQ(j["states"], 3);
  EXPECT_EQ(j["symbols"], 2);
  EXPECT_EQ(j["initial"].size(), 3U);
  EXPECT_EQ(j["transition"].size(), 3U);
  EXPECT_EQ(j["transition"][0].size(), 3U);
  EXPECT_EQ(j["emission"][2].size(), 2U);
  const DiscreteHmm back = DiscreteHmm::from_json(nlohmann::json::parse(j.dump()), "test");
  EXPECT_EQ(back.transition(), m.transition());
  EXPECT_EQ(back.emission(), m.emission());
  EXPECT_EQ(back.initial(), m.initial());
}

/// Runs DiscreteHmm::from_json with 2 GB of address space; exits 0 on InputError, 1 otherwise.
/// Under AddressSanitizer the address-space limit is not set (its shadow memory alone reserves
/// terabytes of it); the child must still end in InputError.
[[noreturn]] void exit_zero_on_input_error_within_2gb(const nlohmann::json& json) {
#if !defined(__SANITIZE_ADDRESS__)
  const rlimit limit{std::uint64_t{2} << 30, std::uint64_t{2} << 30};
  setrlimit(RLIMIT_AS, &limit);
#endif
  try {
    (void)DiscreteHmm::from_json(json, "m.json");
  } catch (const InputError&) {
    std::exit(0);
  } catch (...) {
  }
  std::exit(1);
}

TEST(DiscreteHmm, MalformedJsonIsAnInputError) {
  const nlohmann::json good = DiscreteHmm::left_right(2, 2).to_json();
  auto broken = good;
  broken.erase("emission");
  EXPECT_THROW((void)DiscreteHmm::from_json(broken, "m.json"), InputError);
  broken = good;
  broken["transition"][1] = {0.5};
  EXPECT_THROW((void)DiscreteHmm::from_json(broken, "m.json"), InputError);
  broken = good;
  broken["emission"][0][0] = "x";
  EXPECT_THROW((void)DiscreteHmm::from_json(broken, "m.json"), InputError);
  broken = good;
  broken["initial"] = {0.6, 0.6};
  EXPECT_THROW((void)DiscreteHmm::from_json(broken, "m.json"), InputError);
  broken = good;
  broken["states"] = -1;
  EXPECT_THROW((void)DiscreteHmm::from_json(broken, "m.json"), InputError);
  // 1000 empty emission rows claiming 10^6 symbols: refused before allocating 1000 × 10^6.
  nlohmann::json huge = {{"states", 1000}, {"symbols", 1000000}};
  huge["initial"] = std::vector<double>(1000, 0.001);
  huge["transition"] = nlohmann::json::array();
  huge["emission"] = nlohmann::json::array();
  for (int i = 0; i < 1000; ++i) huge["emission"].push_back(nlohmann::json::array());
  for (int i = 0; i < 1000; ++i) huge["transition"].push_back(std::vector<double>(1000, 0.001));
  // In a child limited to 2 GB of address space, so the allocation itself would fail.
  EXPECT_EXIT(exit_zero_on_input_error_within_2gb(huge), ::testing::ExitedWithCode(0), "");
  EXPECT_THROW((void)DiscreteHmm::from_json(nlohmann::json::array(), "m.json"), InputError);
}

TEST(ParseSequences, ReadsLinesAndRejectsGarbage) {
  const auto s = parse_sequences("0 1 2\n# comment\n\n3 4\t5\n", "s.txt");
  ASSERT_EQ(s.size(), 2U);
  EXPECT_EQ(s[1], (Sequence{3, 4, 5}));
  EXPECT_THROW((void)parse_sequences("0 1 x\n", "s.txt"), InputError);
  EXPECT_THROW((void)parse_sequences("0 1.5\n", "s.txt"), InputError);
  EXPECT_THROW((void)parse_sequences("\n# nothing\n", "s.txt"), InputError);
}

}  // namespace
}  // namespace onlinesurg::gesture

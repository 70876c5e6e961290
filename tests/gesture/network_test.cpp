#include "onlinesurg/gesture/network.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/gesture/jigsaws_synthetic.hpp"
#include "onlinesurg/gesture/spotting_study.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

DiagonalMixture gaussian(double mean, double var) {
  return {Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Constant(1, 1, mean),
          Eigen::MatrixXd::Constant(1, 1, var)};
}

/// Two left-right models (means -2, 0 and 2, 4) and a one-state model at 6.
GestureNetwork small_network() {
  Eigen::MatrixXd a(2, 2);
  a << 0.6, 0.4, 0, 1;
  const GaussianHmm m0(Eigen::Vector2d(1, 0), a, {gaussian(-2, 1), gaussian(0, 1)});
  const GaussianHmm m1(Eigen::Vector2d(1, 0), a, {gaussian(2, 1), gaussian(4, 1)});
  const GaussianHmm m2(Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Ones(1, 1), {gaussian(6, 2)});
  std::vector<NetworkModel> models = {left_right_network_model("A", m0, 3),
                                      left_right_network_model("B", m1, 2),
                                      ergodic_network_model("N", m2, 0.3)};
  Eigen::Matrix3d g;
  g << 0.2, 0.5, 0.3, 0.4, 0.1, 0.5, 0.6, 0.4, 0.0;
  Eigen::Vector3d start(0.5, 0.3, 0.2);
  return {models, g.array().log().matrix(), start.array().log().matrix()};
}

/// The compound HMM of a network written out explicitly (independent of the token passing).
GaussianHmm compound(const GestureNetwork& net) {
  std::vector<int> first;
  int n = 0;
  for (int m = 0; m < net.models(); ++m) {
    first.push_back(n);
    n += net.model(m).hmm.states();
  }
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  std::vector<DiagonalMixture> e;
  for (int m = 0; m < net.models(); ++m) {
    const GaussianHmm& h = net.model(m).hmm;
    for (int i = 0; i < h.states(); ++i) {
      pi[first[m] + i] = std::exp(net.log_start()[m]) * h.initial()[i];
      const double exit = std::exp(net.model(m).log_exit[i]);
      for (int j = 0; j < h.states(); ++j)
        a(first[m] + i, first[m] + j) = h.transition()(i, j) * (1 - exit);
      for (int b = 0; b < net.models(); ++b) {
        const GaussianHmm& hb = net.model(b).hmm;
        for (int j = 0; j < hb.states(); ++j) {
          a(first[m] + i, first[b] + j) +=
              exit * std::exp(net.log_grammar()(m, b)) * hb.initial()[j];
        }
      }
      e.push_back(h.emissions()[static_cast<std::size_t>(i)]);
    }
  }
  return {pi, a, e};
}

TEST(GestureNetwork, DecodeEqualsViterbiOfTheCompoundModel) {
  const GestureNetwork net = small_network();
  const GaussianHmm flat = compound(net);
  const std::vector<int> model_of = {0, 0, 1, 1, 2};
  Random rng(41);
  for (int trial = 0; trial < 20; ++trial) {
    ObservationMatrix o(10 + trial, 1);
    for (int t = 0; t < o.rows(); ++t) o(t, 0) = rng.uniform(-3, 7);
    const ViterbiResult v = flat.viterbi(o);
    const std::vector<NetworkSegment> segs = net.decode(o);
    // Expand the segments to a model per frame and compare with the compound path's models.
    std::vector<int> decoded(static_cast<std::size_t>(o.rows()), -1);
    int expect_start = 0;
    for (const NetworkSegment& s : segs) {
      EXPECT_EQ(s.start, expect_start);
      expect_start = s.end + 1;
      for (int f = s.start; f <= s.end; ++f) decoded[static_cast<std::size_t>(f)] = s.model;
    }
    EXPECT_EQ(expect_start, o.rows());
    for (std::size_t t = 0; t < decoded.size(); ++t) {
      EXPECT_EQ(decoded[t], model_of[static_cast<std::size_t>(v.path[t])]) << trial << " " << t;
    }
    // A new segment starts exactly where the compound path enters a model's first state from
    // another state (a model restart after its own exit also counts).
    NetworkDecoder d(net, true);
    for (int t = 0; t < o.rows(); ++t) d.step(o.row(t));
    EXPECT_NEAR(d.best().score, v.log_probability, 1e-9);
  }
}

TEST(GestureSpotter, ReportsAfterTheConfirmationLag) {
  // Null model at 0, one command: 3 frames at 5 then... the stream 0×20, 5×6, 0×20.
  const GaussianHmm null(Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Ones(1, 1), {gaussian(0, 1)});
  Eigen::MatrixXd a(2, 2);
  a << 0.5, 0.5, 0, 1;
  const GaussianHmm cmd(Eigen::Vector2d(1, 0), a, {gaussian(5, 1), gaussian(5, 1)});
  std::vector<NetworkModel> models = {ergodic_network_model("null", null, 0.01),
                                      left_right_network_model("C", cmd, 3)};
  Eigen::Matrix2d g;
  g << kNegInf, 0, 0, kNegInf;
  GestureSpotter spotter(GestureNetwork(models, g, Eigen::Vector2d(0, kNegInf)),
                         {.frame_s = 0.1, .confirm_s = 0.2, .max_delay_s = 0.5});
  ObservationMatrix o = ObservationMatrix::Zero(46, 1);
  o.block(20, 0, 6, 1).setConstant(5);
  const std::vector<SpottedCommand> r = spotter.run(o);
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].gesture, "C");
  EXPECT_EQ(r[0].start_frame, 20);
  EXPECT_EQ(r[0].end_frame, 25);
  EXPECT_EQ(r[0].detected_frame, 27);
  EXPECT_NEAR(r[0].delay_s, 0.2, 1e-12);
  // Nothing but manipulation: nothing reported.
  EXPECT_TRUE(spotter.run(ObservationMatrix::Zero(200, 1)).empty());
}

TEST(SpottingScore, MatchesByGestureOverlapAndDelay) {
  const std::vector<TrueCommand> truth = {{"G7", 30, 59}, {"G8", 300, 359}};
  // Feature frames of 3 lines: G7 reported at frame 21 (line 65, 0.2 s late), G8 too late
  // (frame 130 -> 2.4 s), a G9 nowhere near a command.
  const std::vector<SpottedCommand> reports = {
      {7, "G7", 10, 19, 21, 0.2}, {8, "G8", 100, 119, 130, 1.0}, {9, "G9", 200, 210, 213, 0.2}};
  const SpottingScore s = score_spotting(reports, truth, 3600 * 30);
  EXPECT_EQ(s.commands, 2U);
  EXPECT_EQ(s.detected, 1U);
  EXPECT_EQ(s.false_alarms, 2U);
  EXPECT_NEAR(s.mean_delay_s, (22 * 3 - 60) / 30.0, 1e-12);
  EXPECT_NEAR(s.manipulation_s, (3600 * 30 - 90) / 30.0, 1e-9);
}

TEST(GestureSpotter, TheStudysNetworkHasOneModelPerCommandAndTheNullModelAndIsDeterministic) {
  SpottingStudyOptions o;
  o.training_users = 1;
  o.demos_per_command = 3;
  const GestureNetwork a = train_spotting_network(o);
  ASSERT_EQ(a.models(), kSyntheticGestureCount - kSyntheticCommandFirst + 2);
  int commands = 0;
  for (int m = 0; m < a.models(); ++m) commands += a.model(m).command ? 1 : 0;
  EXPECT_EQ(commands, a.models() - 1) << "one null model";
  const GestureNetwork b = train_spotting_network(o);
  EXPECT_EQ(a.log_grammar(), b.log_grammar());
  for (int m = 0; m < a.models(); ++m) EXPECT_EQ(a.model(m).log_exit, b.model(m).log_exit);
  o.training_users = 0;
  EXPECT_THROW((void)train_spotting_network(o), InvalidArgument);
}

TEST(GestureSpotter, SyntheticStreamsMeetTheGoals) {
  const SpottingStudyResult r = run_spotting_study();
  std::printf(
      "commands %zu detected %zu (%.1f %%), false %zu in %.2f h (%.2f/h), delay mean %.3f "
      "max %.3f s, %.2f us/sample, training %.1f s\n",
      r.total.commands, r.total.detected, 100 * r.total.detection_rate(), r.total.false_alarms,
      r.total.manipulation_s / 3600, r.total.false_alarms_per_hour(), r.total.mean_delay_s,
      r.total.max_delay_s, 1e6 * r.seconds_per_sample, r.training_seconds);
  ASSERT_GE(r.total.commands, 60U);
  EXPECT_GE(r.total.manipulation_s, 0.8 * 3600);
  EXPECT_GE(r.total.detection_rate(), 0.95);
  EXPECT_LE(r.total.false_alarms_per_hour(), 1.0);
  EXPECT_LE(r.total.max_delay_s, 0.5 + 1e-9);
}

}  // namespace
}  // namespace onlinesurg::gesture

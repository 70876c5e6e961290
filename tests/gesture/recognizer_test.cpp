#include "onlinesurg/gesture/recognizer.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::gesture {
namespace {

std::vector<LabeledTrajectory> labeled(const std::vector<SyntheticDemo>& demos) {
  std::vector<LabeledTrajectory> out;
  for (const auto& d : demos) out.push_back({gesture_name(d.kind), d.trajectory});
  return out;
}

double path_length(const Trajectory& t, int hand) {
  double l = 0;
  for (std::size_t n = 1; n < t.size(); ++n) {
    l += (t.samples[n].instrument[static_cast<std::size_t>(hand)].position_mm -
          t.samples[n - 1].instrument[static_cast<std::size_t>(hand)].position_mm)
             .norm();
  }
  return l;
}

/// A recogniser trained once for the tests in this file (small: 10 teacher demos per class).
const RecognizerTrainingResult& trained() {
  static const RecognizerTrainingResult result =
      GestureRecognizer::train(labeled(synthesize_set({teacher_user(1)}, 10, true)));
  return result;
}

TEST(Synthetic, DeterministicForASeed) {
  const SyntheticUser u = random_user(7, "u");
  const Trajectory a = synthesize_demo(GestureKind::kSuture, u, 3);
  const Trajectory b = synthesize_demo(GestureKind::kSuture, u, 3);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_EQ(a.samples[n].instrument[kRight].position_mm,
              b.samples[n].instrument[kRight].position_mm);
    EXPECT_EQ(a.samples[n].time_s, b.samples[n].time_s);
  }
  const Trajectory c = synthesize_demo(GestureKind::kSuture, u, 4);
  EXPECT_NE(a.samples.back().instrument[kRight].position_mm,
            c.samples.back().instrument[kRight].position_mm);
  EXPECT_NO_THROW(check_trajectory(a, "synthetic"));
}

TEST(Synthetic, GesturesFollowTheDescriptionOfTheStudy) {
  const SyntheticUser teacher = teacher_user(3);
  for (int r = 0; r < 5; ++r) {
    const Trajectory retract = synthesize_demo(GestureKind::kRetract, teacher, r);
    EXPECT_GT(path_length(retract, kRight), 40.0);  // one long movement of the right hand
    // The resting hand only trembles: far less travel than the moving one.
    EXPECT_LT(path_length(retract, kLeft), 0.5 * path_length(retract, kRight));
    const Trajectory knot = synthesize_demo(GestureKind::kKnotTying, teacher, r);
    const double ratio = path_length(knot, kLeft) / path_length(knot, kRight);
    EXPECT_NEAR(ratio, 1.0, 0.25);  // symmetric, both hands
    const Trajectory measure = synthesize_demo(GestureKind::kMeasureDistance, teacher, r);
    auto distance = [&](std::size_t n) {
      return (measure.samples[n].instrument[kLeft].position_mm -
              measure.samples[n].instrument[kRight].position_mm)
          .norm();
    };
    double closest = 1e9;
    for (std::size_t n = 0; n < measure.size(); ++n) closest = std::min(closest, distance(n));
    EXPECT_LT(closest, 0.6 * distance(0));  // toward the other hand
    EXPECT_NEAR(distance(measure.size() - 1), distance(0), 0.25 * distance(0));  // and back
  }
  SyntheticUser lefty = teacher;
  lefty.left_handed = true;
  const Trajectory retract = synthesize_demo(GestureKind::kRetract, lefty, 0);
  EXPECT_GT(path_length(retract, kLeft), 2.0 * path_length(retract, kRight));
}

TEST(GestureRecognizer, RecognisesOtherUsersAndRejectsManipulation) {
  const GestureRecognizer& r = trained().recognizer;
  ASSERT_EQ(r.gestures().size(), 4U);
  ASSERT_TRUE(r.garbage().has_value());
  const auto test =
      labeled(synthesize_set({random_user(101, "a"), random_user(102, "b")}, 4, true));
  const ConfusionMatrix m = evaluate(r, test);
  EXPECT_EQ(m.total(), test.size());
  EXPECT_GE(m.gesture_accuracy(), 0.85);
  EXPECT_LE(m.null_false_command_rate(), 0.125);
}

TEST(GestureRecognizer, ResultCarriesContextAndModelLikelihoods) {
  const GestureRecognizer& r = trained().recognizer;
  const Trajectory demo = synthesize_demo(GestureKind::kKnotTying, random_user(5, "x"), 0);
  const RecognitionResult res = r.recognize(demo);
  ASSERT_EQ(res.log_likelihoods.size(), 4U);
  const Sequence o = r.symbols(demo);
  EXPECT_EQ(res.symbols, static_cast<int>(o.size()));
  for (std::size_t g = 0; g < 4; ++g) {
    EXPECT_DOUBLE_EQ(res.log_likelihoods[g], r.gestures()[g].hmm.log_likelihood(o));
  }
  const auto best = std::max_element(res.log_likelihoods.begin(), res.log_likelihoods.end());
  EXPECT_EQ(res.gesture_index, best - res.log_likelihoods.begin());
  EXPECT_EQ(res.end_position_mm[kLeft], demo.samples.back().instrument[kLeft].position_mm);
  EXPECT_EQ(res.end_position_mm[kRight], demo.samples.back().instrument[kRight].position_mm);
  EXPECT_EQ(res.end_time_s, demo.samples.back().time_s);
  EXPECT_NEAR(res.per_symbol, *best / res.symbols, 1e-12);
}

TEST(GestureRecognizer, JsonRoundTripGivesTheSameDecisions) {
  const GestureRecognizer& r = trained().recognizer;
  const nlohmann::json j = r.to_json();
  // Each gesture carries the bare HMM in its exact format.
  EXPECT_EQ(j["gestures"][0]["hmm"].size(), 5U);
  const GestureRecognizer back =
      GestureRecognizer::from_json(nlohmann::json::parse(j.dump()), "m.json");
  for (int k = 0; k < 5; ++k) {
    const Trajectory demo = synthesize_demo(static_cast<GestureKind>(k), random_user(9, "y"), 1);
    const RecognitionResult a = r.recognize(demo);
    const RecognitionResult b = back.recognize(demo);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.gesture, b.gesture);
    EXPECT_NEAR(a.per_symbol, b.per_symbol, 1e-9);
  }
  nlohmann::json broken = j;
  broken["gestures"][0]["hmm"]["symbols"] = 3;
  EXPECT_THROW((void)GestureRecognizer::from_json(broken, "m.json"), InputError);
  broken = j;
  broken.erase("codebook");
  EXPECT_THROW((void)GestureRecognizer::from_json(broken, "m.json"), InputError);
  EXPECT_THROW((void)GestureRecognizer::from_json(nlohmann::json::object(), "m.json"), InputError);
}

TEST(GestureRecognizer, StillInstrumentsAreTooShortAndBadInputThrows) {
  const GestureRecognizer& r = trained().recognizer;
  Trajectory still;
  for (int n = 0; n < 20; ++n) {
    TrajectorySample s;
    s.time_s = 0.1 * n;
    s.instrument[kLeft].position_mm = {-30, 80, 0};
    s.instrument[kRight].position_mm = {30, 80, 0};
    still.samples.push_back(s);
  }
  EXPECT_EQ(r.recognize(still).status, RecognitionStatus::kTooShort);
  EXPECT_THROW((void)r.recognize(Trajectory{}), InvalidArgument);
  EXPECT_THROW((void)evaluate(r, {{"wave", still}}), InvalidArgument);
  EXPECT_THROW((void)GestureRecognizer::train(
                   {{"null", synthesize_demo(GestureKind::kNull, teacher_user(), 0)}}),
               InvalidArgument);
  EXPECT_THROW((void)GestureRecognizer::train({{"retract", still}}), InvalidArgument);
  RecognizerOptions bad;
  bad.states = 0;
  EXPECT_THROW((void)GestureRecognizer::train({}, bad), InvalidArgument);
}

TEST(GestureRecognizer, EmbeddedDefaultModelLoadsAndRecognises) {
  const std::filesystem::path file =
      std::filesystem::path(ONLINESURG_DATA_DIR) / "gesture" / "default_model.json";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "no " << file;
  const GestureRecognizer r = GestureRecognizer::from_json(io::read_json(file), file.string());
  int correct = 0;
  for (int k = 0; k < kGestureKinds; ++k) {
    for (int rep = 0; rep < 3; ++rep) {
      const RecognitionResult res =
          r.recognize(synthesize_demo(static_cast<GestureKind>(k), random_user(55, "z"), rep));
      correct += res.recognized() && res.gesture == gesture_name(static_cast<GestureKind>(k));
    }
  }
  EXPECT_GE(correct, 10);  // of 12
}

TEST(Jigsaws, SegmentsBecomeLabelledDemonstrations) {
  Trajectory trial;
  for (int n = 0; n < 10; ++n) {
    TrajectorySample s;
    s.time_s = n / 30.0;
    s.instrument[kRight].position_mm = {static_cast<double>(n), 0, 0};
    trial.samples.push_back(s);
  }
  const auto parts = jigsaws_labeled_segments(trial, {{1, 4, "G1"}, {5, 10, "G3"}});
  ASSERT_EQ(parts.size(), 2U);
  EXPECT_EQ(parts[0].label, "G1");
  EXPECT_EQ(parts[0].trajectory.size(), 4U);
  EXPECT_EQ(parts[1].trajectory.samples.front().instrument[kRight].position_mm.x(), 4.0);
  EXPECT_EQ(parts[1].trajectory.size(), 6U);
  EXPECT_THROW((void)jigsaws_labeled_segments(trial, {{5, 11, "G2"}}), InvalidArgument);
}

TEST(ConfusionMatrix, RatesAndPicture) {
  ConfusionMatrix m;
  m.labels = {"a", "b"};
  m.counts = Eigen::MatrixXi::Zero(3, 3);
  m.counts << 8, 1, 1, 0, 10, 0, 1, 0, 9;
  EXPECT_NEAR(m.gesture_accuracy(), 18.0 / 20.0, 1e-12);
  EXPECT_NEAR(m.null_false_command_rate(), 0.1, 1e-12);
  const cv::Mat image = render_confusion_matrix(m, "test");
  EXPECT_EQ(image.type(), CV_8UC3);
  EXPECT_GT(image.cols, 3 * 90);
  EXPECT_GT(image.rows, 3 * 90);
}

}  // namespace
}  // namespace onlinesurg::gesture

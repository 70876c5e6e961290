#include "onlinesurg/gesture/recognizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::gesture {
namespace {
std::vector<LabeledTrajectory> labeled(const std::vector<SyntheticDemo>& demos) {
  std::vector<LabeledTrajectory> out;
  for (const auto& d : demos) out.push_back({to_string(d.kind), d.trajectory});
  return out;
}

/// A recogniser trained once for the tests in this file (small: 10 teacher demos per class).
const RecognizerTrainingResult& trained() {
  static const RecognizerTrainingResult result =
      GestureRecognizer::train(labeled(synthesize_set({teacher_user(1)}, 10, true)));
  return result;
}

/// Teacher demonstrations: `per_gesture` of each gesture and `nulls` of manipulation.
std::vector<LabeledTrajectory> teacher_demos(std::uint64_t seed, int per_gesture, int nulls) {
  std::vector<LabeledTrajectory> demos =
      labeled(synthesize_set({teacher_user(seed)}, per_gesture, false));
  for (int r = 0; r < nulls; ++r)
    demos.push_back({kNullLabel, synthesize_demo(GestureKind::kNull, teacher_user(seed), r)});
  return demos;
}

/// Options that calibrate the rejection threshold on 3 folds (quicker than 5) for target rate
/// `alpha`.
RecognizerOptions three_fold_options(double alpha) {
  RecognizerOptions o;
  o.calibration_folds = 3;
  o.null_false_command_rate = alpha;
  return o;
}

/// The message of the InputError from_json throws for `j`, or "" when it accepts it.
std::string model_error(const nlohmann::json& j) {
  try {
    (void)GestureRecognizer::from_json(j, "model.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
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

TEST(RejectionCalibration, ThresholdIsTheConformalBoundOfOutOfFoldNullScores) {
  const auto demos = teacher_demos(4, 6, 24);
  const RecognizerOptions o = three_fold_options(0.1);
  const RecognizerTrainingResult result = GestureRecognizer::train(demos, o);
  const RejectionCalibration& cal = result.summary.calibration;
  ASSERT_EQ(cal.folds, 3);
  // Independent reference: the same stratified folds done by hand, each fold an uncalibrated
  // recogniser trained without the held-out demonstrations.
  RecognizerOptions plain = o;
  plain.calibration_folds = 0;
  std::vector<double> reference;
  std::size_t gestures = 0;
  for (int k = 0; k < 3; ++k) {
    std::vector<LabeledTrajectory> train;
    std::vector<LabeledTrajectory> held_out;
    std::map<std::string, int> seen;
    for (const auto& d : demos) (seen[d.label]++ % 3 == k ? held_out : train).push_back(d);
    const GestureRecognizer model = GestureRecognizer::train(train, plain).recognizer;
    EXPECT_EQ(model.ratio_threshold(), 0.0);
    for (const auto& d : held_out) {
      const RecognitionResult r = model.recognize(d.trajectory);
      if (d.label != kNullLabel) {
        ++gestures;
      } else if (r.log_likelihood_ratio) {
        reference.push_back(*r.log_likelihood_ratio);
      }
    }
  }
  std::sort(reference.begin(), reference.end());
  ASSERT_EQ(cal.null_scores.size(), reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i)
    EXPECT_NEAR(cal.null_scores[i], reference[i], 1e-9);
  EXPECT_EQ(cal.heldout_gestures, gestures);
  // Split-conformal rank ceil((n+1)(1-alpha)) for n scores.
  const std::size_t n = reference.size();
  const auto rank = static_cast<std::size_t>(std::ceil((n + 1) * 0.9 - 1e-9));
  ASSERT_LE(rank, n);
  EXPECT_TRUE(cal.conformal_bound_holds);
  EXPECT_EQ(cal.rank, rank);
  EXPECT_DOUBLE_EQ(cal.threshold, std::max(0.0, reference[rank - 1]));
  EXPECT_DOUBLE_EQ(result.recognizer.ratio_threshold(), cal.threshold);
  // At most alpha of the held-out null scores reach the threshold (ties aside).
  EXPECT_LE(cal.heldout_nulls_accepted, n - rank + 1);
  // The decision is the likelihood-ratio test at that threshold.
  for (int k = 0; k <= kGestureKinds; ++k) {
    for (int rep = 0; rep < 3; ++rep) {
      const RecognitionResult r = result.recognizer.recognize(
          synthesize_demo(static_cast<GestureKind>(k), random_user(31, "w"), rep));
      if (r.status == RecognitionStatus::kTooShort) continue;
      ASSERT_TRUE(r.log_likelihood_ratio.has_value());
      const double best = *std::max_element(r.log_likelihoods.begin(), r.log_likelihoods.end());
      EXPECT_NEAR(*r.log_likelihood_ratio, best - *r.garbage_log_likelihood, 1e-9);
      EXPECT_EQ(r.recognized(),
                r.per_symbol >= r.threshold && *r.log_likelihood_ratio >= cal.threshold);
    }
  }
}

TEST(RejectionCalibration, SmallerTargetRateGivesAHigherThresholdAndFewScoresUseTheLargest) {
  const auto demos = teacher_demos(6, 5, 15);
  RecognizerOptions o = three_fold_options(0.4);
  const auto loose = GestureRecognizer::train(demos, o);
  o.null_false_command_rate = 0.01;  // needs n >= 99 scores for the conformal bound
  const auto strict = GestureRecognizer::train(demos, o);
  EXPECT_GE(strict.recognizer.ratio_threshold(), loose.recognizer.ratio_threshold());
  const RejectionCalibration& cal = strict.summary.calibration;
  EXPECT_FALSE(cal.conformal_bound_holds);
  ASSERT_FALSE(cal.null_scores.empty());
  EXPECT_EQ(cal.rank, cal.null_scores.size());
  EXPECT_DOUBLE_EQ(cal.threshold, std::max(0.0, cal.null_scores.back()));
  // Without null demonstrations there is no null model and nothing to calibrate.
  const auto no_null = GestureRecognizer::train(teacher_demos(6, 5, 0), o);
  EXPECT_FALSE(no_null.recognizer.garbage().has_value());
  EXPECT_EQ(no_null.summary.calibration.folds, 0);
  EXPECT_EQ(no_null.recognizer.ratio_threshold(), 0.0);
}

TEST(RejectionCalibration, RejectsInvalidOptionsAndVersionOneModels) {
  for (const double alpha : {0.0, 1.0, -0.1, std::nan("")}) {
    RecognizerOptions o;
    o.null_false_command_rate = alpha;
    EXPECT_FALSE(o.is_valid(nullptr)) << alpha;
  }
  for (const int folds : {1, -1, 51}) {
    RecognizerOptions o;
    o.calibration_folds = folds;
    EXPECT_FALSE(o.is_valid(nullptr)) << folds;
  }
  nlohmann::json j = trained().recognizer.to_json();
  EXPECT_EQ(j["version"], 2);
  j.erase("ratio_threshold");  // a version 1 file with a garbage model
  EXPECT_THROW((void)GestureRecognizer::from_json(j, "old.json"), InputError);
  j["ratio_threshold"] = "high";
  EXPECT_THROW((void)GestureRecognizer::from_json(j, "old.json"), InputError);
}

TEST(GestureRecognizer, ModelFilesWithUnknownVersionOrFractionalCountsAreRefused) {
  nlohmann::json j = trained().recognizer.to_json();
  j["version"] = 99;
  EXPECT_THROW((void)GestureRecognizer::from_json(j, "m.json"), InputError);
  j["version"] = 2;
  j["options"]["min_symbols"] = 7.5;  // was truncated to 7
  try {
    (void)GestureRecognizer::from_json(j, "m.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'min_symbols' must be an integer"), std::string::npos);
  }
  j["options"]["min_symbols"] = 3e10;  // wrapped before
  EXPECT_THROW((void)GestureRecognizer::from_json(j, "m.json"), InputError);
  j["format"] = 7;  // nlohmann's type_error escaped (exit 1) before
  EXPECT_THROW((void)GestureRecognizer::from_json(j, "m.json"), InputError);
}

TEST(GestureRecognizer, ModelFilesWithNonsenseAreRefused) {
  const nlohmann::json good = trained().recognizer.to_json();
  EXPECT_EQ(model_error(good), "");
  nlohmann::json j = good;
  j["version"] = 99;
  EXPECT_NE(model_error(j).find("version"), std::string::npos);
  j = good;
  j["options"]["min_symbols"] = 2e9;  // a float in JSON, and beyond any real gesture
  EXPECT_NE(model_error(j).find("min_symbols"), std::string::npos);
  j["options"]["min_symbols"] = 2000000000;
  EXPECT_NE(model_error(j).find("min_symbols"), std::string::npos);
  j = good;
  j["options"]["states"] = 4.5;
  EXPECT_NE(model_error(j).find("states"), std::string::npos);
  j = good;
  j["options"]["spacing_mm"] = 1e-300;
  EXPECT_NE(model_error(j).find("spacing_mm"), std::string::npos);
  j = good;
  j["normalizer"]["maximum"] = j["normalizer"]["minimum"];  // every feature maps to 0
  EXPECT_NE(model_error(j).find("normalizer"), std::string::npos);
  j = good;
  j["normalizer"]["maximum"][3] = j["normalizer"]["minimum"][3].get<double>() - 1.0;
  EXPECT_NE(model_error(j).find("normalizer feature 3"), std::string::npos);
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
      correct += res.recognized() && res.gesture == to_string(static_cast<GestureKind>(k));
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

// The picture of the matrix is drawn by the CLI (tools/plot); tests/cli/cli_outputs_test.sh checks
// it as a PNG of the expected size.
TEST(ConfusionMatrix, Rates) {
  ConfusionMatrix m;
  m.labels = {"a", "b"};
  m.counts = Eigen::MatrixXi::Zero(3, 3);
  m.counts << 8, 1, 1, 0, 10, 0, 1, 0, 9;
  EXPECT_NEAR(m.gesture_accuracy(), 18.0 / 20.0, 1e-12);
  EXPECT_NEAR(m.null_false_command_rate(), 0.1, 1e-12);
  EXPECT_EQ(m.total(), 30U);
}

}  // namespace
}  // namespace onlinesurg::gesture

#pragma once
/// The evaluation of the gesture recogniser as in the study of Sec. 4.2.3: train on one teacher's
/// demonstrations, test on other users, count a confusion matrix. `synthetic_study` is that
/// design on synthetic users (what `onlinesurg gesture eval` and bench/gesture/report.sh run);
/// `evaluate_study` scores any training and test sets (e.g. read from a folder).
///
/// Usage:
///   const gesture::StudyResult r = gesture::synthetic_study({.seed = 3});
///   std::printf("%.1f %%\n", 100 * r.confusion.gesture_accuracy());

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/gesture/synthetic.hpp"

namespace onlinesurg::gesture {

/// The synthetic study design: one teacher, `users` other users drawn from the population.
struct SyntheticStudyOptions {
  std::uint64_t seed = 1;  ///< default 1; seeds the teacher (seed) and user k (seed·1000 + k)
  int users = 10;          ///< default 10; other users, ≥ 0 (≥ 1 to evaluate)
  int teacher_demos = 25;  ///< default 25; teacher demonstrations per gesture, ≥ 1
  /// default 100; teacher demonstrations of ordinary manipulation (recorded manipulation is
  /// plentiful, unlike taught gestures), ≥ 0
  int teacher_null_demos = 100;
  int user_demos = 10;  ///< default 10; demonstrations per class (gestures and null) per user, ≥ 1
  /// default: the recogniser's defaults (the CLI seeds its codebook with `seed` too)
  RecognizerOptions recognizer{};

  /// All demonstrations the design makes (teacher and users).
  [[nodiscard]] std::uint64_t demonstrations() const;
  /// Also refuses more than kMaxSyntheticDemos demonstrations.
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// The demonstrations of the design, deterministic for the seed.
struct SyntheticStudySets {
  std::vector<SyntheticDemo> teacher;  ///< teacher_demos per gesture, then the null demos
  std::vector<SyntheticDemo> users;    ///< user_demos per class of user01, user02, ...
};
/// Synthesises the sets (users may be 0: the teacher only). Throws InvalidArgument for invalid
/// options.
[[nodiscard]] SyntheticStudySets synthesize_study(const SyntheticStudyOptions& options);

/// The labelled form of demonstrations (label = to_string of the kind).
[[nodiscard]] std::vector<LabeledTrajectory> labeled(const std::vector<SyntheticDemo>& demos);

/// A study read from a folder: the teacher's demonstrations train, every other user's test.
struct LabeledStudySets {
  std::vector<LabeledTrajectory> train;  ///< DIR/<teacher>/<label>/*.csv
  std::vector<LabeledTrajectory> test;   ///< DIR/<user>/<label>/*.csv of every other sub-folder
};
/// Reads a folder as written by `gesture synth` (write_synthetic_set). Throws InputError for an
/// unreadable folder or demonstration.
[[nodiscard]] LabeledStudySets read_study_folder(const std::filesystem::path& dir,
                                                 const std::string& teacher);

struct StudyResult {
  std::optional<RecognizerTrainingResult> training;  ///< unless a trained model was given
  ConfusionMatrix confusion;                         ///< over the test set
  double recognition_seconds = 0.0;                  ///< evaluate() over the test set
  /// mean recognition time of one test demonstration, ms (recognition_seconds with none)
  [[nodiscard]] double recognition_ms_mean() const;
};

/// Trains on `train` with `options` (or uses `model` when given) and recognises every
/// demonstration of `test`. Throws InvalidArgument for an empty training set without a model,
/// invalid options, or test labels the recogniser does not know. `progress` gets the training's
/// and then the evaluation's steps.
[[nodiscard]] StudyResult evaluate_study(const std::vector<LabeledTrajectory>& train,
                                         const std::vector<LabeledTrajectory>& test,
                                         const RecognizerOptions& options,
                                         const GestureRecognizer* model = nullptr,
                                         const ProgressCallback& progress = {});

/// The synthetic study: synthesize_study, then evaluate_study (training on the teacher unless
/// `model` is given, testing on the users). Throws InvalidArgument for invalid options or users 0.
[[nodiscard]] StudyResult synthetic_study(const SyntheticStudyOptions& options,
                                          const GestureRecognizer* model = nullptr,
                                          const ProgressCallback& progress = {});

/// {demonstrations, gestures: [{name, iterations, log_likelihood, threshold_per_symbol}],
/// garbage_model, ratio_threshold, calibration (null when not calibrated), skipped_null_
/// demonstrations, codebook_inertia, seconds}
[[nodiscard]] nlohmann::json to_json(const RecognizerTrainingResult& training);
/// {training (null with a given model), rows (true labels), columns (recognised, then
/// "rejected"), counts, gesture_accuracy, null_false_command_rate, test_demonstrations,
/// recognition_ms_mean}
[[nodiscard]] nlohmann::json to_json(const StudyResult& result);

}  // namespace onlinesurg::gesture

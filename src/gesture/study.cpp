#include "onlinesurg/gesture/study.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::gesture {
namespace {

/// The teacher's training set: `per_gesture` demonstrations of each gesture and `null_demos` of
/// ordinary manipulation.
std::vector<SyntheticDemo> teacher_set(std::uint64_t seed, int per_gesture, int null_demos) {
  const SyntheticUser teacher = teacher_user(seed);
  std::vector<SyntheticDemo> demos = synthesize_set({teacher}, per_gesture, false);
  for (int r = 0; r < null_demos; ++r)
    demos.push_back(
        {GestureKind::kNull, teacher.name, r, synthesize_demo(GestureKind::kNull, teacher, r)});
  return demos;
}

/// user01, user02, ... drawn from the population with seeds seed·1000 + k.
std::vector<SyntheticUser> study_users(std::uint64_t seed, int users) {
  std::vector<SyntheticUser> u;
  for (int k = 1; k <= users; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "user%02d", k);
    u.push_back(random_user(seed * 1000 + static_cast<std::uint64_t>(k), name));
  }
  return u;
}

nlohmann::json calibration_json(const RejectionCalibration& c) {
  if (c.folds == 0) return nullptr;
  return {{"folds", c.folds},
          {"null_scores", c.null_scores.size()},
          {"rank", c.rank},
          {"conformal_bound_holds", c.conformal_bound_holds},
          {"ratio_threshold", c.threshold},
          {"heldout_gestures", c.heldout_gestures},
          {"heldout_gestures_accepted", c.heldout_gestures_accepted},
          {"heldout_nulls_accepted", c.heldout_nulls_accepted}};
}

}  // namespace

std::uint64_t SyntheticStudyOptions::demonstrations() const {
  const auto count = [](int v) { return static_cast<std::uint64_t>(std::max(v, 0)); };
  return count(teacher_demos) * kGestureKinds + count(teacher_null_demos) +
         count(users) * count(user_demos) * (kGestureKinds + 1);
}

bool SyntheticStudyOptions::is_valid(std::string* why) const {
  const auto fail = [why](std::string message) {
    if (why != nullptr) *why = std::move(message);
    return false;
  };
  if (users < 0 || teacher_demos < 1 || user_demos < 1 || teacher_null_demos < 0)
    return fail(
        "users and teacher_null_demos must be >= 0, teacher_demos and user_demos >= 1, got " +
        detail::concat(users, ", ", teacher_null_demos, ", ", teacher_demos, ", ", user_demos));
  if (demonstrations() > kMaxSyntheticDemos)
    return fail(detail::concat(
        demonstrations(),
        " synthetic demonstrations exceed the limit kMaxSyntheticDemos = ", kMaxSyntheticDemos));
  std::string reason;
  if (!recognizer.is_valid(&reason)) return fail("recognizer: " + reason);
  return true;
}

SyntheticStudySets synthesize_study(const SyntheticStudyOptions& options) {
  std::string why;
  check_argument(options.is_valid(&why), "SyntheticStudyOptions: ", why);
  SyntheticStudySets sets;
  sets.teacher = teacher_set(options.seed, options.teacher_demos, options.teacher_null_demos);
  if (options.users > 0)
    sets.users = synthesize_set(study_users(options.seed, options.users), options.user_demos, true);
  return sets;
}

std::vector<LabeledTrajectory> labeled(const std::vector<SyntheticDemo>& demos) {
  std::vector<LabeledTrajectory> out;
  out.reserve(demos.size());
  for (const auto& d : demos) out.push_back({to_string(d.kind), d.trajectory});
  return out;
}

LabeledStudySets read_study_folder(const std::filesystem::path& dir, const std::string& teacher) {
  LabeledStudySets sets;
  std::error_code ec;
  for (const auto& entry : io::list_folder(dir)) {
    if (!entry.is_directory(ec)) continue;
    auto demos = read_labeled_directory(entry.path());
    auto& into = entry.path().filename() == teacher ? sets.train : sets.test;
    into.insert(into.end(), demos.begin(), demos.end());
  }
  return sets;
}

double StudyResult::recognition_ms_mean() const {
  return 1e3 * recognition_seconds /
         static_cast<double>(std::max<std::size_t>(1, confusion.total()));
}

StudyResult evaluate_study(const std::vector<LabeledTrajectory>& train,
                           const std::vector<LabeledTrajectory>& test,
                           const RecognizerOptions& options, const GestureRecognizer* model,
                           const ProgressCallback& progress) {
  StudyResult r;
  GestureRecognizer recognizer;
  if (model == nullptr) {
    check_argument(!train.empty(), "evaluate_study: no training demonstrations (and no model)");
    r.training = GestureRecognizer::train(train, options, progress);
    recognizer = r.training->recognizer;
  } else {
    recognizer = *model;
  }
  Stopwatch watch;
  r.confusion = evaluate(recognizer, test, progress);
  r.recognition_seconds = watch.seconds();
  return r;
}

StudyResult synthetic_study(const SyntheticStudyOptions& options, const GestureRecognizer* model,
                            const ProgressCallback& progress) {
  check_argument(options.users >= 1, "synthetic_study: users must be >= 1, got ", options.users);
  const SyntheticStudySets sets = synthesize_study(options);
  return evaluate_study(labeled(sets.teacher), labeled(sets.users), options.recognizer, model,
                        progress);
}

nlohmann::json to_json(const RecognizerTrainingResult& r) {
  nlohmann::json g = nlohmann::json::array();
  for (std::size_t k = 0; k < r.summary.gestures.size(); ++k) {
    g.push_back({{"name", r.recognizer.gestures()[k].name},
                 {"iterations", r.summary.gestures[k].iterations},
                 {"log_likelihood", r.summary.gestures[k].final_log_likelihood},
                 {"threshold_per_symbol", r.recognizer.gestures()[k].threshold_per_symbol}});
  }
  return {{"demonstrations", r.summary.demonstrations},
          {"gestures", g},
          {"garbage_model", r.recognizer.garbage().has_value()},
          {"ratio_threshold", r.recognizer.ratio_threshold()},
          {"calibration", calibration_json(r.summary.calibration)},
          {"skipped_null_demonstrations", r.summary.skipped_null_demonstrations},
          {"codebook_inertia", r.summary.codebook.inertia},
          {"seconds", r.summary.seconds}};
}

nlohmann::json to_json(const StudyResult& r) {
  const ConfusionMatrix& m = r.confusion;
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.counts.rows(); ++i) {
    std::vector<int> row(static_cast<std::size_t>(m.counts.cols()));
    for (Eigen::Index c = 0; c < m.counts.cols(); ++c)
      row[static_cast<std::size_t>(c)] = m.counts(i, c);
    rows.push_back(row);
  }
  std::vector<std::string> columns = m.labels;
  columns.push_back("rejected");
  std::vector<std::string> row_labels = m.labels;
  row_labels.push_back(kNullLabel);
  return {{"training", r.training ? to_json(*r.training) : nlohmann::json(nullptr)},
          {"rows", row_labels},
          {"columns", columns},
          {"counts", rows},
          {"gesture_accuracy", m.gesture_accuracy()},
          {"null_false_command_rate", m.null_false_command_rate()},
          {"test_demonstrations", m.total()},
          {"recognition_ms_mean", r.recognition_ms_mean()}};
}

}  // namespace onlinesurg::gesture

/// `hmm score|viterbi|train` and `gesture synth|train|recognize|eval|jigsaws`: the gesture
/// component on the command line (dissertation Sec. 4.2).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "plot.hpp"

namespace onlinesurg::cli {
namespace {

namespace fs = std::filesystem;
using namespace onlinesurg::gesture;

/// `hmm score|viterbi|train`: files and, for train, the library's BaumWelchOptions.
struct HmmArgs {
  std::string model;
  std::string sequences;
  std::string output;
  BaumWelchOptions training;
};

DiscreteHmm load_hmm(const std::string& path) {
  return DiscreteHmm::from_json(io::read_json(path), path);
}

std::vector<Sequence> load_sequences(const std::string& path, const DiscreteHmm& model) {
  std::vector<Sequence> s = parse_sequences(io::read_file(path), path);
  for (std::size_t k = 0; k < s.size(); ++k) {
    try {
      model.check_sequence(s[k]);
    } catch (const InvalidArgument& e) {
      throw InputError(path, detail::concat("sequence ", k + 1, ": ", e.what()));
    }
  }
  return s;
}

void run_hmm_score(const Context& context, const HmmArgs& args) {
  const DiscreteHmm model = load_hmm(args.model);
  const auto sequences = load_sequences(args.sequences, model);
  nlohmann::json lines = nlohmann::json::array();
  std::vector<double> ll;
  for (const auto& s : sequences) {
    ll.push_back(model.log_likelihood(s));
    lines.push_back({{"length", s.size()},
                     {"log_likelihood", std::isfinite(ll.back()) ? nlohmann::json(ll.back())
                                                                 : nlohmann::json(nullptr)}});
  }
  emit(context, {{"model", args.model}, {"sequences", lines}}, [&] {
    for (const double v : ll) std::printf("%.10g\n", v);
  });
}

void run_hmm_viterbi(const Context& context, const HmmArgs& args) {
  const DiscreteHmm model = load_hmm(args.model);
  const auto sequences = load_sequences(args.sequences, model);
  nlohmann::json lines = nlohmann::json::array();
  std::vector<ViterbiResult> results;
  for (const auto& s : sequences) {
    results.push_back(model.viterbi(s));
    const auto& v = results.back();
    lines.push_back(
        {{"log_probability", std::isfinite(v.log_probability) ? nlohmann::json(v.log_probability)
                                                              : nlohmann::json(nullptr)},
         {"path", v.path}});
  }
  emit(context, {{"model", args.model}, {"sequences", lines}}, [&] {
    for (const auto& v : results) {
      std::printf("%.10g", v.log_probability);
      for (const int q : v.path) std::printf(" %d", q);
      std::printf("\n");
    }
  });
}

void run_hmm_train(const Context& context, const HmmArgs& args) {
  check_output_is_not_input(args.output, {args.model, args.sequences});
  const DiscreteHmm model = load_hmm(args.model);
  const auto sequences = load_sequences(args.sequences, model);
  const BaumWelchResult r = baum_welch(model, sequences, args.training, progress_bar(context));
  if (r.summary.status == BaumWelchStatus::kNoUsableData)
    throw std::runtime_error(r.summary.message);
  io::write_json(args.output, r.model.to_json());
  emit(context,
       {{"output", args.output},
        {"status", to_string(r.summary.status)},
        {"iterations", r.summary.iterations},
        {"initial_log_likelihood", r.summary.initial_log_likelihood},
        {"final_log_likelihood", r.summary.final_log_likelihood},
        {"skipped_sequences", r.summary.skipped_sequences},
        {"seconds", r.summary.seconds}},
       [&] {
         std::printf(
             "%s after %d iterations: ln P %.6g -> %.6g (%zu sequences, %zu skipped)\nwrote %s\n",
             to_string(r.summary.status), r.summary.iterations, r.summary.initial_log_likelihood,
             r.summary.final_log_likelihood, sequences.size(), r.summary.skipped_sequences,
             args.output.c_str());
       });
}

struct SynthArgs {
  std::string output;
  std::uint64_t seed = 1;
  int users = 10;
  int teacher_demos = 25;
  int teacher_null_demos = 100;
  int user_demos = 10;
};

/// Refuses a synthetic study larger than kMaxSyntheticDemos before anything is allocated.
void check_synthetic_size(int users, int user_demos, int teacher_demos, int teacher_null_demos) {
  const auto count = [](int v) { return static_cast<std::uint64_t>(std::max(v, 0)); };
  const std::uint64_t total = count(teacher_demos) * kGestureKinds + count(teacher_null_demos) +
                              count(users) * count(user_demos) * (kGestureKinds + 1);
  check_argument(total <= kMaxSyntheticDemos, total,
                 " synthetic demonstrations (--teacher-demos x ", kGestureKinds,
                 " + --teacher-null-demos + --users x --user-demos x ", kGestureKinds + 1,
                 ") exceed the limit kMaxSyntheticDemos = ", kMaxSyntheticDemos);
}

void run_synth(const Context& context, const SynthArgs& a) {
  check_argument(
      a.users >= 0 && a.teacher_demos >= 1 && a.user_demos >= 1 && a.teacher_null_demos >= 0,
      "--users and --teacher-null-demos must be >= 0, --teacher-demos and --user-demos "
      ">= 1");
  check_synthetic_size(a.users, a.user_demos, a.teacher_demos, a.teacher_null_demos);
  // One set; demonstrations of a larger previous run into the same folder are removed.
  OutputSet set(a.output, "gesture-synth", "");
  const SyntheticStudySets sets = synthesize_study({.seed = a.seed,
                                                    .users = a.users,
                                                    .teacher_demos = a.teacher_demos,
                                                    .teacher_null_demos = a.teacher_null_demos,
                                                    .user_demos = a.user_demos});
  std::size_t files = write_synthetic_set(set.staging_folder(), sets.teacher);
  if (!sets.users.empty()) files += write_synthetic_set(set.staging_folder(), sets.users);
  set.commit(OutputGuard{});
  emit(context, {{"output", a.output}, {"files", files}, {"seed", a.seed}}, [&] {
    if (a.users > 0) {
      std::printf(
          "wrote %zu demonstrations to %s (teacher/ and user01..user%02d/, each "
          "<gesture>/NNN.csv)\n",
          files, a.output.c_str(), a.users);
    } else {
      std::printf("wrote %zu demonstrations to %s (teacher/<gesture>/NNN.csv)\n", files,
                  a.output.c_str());
    }
  });
}

/// `gesture train` (and the training half of `gesture eval`): the library's RecognizerOptions.
struct TrainArgs {
  std::string input;
  std::string output;
  RecognizerOptions options;
  /// --seed: of the codebook and, in `gesture eval` without DIR, of the synthetic study.
  std::uint64_t seed = RecognizerOptions{}.codebook.seed;
};

/// The options of TrainArgs by the RecognizerOptions fields they set (for is_valid's reasons).
const std::vector<std::pair<std::string_view, std::string_view>> kTrainOptionOfField = {
    {"spacing_mm", "--spacing"},
    {"size", "--symbols"},
    {"probability_floor", "--floor"},
    {"garbage_states", "--null-states"},
    {"states", "--states"},
    {"threshold_sigma", "--threshold-sigma"},
    {"null_false_command_rate", "--null-rate"},
    {"calibration_folds", "--calibration-folds"}};

RecognizerOptions recognizer_options(const TrainArgs& a) {
  RecognizerOptions o = a.options;
  o.codebook.seed = a.seed;
  require_valid(o, kTrainOptionOfField);
  return o;
}

void print_calibration(const RecognizerTrainingResult& r) {
  const RejectionCalibration& c = r.summary.calibration;
  if (c.folds == 0) return;
  std::printf(
      "  null model: likelihood-ratio threshold %.3f nats (%d-fold cross-validation: order "
      "statistic %zu of %zu held-out manipulation scores%s; %zu of %zu held-out gestures "
      "accepted)\n",
      c.threshold, c.folds, c.rank, c.null_scores.size(),
      c.conformal_bound_holds ? "" : ", too few for the conformal bound: the largest",
      c.heldout_gestures_accepted, c.heldout_gestures);
}

/// Registers the sub-folders of `folder` (labels of a training folder, users of an evaluation
/// folder) as input folders: every file below them is read. Files directly in `folder` are not
/// read, so a model or picture may be written there.
OutputGuard subfolder_inputs(const fs::path& folder) {
  OutputGuard guard;
  guard.read(folder);
  std::error_code ec;
  for (const auto& entry : io::list_folder(folder))
    if (entry.is_directory(ec)) guard.read_tree(entry.path());
  return guard;
}

void run_train(const Context& context, const TrainArgs& a) {
  subfolder_inputs(a.input).check(a.output);
  const auto demos = read_labeled_directory(a.input);
  const RecognizerTrainingResult r =
      GestureRecognizer::train(demos, recognizer_options(a), progress_bar(context));
  io::write_json(a.output, r.recognizer.to_json());
  nlohmann::json summary = to_json(r);
  summary["output"] = a.output;
  emit(context, summary, [&] {
    std::printf("trained %zu gesture models on %zu demonstrations in %.2f s%s\n",
                r.recognizer.gestures().size(), demos.size(), r.summary.seconds,
                r.recognizer.garbage() ? " (+ null-class model)" : "");
    for (const auto& g : r.recognizer.gestures()) {
      std::printf("  %-18s threshold %.3f nats/symbol\n", g.name.c_str(), g.threshold_per_symbol);
    }
    print_calibration(r);
    std::printf("wrote %s\n", a.output.c_str());
  });
}

/// The confusion matrix as a heat map: row-normalised shades (correct cells to green, errors to
/// red), counts in the cells. `null_class` false (data without one, e.g. JIGSAWS): no null row,
/// the last column is "none" (no prediction) and the caption gives the accuracy only.
cv::Mat confusion_picture(const ConfusionMatrix& m, const std::string& title,
                          bool null_class = true) {
  const auto n = static_cast<int>(m.counts.rows());
  const int shown_rows = null_class ? n : n - 1;
  char caption[160];
  if (null_class) {
    std::snprintf(caption, sizeof caption,
                  "gesture accuracy %.1f %%   null taken for a command %.1f %%",
                  100 * m.gesture_accuracy(), 100 * m.null_false_command_rate());
  } else {
    std::snprintf(caption, sizeof caption, "accuracy %.1f %% of %d", 100 * m.gesture_accuracy(),
                  static_cast<int>(m.counts.topRows(shown_rows).sum()));
  }
  plot::HeatMap map{.title = title,
                    .subtitle = "rows: true class, columns: recognised",
                    .caption = caption,
                    .row_labels = m.labels,
                    .column_labels = m.labels,
                    .shade = Eigen::MatrixXd(shown_rows, n)};
  map.column_labels.push_back(null_class ? "rejected" : "none");
  if (null_class) map.row_labels.push_back(kNullLabel);
  for (int r = 0; r < shown_rows; ++r) {
    const double total = std::max(1, m.counts.row(r).sum());
    map.text.emplace_back(), map.colour.emplace_back();
    for (int c = 0; c < n; ++c) {
      const bool correct = r == c || (r == n - 1 && c == n - 1);
      map.shade(r, c) = m.counts(r, c) / total;
      map.text.back().push_back(std::to_string(m.counts(r, c)));
      map.colour.back().push_back(correct ? plot::Colour{100, 200, 100}
                                          : plot::Colour{255, 55, 55});
    }
  }
  return plot::heat_map(map);
}

struct RecognizeArgs {
  std::string model;
  std::vector<std::string> demos;
};

GestureRecognizer load_recognizer(const std::string& path) {
  const std::string file = path.empty() ? data_file("gesture/default_model.json").string() : path;
  return GestureRecognizer::from_json(io::read_json(file), file);
}

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void run_recognize(const Context& context, const RecognizeArgs& a) {
  const GestureRecognizer recognizer = load_recognizer(a.model);
  nlohmann::json results = nlohmann::json::array();
  std::vector<RecognitionResult> rs;
  for (const auto& path : a.demos) {
    rs.push_back(recognizer.recognize(read_trajectory_csv(path)));
    const auto& r = rs.back();
    nlohmann::json ll = nlohmann::json::object();
    for (std::size_t g = 0; g < r.log_likelihoods.size(); ++g)
      ll[recognizer.gestures()[g].name] = r.log_likelihoods[g];
    results.push_back(
        {{"file", path},
         {"status", to_string(r.status)},
         {"gesture", r.recognized() ? nlohmann::json(r.gesture) : nlohmann::json(nullptr)},
         {"best_match", r.gesture},
         {"symbols", r.symbols},
         {"per_symbol", r.per_symbol},
         {"threshold", r.threshold},
         {"log_likelihoods", ll},
         {"end_position_left_mm", vec_json(r.end_position_mm[kLeft])},
         {"end_position_right_mm", vec_json(r.end_position_mm[kRight])},
         {"end_time_s", r.end_time_s}});
  }
  emit(context, {{"results", results}}, [&] {
    for (std::size_t k = 0; k < rs.size(); ++k) {
      const auto& r = rs[k];
      std::printf("%s: %s", a.demos[k].c_str(),
                  r.recognized() ? r.gesture.c_str() : to_string(r.status));
      if (!r.recognized() && !r.gesture.empty()) std::printf(" (closest %s)", r.gesture.c_str());
      std::printf(
          "  [%d symbols, %.3f nats/symbol, threshold %.3f]  end left (%.1f, %.1f, %.1f) right "
          "(%.1f, %.1f, %.1f) mm\n",
          r.symbols, r.per_symbol, r.threshold, r.end_position_mm[0].x(), r.end_position_mm[0].y(),
          r.end_position_mm[0].z(), r.end_position_mm[1].x(), r.end_position_mm[1].y(),
          r.end_position_mm[1].z());
    }
  });
}

struct EvalArgs {
  std::string input;
  std::string model;
  std::string png;
  std::string teacher = "teacher";
  TrainArgs train;
  int users = 10;
  int teacher_demos = 25;
  int teacher_null_demos = 100;
  int user_demos = 10;
};

/// The human form of `gesture eval`: the confusion matrix and the goals.
void print_study(const StudyResult& r, const nlohmann::json& result) {
  const ConfusionMatrix& m = r.confusion;
  const auto cols = result["columns"].get<std::vector<std::string>>();
  const auto row_labels = result["rows"].get<std::vector<std::string>>();
  std::printf("Confusion matrix (%s; rows true, columns recognised)\n%-18s",
              result["source"].get<std::string>().c_str(), "");
  for (const auto& c : cols) std::printf(" %12.12s", c.c_str());
  std::printf("\n");
  for (Eigen::Index row = 0; row < m.counts.rows(); ++row) {
    std::printf("%-18s", row_labels[static_cast<std::size_t>(row)].c_str());
    for (Eigen::Index c = 0; c < m.counts.cols(); ++c) std::printf(" %12d", m.counts(row, c));
    std::printf("\n");
  }
  std::printf(
      "gesture accuracy %.1f %% (goal >= 95 %%), null taken for a command %.1f %% (goal <= "
      "2 %%)\n",
      100 * m.gesture_accuracy(), 100 * m.null_false_command_rate());
  if (r.training) print_calibration(*r.training);
  if (!result["png"].is_null()) std::printf("wrote %s\n", result["png"].get<std::string>().c_str());
}

void run_eval(const Context& context, const EvalArgs& a) {
  if (!a.input.empty()) {
    OutputGuard guard = subfolder_inputs(a.input);
    guard.read(a.model);
    if (!a.png.empty()) guard.check(a.png);
  } else if (!a.png.empty()) {
    check_output_is_not_input(a.png, {a.model});
  }
  std::optional<GestureRecognizer> model;
  if (!a.model.empty()) model = load_recognizer(a.model);
  const GestureRecognizer* given = model ? &*model : nullptr;
  StudyResult r;
  std::string source;
  if (a.input.empty()) {
    check_argument(
        a.users >= 1 && a.teacher_demos >= 1 && a.user_demos >= 1 && a.teacher_null_demos >= 0,
        "--users, --teacher-demos and --user-demos must be >= 1, --teacher-null-demos "
        ">= 0");
    check_synthetic_size(a.users, a.user_demos, a.teacher_demos, a.teacher_null_demos);
    r = synthetic_study({.seed = a.train.seed,
                         .users = a.users,
                         .teacher_demos = a.teacher_demos,
                         .teacher_null_demos = a.teacher_null_demos,
                         .user_demos = a.user_demos,
                         .recognizer = recognizer_options(a.train)},
                        given, progress_bar(context));
    source = detail::concat("synthetic, seed ", a.train.seed);
  } else {
    const LabeledStudySets sets = read_study_folder(a.input, a.teacher);
    check_argument(!sets.test.empty(), "eval: ", a.input, " has no user folders besides '",
                   a.teacher, "'");
    check_argument(given != nullptr || !sets.train.empty(), "eval: no '", a.teacher,
                   "' folder to train on (or pass --model)");
    r = evaluate_study(sets.train, sets.test, recognizer_options(a.train), given,
                       progress_bar(context));
    source = a.input;
  }
  if (!a.png.empty()) {
    io::write_image(a.png, confusion_picture(r.confusion, "Gesture commands: " + source));
  }
  nlohmann::json result = to_json(r);
  result["source"] = source;
  result["png"] = a.png.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.png);
  emit(context, result, [&] { print_study(r, result); });
}

struct JigsawsArgs {
  std::string input;
  std::string task = "Suturing";
  std::string png;
  std::string method = "kinematic";
  std::string normalization = "trial";
  JigsawsEvaluationOptions options;
  JigsawsKinematicOptions kinematic;
};

nlohmann::json confusion_json(const ConfusionMatrix& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < m.counts.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < m.counts.cols(); ++c) row.push_back(m.counts(r, c));
    rows.push_back(row);
  }
  return {{"labels", m.labels}, {"columns_after_labels", {"rejected"}}, {"counts", rows}};
}

nlohmann::json path_users_json(const JigsawsEvaluation& e) {
  nlohmann::json users = nlohmann::json::array();
  for (const JigsawsUserResult& u : e.users) {
    users.push_back({{"user", u.user},
                     {"segments", u.segments},
                     {"correct_segments", u.correct_segments},
                     {"segment_accuracy", u.segment_accuracy()},
                     {"frames", u.frames},
                     {"correct_frames", u.correct_frames},
                     {"frame_accuracy", u.frame_accuracy()},
                     {"unseen_label_segments", u.unseen_label_segments},
                     {"too_short_segments", u.too_short_segments},
                     {"training_segments", u.training_segments},
                     {"skipped_training_segments", u.skipped_training_segments},
                     {"unsegmented_frames", nullptr},
                     {"unsegmented_correct_frames", nullptr},
                     {"unsegmented_frame_accuracy", nullptr},
                     {"decimation", nullptr},
                     {"cv_frame_accuracy", nullptr}});
  }
  return users;
}

nlohmann::json kinematic_users_json(const JigsawsKinematicEvaluation& e) {
  nlohmann::json users = nlohmann::json::array();
  for (const JigsawsKinematicUserResult& u : e.users) {
    users.push_back({{"user", u.user},
                     {"segments", u.given.segments},
                     {"correct_segments", u.given.correct_segments},
                     {"segment_accuracy", u.given.segment_accuracy()},
                     {"frames", u.given.frames},
                     {"correct_frames", u.given.correct_frames},
                     {"frame_accuracy", u.given.frame_accuracy()},
                     {"unseen_label_segments", u.unseen_label_segments},
                     {"too_short_segments", u.too_short_segments},
                     {"training_segments", u.training_segments},
                     {"skipped_training_segments", 0},
                     {"unsegmented_frames", u.unsegmented.frames},
                     {"unsegmented_correct_frames", u.unsegmented.correct_frames},
                     {"unsegmented_frame_accuracy", u.unsegmented.frame_accuracy()},
                     {"decimation", u.decimation},
                     {"cv_frame_accuracy", u.cv_frame_accuracy}});
  }
  return users;
}

/// The method-independent part of the JSON report.
nlohmann::json jigsaws_json(const JigsawsArgs& a, const JigsawsDataset& data) {
  return {{"input", a.input},
          {"task", a.task},
          {"method", a.method},
          {"trials", data.trials.size()},
          {"kinematics_without_transcription", data.kinematics_without_transcription},
          {"transcription_without_kinematics", data.transcription_without_kinematics},
          {"reference",
           {{"frame_accuracy", kJigsawsPublishedFrameAccuracy},
            {"source", "Ahmidi et al. 2017, HMM-based methods, leave-one-user-out"},
            {"measured_here", false},
            {"note",
             "published value for recognition with segmentation of the unsegmented stream "
             "(compare mean_unsegmented_frame_accuracy); mean_frame_accuracy classifies the "
             "transcribed segments"}}},
          {"png", a.png.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.png)}};
}

void print_jigsaws(const JigsawsArgs& a, const nlohmann::json& r) {
  std::printf(
      "JIGSAWS %s, leave-one-user-out, method %s (%zu trials, %zu users, %zu labels; %zu "
      "kinematics files without transcription skipped)\n",
      a.task.c_str(), a.method.c_str(), r["trials"].get<std::size_t>(), r["users"].size(),
      r["labels"].size(), r["kinematics_without_transcription"].get<std::size_t>());
  std::printf("%-6s %9s %12s %9s %12s %12s %7s %10s\n", "user", "segments", "segment acc", "frames",
              "frame acc", "unsegmented", "unseen", "too short");
  for (const auto& u : r["users"]) {
    const std::string unseg =
        u["unsegmented_frame_accuracy"].is_null()
            ? "-"
            : detail::concat(std::round(1000 * u["unsegmented_frame_accuracy"].get<double>()) / 10,
                             "%");
    std::printf(
        "%-6s %9zu %11.1f%% %9zu %11.1f%% %12s %7zu %10zu\n", u["user"].get<std::string>().c_str(),
        u["segments"].get<std::size_t>(), 100 * u["segment_accuracy"].get<double>(),
        u["frames"].get<std::size_t>(), 100 * u["frame_accuracy"].get<double>(), unseg.c_str(),
        u["unseen_label_segments"].get<std::size_t>(), u["too_short_segments"].get<std::size_t>());
  }
  std::printf("mean over users, given segments: segment accuracy %.1f %%, frame-wise %.1f %%\n",
              100 * r["mean_segment_accuracy"].get<double>(),
              100 * r["mean_frame_accuracy"].get<double>());
  if (!r["mean_unsegmented_frame_accuracy"].is_null()) {
    std::printf("mean over users, unsegmented stream: frame-wise %.1f %%\n",
                100 * r["mean_unsegmented_frame_accuracy"].get<double>());
  }
  std::printf(
      "literature reference, not measured here: ~%.0f %% frame-wise (HMM-based methods, "
      "LOUO, Ahmidi et al. 2017; recognition with segmentation of the unsegmented stream)\n",
      100 * kJigsawsPublishedFrameAccuracy);
  if (!a.png.empty()) std::printf("wrote %s\n", a.png.c_str());
}

void run_jigsaws(const Context& context, const JigsawsArgs& a) {
  if (!a.png.empty()) {
    OutputGuard guard;  // the task folder's trials and transcriptions are read
    guard.read_tree(fs::path(a.input) / "kinematics");
    guard.read_tree(fs::path(a.input) / "transcriptions");
    guard.check(a.png);
  }
  const JigsawsDataset data = read_jigsaws_task(a.input, a.task);
  nlohmann::json r = jigsaws_json(a, data);
  ConfusionMatrix picture;
  if (a.method == "path") {
    const JigsawsEvaluation e = evaluate_jigsaws_louo(data, a.options, progress_bar(context));
    picture = e.confusion;
    r["labels"] = e.confusion.labels;
    r["users"] = path_users_json(e);
    r["mean_segment_accuracy"] = e.mean_segment_accuracy();
    r["mean_frame_accuracy"] = e.mean_frame_accuracy();
    r["pooled_frame_accuracy"] = e.pooled_frame_accuracy();
    r["mean_unsegmented_frame_accuracy"] = nullptr;
    r["confusion"] = {{"given_segments", confusion_json(e.confusion)}, {"unsegmented", nullptr}};
    r["seconds"] = e.seconds;
  } else {
    JigsawsKinematicOptions o = a.kinematic;
    o.normalization = a.normalization == "user" ? KinematicNormalization::kPerUser
                                                : KinematicNormalization::kPerTrial;
    const JigsawsKinematicEvaluation e =
        evaluate_jigsaws_kinematic_louo(data, o, progress_bar(context));
    picture = e.given_confusion;
    const auto& c = e.given_confusion.counts;
    r["labels"] = e.given_confusion.labels;
    r["users"] = kinematic_users_json(e);
    r["mean_segment_accuracy"] = e.mean_given_segment_accuracy();
    r["mean_frame_accuracy"] = e.mean_given_frame_accuracy();
    r["pooled_frame_accuracy"] =
        c.sum() > 0 ? static_cast<double>(c.diagonal().sum()) / c.sum() : 0.0;
    r["mean_unsegmented_frame_accuracy"] = e.mean_unsegmented_frame_accuracy();
    r["confusion"] = {{"given_segments", confusion_json(e.given_confusion)},
                      {"unsegmented", confusion_json(e.unsegmented_confusion)}};
    r["seconds"] = e.seconds;
  }
  if (!a.png.empty()) {
    io::write_image(
        a.png, confusion_picture(
                   picture,
                   "JIGSAWS " + a.task + ", leave-one-user-out, given segments (" + a.method + ")",
                   false));
  }
  emit(context, r, [&] { print_jigsaws(a, r); });
}

void add_train_options(CLI::App& c, TrainArgs& a) {
  RecognizerOptions& o = a.options;
  c.add_option("--states", o.states, "HMM states per gesture (4-6 in the text)");
  c.add_option("--symbols", o.codebook.size, "Codebook size (k-means++ symbols)");
  c.add_option("--seed", a.seed, "Seed of the codebook (and of the synthetic data for eval)")
      ->check(seed_value());
  c.add_option("--spacing", o.features.spacing_mm, "Resampling distance l of (4.1) in mm");
  c.add_option("--threshold-sigma", o.threshold_sigma,
               "Rejection threshold: standard deviations below the mean training nats/symbol");
  c.add_option("--null-rate", o.null_false_command_rate,
               "Target rate alpha of manipulation taken for a command, for the calibration of the "
               "likelihood-ratio threshold by cross-validation on the training data");
  c.add_option("--calibration-folds", o.calibration_folds,
               "Cross-validation folds of that calibration (0: threshold 0)");
  c.add_option("--null-states", o.garbage_states, "States of the null-class (manipulation) HMM");
  c.add_option("--floor", o.training.probability_floor, "Baum-Welch probability floor");
}

void add_hmm_model_io(CLI::App& c, HmmArgs& a) {
  c.add_option("--model", a.model, "HMM JSON {states, symbols, initial, transition, emission}")
      ->required();
  c.add_option("--sequences", a.sequences,
               "Text file, one sequence a line, symbols 0..M-1 separated by spaces")
      ->required();
}

/// `hmm score|viterbi|train`.
void add_hmm_commands(CLI::App& app, Context& context) {
  CLI::App* hmm = app.add_subcommand("hmm", "Discrete hidden Markov models: score, viterbi, train");
  hmm->require_subcommand(1);
  using Run = void (*)(const Context&, const HmmArgs&);
  const auto add = [&](const char* name, const char* description, Run run) {
    auto args = std::make_shared<HmmArgs>();
    CLI::App* c = hmm->add_subcommand(name, description);
    add_hmm_model_io(*c, *args);
    add_json_flag(*c, context);
    c->callback([&context, args, run] { run(context, *args); });
    return std::pair{c, args};
  };
  add("score", "Forward log-likelihood ln P(O|λ) of each sequence", run_hmm_score);
  add("viterbi", "Best state path and its log-probability per sequence", run_hmm_viterbi);
  const auto [train, args] =
      add("train", "Baum-Welch re-estimation from an initial model", run_hmm_train);
  train->add_option("--iterations", args->training.max_iterations, "Maximum iterations");
  train->add_option("--tolerance", args->training.tolerance,
                    "Relative log-likelihood gain to stop at");
  train->add_option("--floor", args->training.probability_floor,
                    "Probability floor for entries the initial model allows");
  train->add_option("-o,--output", args->output, "Trained model JSON (written atomically)")
      ->required();
  train->callback([&context, args = args] {
    require_valid(args->training, {{"max_iterations", "--iterations"},
                                   {"tolerance", "--tolerance"},
                                   {"probability_floor", "--floor"}});
    run_hmm_train(context, *args);
  });
}

/// The size of a synthetic study: --users, --teacher-demos, --teacher-null-demos, --user-demos
/// (`note` says when they apply).
void add_study_size_options(CLI::App& c, int& users, int& teacher_demos, int& teacher_null_demos,
                            int& user_demos, const std::string& note) {
  const CLI::Validator count = in_range(0, static_cast<double>(kMaxSyntheticDemos));
  c.add_option("--users", users, "Other (synthetic) users" + note)->check(count);
  c.add_option("--teacher-demos", teacher_demos, "Teacher demonstrations per gesture" + note)
      ->check(count);
  c.add_option("--teacher-null-demos", teacher_null_demos,
               "Teacher demonstrations of ordinary manipulation (null class)" + note)
      ->check(count);
  c.add_option("--user-demos", user_demos, "Demonstrations per class of each user" + note)
      ->check(count);
}

void add_synth_command(CLI::App& gesture, Context& context) {
  auto a = std::make_shared<SynthArgs>();
  CLI::App* synth =
      gesture.add_subcommand("synth", "Synthetic demonstrations: a teacher and other users");
  synth->add_option("-o,--output", a->output, "Output folder")->required();
  synth->add_option("--seed", a->seed, "Seed")->check(seed_value());
  add_study_size_options(*synth, a->users, a->teacher_demos, a->teacher_null_demos, a->user_demos,
                         "");
  add_json_flag(*synth, context);
  synth->callback([&context, a] { run_synth(context, *a); });
}

void add_train_and_recognize_commands(CLI::App& gesture, Context& context) {
  auto train = std::make_shared<TrainArgs>();
  CLI::App* gtrain = gesture.add_subcommand(
      "train", "Train the recogniser on DIR/<gesture>/*.csv (DIR/null: ordinary manipulation)");
  gtrain->add_option("dir", train->input, "Folder of labelled demonstrations")->required();
  gtrain->add_option("-o,--output", train->output, "Model JSON (written atomically)")->required();
  add_train_options(*gtrain, *train);
  add_json_flag(*gtrain, context);
  gtrain->callback([&context, train] { run_train(context, *train); });

  auto rec = std::make_shared<RecognizeArgs>();
  CLI::App* recognize =
      gesture.add_subcommand("recognize", "Recognise the command of demonstration CSV files");
  recognize->add_option("--model", rec->model,
                        "Model JSON (default: the embedded data/gesture/default_model.json)");
  recognize->add_option("demos", rec->demos, "Trajectory CSV files")->required();
  add_json_flag(*recognize, context);
  recognize->callback([&context, rec] { run_recognize(context, *rec); });
}

void add_eval_command(CLI::App& gesture, Context& context) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* eval = gesture.add_subcommand(
      "eval", "Train on the teacher, test on the other users; confusion matrix");
  eval->add_option("dir", a->input, "Folder from 'gesture synth' (default: synthesise in memory)");
  eval->add_option("--model", a->model, "Use this model instead of training on the teacher");
  eval->add_option("-o,--png", a->png, "Write the confusion matrix picture (PNG) here");
  eval->add_option("--teacher", a->teacher, "Name of the teacher's folder");
  add_study_size_options(*eval, a->users, a->teacher_demos, a->teacher_null_demos, a->user_demos,
                         " (without dir)");
  add_train_options(*eval, a->train);
  add_json_flag(*eval, context);
  eval->callback([&context, a] {
    (void)recognizer_options(a->train);  // bad training options refused before any synthesis
    run_eval(context, *a);
  });
}

void add_jigsaws_command(CLI::App& gesture, Context& context) {
  auto a = std::make_shared<JigsawsArgs>();
  CLI::App* jig = gesture.add_subcommand(
      "jigsaws",
      "Leave-one-user-out gesture recognition on a JIGSAWS task folder "
      "(DIR/kinematics/AllGestures/<Task>_<User><Trial>.txt, DIR/transcriptions/...), given "
      "segments and the unsegmented stream");
  jig->add_option("dir", a->input, "JIGSAWS task folder, e.g. jigsaws/Suturing")->required();
  jig->add_option("--task", a->task,
                  "Task name, the file prefix (Suturing, Knot_Tying, Needle_Passing)");
  jig->add_option("-o,--png", a->png, "Write the pooled confusion matrix picture (PNG)");
  jig->add_option("--method", a->method,
                  "kinematic: all 76 columns, Gaussian HMMs, both settings (default); path: the "
                  "twelve path features of Sec. 4.2.1 with a k-means codebook, given segments")
      ->check(CLI::IsMember({"kinematic", "path"}));
  jig->add_option("--normalization", a->normalization,
                  "kinematic: standardise per trial (default) or per user (no labels used)")
      ->check(CLI::IsMember({"trial", "user"}));
  jig->add_option("--decimations", a->kinematic.decimation_candidates,
                  "kinematic: candidate spacings in frames, chosen by cross-validation on the "
                  "training users (default 2 3 5)");
  jig->add_option("--components", a->kinematic.model.components,
                  "kinematic: Gaussians per HMM state");
  RecognizerOptions& o = a->options.recognizer;
  jig->add_option("--spacing", o.features.spacing_mm, "path: resampling distance l of (4.1) in mm");
  jig->add_option("--states", o.states, "HMM states per gesture");
  jig->add_option("--symbols", o.codebook.size, "path: codebook size (k-means++ symbols)");
  jig->add_option("--seed", o.codebook.seed, "path: seed of the codebook")->check(seed_value());
  add_json_flag(*jig, context);
  jig->callback([&context, a] {
    a->kinematic.model.states = a->options.recognizer.states;
    require_valid(a->options.recognizer, kTrainOptionOfField);
    std::string why;
    if (!a->kinematic.is_valid(&why)) throw InvalidArgument("gesture jigsaws: " + why);
    run_jigsaws(context, *a);
  });
}

}  // namespace

void add_gesture_commands(CLI::App& app, Context& context) {
  add_hmm_commands(app, context);
  CLI::App* gesture =
      app.add_subcommand("gesture", "Gesture commands from two instrument trajectories (Sec. 4.2)");
  gesture->require_subcommand(1);
  add_synth_command(*gesture, context);
  add_train_and_recognize_commands(*gesture, context);
  add_eval_command(*gesture, context);
  add_jigsaws_command(*gesture, context);
}

}  // namespace onlinesurg::cli

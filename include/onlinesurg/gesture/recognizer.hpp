#pragma once
/// Gesture commands from two instrument trajectories (Sec. 4.2.1): resampling, features,
/// normalisation, k-means++ symbols, one left-right HMM per gesture, classification by maximum
/// log-likelihood and a rejection rule so that ordinary manipulation is not taken for a command.
///
/// Rejection (both tests must pass for a command):
/// 1. length-normalised likelihood: ln P(O|λ_g)/T of the winner must reach its threshold, the mean
///    minus `threshold_sigma` standard deviations over the gesture's own training demonstrations
///    (a loose sanity test against sequences unlike anything trained);
/// 2. likelihood-ratio test against the null class: when null-class demonstrations (ordinary
///    manipulation) were given, a null model λ_null (ergodic, `garbage_states` states) is trained
///    on them and a command needs Λ(O) = ln P(O|λ_g) − ln P(O|λ_null) ≥ τ (the whole sequence, in
///    nats). τ is calibrated on the training data only, by stratified `calibration_folds`-fold
///    cross-validation: every fold trains the complete recogniser without its held-out
///    demonstrations and scores the held-out null demonstrations; τ is the split-conformal upper
///    bound of those n out-of-fold null scores for the target rate α = `null_false_command_rate`
///    (the ⌈(n+1)(1−α)⌉-th smallest, the largest when n < (1−α)/α), and never below 0 (the
///    equal-prior Bayes boundary). For held-out manipulation exchangeable with the training null
///    demonstrations this gives P(false command) ≤ α; other users are not exchangeable with the
///    teacher, so α is set below the goal of 2 %.
/// Thread safety: a trained GestureRecognizer is immutable; recognize() is reentrant.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/gesture/codebook.hpp"
#include "onlinesurg/gesture/features.hpp"
#include "onlinesurg/gesture/hmm.hpp"
#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture {

/// The label of demonstrations of ordinary manipulation (not a command).
inline constexpr const char* kNullLabel = "null";

struct RecognizerOptions {
  FeatureOptions features;               ///< resampling and features
  CodebookOptions codebook{.size = 24};  ///< default 24 symbols
  int states = 5;                        ///< default 5 (the text: 4-6); [1, 64]
  int max_jump = 1;                      ///< default 1: left-right without skips; [0, states)
  /// Default 1: the null model is the symbol distribution of ordinary manipulation (more states
  /// followed the teacher's manipulation too closely and generalised worse to other users in
  /// development runs on synthetic users of seeds 101-140); [1, 64].
  int garbage_states = 1;
  BaumWelchOptions training{
      .max_iterations = 60, .tolerance = 1e-6, .probability_floor = 3e-3};  ///< floor 3e-3
  double threshold_sigma = 20.0;  ///< default 20; rejection threshold below the mean, ≥ 0
  /// Default 0.01; target α of the likelihood-ratio test's calibration (see above), (0, 1).
  double null_false_command_rate = 0.01;
  /// Default 5; folds of the cross-validation that calibrates τ; 0 = no calibration (τ = 0),
  /// otherwise [2, 50].
  int calibration_folds = 5;
  int min_symbols = 3;  ///< default 3; shorter sequences are kTooShort, [1, 100000]
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A labelled demonstration for training or evaluation.
struct LabeledTrajectory {
  std::string label;  ///< gesture name, or kNullLabel
  Trajectory trajectory;
};

enum class RecognitionStatus {
  kRecognized,  ///< a command; `gesture` names it
  kRejected,    ///< looks like ordinary manipulation (threshold or garbage model)
  kTooShort,    ///< fewer than min_symbols after resampling (the instruments hardly moved)
};

[[nodiscard]] const char* to_string(RecognitionStatus status);

/// The recognised command with its spatio-temporal context.
struct RecognitionResult {
  RecognitionStatus status = RecognitionStatus::kTooShort;
  std::string gesture;  ///< best gesture (also set when rejected), "" when too short
  int gesture_index = -1;
  std::vector<double> log_likelihoods;           ///< ln P(O|λ_g) per gesture, in gestures() order
  double per_symbol = 0;                         ///< winner's ln P / T
  double threshold = 0;                          ///< winner's per-symbol threshold
  std::optional<double> garbage_log_likelihood;  ///< ln P(O|λ_null) when the model has one
  /// Λ(O) = ln P(O|λ_winner) − ln P(O|λ_null) in nats, when the model has a null model.
  std::optional<double> log_likelihood_ratio;
  double ratio_threshold = 0;  ///< τ of the likelihood-ratio test (0 without a null model)
  int symbols = 0;             ///< T
  /// Where the instruments were at the end (and start) of the gesture, [kLeft], [kRight], mm.
  std::array<Eigen::Vector3d, 2> end_position_mm{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 2> start_position_mm{Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d::Zero()};
  double start_time_s = 0;
  double end_time_s = 0;
  [[nodiscard]] bool recognized() const { return status == RecognitionStatus::kRecognized; }
};

/// How τ of the likelihood-ratio test was chosen (cross-validation on the training data).
struct RejectionCalibration {
  int folds = 0;                       ///< 0: not calibrated (no null demonstrations or folds 0)
  std::vector<double> null_scores;     ///< out-of-fold Λ of the null demonstrations, sorted
  std::size_t rank = 0;                ///< 1-based order statistic taken (0: none)
  bool conformal_bound_holds = false;  ///< n ≥ (1−α)/α, so the rank lies inside the scores
  double threshold = 0;                ///< τ
  std::size_t heldout_gestures = 0;    ///< out-of-fold gesture demonstrations scored
  std::size_t heldout_gestures_accepted = 0;  ///< ... classified right and accepted at τ
  std::size_t heldout_nulls_accepted = 0;  ///< null demonstrations with Λ ≥ τ (0 unless τ ties)
};

struct RecognizerTrainingSummary {
  std::vector<BaumWelchSummary> gestures;  ///< one per gesture, in gestures() order
  std::optional<BaumWelchSummary> garbage;
  RejectionCalibration calibration;
  std::size_t skipped_null_demonstrations = 0;  ///< null demos too short for features (ignored)
  CodebookSummary codebook;
  std::size_t demonstrations = 0;
  double seconds = 0;
};

class GestureRecognizer;
struct RecognizerTrainingResult;

/// A trained recogniser: normaliser, codebook, one HMM per gesture (+ optional garbage model).
class GestureRecognizer {
 public:
  /// One gesture model.
  struct GestureModel {
    std::string name;
    DiscreteHmm hmm;
    double threshold_per_symbol = 0;
  };

  /// Trains on labelled demonstrations (at least one per gesture; label kNullLabel feeds the
  /// null model and the calibration of τ). Null demonstrations too short to give min_symbols
  /// features are skipped (they could never become a command). Throws InvalidArgument on invalid
  /// options, no gestures, or a gesture demonstration too short to give features.
  [[nodiscard]] static RecognizerTrainingResult train(const std::vector<LabeledTrajectory>& demos,
                                                      const RecognizerOptions& options = {},
                                                      const ProgressCallback& progress = {});

  /// Classifies one demonstration (pedal press to release).
  [[nodiscard]] RecognitionResult recognize(const Trajectory& trajectory) const;
  /// The symbol sequence the recogniser sees for a trajectory (resampled, normalised, quantised).
  [[nodiscard]] Sequence symbols(const Trajectory& trajectory) const;

  [[nodiscard]] const std::vector<GestureModel>& gestures() const { return gestures_; }
  [[nodiscard]] const std::optional<DiscreteHmm>& garbage() const { return garbage_; }
  /// τ of the likelihood-ratio test in nats (0 without a null model).
  [[nodiscard]] double ratio_threshold() const { return ratio_threshold_; }
  [[nodiscard]] const Codebook& codebook() const { return codebook_; }
  [[nodiscard]] const FeatureNormalizer& normalizer() const { return normalizer_; }
  [[nodiscard]] const RecognizerOptions& options() const { return options_; }

  /// JSON model file: options, normaliser, codebook, gestures with their bare HMMs (the exact
  /// DiscreteHmm format) and thresholds, optional garbage HMM and τ ("ratio_threshold").
  [[nodiscard]] nlohmann::json to_json() const;
  [[nodiscard]] static GestureRecognizer from_json(const nlohmann::json& json,
                                                   const std::string& source);

 private:
  /// Everything but the calibration of τ (which calls this once per fold).
  static RecognizerTrainingResult train_models(const std::vector<LabeledTrajectory>& demos,
                                               const RecognizerOptions& options,
                                               const ProgressCallback& progress);

  RecognizerOptions options_;
  double ratio_threshold_ = 0;
  FeatureNormalizer normalizer_;
  Codebook codebook_;
  std::vector<GestureModel> gestures_;
  std::optional<DiscreteHmm> garbage_;
};

struct RecognizerTrainingResult {
  GestureRecognizer recognizer;
  RecognizerTrainingSummary summary;
};

/// Rows: true labels (gestures then kNullLabel); columns: predicted gestures then "rejected".
struct ConfusionMatrix {
  std::vector<std::string> labels;  ///< gesture names (rows and the first columns)
  Eigen::MatrixXi counts;           ///< (G+1) × (G+1)
  std::size_t total() const { return static_cast<std::size_t>(counts.sum()); }
  /// Correct commands / gesture demonstrations (a rejected gesture counts as wrong).
  [[nodiscard]] double gesture_accuracy() const;
  /// Null-class demonstrations taken for a command / null demonstrations (0 when none).
  [[nodiscard]] double null_false_command_rate() const;
};

/// Recognises every demonstration and counts the outcomes. Labels not known to the recogniser
/// (other than kNullLabel) throw InvalidArgument.
[[nodiscard]] ConfusionMatrix evaluate(const GestureRecognizer& recognizer,
                                       const std::vector<LabeledTrajectory>& demos,
                                       const ProgressCallback& progress = {});

}  // namespace onlinesurg::gesture

namespace onlinesurg::gesture {

/// Reads a folder of labelled demonstrations: `dir/<label>/*.csv` (project trajectory CSV), the
/// label being the sub-folder name; files sorted by name. Throws InputError when there is none.
[[nodiscard]] std::vector<LabeledTrajectory> read_labeled_directory(
    const std::filesystem::path& dir);

/// Cuts a JIGSAWS trial into its labelled segments (frames 1-based, inclusive), for per-segment
/// classification. Throws InvalidArgument when a segment lies outside the trajectory.
[[nodiscard]] std::vector<LabeledTrajectory> jigsaws_labeled_segments(
    const Trajectory& trial, const std::vector<JigsawsSegment>& segments);

}  // namespace onlinesurg::gesture

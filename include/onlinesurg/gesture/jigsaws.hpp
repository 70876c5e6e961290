#pragma once
/// Leave-one-user-out (LOUO) per-segment gesture classification on JIGSAWS-format data (Gao et
/// al. 2014), the evaluation protocol of Ahmidi et al. 2017, with the recogniser of Sec. 4.2.1.
///
/// Layout of a task folder (as distributed):
///
///     DIR/kinematics/AllGestures/<Task>_<User><Trial>.txt   76 numbers a line, 30 Hz
///     DIR/transcriptions/<Task>_<User><Trial>.txt           "start_frame end_frame G#" a line
///
/// e.g. `Suturing_B001.txt`: user one letter (B…I in JIGSAWS), trial three digits. Only trials
/// with both files are used; the others are counted (JIGSAWS itself has kinematics of some trials
/// without transcriptions).
///
/// Protocol: for each user u, train one left-right HMM per G-label present in the segments of the
/// other users (no null class, so no garbage model), classify every segment of u by maximum
/// log-likelihood (the rejection rule does not apply: JIGSAWS has no "not a gesture" class), and
/// count segment accuracy and frame-wise accuracy (each frame of a segment gets the segment's
/// predicted label; frames outside every segment are not counted). A segment whose label no other
/// user performed, or that is too short to give features, counts as wrong.
///
/// This is classification of given segments: the boundaries come from the transcription. The
/// published numbers (Ahmidi et al. 2017, about 80 % frame-wise for HMM-based methods) are for
/// recognition with segmentation on the unsegmented stream, a harder task.

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/gesture/gaussian_gestures.hpp"
#include "onlinesurg/gesture/kinematics.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture {

/// Frame-wise accuracy of HMM-based gesture recognition on JIGSAWS reported in the literature
/// (Ahmidi et al. 2017, LOUO), quoted as the reference of the issue; not measured here.
inline constexpr double kJigsawsPublishedFrameAccuracy = 0.80;

/// One trial: its kinematics and labelled segments.
struct JigsawsTrial {
  std::string name;   ///< file stem, e.g. "Suturing_B001"
  std::string user;   ///< "B"
  std::string trial;  ///< "001"
  Trajectory kinematics;
  std::vector<JigsawsSegment> segments;
  /// All 76 columns, T×76, units of the file (last, so that aggregate initialisers of the
  /// older four fields still compile).
  Eigen::MatrixXd columns = {};
};

/// The trials of one task, sorted by user then trial.
struct JigsawsDataset {
  std::string task;
  std::vector<JigsawsTrial> trials;
  std::size_t kinematics_without_transcription = 0;  ///< skipped trials
  std::size_t transcription_without_kinematics = 0;  ///< skipped trials
  /// The distinct users, sorted.
  [[nodiscard]] std::vector<std::string> users() const;
};

/// Reads `dir` (the task folder) for `task` ("Suturing", "Knot_Tying", "Needle_Passing").
/// Throws InputError when the folder or its sub-folders are missing, no trial of the task has
/// both files, a kinematics line does not hold 76 numbers, or a transcription segment lies outside
/// its trial's frames (the message names the file).
[[nodiscard]] JigsawsDataset read_jigsaws_task(const std::filesystem::path& dir,
                                               const std::string& task,
                                               const JigsawsOptions& options = {});

struct JigsawsEvaluationOptions {
  /// Default: the recogniser defaults with spacing 2 mm (JIGSAWS gestures are small movements of
  /// a few cm, ~2-3x smaller than the commands of Sec. 4.2.2).
  RecognizerOptions recognizer = [] {
    RecognizerOptions o;
    o.features.spacing_mm = 2.0;
    return o;
  }();
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Results for one held-out user.
struct JigsawsUserResult {
  std::string user;
  std::size_t segments = 0;
  std::size_t correct_segments = 0;
  std::size_t frames = 0;  ///< frames inside the user's labelled segments
  std::size_t correct_frames = 0;
  std::size_t unseen_label_segments = 0;      ///< labels no training user performed (counted wrong)
  std::size_t too_short_segments = 0;         ///< too short for features (counted wrong)
  std::size_t training_segments = 0;          ///< segments of the other users trained on
  std::size_t skipped_training_segments = 0;  ///< too short to train on
  [[nodiscard]] double segment_accuracy() const;
  [[nodiscard]] double frame_accuracy() const;
};

struct JigsawsEvaluation {
  std::string task;
  std::vector<JigsawsUserResult> users;  ///< one per user, sorted
  /// Pooled over all users; rows: true labels (all G-labels of the data, sorted by number),
  /// columns: predicted label, last column "rejected" = no prediction (unseen label or too short).
  /// The kNullLabel row is empty (JIGSAWS has no null class).
  ConfusionMatrix confusion;
  double seconds = 0;
  [[nodiscard]] double mean_segment_accuracy() const;  ///< mean over users
  [[nodiscard]] double mean_frame_accuracy() const;    ///< mean over users
  [[nodiscard]] double pooled_frame_accuracy() const;  ///< correct frames / frames, all users
};

/// Leave-one-user-out per-segment classification (see the file comment). Throws InvalidArgument
/// for fewer than two users or invalid options. Progress: one step per held-out user.
[[nodiscard]] JigsawsEvaluation evaluate_jigsaws_louo(const JigsawsDataset& data,
                                                      const JigsawsEvaluationOptions& options = {},
                                                      const ProgressCallback& progress = {});

/// How kinematic features are standardised; neither uses labels.
enum class KinematicNormalization {
  kPerTrial,  ///< each trial on its own frames
  kPerUser,   ///< all trials of the trial's user together
};

/// Gaussian-HMM recognition on the full kinematics (kinematics.hpp, gaussian_gestures.hpp).
struct JigsawsKinematicOptions {
  KinematicFeatureOptions features;  ///< decimation replaced by the cross-validated choice
  GaussianGestureOptions model;      ///< per-gesture HMMs
  /// Default {2, 3, 5}: candidate temporal spacings (frames averaged into one feature frame);
  /// one is chosen per held-out user by cross-validation on the training users only (given
  /// segments, frame-wise accuracy); a single candidate, or fewer than two training users, skips
  /// the cross-validation (the first candidate is used). Each in
  /// [1, 60], at most 8.
  std::vector<int> decimation_candidates = {2, 3, 5};
  int cv_folds = 3;  ///< default 3 folds of the training users (fewer users: one each); [2, 20]
  KinematicNormalization normalization = KinematicNormalization::kPerTrial;  ///< default per trial
  double grammar_smoothing = 1.0;  ///< default 1; add-k of the gesture bigram counts, > 0
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Frames (and segments) right in one setting.
struct JigsawsSettingResult {
  std::size_t segments = 0;
  std::size_t correct_segments = 0;  ///< given segments only
  std::size_t frames = 0;            ///< labelled frames
  std::size_t correct_frames = 0;
  [[nodiscard]] double segment_accuracy() const;
  [[nodiscard]] double frame_accuracy() const;
};

struct JigsawsKinematicUserResult {
  std::string user;
  int decimation = 0;                ///< chosen spacing in frames
  double cv_frame_accuracy = 0;      ///< the inner cross-validation score of that spacing
  JigsawsSettingResult given;        ///< boundaries from the transcription
  JigsawsSettingResult unsegmented;  ///< recognition of the whole trial (network Viterbi)
  std::size_t training_segments = 0;
  std::size_t unseen_label_segments = 0;  ///< counted wrong in the given setting
  std::size_t too_short_segments = 0;     ///< no frame of features or impossible under all models
};

struct JigsawsKinematicEvaluation {
  std::string task;
  std::vector<JigsawsKinematicUserResult> users;
  /// Frames, pooled over users; rows true label, columns predicted, last column "rejected" (no
  /// prediction); labels as in JigsawsEvaluation.
  ConfusionMatrix given_confusion;
  ConfusionMatrix unsegmented_confusion;  ///< frames; "rejected" = frames of an unknown label
  double seconds = 0;
  [[nodiscard]] double mean_given_frame_accuracy() const;
  [[nodiscard]] double mean_given_segment_accuracy() const;
  [[nodiscard]] double mean_unsegmented_frame_accuracy() const;
};

/// Leave-one-user-out with the kinematic features and Gaussian HMMs, in both settings: the
/// transcribed segments classified, and each trial recognised unsegmented by the gesture network
/// with the training users' bigram grammar (frame-wise accuracy over labelled frames). Throws
/// InvalidArgument for fewer than two users or invalid options; progress one step per user.
[[nodiscard]] JigsawsKinematicEvaluation evaluate_jigsaws_kinematic_louo(
    const JigsawsDataset& data, const JigsawsKinematicOptions& options = {},
    const ProgressCallback& progress = {});

/// The distinct G-labels of the data, ordered by number (G2 before G10).
[[nodiscard]] std::vector<std::string> jigsaws_labels(const JigsawsDataset& data);

}  // namespace onlinesurg::gesture

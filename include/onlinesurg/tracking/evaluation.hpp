#pragma once
/// Files and numbers around the tracker: the EndoVis 2015 instrument-tracking CSV (one line per
/// frame: shaft end x, y, rotation; head x, y, clasper angle), the kinematic prediction CSV of a
/// sequence folder, writing a synthetic sequence as such a folder, error statistics, and the
/// evaluation of the tracker on a whole sequence against its ground truth (`onlinesurg track DIR`).
///
/// Sequence folder: frames/000000.png ..., kinematics.csv (columns of kKinematicsHeader), and
/// optionally ground_truth.csv in the EndoVis layout (NaN rows where the instrument is invisible).
/// With camera.yaml (a camera with lens distortion, e.g. the ray-traced sequences), the frames are
/// as the lens saw them and the tracker runs on them undistorted to the same intrinsics
/// (undistorted_frames); kinematics.csv and ground_truth.csv are in those undistorted pixels.
/// Joint-space sequences add joints.csv (joint_csv_header()), robot.json (the calibrated robot
/// description that predicts kinematics.csv) and robot_true.json (the robots as rendered).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/tracking/shaft_model.hpp"
#include "onlinesurg/tracking/synthetic.hpp"
#include "onlinesurg/tracking/tracker.hpp"

namespace onlinesurg::tracking {

/// One EndoVis 2015 tracking line. Units as stored (pixels; the angles as the file gives them).
struct EndoVisFrame {
  Eigen::Vector2d shaft_end = Eigen::Vector2d::Zero();
  double rotation = 0.0;
  Eigen::Vector2d head = Eigen::Vector2d::Zero();
  double clasper = 0.0;
  [[nodiscard]] bool visible() const { return shaft_end.allFinite() && head.allFinite(); }
};

/// Reads an EndoVis 2015 tracking CSV (6 columns, optional header; NaN marks a frame without the
/// instrument). Throws InputError naming the file and line for anything else.
[[nodiscard]] std::vector<EndoVisFrame> read_endovis_csv(const std::filesystem::path& path);
/// Writes the EndoVis layout (NaN rows for invisible frames), atomically.
void write_endovis_csv(const std::filesystem::path& path, const std::vector<EndoVisFrame>& frames);

/// Column names of kinematics.csv.
[[nodiscard]] const std::vector<std::string>& kinematics_header();
/// Reads kinematics.csv: one KinematicPrediction per line. NaN values are kept (the tracker
/// reports them as invalid input). Throws InputError for a malformed file.
[[nodiscard]] std::vector<KinematicPrediction> read_kinematics_csv(
    const std::filesystem::path& path);
void write_kinematics_csv(const std::filesystem::path& path,
                          const std::vector<KinematicPrediction>& rows);

/// Writes frames/, kinematics.csv, ground_truth.csv (and for joint-space sequences joints.csv,
/// robot.json, robot_true.json) of a synthetic sequence into `folder`.
void write_sequence(const std::filesystem::path& folder, const SyntheticSequence& sequence,
                    const ProgressCallback& progress = {});

/// The file name of a sequence folder's lens (camera::write_camera format).
inline constexpr const char* kSequenceCameraFile = "camera.yaml";

/// A sequence from any source, for write_sequence: `frame(i)` draws frame i (CV_8UC3) for every i
/// of `kinematics`; `camera` is written as camera.yaml when given.
struct SequenceFiles {
  std::function<cv::Mat(std::size_t)> frame;
  std::vector<KinematicPrediction> kinematics;
  std::vector<EndoVisFrame> truth;  ///< empty (no ground_truth.csv) or one per frame
  std::optional<camera::PinholeCamera> camera;
};
/// Writes frames/, kinematics.csv, ground_truth.csv and camera.yaml of `files` into `folder`.
/// Throws InvalidArgument when truth is neither empty nor one per frame.
void write_sequence(const std::filesystem::path& folder, const SequenceFiles& files,
                    const ProgressCallback& progress = {});

/// Mean, median, 95th percentile and maximum of a set of errors (NaN entries ignored).
struct ErrorStats {
  int count = 0;
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
};
[[nodiscard]] ErrorStats error_stats(std::vector<double> errors);
/// {frames, mean_px, median_px, p95_px, max_px}
[[nodiscard]] nlohmann::json to_json(const ErrorStats& stats);

/// Errors of several sequences pooled as one set of frames: the count and maximum exact, the mean
/// weighted by each entry's count (each frame counts once, not each sequence). The median and
/// 95th percentile cannot be pooled from per-sequence statistics (they need the frames) and are
/// not given. What `track --sequences` and `merge` report over all sequences.
struct PooledErrorStats {
  std::int64_t count = 0;
  double mean = 0.0, max = 0.0;  ///< 0 when count = 0
};
/// Throws InvalidArgument for an entry with count < 0 or a non-finite mean/max with count > 0.
[[nodiscard]] PooledErrorStats pool_error_stats(const std::vector<ErrorStats>& stats);
/// {frames, mean_px, max_px}
[[nodiscard]] nlohmann::json to_json(const PooledErrorStats& stats);

/// A sequence's frame `index` (0-based): the image (CV_8UC3; empty when unusable) or nullopt when
/// the frame does not exist. The tracker is given an empty image for both (it predicts only).
using FrameSource = std::function<std::optional<cv::Mat>(std::size_t index)>;
/// The file name of frame `index` in a sequence folder's frames/ (000000.png, ...).
[[nodiscard]] std::string sequence_frame_name(std::size_t index);
/// Frames read from `folder`/frames/NNNNNN.png: nullopt when the file is missing, an empty image
/// when it is not 8-bit; an unreadable file throws InputError naming it.
[[nodiscard]] FrameSource folder_frames(const std::filesystem::path& folder);
/// Frames of `source` resampled (bilinear) to the undistorted image of `camera` (same size and
/// intrinsics, no distortion): pixel p of the result shows what the lens images at
/// camera.normalized_to_pixel(K⁻¹p). `source` unchanged when the camera has no distortion. The
/// map is computed once; the returned source may be called from one thread at a time.
[[nodiscard]] FrameSource undistorted_frames(FrameSource source,
                                             const camera::PinholeCamera& camera);

struct SequenceEvaluationOptions {
  TrackerOptions tracker{};  ///< default: the tracker's defaults
};

/// Per-frame tip positions and errors (px), one entry per frame; NaN where the ground truth does
/// not show the instrument (the curves of Fig. 3.6).
struct TipSeries {
  std::vector<double> truth_x, truth_y;
  std::vector<double> tracked_x, tracked_y;
  std::vector<double> predicted_x, predicted_y;
  std::vector<double> error_x, error_y;                        ///< tracked − truth
  std::vector<double> prediction_error_x, prediction_error_y;  ///< prediction − truth
};

struct SequenceEvaluationResult {
  std::vector<FrameResult> frames;  ///< one per kinematic prediction
  int missing_frames = 0;           ///< frames the source did not have
  int losses = 0;                   ///< InstrumentTracker::losses at the end
  int recoveries = 0;               ///< InstrumentTracker::recoveries at the end
  double tracking_seconds = 0.0;    ///< sum of FrameResult::seconds
  bool ground_truth = false;        ///< a ground truth was given (possibly all invisible)
  /// Distances to the ground truth over the frames where it shows the instrument, px: tracked tip
  /// to true head, tracked shaft end to true shaft end, predicted tip to true head.
  ErrorStats tip_error, shaft_end_error, prediction_tip_error;
  TipSeries series;
  /// frames / tracking_seconds (0 when no time was measured)
  [[nodiscard]] double frames_per_second() const;
};

/// Runs one InstrumentTracker over the sequence: frame i of `frames` with `kinematics[i]`, scored
/// against `truth[i]` where it exists (`truth` may be empty or shorter): the tip errors where its
/// head is finite, the shaft-end error where its shaft end is.
/// `on_frame` (optional) sees each frame and its result (e.g. to draw overlays); `progress` gets
/// (frames done, frames, "tracking"). Throws InvalidArgument for empty kinematics or invalid
/// options.
[[nodiscard]] SequenceEvaluationResult evaluate_sequence(
    const FrameSource& frames, const std::vector<KinematicPrediction>& kinematics,
    const std::vector<EndoVisFrame>& truth, const SequenceEvaluationOptions& options = {},
    const std::function<void(std::size_t, const cv::Mat&, const FrameResult&)>& on_frame = {},
    const ProgressCallback& progress = {});

/// {frames, missing_frames, losses, recoveries, frames_per_second, ground_truth} and, with a
/// ground truth, tip_error, shaft_end_error, prediction_tip_error (to_json of ErrorStats).
[[nodiscard]] nlohmann::json to_json(const SequenceEvaluationResult& result);
/// tracked.csv: frame, status, tx, ty, hx, hy, theta, tip_x, tip_y, pred_tx, pred_ty, pred_tip_x,
/// pred_tip_y, coherence, seconds; one row per frame.
[[nodiscard]] io::CsvTable tracked_table(const SequenceEvaluationResult& result);

/// The overlay of Fig. 3.5: kinematic prediction in blue, tracked shaft and tip in yellow (grey
/// when the frame was not good), on a copy of `frame` (CV_8UC3). The shaft's long edges follow
/// its perspective taper (ShaftState::half_width), 160 px up the axis at most.
[[nodiscard]] cv::Mat draw_overlay(const cv::Mat& frame, const FrameResult& result);

}  // namespace onlinesurg::tracking

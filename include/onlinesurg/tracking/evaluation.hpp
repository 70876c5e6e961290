#pragma once
/// Files and numbers around the tracker: the EndoVis 2015 instrument-tracking CSV (one line per
/// frame: shaft end x, y, rotation; head x, y, clasper angle), the kinematic prediction CSV of a
/// sequence folder, writing a synthetic sequence as such a folder, and error statistics.
///
/// Sequence folder: frames/000000.png ..., kinematics.csv (columns of kKinematicsHeader), and
/// optionally ground_truth.csv in the EndoVis layout (NaN rows where the instrument is invisible).
/// Joint-space sequences add joints.csv (joint_csv_header()), robot.json (the calibrated robot
/// description that predicts kinematics.csv) and robot_true.json (the robots as rendered).

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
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

/// Mean, median, 95th percentile and maximum of a set of errors (NaN entries ignored).
struct ErrorStats {
  int count = 0;
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
};
[[nodiscard]] ErrorStats error_stats(std::vector<double> errors);

/// The overlay of Fig. 3.5: kinematic prediction in blue, tracked shaft and tip in yellow (grey
/// when the frame was not good), on a copy of `frame` (CV_8UC3).
[[nodiscard]] cv::Mat draw_overlay(const cv::Mat& frame, const FrameResult& result);

}  // namespace onlinesurg::tracking

#pragma once
/// Deterministic synthetic laparoscope sequences with ground truth, standing in for the
/// dissertation's 700 hand-labelled frames (not public): PAL 720×576 deinterlaced frames of
/// procedural tissue with vessels and specular highlights, a shaded shaft of a chosen colour with a
/// metallic wrist and jaws, smooth motion about a trocar with sudden direction changes, a full
/// occlusion and an exit from the view; and the kinematic prediction with a smooth,
/// position-dependent bias (10-40 px) and noise, as forward kinematics would deliver it.
///
/// Thread safety: a sequence is immutable after construction; render() may be called
/// concurrently.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/tracking/kinematics.hpp"
#include "onlinesurg/tracking/shaft_model.hpp"

namespace onlinesurg::tracking {

enum class ShaftColor { kDarkGrey, kBlack, kBlue, kMetallic, kGreen };

/// "dark-grey", "black", "blue", "metallic", "green"; throws InvalidArgument for other names.
[[nodiscard]] ShaftColor parse_shaft_color(const std::string& name);
[[nodiscard]] std::string to_string(ShaftColor color);
/// The shaft's base colour, BGR.
[[nodiscard]] cv::Scalar shaft_bgr(ShaftColor color);

/// The PAL laparoscope of the synthetic scenes: 720×576, f = 520 px, centred, no distortion.
[[nodiscard]] camera::PinholeCamera synthetic_camera();

struct SyntheticOptions {
  int frames = 250;                          ///< default 250 (10 s at 25 fps), ≥ 1
  double fps = 25.0;                         ///< default 25 frames/s (PAL), > 0
  std::uint64_t seed = 7;                    ///< default 7; same seed, same sequence
  ShaftColor color = ShaftColor::kDarkGrey;  ///< default dark grey
  double bias_min_px = 10.0;                 ///< default 10 px; smallest kinematic bias, ≥ 0
  double bias_max_px = 40.0;         ///< default 40 px; largest kinematic bias, ≥ bias_min_px
  double prediction_noise_px = 0.7;  ///< default 0.7 px; per-frame noise of the prediction, ≥ 0
  double image_noise = 3.0;          ///< default 3 grey levels; sensor noise σ, ≥ 0
  bool direction_changes = true;     ///< default true; the motion reverses suddenly 3 times
  bool occlusion = true;  ///< default true; a tissue fold covers the instrument 14 frames
  bool exit_view = true;  ///< default true; the instrument is retracted out of view once
  /// default false: the prediction is the true axis with an image-space bias (bias_*_px,
  /// prediction_noise_px). true: the instrument and camera robots (HybridKinematics) are posed by
  /// inverse kinematics along the motion; their joint readings (with encoder noise) go through the
  /// forward kinematics (3.3)-(3.5) of a calibrated description whose base-to-base transform is off
  /// by the two errors below; bias_*_px and prediction_noise_px are then unused.
  bool joint_space = false;
  double base_rotation_error_deg = 0.4;  ///< default 0.4°; calibration error of ᶜᴮT_IB, ≥ 0
  double base_translation_error_mm = 2.0;  ///< default 2 mm; calibration error of ᶜᴮT_IB, ≥ 0
  double encoder_noise_rad = 1e-4;  ///< default 1e-4 rad; σ of every arm joint reading, ≥ 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Ground truth of one frame.
struct SyntheticTruth {
  ShaftState state;  ///< true model state (virtual points of the true axis)
  Eigen::Vector2d tip = Eigen::Vector2d::Zero();  ///< px, centre of the jaws
  double clasper_rad = 0.0;                       ///< opening angle of the jaws
  bool visible = true;                            ///< distal end in view and not occluded
  bool occluded = false;
  ShaftAxis axis;  ///< true axis in the camera frame
};

/// Renders one frame: the instrument with axis `axis` over tissue `background` (from
/// make_tissue_texture, at least 720×576 + 2·margin), shifted by (`dx`, `dy`) px of breathing.
/// Deterministic in `noise_seed`.
[[nodiscard]] cv::Mat render_instrument_frame(const camera::PinholeCamera& camera,
                                              const ShaftAxis& axis, double clasper_rad,
                                              ShaftColor color, const cv::Mat& background, int dx,
                                              int dy, double image_noise, std::uint64_t noise_seed);

/// Procedural tissue: reddish, low-frequency shading, vessels, specular spots. `margin` px extra
/// on every side for breathing motion.
[[nodiscard]] cv::Mat make_tissue_texture(int width, int height, int margin, std::uint64_t seed);

class SyntheticSequence {
 public:
  /// Throws InvalidArgument for invalid options.
  explicit SyntheticSequence(const SyntheticOptions& options = {});

  [[nodiscard]] int size() const { return static_cast<int>(truth_.size()); }
  [[nodiscard]] const camera::PinholeCamera& camera() const { return camera_; }
  [[nodiscard]] const SyntheticOptions& options() const { return options_; }
  [[nodiscard]] const SyntheticTruth& truth(int frame) const;
  /// The biased kinematic prediction of the frame (what the robot would report).
  [[nodiscard]] const KinematicPrediction& prediction(int frame) const;
  /// Renders frame `frame` (CV_8UC3 BGR, 720×576).
  [[nodiscard]] cv::Mat render(int frame) const;
  /// Frames where the occlusion / the exit from view start and end ([first, last)).
  [[nodiscard]] std::vector<std::pair<int, int>> invisible_intervals() const;

  /// True when the prediction comes from joint readings (SyntheticOptions::joint_space).
  [[nodiscard]] bool joint_space() const { return calibrated_robot_.has_value(); }
  /// The (noisy) joint readings of a frame; throws InvalidArgument without joint_space.
  [[nodiscard]] const JointReadings& joints(int frame) const;
  /// The exact joint values that pose the instrument of the frame (no encoder noise).
  [[nodiscard]] const JointReadings& true_joints(int frame) const;
  /// The robots as they are (rendered) and as calibrated (predicting); throw without joint_space.
  [[nodiscard]] const HybridKinematics& true_robot() const;
  [[nodiscard]] const HybridKinematics& calibrated_robot() const;

 private:
  SyntheticOptions options_;
  camera::PinholeCamera camera_;
  cv::Mat texture_;
  cv::Mat occluder_texture_;
  std::vector<SyntheticTruth> truth_;
  std::vector<KinematicPrediction> prediction_;
  std::vector<JointReadings> joints_, true_joints_;
  std::optional<HybridKinematics> true_robot_, calibrated_robot_;
  std::vector<Eigen::Vector2i> breathing_;
  int occlusion_first_ = -1, occlusion_last_ = -1;
  Eigen::Vector2d occluder_centre_ = Eigen::Vector2d::Zero();
  double occluder_radius_ = 0.0;
};

}  // namespace onlinesurg::tracking

#pragma once
/// Kinematic simulation of the two alignment tasks of Sec. 4.3, reproducing Fig. 4.7: (a) image
/// trajectories, (b) error decay, (c) velocity screw, (d) remote-centre-of-motion check.
///
/// Instruments and laparoscope are held by RCM mechanisms (robot::make_rcm_instrument); joint
/// rates come from the robot Jacobian (4.26). Vision runs at `vision_rate_hz`, the robot loop at
/// `robot_rate_hz`; between frames the features are predicted by a constant-velocity Kalman filter
/// (or held, `use_predictor = false`). Instrument task: starts position-based (kinematic estimate
/// with a calibration error) until the tip is visible in both images, then image-based.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "onlinesurg/control/predictor.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::control {

enum class ServoTask { kInstrument, kCamera };

struct ServoSimulationOptions {
  ServoTask task = ServoTask::kInstrument;
  ServoOptions servo{};  ///< gains; focal_px is overwritten by `focal_px` below
  /// Normalised units; the measurement variance used is at least (feature_noise_px/focal_px)².
  PredictorOptions predictor{.acceleration_noise = 1e-3, .measurement_noise = 1e-8};
  bool use_predictor = true;     ///< default true; Kalman prediction between frames (else hold)
  int iterations = 200;          ///< default 200; vision frames simulated, ≥ 1
  double vision_rate_hz = 25.0;  ///< default 25; camera frame rate, Hz, > 0
  double robot_rate_hz = 250.0;  ///< default 250; control loop rate, Hz, ≥ vision_rate_hz
  double focal_px = 800.0;       ///< default 800; laparoscope focal length, px, > 0
  int width = 640;               ///< default 640; image width, px
  int height = 480;              ///< default 480; image height, px
  double baseline = 5.0;         ///< default 5; stereo baseline of the laparoscope, mm, > 0
  double feature_noise_px = 0.0;  ///< default 0; Gaussian noise on each tracked coordinate, px, ≥ 0
  unsigned seed = 1;              ///< default 1; noise seed
  /// Instrument task: tip start, target (laser spot) and trocar point, in the left camera frame,
  /// mm.
  Eigen::Vector3d instrument_start{18.0, 14.0, 78.0};
  Eigen::Vector3d target{2.0, -3.0, 92.0};
  Eigen::Vector3d instrument_trocar{90.0, -40.0, -10.0};
  /// Calibration error of the kinematic tip estimate used by the position-based phase, mm.
  Eigen::Vector3d kinematic_bias{2.5, -1.5, 2.0};
  /// Camera task: the laparoscope trocar is the world origin (z forward); insertion depth and
  /// initial pivot angles (rad); the instrument tip to centre, world frame, mm.
  double camera_depth = 40.0;
  Eigen::Vector2d camera_pivots{0.12, -0.10};
  Eigen::Vector3d camera_feature_point{-8.0, 6.0, 130.0};

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// One vision frame of the simulation.
struct ServoSample {
  double time = 0.0;                                      ///< s
  Eigen::Vector2d pixel_left = Eigen::Vector2d::Zero();   ///< tracked point, left image, px
  Eigen::Vector2d pixel_right = Eigen::Vector2d::Zero();  ///< right image (instrument task), px
  double error_px = 0.0;              ///< max over images of the pixel distance to the goal
  bool image_based = false;           ///< false while position-based (instrument outside the view)
  Vector6d twist = Vector6d::Zero();  ///< commanded twist of E (or C) in its own frame
  double rcm_distance = 0.0;          ///< distance of the trocar point from the shaft axis, mm
  double twist_residual =
      0.0;  ///< ‖J q̇ − ξ‖: part of the twist the RCM mechanism cannot realise, mm/s
  ServoStatus status = ServoStatus::kOk;
};

enum class ServoSimulationStatus { kConverged, kMaxIterations };

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(ServoSimulationStatus status) {
  return enum_name(status, {"converged", "max_iterations"});
}

struct ServoSimulationResult {
  ServoSimulationStatus status = ServoSimulationStatus::kMaxIterations;
  std::vector<ServoSample> samples;                      ///< one per vision frame
  Eigen::Vector2d goal_left = Eigen::Vector2d::Zero();   ///< goal pixel, left image
  Eigen::Vector2d goal_right = Eigen::Vector2d::Zero();  ///< goal pixel, right image
  int iterations_to_1px = -1;  ///< first frame with error < 1 px, −1 if never
  int switch_iteration = -1;   ///< first image-based frame (instrument task), −1 if never
  double final_error_px = 0.0;
  double max_rcm_distance = 0.0;    ///< mm
  double max_twist_residual = 0.0;  ///< mm/s
  double final_error_3d = 0.0;      ///< distance tip ↔ target (instrument) at the end, mm
  double seconds = 0.0;
};

/// Runs the simulation. Throws InvalidArgument for invalid options (e.g. a start behind the
/// camera).
[[nodiscard]] ServoSimulationResult simulate_servo(const ServoSimulationOptions& options,
                                                   const ProgressCallback& progress = {});

}  // namespace onlinesurg::control

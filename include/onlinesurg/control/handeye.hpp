#pragma once
/// Hand-eye calibration AX = XB, dissertation Sec. 5.2.3 ([179]): the camera pose X = T_gripper_cam
/// on the robot flange from robot poses T_base_gripper,i and camera observations T_cam_target,i of
/// a fixed target. Ceres (maximum likelihood under camera-pose noise: jointly X and Y =
/// T_base_target from N_i = A_i Y⁻¹ B_i X ≈ I, rotation weighted by σ_t/σ_r, seeded by Park's
/// method) side by side with OpenCV `calibrateHandEye` (Tsai, Park, Horaud, Andreff, Daniilidis).
///
/// Not real-time (allocates). Thread safety: pure functions.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

namespace onlinesurg::control {

/// Robot and camera poses, one pair per station.
struct HandEyeData {
  std::vector<Eigen::Isometry3d> T_base_gripper;  ///< OpenCV gripper2base
  std::vector<Eigen::Isometry3d> T_cam_target;    ///< OpenCV target2cam
};

enum class HandEyeMethod { kCeres, kTsai, kPark, kHoraud, kAndreff, kDaniilidis };
[[nodiscard]] const char* to_string(HandEyeMethod method);

struct HandEyeOptions {
  HandEyeMethod method = HandEyeMethod::kCeres;
  double target_size = 50.0;  ///< default 50; lever of the virtual points of the Ceres residual
                              ///< (and the RMS), mm, > 0
  int max_iterations = 100;   ///< default 100; Ceres iterations, ≥ 1
  /// default 150; σ_t/σ_r of the camera pose noise weighting rotation against translation, mm/rad,
  /// > 0
  double rotation_weight = 150.0;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class HandEyeStatus { kOk, kNoConvergence };

struct HandEyeResult {
  HandEyeStatus status = HandEyeStatus::kOk;
  HandEyeMethod method = HandEyeMethod::kCeres;
  Eigen::Isometry3d T_gripper_cam = Eigen::Isometry3d::Identity();  ///< X
  Eigen::Isometry3d T_base_target =
      Eigen::Isometry3d::Identity();  ///< Y (estimated for every method)
  double rms_residual = 0.0;  ///< RMS distance of the virtual target points between stations, mm
  int iterations = 0;
  double elapsed_s = 0.0;
  std::string message;
};

/// Calibrates X. Throws InvalidArgument for fewer than 3 stations, unequal sizes or non-finite
/// poses.
[[nodiscard]] HandEyeResult calibrate_hand_eye(const HandEyeData& data,
                                               const HandEyeOptions& options = {});

/// Synthetic stations around a target, with Gaussian pose noise on both sides.
struct SyntheticHandEyeOptions {
  int stations = 15;  ///< default 15; number of robot poses, ≥ 3
  double camera_rotation_noise =
      2e-3;  ///< default 2e-3; σ of the camera pose rotation noise, rad, ≥ 0
  double camera_translation_noise =
      0.3;  ///< default 0.3; σ of the camera pose translation noise, mm, ≥ 0
  double robot_rotation_noise =
      2e-4;  ///< default 2e-4; σ of the robot pose rotation noise, rad, ≥ 0
  double robot_translation_noise =
      0.05;  ///< default 0.05; σ of the robot pose translation noise, mm, ≥ 0
  unsigned seed = 1;
};

/// Poses consistent with `T_gripper_cam` and `T_base_target`, then perturbed.
[[nodiscard]] HandEyeData make_synthetic_hand_eye(const Eigen::Isometry3d& T_gripper_cam,
                                                  const Eigen::Isometry3d& T_base_target,
                                                  const SyntheticHandEyeOptions& options = {});

/// Rotation angle (rad) and translation distance (mm) between two transforms.
struct PoseError {
  double rotation = 0.0;
  double translation = 0.0;
};
[[nodiscard]] PoseError pose_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

/// Reads stations from OpenCV YAML: a sequence `stations` of maps with 4×4 matrices
/// `T_base_gripper` and `T_cam_target` (mm). Throws InputError naming the file and the station on
/// malformed input.
[[nodiscard]] HandEyeData read_hand_eye_data(const std::filesystem::path& path);
/// Writes stations in the format read_hand_eye_data() reads (atomically).
void write_hand_eye_data(const std::filesystem::path& path, const HandEyeData& data);

}  // namespace onlinesurg::control

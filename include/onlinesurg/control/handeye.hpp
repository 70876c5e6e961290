#pragma once
/// Hand-eye calibration AX = XB, dissertation Sec. 5.2.3 ([179]): the camera pose X = T_gripper_cam
/// on the robot flange from robot poses T_base_gripper,i and camera observations T_cam_target,i of
/// a fixed target. Ceres: the maximum-likelihood estimate under Gaussian pose noise on both sides
/// (camera A_i = exp(ε_i)·Ā_i, robot B_i = B̄_i·exp(φ_i), ε, φ ~ N(0, diag(σ_t² I, σ_r² I)) in
/// se(3) [v; ω]): jointly X, Y = T_base_target and the true camera poses Ā_i (with B̄_i = Y Ā_i⁻¹
/// X⁻¹), minimising Σ_i ‖W_c log(A_i Ā_i⁻¹)‖² + ‖W_r log(B̄_i⁻¹ B_i)‖², seeded by the better of
/// Park's and Daniilidis' closed forms. Without robot noise (σ_robot = 0) the latent poses drop out
/// and the residual is W_c log(A_i Y⁻¹ B_i X). Side by side with OpenCV `calibrateHandEye` (Tsai,
/// Park, Horaud, Andreff, Daniilidis).
///
/// Not real-time (allocates). Thread safety: pure functions.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>
#include "onlinesurg/core/enum_names.hpp"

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
  /// Default 500; stations accepted at most, range [3, 100000]. OpenCV's closed forms (the Ceres
  /// seed) use every pair of stations, so memory grows with the square (2000 stations > 600 MB).
  int max_stations = 500;
  /// Noise model of the Ceres estimate (the defaults are those of make_synthetic_hand_eye()).
  double camera_rotation_sigma = 2e-3;  ///< default 2e-3; σ of the camera pose rotation, rad, > 0
  double camera_translation_sigma =
      0.3;                             ///< default 0.3; σ of the camera pose translation, mm, > 0
  double robot_rotation_sigma = 2e-4;  ///< default 2e-4; σ of the robot pose rotation, rad, ≥ 0
  double robot_translation_sigma = 0.05;  ///< default 0.05; σ of the robot translation, mm, ≥ 0
                                          ///< (both robot σ zero, or both > 0)

  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class HandEyeStatus { kOk, kFailed };

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(HandEyeStatus status) {
  return enum_name(status, {"ok", "failed"});
}

struct HandEyeResult {
  HandEyeStatus status = HandEyeStatus::kOk;
  HandEyeMethod method = HandEyeMethod::kCeres;
  Eigen::Isometry3d T_gripper_cam = Eigen::Isometry3d::Identity();  ///< X
  Eigen::Isometry3d T_base_target =
      Eigen::Isometry3d::Identity();  ///< Y (estimated for every method)
  double rms_residual = 0.0;  ///< RMS distance of the virtual target points between stations, mm
  int iterations = 0;
  double seconds = 0.0;
  std::string message;
};

/// Largest translation of a pose accepted, mm (1 km): beyond, the residuals overflow (1e308: RMS
/// inf) and no robot or camera of this library works at that scale.
inline constexpr double kMaxHandEyeTranslationMm = 1e6;
/// Smallest rotation (rad) between two stations that counts as a motion for check_hand_eye_data.
inline constexpr double kMinHandEyeRotationRad = 1e-3;

/// Throws InvalidArgument naming the station and the reason unless `data` can be calibrated:
/// equal sizes, 3..max_stations stations, every pose rigid (orthonormal rotation, det +1, bottom
/// row 0 0 0 1, |t| <= kMaxHandEyeTranslationMm), and two robot motions about different axes
/// (AX = XB has no unique X otherwise: identical stations, or rotations about one axis only).
void check_hand_eye_data(const HandEyeData& data, const HandEyeOptions& options = {});

/// Calibrates X. Throws InvalidArgument for invalid options or data (check_hand_eye_data).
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

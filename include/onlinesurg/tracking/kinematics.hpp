#pragma once
/// Sensor-based state prediction of Sec. 3.2.2, (3.1)-(3.5): joint readings of the instrument robot
/// (6 arm joints + 4 EndoWrist-like joints of the needle driver, (3.1)) and of the camera robot
/// (6 joints, the laparoscope as a straight tool), forward kinematics of both, the transform
/// between the two robot bases, and the projection (3.4) of the three virtual shaft points.
///
/// Frames (all lengths in mm, angles in rad):
/// - IB: instrument robot base, CB: camera robot base, C: laparoscope optical centre (x right,
///   y down, z viewing direction; the world frame of (3.2)-(3.5)).
/// - M: instrument mount on the instrument arm's flange; origin on the shaft axis, z along the
/// shaft
///   towards the patient. E: distal end of the shaft (origin at its centre), W: yaw axis of the
///   jaws.
///
/// (3.3) with transforms written as "frame of the left index ← frame of the right index":
///   ᶜx = (ᶜᴮT_C(q_c))⁻¹ · ᶜᴮT_IB · ᴵᴮT_M(q_e1..6) · ᴹx(q_e7..10),
/// i.e. the camera arm's forward kinematics inverted, the base-to-base transform, the instrument
/// arm's forward kinematics. (The text prints the inverse on the instrument factor; read with the
/// opposite index convention, "left frame → right frame", it is the same product.)
///
/// EndoWrist-like needle driver (Fig. 3.3, robot::InstrumentGeometry and robot::endowrist_chain),
/// joints q_e7..q_e10 = [roll, wrist pitch, jaw 1, jaw 2]: roll about z_M, shaft of length L to E,
/// pitch about x_E, a wrist link of length w along the pitched shaft direction to W, the two jaws
/// rotate about y_W. The functional part's centre (the
/// tip of (3.30)) lies jaw_length/2 along the mean jaw direction; the clasper angle is |q9 − q10|.
///
/// Thread safety: a HybridKinematics is an immutable value; all methods are const and allocation
/// free.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/robot/arm.hpp"  // the arms (robot::six_axis_arm) and their inverse kinematics
#include "onlinesurg/robot/instrument.hpp"
#include "onlinesurg/robot/serial_chain.hpp"
#include "onlinesurg/tracking/shaft_model.hpp"

namespace onlinesurg::tracking {

inline constexpr int kArmJoints = 6;                                         ///< i of (3.1)
inline constexpr int kWristJoints = 4;                                       ///< j − i of (3.1)
inline constexpr int kInstrumentJoints = kArmJoints + kWristJoints;          ///< j of (3.1)
inline constexpr int kCameraJoints = 6;                                      ///< q_c
inline constexpr int kJointColumns = 1 + kInstrumentJoints + kCameraJoints;  ///< time + q

/// One joint reading q = [q_e, q_c] of (3.1)-(3.2) with its time stamp.
struct JointReadings {
  using InstrumentVector = Eigen::Matrix<double, kInstrumentJoints, 1>;
  using CameraVector = Eigen::Matrix<double, kCameraJoints, 1>;
  double time_s = 0.0;                                     ///< s
  InstrumentVector instrument = InstrumentVector::Zero();  ///< q_e: 6 arm + roll, pitch, jaw 1, 2
  CameraVector camera = CameraVector::Zero();              ///< q_c: 6 camera arm joints

  [[nodiscard]] bool finite() const;
};

/// The instrument in the camera frame C, what (3.3) delivers.
struct InstrumentPose {
  Eigen::Isometry3d T_C_M = Eigen::Isometry3d::Identity();  ///< mount
  Eigen::Isometry3d T_C_E = Eigen::Isometry3d::Identity();  ///< distal shaft end, z along shaft
  Eigen::Isometry3d T_C_W = Eigen::Isometry3d::Identity();  ///< yaw axis; x = mean jaw direction
  Eigen::Vector3d jaw_tip_1 = Eigen::Vector3d::Zero();      ///< mm
  Eigen::Vector3d jaw_tip_2 = Eigen::Vector3d::Zero();      ///< mm
  double clasper_rad = 0.0;                                 ///< |q_e9 − q_e10|
  ShaftAxis axis;  ///< distal end, direction towards the trocar, radius, k3 distance, tip
};

/// The robot description of the hybrid tracker: both arms, the needle driver, the base-to-base
/// transform ᶜᴮT_IB and the laparoscope camera g of (3.4) (its distortion is the optional remap).
class HybridKinematics {
 public:
  /// Throws InvalidArgument when an arm does not have 6 joints, the geometry is invalid or the
  /// base-to-base transform is not a finite rigid transform.
  HybridKinematics(robot::SerialChain instrument_arm, const robot::InstrumentGeometry& wrist,
                   robot::SerialChain camera_arm, const Eigen::Isometry3d& T_CB_IB,
                   camera::PinholeCamera camera);

  [[nodiscard]] const robot::SerialChain& instrument_arm() const { return instrument_arm_; }
  [[nodiscard]] const robot::SerialChain& camera_arm() const { return camera_arm_; }
  [[nodiscard]] const robot::SerialChain& wrist_chain() const { return wrist_chain_; }
  [[nodiscard]] const robot::InstrumentGeometry& wrist() const { return wrist_; }
  [[nodiscard]] const Eigen::Isometry3d& base_to_base() const { return T_CB_IB_; }
  [[nodiscard]] const camera::PinholeCamera& camera() const { return camera_; }

  /// The same robots with another base-to-base transform (e.g. a calibration error).
  [[nodiscard]] HybridKinematics with_base_to_base(const Eigen::Isometry3d& T_CB_IB) const;

  /// ᶜᴮT_C(q_c): the optical centre in the camera robot base.
  [[nodiscard]] Eigen::Isometry3d camera_pose(const JointReadings& q) const;
  /// ᶜT_IB = (ᶜᴮT_C)⁻¹ · ᶜᴮT_IB: the instrument robot base in the camera frame.
  [[nodiscard]] Eigen::Isometry3d instrument_base_in_camera(const JointReadings& q) const;
  /// (3.3) for the shaft, the wrist and the jaws. nullopt for non-finite readings.
  [[nodiscard]] std::optional<InstrumentPose> instrument_in_camera(const JointReadings& q) const;
  /// (3.5): the three virtual points and the tip projected with g. nullopt for non-finite
  /// readings or points behind the camera.
  [[nodiscard]] std::optional<KinematicPrediction> predict(const JointReadings& q) const;

 private:
  robot::SerialChain instrument_arm_;
  robot::SerialChain camera_arm_;
  robot::SerialChain wrist_chain_;
  robot::InstrumentGeometry wrist_;
  Eigen::Isometry3d T_CB_IB_;
  camera::PinholeCamera camera_;
};

/// A base-to-base calibration error: `rotation_deg` about a fixed oblique axis, then
/// `translation_mm` along a fixed oblique direction (fixed so that runs compare). Right-multiplied
/// onto the true ᶜᴮT_ᴵᴮ it is the calibration a tracker believes: the synthetic sequences'
/// (SyntheticOptions::base_*_error) and the DDS laparoscope rig's.
[[nodiscard]] Eigen::Isometry3d calibration_error(double rotation_deg, double translation_mm);

/// Robot description file (JSON):
/// { "instrument_arm": {"dh": [{"type": "revolute"|"prismatic", "a", "alpha", "d", "theta"}...],
///                      "base": T, "tool": T},
///   "endowrist": {"shaft_length_mm", "shaft_radius_mm", "wrist_length_mm", "jaw_length_mm",
///                 "model_length_mm"},
///   "camera_arm": {...as instrument_arm...},
///   "base_to_base": T,   // ᶜᴮT_IB
///   "camera": {"width", "height", "fx", "fy", "cx", "cy", "distortion": [k1, k2, p1, p2, k3]} }
/// with T = {"rotation_vector": [rx, ry, rz] (axis·angle, rad), "translation_mm": [x, y, z]}.
/// Throws InputError naming the file and the field.
[[nodiscard]] HybridKinematics read_robot_description(const std::filesystem::path& path);
/// Writes the description above atomically.
void write_robot_description(const std::filesystem::path& path, const HybridKinematics& robot);

/// Column names of a joint CSV: time_s, e1..e10, c1..c6.
[[nodiscard]] const std::vector<std::string>& joint_csv_header();
/// Reads a joint CSV (kJointColumns columns). NaN values are kept (the tracker reports them);
/// ±Inf or magnitudes above 1e6 (s, rad or mm) are refused. Throws InputError naming the file and
/// line for anything else.
[[nodiscard]] std::vector<JointReadings> read_joint_csv(const std::filesystem::path& path);
void write_joint_csv(const std::filesystem::path& path, const std::vector<JointReadings>& rows);

}  // namespace onlinesurg::tracking

#pragma once
/// Features of full JIGSAWS kinematics (Gao et al. 2014): the 76 columns of a line are four arms
/// (master left, master right, slave left, slave right), each 19 numbers: tool tip xyz (m), a
/// 3×3 rotation matrix (9, row-major), linear velocity (3, m/s), angular velocity (3, rad/s),
/// gripper angle (rad). The path features of Sec. 4.2.1 (features.hpp) keep only positions and a
/// binary gripper; these keep what the data holds, per arm:
/// - position (3);
/// - orientation relative to a reference orientation of that arm (the chordal mean over the data
///   the normaliser was fitted on), as a rotation vector (3, a minimal parameterisation that is
///   well away from its π singularity because the reference is central);
/// - linear velocity (3) and angular velocity expressed in the tool frame, Rᵀω (3), so a user
///   who holds the tool turned differently makes the same wrist roll look the same;
/// - gripper angle (1, continuous).
/// Frames are averaged in blocks of `decimation` (the temporal resampling; its spacing is chosen
/// by cross-validation on training users, see kinematic_recognizer.hpp), then standardised with
/// the mean and deviation of the data the normaliser was fitted on: a trial (per-trial
/// normalisation) or all trials of a user; neither uses labels.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture {

inline constexpr int kJigsawsColumns = 76;
inline constexpr int kJigsawsArmColumns = 19;
/// A row of a (column-major) matrix or a row vector, without a copy.
using RowRef = Eigen::Ref<const Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;
using MutableRowRef = Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>>;
/// The four arms of a JIGSAWS line, in column order.
enum JigsawsArm : int { kMasterLeft = 0, kMasterRight = 1, kSlaveLeft = 2, kSlaveRight = 3 };

/// Parses a kinematics file (whitespace or comma separated, 76 numbers a line) into a T×76
/// matrix in the units of the file. Throws InputError on a line without 76 finite numbers or no
/// lines.
[[nodiscard]] Eigen::MatrixXd parse_jigsaws_columns(std::string_view text,
                                                    const std::string& source);
[[nodiscard]] Eigen::MatrixXd read_jigsaws_columns(const std::filesystem::path& path);
/// The slave positions and gripper states of a T×76 matrix as a Trajectory (the same result as
/// parse_jigsaws_kinematics on the file's text).
[[nodiscard]] Trajectory jigsaws_trajectory(const Eigen::MatrixXd& columns,
                                            const JigsawsOptions& options = {});

struct KinematicFeatureOptions {
  bool slave = true;               ///< default true; use the two slave (patient-side) arms
  bool master = false;             ///< default false; also the two master (surgeon-side) arms
  bool positions = true;           ///< default true
  bool rotations = true;           ///< default true; relative rotation vector
  bool linear_velocities = true;   ///< default true
  bool angular_velocities = true;  ///< default true; in the tool frame
  bool gripper = true;             ///< default true
  int decimation = 3;              ///< default 3 frames (30 Hz -> 10 Hz); [1, 60]
  double min_deviation = 1e-9;     ///< default 1e-9; features with a smaller spread map to 0, > 0
  [[nodiscard]] bool is_valid(std::string* why) const;
  /// Features per (decimated) frame, D.
  [[nodiscard]] int dimension() const;
};

/// Reference orientations + standardisation, fitted on unlabelled kinematics.
/// Thread safety: immutable after fit; const members are reentrant.
class KinematicNormalizer {
 public:
  KinematicNormalizer() = default;
  /// Fits on the frames of all given T×76 matrices. Throws InvalidArgument for invalid options,
  /// no frames, or a matrix without 76 columns.
  [[nodiscard]] static KinematicNormalizer fit(const std::vector<const Eigen::MatrixXd*>& trials,
                                               const KinematicFeatureOptions& options = {});
  [[nodiscard]] static KinematicNormalizer fit(const Eigen::MatrixXd& trial,
                                               const KinematicFeatureOptions& options = {});

  /// Raw (not standardised) features of one 76-column line into `out` (D values). No allocation.
  void frame_features(const RowRef& line, MutableRowRef out) const;
  /// Decimated, standardised features: ⌈T / decimation⌉ × D. Feature frame k covers lines
  /// [k·decimation, (k+1)·decimation).
  [[nodiscard]] Eigen::MatrixXd apply(const Eigen::MatrixXd& columns) const;
  /// Standardises one raw feature frame in place.
  void standardize(MutableRowRef features) const;

  [[nodiscard]] const KinematicFeatureOptions& options() const { return options_; }
  [[nodiscard]] const Eigen::RowVectorXd& mean() const { return mean_; }
  [[nodiscard]] const Eigen::RowVectorXd& deviation() const { return deviation_; }

 private:
  KinematicFeatureOptions options_;
  std::array<Eigen::Matrix3d, 4> reference_{
      Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(),
      Eigen::Matrix3d::Identity()};
  Eigen::RowVectorXd mean_;
  Eigen::RowVectorXd inverse_deviation_;
  Eigen::RowVectorXd deviation_;
};

/// The rotation matrix of `arm` in a 76-column line (row-major entries 4-12 of the arm).
[[nodiscard]] Eigen::Matrix3d jigsaws_rotation(const RowRef& line, int arm);

}  // namespace onlinesurg::gesture

#pragma once
/// Replay devices: recorded kinematics and image folders played back through the device
/// interfaces, so that everything above them runs without hardware.
///
/// Timing: kinematics replay in real time on the device's clock (the sample whose recorded time
/// has passed since construction); after the last sample the readings age into kStale and
/// kDisconnected, as a device that stopped answering. Image folders deliver one pair per read()
/// (kStepped, for batch processing) or by a frame rate (kRealTime, skipped pairs counted as
/// dropped); a stepped read past the last pair reports kDisconnected (end of stream).
///
/// Replays are read only: valid commands are refused with kUnsupported (after the validity and
/// age checks of CommandGuard, so invalid ones are counted as such).
///
/// Thread safety: every method locks an internal mutex.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "onlinesurg/adapters/interfaces.hpp"
#include "onlinesurg/gesture/trajectory.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/robot/serial_chain.hpp"

namespace onlinesurg::adapters {

/// One recorded instant of an arm.
struct ArmRecord {
  double time_s = 0.0;  ///< recorded time, s, non-decreasing
  JointState joints;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< T_base_tool, mm
  Vector6d twist = Vector6d::Zero();                       ///< [v mm/s; ω rad/s], base frame
};

/// A recorded arm: records in time order, every one with `dof` joint positions.
struct ArmRecording {
  std::vector<ArmRecord> records;
  int dof = 0;
};

/// Kinematics CSV: `time_s,q1,…,qn` (header optional, `#` comments) with n = chain.dof(); joints
/// in rad or mm. measured_cp is the chain's forward kinematics, measured_cv J(q)·q̇ with q̇ the
/// finite difference to the next record (zero at the last). Throws InputError naming the file,
/// row and column for a wrong column count, non-finite values, |value| > 1e6 or time going back.
[[nodiscard]] ArmRecording read_kinematics_csv(const std::filesystem::path& path,
                                               const robot::SerialChain& chain);

/// The four arms of a JIGSAWS kinematics file (gesture/trajectory.hpp describes the layout).
enum class JigsawsArm { kMasterLeft = 0, kMasterRight = 1, kSlaveLeft = 2, kSlaveRight = 3 };

/// One arm of a JIGSAWS kinematics file: pose from its xyz (× position_scale) and its 9 rotation
/// entries (row-major R_base_tool), twist from its linear (× position_scale) and angular
/// velocities, measured_js = the gripper angle (1 joint, rad); record n at n / rate_hz. Throws
/// InputError naming the file and line for lines without 76 numbers or non-finite values.
[[nodiscard]] ArmRecording read_jigsaws_arm(const std::filesystem::path& path, JigsawsArm arm,
                                            const gesture::JigsawsOptions& options = {});

struct ReplayArmOptions {
  std::string name = "PSM1";  ///< default "PSM1"
  SafetyOptions safety{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// An ArmInterface that plays an ArmRecording back in real time (setpoints = measurements).
class ReplayArm final : public ArmInterface {
 public:
  /// Throws InvalidArgument for an empty recording, invalid options or records of the wrong size.
  explicit ReplayArm(ArmRecording recording, const ReplayArmOptions& options = {},
                     std::shared_ptr<const Clock> clock = steady_clock_source());

  [[nodiscard]] std::string name() const override { return options_.name; }
  [[nodiscard]] int dof() const override { return recording_.dof; }
  Sample<JointState> measured_js() override;
  Sample<JointState> setpoint_js() override;
  Sample<Eigen::Isometry3d> measured_cp() override;
  Sample<Eigen::Isometry3d> setpoint_cp() override;
  Sample<Vector6d> measured_cv() override;
  Sample<OperatingState> operating_state() override;
  CommandStatus servo_jp(const JointCommand& command) override;
  CommandStatus servo_cp(const PoseCommand& command) override;
  CommandStatus servo_cv(const TwistCommand& command) override;
  CommandStatus state_command(StateCommand command) override;
  [[nodiscard]] CommandCounters command_counters() const override;

  /// Time of the last record after the start, s (the replay's length).
  [[nodiscard]] double duration_s() const;

 private:
  const ArmRecord& current(TimePoint* stamp, std::uint64_t* sequence);
  template <typename T, typename F>
  Sample<T> read_as(const F& value);
  /// A command's answer: `check` (the guard's check, read-only) after the replay's clock.
  template <typename F>
  CommandStatus check_command(const F& check);

  ArmRecording recording_;
  ReplayArmOptions options_;
  mutable std::mutex mutex_;
  CommandGuard guard_;
  TimePoint start_;
};

enum class ReplayTiming {
  kStepped,   ///< each read() delivers the next item, stamped now
  kRealTime,  ///< the item due at the replay rate since construction; skipped ones are dropped
};

struct ImageFolderOptions {
  std::string name = "stereo";                     ///< default "stereo"
  ReplayTiming timing = ReplayTiming::kStepped;    ///< default kStepped
  double frame_rate_hz = 25.0;                     ///< default 25; kRealTime only, frames/s, > 0
  io::ImageMode mode = io::ImageMode::kUnchanged;  ///< default as stored
  SafetyOptions safety{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// One stereo pair of a folder.
struct ImagePair {
  std::string name;
  std::filesystem::path left;
  std::filesystem::path right;
};

/// The pairs of a folder in the layout `onlinesurg stereo --pairs` reads: sub-folders holding
/// left.* and right.*, or files <name>_left.* / <name>_right.* (extensions .png .ppm .pgm .tif
/// .tiff .jpg .bmp), sorted by name. Throws InputError when the folder is missing or has no pair.
[[nodiscard]] std::vector<ImagePair> discover_image_pairs(const std::filesystem::path& folder);

/// A stereo camera replaying the pairs of a folder. Images are read when delivered
/// (io::read_image): a broken image throws InputError naming the file from read().
class ImageFolderStereoCamera final : public StereoCameraInterface {
 public:
  /// Throws InputError (folder) or InvalidArgument (options).
  explicit ImageFolderStereoCamera(const std::filesystem::path& folder,
                                   const ImageFolderOptions& options = {},
                                   std::shared_ptr<const Clock> clock = steady_clock_source());
  [[nodiscard]] std::string name() const override { return options_.name; }
  Sample<StereoImages> read() override;
  [[nodiscard]] std::uint64_t dropped_frames() const override;
  [[nodiscard]] const std::vector<ImagePair>& pairs() const noexcept { return pairs_; }

 private:
  std::vector<ImagePair> pairs_;
  ImageFolderOptions options_;
  mutable std::mutex mutex_;
  CommandGuard guard_;
  TimePoint start_;
  Sample<StereoImages> last_;
  std::size_t next_ = 0;  // kStepped: index of the next pair
  std::uint64_t dropped_ = 0;
};

}  // namespace onlinesurg::adapters

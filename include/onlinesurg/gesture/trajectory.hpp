#pragma once
/// Recorded trajectories of the two instruments, dissertation Sec. 4.2.1: per sample and instrument
/// s_i,n = (x, y, z, f_x, f_y, f_z, g, t), sampled at about 10 Hz.
///
/// Project CSV format (one sample a line, comma separated, `#` comments allowed, header optional):
///
///     t,lx,ly,lz,lfx,lfy,lfz,lg,rx,ry,rz,rfx,rfy,rfz,rg
///
/// t the timestamp in s (non-decreasing), then for the left (l) and the right (r) instrument the
/// tip position in mm, the tip force in N and the gripper state (1 closed, 0 open).
///
/// JIGSAWS kinematics (Gao et al. 2014): 76 numbers a line at 30 Hz; columns 1-19 master left,
/// 20-38 master right, 39-57 slave left, 58-76 slave right, each 19 = xyz (m), 9 rotation
/// entries, 3 linear and 3 angular velocities, gripper angle (rad). Transcriptions hold
/// "start_frame end_frame G#" a line, frames 1-based and inclusive.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "onlinesurg/io/csv.hpp"

namespace onlinesurg::gesture {

/// Index of an instrument in a sample.
enum Instrument : int { kLeft = 0, kRight = 1 };

/// One instrument at one instant.
struct InstrumentState {
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  ///< tip position p_i,n
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();      ///< force at the distal end
  double gripper = 0;                                     ///< 1 closed, 0 open
};

/// Both instruments at one timestamp.
struct TrajectorySample {
  double time_s = 0;
  std::array<InstrumentState, 2> instrument;  ///< [kLeft], [kRight]
};

/// A recorded demonstration: samples in time order.
struct Trajectory {
  std::vector<TrajectorySample> samples;
  [[nodiscard]] std::size_t size() const { return samples.size(); }
  [[nodiscard]] bool empty() const { return samples.empty(); }
};

/// Throws InvalidArgument (naming `source` and the sample) when a value is not finite or a
/// timestamp goes backwards.
void check_trajectory(const Trajectory& trajectory, const std::string& source);

/// Project CSV text -> trajectory. Throws InputError (ragged lines, wrong column count, NaN,
/// timestamps going backwards, no samples).
[[nodiscard]] Trajectory parse_trajectory_csv(std::string_view text, const std::string& source);
[[nodiscard]] Trajectory read_trajectory_csv(const std::filesystem::path& path);
/// Trajectory -> the CSV table with the documented header.
[[nodiscard]] io::CsvTable trajectory_table(const Trajectory& trajectory);
void write_trajectory_csv(const std::filesystem::path& path, const Trajectory& trajectory);

/// Options for reading JIGSAWS kinematics.
struct JigsawsOptions {
  double rate_hz = 30.0;              ///< default 30; sampling rate of the files, > 0
  double position_scale = 1000.0;     ///< default 1000 (m -> mm), > 0
  double gripper_closed_below = 0.0;  ///< default 0 rad; gripper angle below this counts as closed
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Reads JIGSAWS kinematics, keeping the slave positions (columns 39-41, 58-60) and gripper angles
/// (57, 76); forces are zero (JIGSAWS has none). Throws InputError on lines without 76 numbers.
[[nodiscard]] Trajectory parse_jigsaws_kinematics(std::string_view text, const std::string& source,
                                                  const JigsawsOptions& options = {});
[[nodiscard]] Trajectory read_jigsaws_kinematics(const std::filesystem::path& path,
                                                 const JigsawsOptions& options = {});

/// One labelled segment of a JIGSAWS transcription (frames 1-based, inclusive).
struct JigsawsSegment {
  int start_frame = 0;
  int end_frame = 0;
  std::string gesture;  ///< "G1" … "G15"
};
[[nodiscard]] std::vector<JigsawsSegment> parse_jigsaws_transcription(std::string_view text,
                                                                      const std::string& source);
[[nodiscard]] std::vector<JigsawsSegment> read_jigsaws_transcription(
    const std::filesystem::path& path);

/// Samples [first, last] (0-based, inclusive) of `trajectory`; throws when out of range.
[[nodiscard]] Trajectory slice(const Trajectory& trajectory, std::size_t first, std::size_t last);

}  // namespace onlinesurg::gesture

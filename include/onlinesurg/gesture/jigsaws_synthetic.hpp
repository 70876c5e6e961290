#pragma once
/// Synthetic JIGSAWS-format kinematics (76 columns at 30 Hz) with known gestures, for tests and
/// measurements where the real data (which cannot be shipped) is absent. Deterministic for a
/// seed (core::Random).
///
/// Gestures (per phase s ∈ [0, 1], minimum-jerk movements between targets):
/// - G1 reach: the right tool moves (20, 10, 0) mm while its gripper opens and closes;
/// - G2 drive needle: the same movement of the right tool, gripper closed, wrist roll out to
///   100° and back;
/// - G3 pull suture: the left tool moves (0, -30, 15) mm, gripper closed;
/// - G4 transfer: the same movement of the left tool with a 90° wrist roll out and back, the
///   right gripper opening and closing;
/// - G5 return: both tools back to their home positions;
/// - G6 release: the tools almost still, the right gripper opens wide and closes, the left
///   wrist rolls −60° and back.
/// G1/G2 and G3/G4 share their paths: only orientation and gripper tell them apart, so the path
/// features of Sec. 4.2.1 cannot, while the kinematic features (kinematics.hpp) can. A trial is
/// `cycles` repetitions of {G1 G2 | G2 G1} {G3 G4 | G4 G3} G5 [G6, probability 0.5]; the
/// pairs last equally long.
/// Commands (for spotting in a stream, not part of a trial's grammar):
/// - G7 double squeeze: both grippers open wide twice, the tools still;
/// - G8 circle: the right tool draws a 15 mm circle while rolling its wrist 90° and back;
/// - G9 wave: the left tool moves ±15 mm sideways twice while rolling ±45°.
/// Surgeons differ in workspace offset, movement size, speed, the orientation they hold the tools
/// in, gripper bias and gain, tremor, and spread between their own repetitions.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture {

inline constexpr int kSyntheticSurgicalGestures = 6;  ///< G1…G6
inline constexpr int kSyntheticCommandFirst = 7;      ///< G7…G9 are commands
inline constexpr int kSyntheticGestureCount = 9;

struct SyntheticSurgeon {
  std::string name = "B";                               ///< JIGSAWS user letter
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();  ///< workspace offset
  double scale = 1.0;                                   ///< size of all movements
  double speed = 1.0;                                   ///< > 1 faster
  double tool_yaw_rad = 0;    ///< how the tools are held: base orientation about z …
  double tool_pitch_rad = 0;  ///< … and about x
  double gripper_bias_rad = 0;
  double gripper_gain = 1.0;
  double tremor_mm = 0.2;   ///< position noise per frame (standard deviation)
  double variation = 0.15;  ///< relative spread of durations and amplitudes
  std::uint64_t seed = 1;
};

/// A surgeon of the population: offset ±40 mm, scale 0.75-1.3, speed 0.7-1.4, tool yaw ±40°,
/// pitch ±25°, gripper bias ±0.2 rad, gain 0.7-1.3, tremor 0.1-0.4 mm, spread 0.1-0.2.
[[nodiscard]] SyntheticSurgeon random_surgeon(std::uint64_t seed, const std::string& name);

/// Kinematics (T×76, file units) and the transcription (frames 1-based, inclusive).
struct SyntheticKinematics {
  Eigen::MatrixXd columns;
  std::vector<JigsawsSegment> segments;
};

/// The gestures `sequence` (numbers 1…kSyntheticGestureCount) performed one after the other by
/// `surgeon`, contiguous; `seed` selects the repetition. Throws InvalidArgument for an unknown
/// gesture or an empty sequence.
[[nodiscard]] SyntheticKinematics synthesize_gesture_sequence(const SyntheticSurgeon& surgeon,
                                                              const std::vector<int>& sequence,
                                                              std::uint64_t seed);
/// A Suturing-like trial (see the file comment); `trial` selects the repetition.
[[nodiscard]] SyntheticKinematics synthesize_jigsaws_trial(const SyntheticSurgeon& surgeon,
                                                           int trial, int cycles = 3);

/// A long stream of manipulation (trial cycles) with a command (G7-G9, drawn uniformly) after
/// every `min_cycles`…`max_cycles` cycles, until `cycles` cycles are done.
[[nodiscard]] SyntheticKinematics synthesize_command_stream(const SyntheticSurgeon& surgeon,
                                                            int cycles, int min_cycles,
                                                            int max_cycles, std::uint64_t seed);

/// Writes a JIGSAWS task folder: DIR/kinematics/AllGestures/<task>_<name><trial 3 digits>.txt
/// (76 numbers a line, space separated) and DIR/transcriptions/… ("start end G#" a line);
/// returns the number of trials written.
std::size_t write_synthetic_jigsaws(const std::filesystem::path& dir, const std::string& task,
                                    const std::vector<SyntheticSurgeon>& surgeons,
                                    int trials_per_surgeon, int cycles = 3);

}  // namespace onlinesurg::gesture

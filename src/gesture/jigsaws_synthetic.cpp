#include "onlinesurg/gesture/jigsaws_synthetic.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/gesture/kinematics.hpp"
#include "onlinesurg/io/file.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRateHz = 30.0;
constexpr double kGripRest = 0.15;  ///< rad, closed gripper
/// Frames at 30 Hz of G1…G9 at speed 1.
/// G1/G2 and G3/G4 last equally long (their speed does not tell them apart either).
constexpr std::array<int, kSyntheticGestureCount> kBaseFrames = {66, 66, 66, 66, 70,
                                                                 50, 45, 60, 60};

/// Both arms' noiseless state at one frame: position (mm), wrist roll (rad), gripper (rad).
struct ArmState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0;
  double grip = 0;
};

double min_jerk(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }

/// Offset of one arm from the gesture's start, its roll and gripper opening (canonical, amplitude
/// 1) at phase s. G5 (return) is handled by the caller.
ArmState arm_motion(int gesture, int arm, double s) {
  ArmState m;
  const double bump = std::sin(kPi * s);
  const bool right = arm == 1;
  switch (gesture) {
    case 1:
    case 2:
      if (right) m.position = Eigen::Vector3d(20, 10, 0) * min_jerk(s);
      if (right && gesture == 1) m.grip = 1.0 * bump;
      if (right && gesture == 2) m.roll = 100.0 * kPi / 180 * bump;
      break;
    case 3:
    case 4:
      if (!right) m.position = Eigen::Vector3d(0, -30, 15) * min_jerk(s);
      if (!right && gesture == 4) m.roll = 90.0 * kPi / 180 * bump;
      if (right && gesture == 4) m.grip = 1.0 * bump;
      break;
    case 6:
      m.position = Eigen::Vector3d(2, 0, 0) * bump;
      if (right) m.grip = 1.2 * bump;
      if (!right) m.roll = -60.0 * kPi / 180 * bump;
      break;
    case 7:
      m.grip = 1.2 * std::pow(std::sin(2 * kPi * s), 2);
      break;
    case 8:
      if (right) {
        m.position = 15 * Eigen::Vector3d(std::cos(2 * kPi * s) - 1, std::sin(2 * kPi * s), 0);
        m.roll = 90.0 * kPi / 180 * bump;
      }
      break;
    case 9:
      if (!right) {
        m.position = Eigen::Vector3d(15 * std::sin(4 * kPi * s), 0, 0);
        m.roll = 45.0 * kPi / 180 * std::sin(4 * kPi * s);
      }
      break;
    default:
      break;
  }
  return m;
}

/// Appends one gesture's frames (noiseless) to `frames`, starting from `state`.
void add_gesture(const SyntheticSurgeon& u, int gesture, Random& rng,
                 const std::array<Eigen::Vector3d, 2>& home, std::array<ArmState, 2>& state,
                 std::vector<std::array<ArmState, 2>>& frames) {
  const double spread = std::clamp(1 + u.variation * rng.normal(), 0.6, 1.4);
  const int n =
      std::max(20, static_cast<int>(std::lround(kBaseFrames[static_cast<std::size_t>(gesture - 1)] /
                                                u.speed * spread)));
  const double amp = u.scale * std::clamp(1 + u.variation * rng.normal(), 0.6, 1.4);
  const std::array<ArmState, 2> start = state;
  for (int f = 0; f < n; ++f) {
    const double s = static_cast<double>(f + 1) / n;
    for (int a = 0; a < 2; ++a) {
      ArmState& st = state[static_cast<std::size_t>(a)];
      const ArmState& s0 = start[static_cast<std::size_t>(a)];
      if (gesture == 5) {
        st.position = s0.position + (home[static_cast<std::size_t>(a)] - s0.position) * min_jerk(s);
        st.roll = s0.roll;
        st.grip = 0;
        continue;
      }
      const ArmState m = arm_motion(gesture, a, s);
      st.position = s0.position + amp * m.position;
      st.roll = s0.roll + m.roll * std::clamp(amp / u.scale, 0.6, 1.4);
      st.grip = m.grip;
    }
    frames.push_back(state);
  }
}

/// Writes one arm's 19 columns from the noiseless frames (velocities by central differences).
void fill_arm(const SyntheticSurgeon& u, const std::vector<std::array<ArmState, 2>>& frames,
              int arm, int column, double position_gain, Random& rng, Eigen::MatrixXd& out) {
  const auto t_len = static_cast<Eigen::Index>(frames.size());
  const Eigen::Matrix3d base = (Eigen::AngleAxisd(u.tool_yaw_rad, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(u.tool_pitch_rad, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  for (Eigen::Index t = 0; t < t_len; ++t) {
    const ArmState& s = frames[static_cast<std::size_t>(t)][static_cast<std::size_t>(arm)];
    const ArmState& prev = frames[static_cast<std::size_t>(std::max<Eigen::Index>(t - 1, 0))]
                                 [static_cast<std::size_t>(arm)];
    const ArmState& next =
        frames[static_cast<std::size_t>(std::min(t + 1, t_len - 1))][static_cast<std::size_t>(arm)];
    const double dt =
        static_cast<double>(std::min(t + 1, t_len - 1) - std::max<Eigen::Index>(t - 1, 0)) /
        kRateHz;
    Eigen::Vector3d p = s.position + u.offset_mm;
    for (int k = 0; k < 3; ++k) p[k] += u.tremor_mm * rng.normal();
    const double roll = s.roll + 0.01 * rng.normal();
    const Eigen::Matrix3d r =
        base * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    Eigen::Vector3d v =
        dt > 0 ? Eigen::Vector3d((next.position - prev.position) / dt) : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) v[k] += 2.0 * rng.normal();
    const double roll_rate = dt > 0 ? (next.roll - prev.roll) / dt : 0;
    Eigen::Vector3d w = base * Eigen::Vector3d(0, 0, roll_rate);
    for (int k = 0; k < 3; ++k) w[k] += 0.05 * rng.normal();
    const double grip =
        u.gripper_bias_rad + u.gripper_gain * (kGripRest + s.grip) + 0.01 * rng.normal();
    out.row(t).segment<3>(column) = (position_gain * 1e-3 * p).transpose();
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) out(t, column + 3 + 3 * i + j) = r(i, j);
    }
    out.row(t).segment<3>(column + 12) = (position_gain * 1e-3 * v).transpose();
    out.row(t).segment<3>(column + 15) = w.transpose();
    out(t, column + 18) = grip;
  }
}

std::string format_line(const Eigen::RowVectorXd& row) {
  std::string line;
  char buf[32];
  for (Eigen::Index c = 0; c < row.size(); ++c) {
    std::snprintf(buf, sizeof buf, "    %.7e", row[c]);
    line += buf;
  }
  return line + "\n";
}

}  // namespace

SyntheticSurgeon random_surgeon(std::uint64_t seed, const std::string& name) {
  Random rng(seed * 0x9E3779B97F4A7C15ULL + 17);
  SyntheticSurgeon u;
  u.name = name;
  u.offset_mm = Eigen::Vector3d(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-40, 40));
  u.scale = rng.uniform(0.75, 1.3);
  u.speed = rng.uniform(0.7, 1.4);
  u.tool_yaw_rad = rng.uniform(-40, 40) * kPi / 180;
  u.tool_pitch_rad = rng.uniform(-25, 25) * kPi / 180;
  u.gripper_bias_rad = rng.uniform(-0.2, 0.2);
  u.gripper_gain = rng.uniform(0.7, 1.3);
  u.tremor_mm = rng.uniform(0.1, 0.4);
  u.variation = rng.uniform(0.1, 0.2);
  u.seed = seed;
  return u;
}

SyntheticKinematics synthesize_gesture_sequence(const SyntheticSurgeon& surgeon,
                                                const std::vector<int>& sequence,
                                                std::uint64_t seed) {
  check_argument(!sequence.empty(), "synthesize_gesture_sequence: empty sequence");
  Random rng(surgeon.seed * 1000003ULL + seed * 7919ULL + 5);
  const std::array<Eigen::Vector3d, 2> home = {Eigen::Vector3d(-30, 0, 0),
                                               Eigen::Vector3d(30, 0, 0)};
  std::array<ArmState, 2> state;
  state[0].position = home[0];
  state[1].position = home[1];
  std::vector<std::array<ArmState, 2>> frames;
  SyntheticKinematics out;
  for (const int g : sequence) {
    check_argument(g >= 1 && g <= kSyntheticGestureCount, "synthesize_gesture_sequence: gesture ",
                   g, " is not in 1..", kSyntheticGestureCount);
    const int start = static_cast<int>(frames.size()) + 1;
    add_gesture(surgeon, g, rng, home, state, frames);
    out.segments.push_back({start, static_cast<int>(frames.size()), detail::concat("G", g)});
  }
  out.columns = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(frames.size()), kJigsawsColumns);
  for (int arm = 0; arm < 2; ++arm) {
    fill_arm(surgeon, frames, arm, (kSlaveLeft + arm) * kJigsawsArmColumns, 1.0, rng, out.columns);
    fill_arm(surgeon, frames, arm, (kMasterLeft + arm) * kJigsawsArmColumns, 3.0, rng, out.columns);
  }
  return out;
}

SyntheticKinematics synthesize_jigsaws_trial(const SyntheticSurgeon& surgeon, int trial,
                                             int cycles) {
  check_argument(cycles >= 1, "synthesize_jigsaws_trial: cycles must be >= 1");
  Random rng(surgeon.seed * 31ULL + static_cast<std::uint64_t>(trial) * 131ULL + 3);
  std::vector<int> sequence;
  for (int c = 0; c < cycles; ++c) {
    // G1/G2 and G3/G4 in either order, so where a tool starts does not tell them apart.
    const bool swap12 = rng.uniform() < 0.5;
    const bool swap34 = rng.uniform() < 0.5;
    sequence.insert(sequence.end(),
                    {swap12 ? 2 : 1, swap12 ? 1 : 2, swap34 ? 4 : 3, swap34 ? 3 : 4, 5});
    if (rng.uniform() < 0.5) sequence.push_back(6);
  }
  return synthesize_gesture_sequence(surgeon, sequence, static_cast<std::uint64_t>(trial) + 1000);
}

SyntheticKinematics synthesize_command_stream(const SyntheticSurgeon& surgeon, int cycles,
                                              int min_cycles, int max_cycles, std::uint64_t seed) {
  check_argument(cycles >= 1 && min_cycles >= 1 && max_cycles >= min_cycles,
                 "synthesize_command_stream: need cycles >= 1 and 1 <= min_cycles <= max_cycles");
  Random rng(surgeon.seed * 977ULL + seed * 131071ULL + 11);
  std::vector<int> sequence;
  int next = min_cycles +
             static_cast<int>(rng.index(static_cast<std::uint64_t>(max_cycles - min_cycles + 1)));
  for (int c = 1; c <= cycles; ++c) {
    const bool swap12 = rng.uniform() < 0.5;
    const bool swap34 = rng.uniform() < 0.5;
    sequence.insert(sequence.end(),
                    {swap12 ? 2 : 1, swap12 ? 1 : 2, swap34 ? 4 : 3, swap34 ? 3 : 4, 5});
    if (rng.uniform() < 0.5) sequence.push_back(6);
    if (c == next) {
      sequence.push_back(kSyntheticCommandFirst + static_cast<int>(rng.index(3)));
      next += min_cycles +
              static_cast<int>(rng.index(static_cast<std::uint64_t>(max_cycles - min_cycles + 1)));
    }
  }
  return synthesize_gesture_sequence(surgeon, sequence, seed + 500000);
}

std::size_t write_synthetic_jigsaws(const std::filesystem::path& dir, const std::string& task,
                                    const std::vector<SyntheticSurgeon>& surgeons,
                                    int trials_per_surgeon, int cycles) {
  check_argument(trials_per_surgeon >= 1 && trials_per_surgeon <= 999,
                 "write_synthetic_jigsaws: trials_per_surgeon in [1, 999]");
  std::filesystem::create_directories(dir / "kinematics" / "AllGestures");
  std::filesystem::create_directories(dir / "transcriptions");
  std::size_t written = 0;
  for (const SyntheticSurgeon& u : surgeons) {
    for (int t = 1; t <= trials_per_surgeon; ++t) {
      const SyntheticKinematics k = synthesize_jigsaws_trial(u, t, cycles);
      char stem[64];
      std::snprintf(stem, sizeof stem, "_%s%03d.txt", u.name.c_str(), t);
      std::string kin;
      for (Eigen::Index r = 0; r < k.columns.rows(); ++r) kin += format_line(k.columns.row(r));
      std::string tr;
      for (const JigsawsSegment& s : k.segments) {
        tr += detail::concat(s.start_frame, " ", s.end_frame, " ", s.gesture, " \n");
      }
      io::write_file_atomic(dir / "kinematics" / "AllGestures" / (task + stem), kin);
      io::write_file_atomic(dir / "transcriptions" / (task + stem), tr);
      ++written;
    }
  }
  return written;
}

}  // namespace onlinesurg::gesture

#pragma once
/// Synthetic demonstrations of the four gestures of Sec. 4.2.2 and of ordinary manipulation (the
/// null class), with variation between users: scale, speed, orientation, handedness, tremor,
/// pauses. Deterministic for a seed (core::Random, exactly specified algorithms).
///
/// Canonical frame (before a user's rotation): x to the right, y away from the surgeon, z up, mm.
/// The instruments rest at (∓30, 0, 0). Shapes, after the study's description:
/// - knot tying: both hands, mirror-symmetric, 1-3 circular loops in 3D (tilted circles);
/// - suture: 4-8 curvilinear 3D strokes (scalloped arcs progressing along x) of the dominant hand,
///   the other hand resting or following with a smaller amplitude;
/// - retract: the dominant hand alone, one mostly linear pull back and up (50-80 mm);
/// - measure distance: both hands, the dominant one moves toward the other and back, the other
///   rests or makes one or two small movements;
/// - null: 2-5 short point-to-point reaches of either hand with grasps (gripper closed, contact
///   forces 0.3-3 N) and pauses, as in ordinary manipulation.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture {

enum class GestureKind : int {
  kKnotTying = 0,
  kSuture = 1,
  kRetract = 2,
  kMeasureDistance = 3,
  kNull = 4
};
inline constexpr int kGestureKinds = 4;  ///< the commands; kNull is not one

/// "knot_tying", "suture", "retract", "measure_distance", "null".
[[nodiscard]] const char* to_string(GestureKind kind);
/// Inverse of to_string; throws InvalidArgument for an unknown name.
[[nodiscard]] GestureKind gesture_from_name(const std::string& name);

/// How one person executes gestures.
struct SyntheticUser {
  std::string name = "teacher";
  double scale = 1.0;              ///< size factor of all movements
  double speed = 1.0;              ///< execution speed factor (> 1 faster)
  double yaw_rad = 0.0;            ///< rotation of the gesture about z
  double pitch_rad = 0.0;          ///< rotation about x
  bool left_handed = false;        ///< mirror x and swap the hands
  double tremor_mm = 0.1;          ///< standard deviation of the hand tremor per sample
  double pause_probability = 0.1;  ///< chance of a pause inside a demonstration
  double variation = 0.1;          ///< relative spread between the user's own repetitions
  std::uint64_t seed = 1;
};

/// The teacher of the study: neutral execution, little spread.
[[nodiscard]] SyntheticUser teacher_user(std::uint64_t seed = 1);
/// Another user, drawn from the population: scale 0.7-1.4, speed 0.6-1.6, yaw ±25°, pitch ±15°,
/// left-handed with probability 0.2, tremor 0.1-0.5 mm, pauses 0.1-0.4, spread 0.1-0.2.
[[nodiscard]] SyntheticUser random_user(std::uint64_t seed, const std::string& name);

struct SynthOptions {
  double rate_hz = 10.0;  ///< default 10 Hz (Sec. 4.2.1); > 0
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// One demonstration of `kind` by `user`; `repetition` selects the repetition (deterministic for
/// user.seed, kind and repetition).
[[nodiscard]] Trajectory synthesize_demo(GestureKind kind, const SyntheticUser& user,
                                         int repetition, const SynthOptions& options = {});

struct SyntheticDemo {
  GestureKind kind = GestureKind::kNull;
  std::string user;
  int repetition = 0;
  Trajectory trajectory;
};

/// Default 50,000: most demonstrations one synthetic set may hold (~10 KB each at 10 Hz, so
/// ≈ 0.5 GB); a count beyond is refused before anything is allocated.
inline constexpr std::uint64_t kMaxSyntheticDemos = 50'000;

/// `per_gesture` demonstrations of each of the four gestures (and of the null class when
/// `with_null`) by every user. Throws InvalidArgument for per_gesture < 1 or more than
/// kMaxSyntheticDemos demonstrations in all.
[[nodiscard]] std::vector<SyntheticDemo> synthesize_set(const std::vector<SyntheticUser>& users,
                                                        int per_gesture, bool with_null,
                                                        const SynthOptions& options = {});

}  // namespace onlinesurg::gesture

namespace onlinesurg::gesture {

/// Writes demonstrations as `dir/<user>/<gesture>/<repetition, 3 digits>.csv`, each atomically;
/// returns the number of files.
std::size_t write_synthetic_set(const std::filesystem::path& dir,
                                const std::vector<SyntheticDemo>& demos);

}  // namespace onlinesurg::gesture

#pragma once
/// Simulated sensors and a simulated haptic device on the library's own models:
/// - SimulatedStereoCamera: frames ray-traced by sim::StereoRenderer at a frame rate;
/// - SimulatedHapticDevice: the stylus of control's simulated operator (simulate_cut: forward
///   motion, tremor, drift), moved by the rendered force through the hand's compliance;
/// - SimulatedEyeTracker: the tracker output of control's gaze simulation (fixations, saccades,
///   blinks at 220 samples/s).
/// Time comes from the injected clock; nothing sleeps or runs a thread. When the recorded motion
/// ends (haptic, eye tracker) the readings age into kStale and kDisconnected, as a device that
/// stopped answering; set_responding(false) does the same at any moment (fault injection).
///
/// Thread safety: every method locks an internal mutex.

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/adapters/interfaces.hpp"
#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/gaze_simulation.hpp"
#include "onlinesurg/sim/renderer.hpp"

namespace onlinesurg::adapters {

struct SimulatedCameraOptions {
  std::string name = "micro_stereo";  ///< default "micro_stereo"
  double frame_rate_hz = 25.0;        ///< default 25 (the NanEye rate of Sec. 5.2.2), > 0
  SafetyOptions safety{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A stereo camera whose frames the simulator renders: a new pair when 1/frame_rate has passed
/// since the last one (rendered on the read that finds it due, stamped with its due time), the
/// previous pair otherwise. Pairs not read in their frame period are counted as dropped.
class SimulatedStereoCamera final : public StereoCameraInterface {
 public:
  /// The scene must be committed; `projector` may be null (ambient light). Throws
  /// InvalidArgument for invalid options or a null scene.
  SimulatedStereoCamera(std::shared_ptr<const sim::Scene> scene,
                        std::shared_ptr<const sim::StereoRenderer> renderer,
                        std::shared_ptr<const sim::Projector> projector = nullptr,
                        const SimulatedCameraOptions& options = {},
                        std::shared_ptr<const Clock> clock = steady_clock_source());
  [[nodiscard]] std::string name() const override { return options_.name; }
  Sample<StereoImages> read() override;
  [[nodiscard]] std::uint64_t dropped_frames() const override;
  /// Replaces the scene from the next frame on (a moving instrument, deformed tissue); it must be
  /// committed. Throws InvalidArgument otherwise.
  void set_scene(std::shared_ptr<const sim::Scene> scene);
  void set_responding(bool responding);

 private:
  std::shared_ptr<const sim::Scene> scene_;
  std::shared_ptr<const sim::StereoRenderer> renderer_;
  std::shared_ptr<const sim::Projector> projector_;
  SimulatedCameraOptions options_;
  mutable std::mutex mutex_;
  CommandGuard guard_;
  TimePoint start_;
  Sample<StereoImages> last_;
  std::uint64_t dropped_ = 0;
  bool responding_ = true;
};

struct SimulatedHapticOptions {
  std::string name = "MTMR";  ///< default "MTMR"
  /// default: manual mode (the operator's own hand motion, no guide), 30 s; the stylus path of
  /// this cut simulation is what the device reports (sample_every is forced to 1: 1 kHz)
  control::CutSimulationOptions cut = [] {
    control::CutSimulationOptions o;
    o.mode = control::CutMode::kManual;
    return o;
  }();
  SafetyOptions safety{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A haptic device held by control's simulated operator. The stylus position (in the cut plane,
/// z = 0, identity orientation) is the operator's path plus the displacement the rendered force
/// causes: ẋ = hand_compliance · f (mm/s per N, OperatorOptions), integrated while a servo_cf is
/// fresh; a stale wrench is not rendered.
class SimulatedHapticDevice final : public HapticInterface {
 public:
  /// Runs the cut simulation once (about 0.1 s per simulated 30 s). Throws InvalidArgument for
  /// invalid options.
  explicit SimulatedHapticDevice(const SimulatedHapticOptions& options = {},
                                 std::shared_ptr<const Clock> clock = steady_clock_source());
  [[nodiscard]] std::string name() const override { return options_.name; }
  Sample<Eigen::Isometry3d> measured_cp() override;
  Sample<Vector6d> measured_cv() override;
  CommandStatus servo_cf(const WrenchCommand& command) override;
  [[nodiscard]] CommandCounters command_counters() const override;
  /// The wrench rendered now (zero when none is fresh), for tests and logs.
  [[nodiscard]] Vector6d rendered_wrench() const;
  void set_responding(bool responding);

 private:
  void advance();  // caller holds mutex_

  SimulatedHapticOptions options_;
  mutable std::mutex mutex_;
  CommandGuard guard_;
  std::vector<Eigen::Vector2d> path_;  // operator's stylus at 1 kHz, mm
  TimePoint start_;
  TimePoint last_update_{};
  std::uint64_t sequence_ = 0;
  Eigen::Vector2d offset_ = Eigen::Vector2d::Zero();  // displacement by the rendered force, mm
  Eigen::Vector2d position_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_ = Eigen::Vector2d::Zero();
  Vector6d wrench_ = Vector6d::Zero();
  TimePoint wrench_stamp_{};
  bool responding_ = true;
};

struct SimulatedEyeTrackerOptions {
  std::string name = "eye_tracker";       ///< default "eye_tracker"
  control::GazeSimulationOptions gaze{};  ///< default: A.3's 220 Hz tracker, 4 fixations of 4 s
  SafetyOptions safety{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// An eye tracker replaying the raw samples of control::simulate_gaze in real time (sample n at
/// n / sample_rate_hz after construction); blinks give valid = false.
class SimulatedEyeTracker final : public EyeTrackerInterface {
 public:
  /// Throws InvalidArgument for invalid options.
  explicit SimulatedEyeTracker(const SimulatedEyeTrackerOptions& options = {},
                               std::shared_ptr<const Clock> clock = steady_clock_source());
  [[nodiscard]] std::string name() const override { return options_.name; }
  Sample<GazePoint> read() override;
  /// The simulated samples (true and raw gaze), for tests.
  [[nodiscard]] const std::vector<control::GazeSample>& samples() const noexcept {
    return samples_;
  }
  void set_responding(bool responding);

 private:
  SimulatedEyeTrackerOptions options_;
  mutable std::mutex mutex_;
  CommandGuard guard_;
  std::vector<control::GazeSample> samples_;
  TimePoint start_;
  Sample<GazePoint> last_;
  bool responding_ = true;
};

}  // namespace onlinesurg::adapters

#pragma once
/// The guided dissection on simulated devices, from start to its final state: a manual clock
/// ticked at the haptic rate, a SimulatedArm with the RCM instrument, a SimulatedHapticDevice held
/// by control's simulated operator, the synthetic recogniser and a held-out operator's command
/// gesture. What `onlinesurg demo --program` runs; the same GuidedDissection runs on other
/// devices.
///
/// Thread safety: pure function (everything it builds is its own).

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/program/guided_dissection.hpp"

namespace onlinesurg::program {

struct SimulatedDissectionOptions {
  GuidedDissectionOptions program{};
  /// default (18, 14, 78) (Fig. 4.7); the instrument's shaft end at the start, left camera, mm
  Eigen::Vector3d tip_start{18.0, 14.0, 78.0};
  /// default (8, 4, 84); where the operator moves the instrument's shaft end during step 2 (the
  /// laparoscope follows), left camera at home, mm
  Eigen::Vector3d follow_to{8.0, 4.0, 84.0};
  /// default 0.5; duration of that move (smooth start and stop), s, > 0
  double follow_motion_s = 0.5;
  bool laparoscope_arm = true;      ///< default true; false: no ECM, step 2 skipped
  std::uint64_t operator_seed = 7;  ///< default 7; the synthetic operator of step 1 (not the
                                    ///< teacher of seed 1 the recogniser was trained on)
  /// default "" = options.program.command_gesture; the gesture the operator performs ("null":
  /// ordinary manipulation, which must not start the program)
  std::string performed_gesture;
  double max_seconds = 180.0;  ///< default 180; simulated time after which the run stops, s, > 0
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Wall time of the program's ticks while cutting (step 5, the 1 kHz loop): what the haptic
/// rate leaves as budget per tick (1 ms) against what a tick took on this machine.
struct TickTiming {
  std::size_t ticks = 0;  ///< ticks timed
  double p50_us = 0.0;
  double p99_us = 0.0;
  double p999_us = 0.0;  ///< 99.9th percentile
  double max_us = 0.0;
};

struct SimulatedDissectionRun {
  GuidedDissectionResult result;
  TickTiming cut_ticks;  ///< step() while in cutting, cut_hold or cut_paused
  std::vector<Transition> log;
  std::string final_state;
  double simulated_seconds = 0.0;  ///< program clock at the end, s
  double wall_seconds = 0.0;
};

/// Runs the program to its end (done, rejected, safe) or max_seconds; during step 2 the simulated
/// operator moves the instrument arm (servo_cp) from tip_start to follow_to; `pattern` (may be
/// null: step 4 skipped) is the projector's pattern of step 4. `progress` gets (simulated ms, max
/// ms, "program"). Throws InvalidArgument for invalid options.
[[nodiscard]] SimulatedDissectionRun run_simulated_dissection(
    const SimulatedDissectionOptions& options, std::shared_ptr<const pattern::Pattern> pattern,
    const ProgressCallback& progress = {});

/// {state, simulated_seconds, wall_seconds, commands_finite, steps: [{number, name, outcome,
/// start_s, end_s, seconds, wall_seconds, error, error_unit}], transitions: [{time_s, from, to,
/// event}], gesture: {status, gesture, log_likelihood_ratio, ratio_threshold}, follow: {frames,
/// tracked_frames, tip_error_rms_px, tip_error_max_px, final_centre_error_px, render_seconds,
/// track_seconds, centre_error_px: [...], tip_error_px: [...]} (NaN as null), servo: {frames,
/// final_error_px, final_error_mm}, depth: {ran, bad_1px_percent, rms_px, evaluated_pixels,
/// surface_points, seconds, extraction: {status, message, points, error_rms_mm, error_max_mm,
/// plane_error_rms_mm, plane_error_max_mm, plane_fit_rms_mm, seconds}}, cut: {path ("extracted"
/// or "planned"), rms_mm, max_mm, length_mm, max_force_n, haptic_steps, vision_frames},
/// cut_ticks: {ticks, p50_us, p99_us, p999_us, max_us}}
[[nodiscard]] nlohmann::json to_json(const SimulatedDissectionRun& run);

}  // namespace onlinesurg::program

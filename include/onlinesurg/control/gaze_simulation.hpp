#pragma once
/// Gaze-contingent laparoscope alignment in simulation, dissertation A.3: a simulated eye tracker
/// (220 samples/s; fixations with white jitter and a slow drift, saccades, blinks) drives the
/// laparoscope (an RCM mechanism, robot::make_rcm_instrument) through the recursive exponential
/// filter (A.28)–(A.29) and the camera servo law (4.24), so that the image centre is aligned with
/// the point the surgeon looks at.
///
/// Each raw gaze sample (screen px) is back-projected onto the tissue surface (a plane at
/// `tissue_distance`; depth from the stereo laparoscope) and filtered there, in scene
/// coordinates: the filter then sees only the eye, not the camera motion it causes (for a still
/// camera this is the screen-coordinate filter of A.3). The filtered scene point, projected into
/// the current image, is the feature the camera servo centres. Without a valid sample for
/// `max_gap` (blink, gaze off the tissue) the laparoscope holds.
///
/// Not real-time (allocates the result). Thread safety: pure function.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "onlinesurg/control/gaze.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::control {

struct GazeSimulationOptions {
  GazeFilterOptions filter{.tau = 0.3};  ///< default τ = 0.3 s (follow mode; large: continuous)
  /// Camera servo gains; default λ0 = 40 mm/s, a = 2 mm (focal_px is overwritten below).
  ServoOptions servo{.lambda0 = 40.0, .threshold = 2.0};
  double sample_rate_hz = 220.0;   ///< default 220; eye-tracker rate = control rate, Hz, > 0
  double focal_px = 800.0;         ///< default 800; laparoscope focal length, px, > 0
  int width = 800;                 ///< default 800; screen/image width, px (A.3: 800×600), ≥ 2
  int height = 600;                ///< default 600; image height, px, ≥ 2
  double camera_depth = 40.0;      ///< default 40; insertion depth of the laparoscope, mm, > 0
  double tissue_distance = 130.0;  ///< default 130; tissue plane z from the trocar, mm, > depth
  /// Fixation targets on the tissue plane (x, y), mm, in order; the camera starts looking at (0,0).
  std::vector<Eigen::Vector2d> fixations{{14.0, -9.0}, {-12.0, 6.0}, {6.0, 12.0}, {-4.0, -10.0}};
  double fixation_duration = 4.0;  ///< default 4; time per fixation incl. its saccade, s, > 0
  double saccade_duration = 0.04;  ///< default 0.04; saccade (linear gaze shift), s, ≥ 0
  double jitter_px = 15.0;  ///< default 15; white tracker noise per axis, px (A.3: 22.5 px mean)
  double drift_px = 4.0;    ///< default 4; σ of the slow drift (Ornstein–Uhlenbeck), px, ≥ 0
  double drift_time = 0.5;  ///< default 0.5; correlation time of the drift, s, > 0
  double blink_interval = 3.0;   ///< default 3; time between blinks, s (0: no blinks), ≥ 0
  double blink_duration = 0.15;  ///< default 0.15; invalid (NaN) samples per blink, s, ≥ 0
  double max_gap = 0.3;  ///< default 0.3; hold the camera after this long without a sample, s, > 0
  double settle_px = 15.0;  ///< default 15; image-centre error counted as "aligned", px, > 0
  unsigned seed = 1;        ///< default 1; noise seed
  int sample_every = 1;     ///< default 1; keep every n-th sample in the result, ≥ 1

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// One (kept) eye-tracker sample and the camera state after the control step.
struct GazeSample {
  double time = 0.0;                                      ///< s
  Eigen::Vector2d true_px = Eigen::Vector2d::Zero();      ///< where the eye looks, screen px
  Eigen::Vector2d raw_px = Eigen::Vector2d::Zero();       ///< tracker output, px (NaN in a blink)
  Eigen::Vector2d filtered_px = Eigen::Vector2d::Zero();  ///< filtered gaze in the image, px
  double centre_error_px = 0.0;  ///< distance of the current fixation target from the centre, px
  int fixation = 0;              ///< index of the current fixation target
  bool in_saccade = false;
  bool holding = false;               ///< no valid sample for max_gap: zero command
  Vector6d twist = Vector6d::Zero();  ///< laparoscope twist, camera frame
  double rcm_distance = 0.0;          ///< trocar point from the shaft axis, mm
};

/// Per fixation (target i, entered by a saccade at `onset`).
struct FixationSummary {
  double onset = 0.0;             ///< saccade start, s
  double initial_error_px = 0.0;  ///< centre error of the new target at the onset, px
  double reaction_time = -1.0;  ///< onset → centre error below half the initial, s (−1: never)
  double settle_time = -1.0;    ///< onset → centre error below settle_px, s (−1: never)
  double final_error_px = 0.0;  ///< centre error at the end of the fixation, px
  double raw_jitter_px = 0.0;   ///< RMS ‖raw − true‖ in the steady part, px
  double filtered_jitter_px = 0.0;  ///< RMS ‖filtered − true‖ in the steady part, px
};

enum class GazeSimulationStatus { kConverged, kMaxIterations };

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(GazeSimulationStatus status) {
  return enum_name(status, {"converged", "max_iterations"});
}

struct GazeSimulationResult {
  GazeSimulationStatus status = GazeSimulationStatus::kMaxIterations;  ///< every fixation settled
  std::vector<GazeSample> samples;
  std::vector<FixationSummary> fixations;
  /// Over the steady parts of all fixations (from onset + saccade + 8τ to the end: the filter has
  /// forgotten the previous target): RMS of the raw and the filtered gaze error, px, and ratio.
  double raw_jitter_px = 0.0;
  double filtered_jitter_px = 0.0;
  double jitter_reduction = 0.0;  ///< raw / filtered
  /// Steady-state white-noise reduction of (A.28)–(A.29): √((2 − k)/k), k = 1 − exp(−Δt/τ).
  double white_noise_reduction = 0.0;
  double max_reaction_time = 0.0;  ///< s
  double max_final_error_px = 0.0;
  double max_rcm_distance = 0.0;    ///< mm
  std::size_t invalid_samples = 0;  ///< blinks and gaze off the tissue
  std::size_t held_steps = 0;       ///< steps with the camera holding
  double seconds = 0.0;
};

/// Runs the simulation. Throws InvalidArgument for invalid options.
[[nodiscard]] GazeSimulationResult simulate_gaze(const GazeSimulationOptions& options,
                                                 const ProgressCallback& progress = {});

}  // namespace onlinesurg::control

#pragma once
/// Manual versus guided cutting on the sinusoidal path of Fig. 4.11 with a simulated operator
/// (forward motion, physiological tremor, drift, reaction delay), 1 kHz haptic loop and
/// 25 frames/s micro-camera vision, dissertation Sec. 4.4.3.
///
/// Guided: HapticGuide sets the blade orientation; the operator only pushes forward and feels the
/// fixture. Manual: the (tremor-filtered) stylus sets the blade position and orientation directly
/// and the operator steers by what they saw `reaction_delay` ago.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "onlinesurg/control/cut_path_image.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::control {

/// The simulated operator.
struct OperatorOptions {
  double forward_speed = 3.0;      ///< default 3; intended forward speed, mm/s, > 0
  double tremor_amplitude = 0.08;  ///< default 0.08; physiological tremor amplitude, mm, ≥ 0
  double tremor_hz = 9.5;          ///< default 9.5; tremor frequency (8–12 Hz), Hz, > 0
  double drift_speed =
      0.3;  ///< default 0.3; std. dev. of the slowly varying lateral drift, mm/s, ≥ 0
  double drift_time = 1.0;       ///< default 1; correlation time of the drift, s, > 0
  double reaction_delay = 0.25;  ///< default 0.25; visuo-motor delay of the manual operator, s, ≥ 0
  double lateral_gain =
      1.5;  ///< default 1.5; manual correction of the seen lateral error, 1/s, ≥ 0
  double angle_gain = 2.0;  ///< default 2; manual correction of the seen blade angle, 1/s, ≥ 0
  double angle_noise =
      0.05;  ///< default 0.05; std. dev. of the stylus twist rate noise, rad/s/√Hz, ≥ 0
  double hand_compliance = 3.0;  ///< default 3; hand velocity per unit device force, mm/s/N, ≥ 0

  [[nodiscard]] bool is_valid(std::string* why) const;
};

enum class CutMode { kGuided, kManual };

struct CutSimulationOptions {
  CutMode mode = CutMode::kGuided;
  double amplitude = 7.0;    ///< default 7; sine amplitude (Fig. 4.11), mm
  double wavelength = 60.0;  ///< default 60; sine wavelength, mm, > 0
  double length = 120.0;     ///< default 120; path length along x, mm, > 0
  double duration = 30.0;    ///< default 30; simulated time, s, > 0
  double start_offset =
      1.0;  ///< default 1; lateral start offset of the blade (+: left of the path), mm
  double start_angle = 0.0;  ///< default 0; blade angle error at the start, rad
  double approach_length =
      15.0;  ///< default 15; path length excluded from the RMS (the approach), mm, ≥ 0
  double vision_rate_hz = 25.0;  ///< default 25; micro-camera frame rate, Hz, > 0
  double vision_noise = 0.01;  ///< default 0.01; std. dev. of the measured blade position, mm, ≥ 0
  double mm_per_px = 0.025;    ///< default 0.025; micro-camera scale for errors in px, mm/px, > 0
  double structure_width =
      1.5;  ///< default 1.5; width of the structure to cut (Fig. 4.11), mm, > 0
  /// Guided mode: the path the guide follows is re-extracted every vision frame from a rendered
  /// micro-camera image (a window around the measured blade, the structure drawn dark with
  /// grey-level noise; extract_cut_path: Otsu → skeleton → P-spline) instead of the true path.
  bool path_from_image = false;
  int image_width = 240;     ///< default 240; micro-camera window width, px (6 mm), ≥ 32
  int image_height = 320;    ///< default 320; window height, px (8 mm), ≥ 32
  double image_noise = 8.0;  ///< default 8; grey-level noise σ of the rendered image, ≥ 0
  /// Path extraction from the micro-camera image: P-spline with 6 segments, λ = 1, thinning on a
  /// 3× coarser grid (the 1.5 mm structure is 60 px wide at 0.025 mm/px).
  CutPathOptions image_extraction{.spline = {.segments = 6, .lambda = 1.0},
                                  .thinning_downscale = 3};
  HapticGuideOptions guide{};
  OperatorOptions human{};
  unsigned seed = 1;      ///< default 1; noise seed
  int sample_every = 10;  ///< default 10; keep every n-th 1 kHz step in the result, ≥ 1

  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct CutSample {
  double time = 0.0;                                 ///< s
  Eigen::Vector2d blade = Eigen::Vector2d::Zero();   ///< true blade tip, mm
  Eigen::Vector2d device = Eigen::Vector2d::Zero();  ///< stylus position, mm
  double lateral_error = 0.0;                        ///< signed distance to the path, mm
  double angle_error = 0.0;                          ///< blade angle − path tangent angle, rad
  double force = 0.0;                                ///< ‖f‖, N (guided)
  double v = 0.0;                                    ///< forward speed, mm/s
  bool after_approach = false;
};

enum class CutStatus { kOk, kTimeLimit, kLeftStructure };

/// The status as one snake_case word (CONTRIBUTING.md, "Result vocabulary").
[[nodiscard]] constexpr const char* to_string(CutStatus status) {
  return enum_name(status, {"ok", "time_limit", "left_structure"});
}

struct CutSimulationResult {
  CutStatus status = CutStatus::kTimeLimit;
  std::vector<CutSample> samples;
  double lateral_rms = 0.0;        ///< after the approach, mm
  double lateral_rms_px = 0.0;     ///< the same in micro-camera px
  double lateral_max = 0.0;        ///< after the approach, mm
  double angle_rms_deg = 0.0;      ///< after the approach, degrees
  double max_force = 0.0;          ///< N
  double time_on_structure = 0.0;  ///< fraction of post-approach time within ±structure_width/2
  double completed_length = 0.0;   ///< path length covered, mm
  double seconds = 0.0;            ///< wall time
  std::size_t steps = 0;           ///< 1 kHz steps simulated
  /// path_from_image: micro-camera frames processed, frames without a usable structure (the
  /// previous path kept), and the deviation of the extracted path from the true one, px (RMS
  /// and max over the sampled points of every frame).
  std::size_t image_frames = 0;
  std::size_t image_failures = 0;
  double path_deviation_rms_px = 0.0;
  double path_deviation_max_px = 0.0;
};

/// Runs one simulated cut. Throws InvalidArgument for invalid options.
[[nodiscard]] CutSimulationResult simulate_cut(const CutSimulationOptions& options,
                                               const ProgressCallback& progress = {});

}  // namespace onlinesurg::control

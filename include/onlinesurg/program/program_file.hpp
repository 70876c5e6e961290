#pragma once
/// A surgical program described by a file (what `onlinesurg run PROGRAM.json` reads): which
/// program, on which devices, with which parameters. Every key is optional (the library's
/// defaults, documented at the Options fields they set); unknown keys, wrong types and values the
/// options refuse are InputErrors naming the file and the field.
///
///   {
///     "program": "guided_dissection",      // the only program so far
///     "devices": "simulated",              // "simulated" (replay and DDS: not yet, refused)
///     "pattern": "default",                // "default" (embedded), "none" (step 4 skipped) or a
///                                          // pattern PNG, relative to the file's folder
///     "command_gesture": "retract", "performed_gesture": "retract",
///     "operator_seed": 7, "seed": 1, "max_seconds": 180, "vision_rate_hz": 25,
///     "tip_start_mm": [18, 14, 78],
///     "calibration": {"instrument_trocar_mm": [90, -40, -10], "laparoscope_trocar_mm": [0, 0,
///     -40],
///                     "incision_point_mm": [2, -3, 92],
///                     "focal_px": 800, "width": 640, "height": 480, "baseline_mm": 5},
///     "follow": {"laparoscope_arm": true, "frames": 20, "centre_tolerance_px": 20,
///                "to_mm": [8, 4, 84], "motion_s": 0.5,
///                "occlude_from": 0, "occlude_frames": 0},   // the fault hook of step 2
///     "servo": {"tolerance_px": 1, "timeout_s": 30, "feature_noise_px": 0},
///     "depth": {                        // step 4 (used when a pattern is set)
///       "marking": {"enabled": true,    // sim::SurfaceMarking: the line drawn on the tissue
///                   "amplitude_mm": 0.8, "wavelength_mm": 8, "phase_rad": 0, "offset_mm": 0,
///                   "x_min_mm": -3.4, "x_max_mm": 3.4, "width_mm": 0.4, "darkness": 0.3,
///                   "texel_mm": 0.02},
///       "extraction": {                 // control::StructureExtractionOptions
///                   "envelope_px": 2, "smoothing_px": 1.5, "background_px": 15,
///                   "threshold": 0.7, "min_background": 0.05, "min_area_px": 100,
///                   "min_length_px": 30, "profile_radius_px": 6, "spacing_px": 3,
///                   "path_smoothing": 2, "disparity_radius_px": 3, "depth_smoothing": 5,
///                   "outlier_factor": 3, "min_planarity": 0.02},
///       "point_cloud_stride": 3},       // the report's tissue point cloud: every n-th pixel
///     "cut": {"amplitude_mm": 7, "wavelength_mm": 60, "length_mm": 60, "start_offset_mm": 0,
///             "blade_vision_noise_mm": 0.01, "timeout_s": 90}
///   }
///
/// Thread safety: pure functions.

#include <filesystem>
#include <string>

#include "onlinesurg/program/simulated_run.hpp"

namespace onlinesurg::program {

struct ProgramFile {
  std::string program = "guided_dissection";
  std::string devices = "simulated";
  /// "" = the embedded default pattern, "none" = no pattern (step 4 skipped), else a file path
  /// (made absolute against the program file's folder)
  std::string pattern;
  SimulatedDissectionOptions options{};
};

/// Parses a program description; `source` names it in errors and `base_dir` resolves a relative
/// pattern path. Throws InputError as described above (the result's options are valid).
[[nodiscard]] ProgramFile parse_program_file(std::string_view text, const std::string& source,
                                             const std::filesystem::path& base_dir);
/// Reads and parses `path` (bounded by input_limits().max_file_bytes).
[[nodiscard]] ProgramFile read_program_file(const std::filesystem::path& path);

}  // namespace onlinesurg::program

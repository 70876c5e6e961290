#include "onlinesurg/program/program_file.hpp"

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json_fields.hpp"

namespace onlinesurg::program {
namespace {

/// `key` of `object` into `value` when present (the default stays otherwise).
template <typename T>
void read_into(const io::Json& object, const char* key, T& value, const std::string& source) {
  value = io::json_get_or<T>(object, key, value, source);
}

void read_calibration(const io::Json& j, GuidedDissectionCalibration& c,
                      const std::string& source) {
  io::json_check_keys(j,
                      {"instrument_trocar_mm", "laparoscope_trocar_mm", "incision_point_mm",
                       "focal_px", "width", "height", "baseline_mm"},
                      "calibration", source);
  c.laparoscope_trocar =
      io::json_vec3_or(j, "laparoscope_trocar_mm", c.laparoscope_trocar, "calibration", source);
  c.instrument_trocar =
      io::json_vec3_or(j, "instrument_trocar_mm", c.instrument_trocar, "calibration", source);
  c.incision_point =
      io::json_vec3_or(j, "incision_point_mm", c.incision_point, "calibration", source);
  read_into(j, "focal_px", c.focal_px, source);
  read_into(j, "width", c.width, source);
  read_into(j, "height", c.height, source);
  read_into(j, "baseline_mm", c.baseline, source);
}

void read_servo(const io::Json& j, GuidedDissectionOptions& o, const std::string& source) {
  io::json_check_keys(j, {"tolerance_px", "timeout_s", "feature_noise_px"}, "servo", source);
  read_into(j, "tolerance_px", o.servo_tolerance_px, source);
  read_into(j, "timeout_s", o.servo_timeout_s, source);
  read_into(j, "feature_noise_px", o.feature_noise_px, source);
}

void read_follow(const io::Json& j, SimulatedDissectionOptions& o, const std::string& source) {
  io::json_check_keys(j,
                      {"laparoscope_arm", "frames", "centre_tolerance_px", "to_mm", "motion_s",
                       "occlude_from", "occlude_frames"},
                      "follow", source);
  FollowOptions& f = o.program.follow;
  read_into(j, "laparoscope_arm", o.laparoscope_arm, source);
  read_into(j, "frames", f.frames, source);
  read_into(j, "centre_tolerance_px", f.centre_tolerance_px, source);
  o.follow_to = io::json_vec3_or(j, "to_mm", o.follow_to, "follow", source);
  read_into(j, "motion_s", o.follow_motion_s, source);
  read_into(j, "occlude_from", f.occlude_from, source);
  read_into(j, "occlude_frames", f.occlude_frames, source);
}

void read_cut(const io::Json& j, GuidedDissectionOptions& o, const std::string& source) {
  io::json_check_keys(j,
                      {"amplitude_mm", "wavelength_mm", "length_mm", "start_offset_mm",
                       "blade_vision_noise_mm", "timeout_s"},
                      "cut", source);
  read_into(j, "amplitude_mm", o.path_amplitude, source);
  read_into(j, "wavelength_mm", o.path_wavelength, source);
  read_into(j, "length_mm", o.path_length, source);
  read_into(j, "start_offset_mm", o.start_offset, source);
  read_into(j, "blade_vision_noise_mm", o.blade_vision_noise, source);
  read_into(j, "timeout_s", o.cut_timeout_s, source);
}

void read_marking(const io::Json& j, sim::SurfaceMarking& m, const std::string& source) {
  io::json_check_keys(j,
                      {"enabled", "amplitude_mm", "wavelength_mm", "phase_rad", "offset_mm",
                       "x_min_mm", "x_max_mm", "width_mm", "darkness", "texel_mm"},
                      "depth.marking", source);
  read_into(j, "enabled", m.enabled, source);
  read_into(j, "amplitude_mm", m.amplitude_mm, source);
  read_into(j, "wavelength_mm", m.wavelength_mm, source);
  read_into(j, "phase_rad", m.phase_rad, source);
  read_into(j, "offset_mm", m.offset_mm, source);
  read_into(j, "x_min_mm", m.x_min_mm, source);
  read_into(j, "x_max_mm", m.x_max_mm, source);
  read_into(j, "width_mm", m.width_mm, source);
  read_into(j, "darkness", m.darkness, source);
  read_into(j, "texel_mm", m.texel_mm, source);
}

void read_extraction(const io::Json& j, control::StructureExtractionOptions& e,
                     const std::string& source) {
  io::json_check_keys(
      j,
      {"envelope_px", "smoothing_px", "background_px", "threshold", "min_background", "min_area_px",
       "min_length_px", "profile_radius_px", "spacing_px", "path_smoothing", "disparity_radius_px",
       "depth_smoothing", "outlier_factor", "min_planarity"},
      "depth.extraction", source);
  read_into(j, "envelope_px", e.envelope_px, source);
  read_into(j, "smoothing_px", e.smoothing_px, source);
  read_into(j, "background_px", e.background_px, source);
  read_into(j, "threshold", e.threshold, source);
  read_into(j, "min_background", e.min_background, source);
  read_into(j, "min_area_px", e.min_area_px, source);
  read_into(j, "min_length_px", e.min_length_px, source);
  read_into(j, "profile_radius_px", e.profile_radius_px, source);
  read_into(j, "spacing_px", e.spacing_px, source);
  read_into(j, "path_smoothing", e.path_smoothing, source);
  read_into(j, "disparity_radius_px", e.disparity_radius_px, source);
  read_into(j, "depth_smoothing", e.depth_smoothing, source);
  read_into(j, "outlier_factor", e.outlier_factor, source);
  read_into(j, "min_planarity", e.min_planarity, source);
}

/// Step 4: the marking on the simulated tissue, the structure extraction, the point cloud.
void read_depth(const io::Json& j, GuidedDissectionOptions& o, const std::string& source) {
  io::json_check_keys(j, {"marking", "extraction", "point_cloud_stride"}, "depth", source);
  if (j.contains("marking")) read_marking(j["marking"], o.depth.scene.marking, source);
  if (j.contains("extraction")) read_extraction(j["extraction"], o.extraction, source);
  read_into(j, "point_cloud_stride", o.point_cloud_stride, source);
}

/// The synthetic operator performs (and the recogniser knows) the gestures of gesture::synthetic.
void check_gesture_name(const std::string& name, const char* key, const std::string& source) {
  try {
    (void)gesture::gesture_from_name(name);
  } catch (const InvalidArgument& e) {
    throw InputError(source, std::string(key) + ": " + e.what());
  }
}

}  // namespace

ProgramFile parse_program_file(std::string_view text, const std::string& source,
                               const std::filesystem::path& base_dir) {
  const io::Json j = io::parse_json(text, source);
  io::json_check_keys(j,
                      {"program", "devices", "pattern", "command_gesture", "performed_gesture",
                       "operator_seed", "seed", "max_seconds", "vision_rate_hz", "tip_start_mm",
                       "calibration", "follow", "servo", "depth", "cut"},
                      "the program", source);
  ProgramFile file;
  read_into(j, "program", file.program, source);
  if (file.program != "guided_dissection")
    throw InputError(source,
                     "program: unknown program '" + file.program + "' (known: guided_dissection)");
  read_into(j, "devices", file.devices, source);
  if (file.devices != "simulated") {
    throw InputError(source, "devices: '" + file.devices +
                                 "' is not supported by this version (simulated only; replay "
                                 "and DDS devices run the same program from C++)");
  }
  std::string pattern = "default";
  read_into(j, "pattern", pattern, source);
  if (pattern.empty()) throw InputError(source, "pattern: empty (\"default\", \"none\" or a file)");
  file.pattern = pattern == "default" ? std::string()
                 : pattern == "none"  ? std::string("none")
                                      : (base_dir / pattern).lexically_normal().string();
  SimulatedDissectionOptions& o = file.options;
  read_into(j, "command_gesture", o.program.command_gesture, source);
  read_into(j, "performed_gesture", o.performed_gesture, source);
  read_into(j, "operator_seed", o.operator_seed, source);
  read_into(j, "seed", o.program.seed, source);
  read_into(j, "max_seconds", o.max_seconds, source);
  read_into(j, "vision_rate_hz", o.program.vision_rate_hz, source);
  o.tip_start = io::json_vec3_or(j, "tip_start_mm", o.tip_start, "the program", source);
  if (j.contains("calibration")) read_calibration(j["calibration"], o.program.calibration, source);
  if (j.contains("follow")) read_follow(j["follow"], o, source);
  if (j.contains("servo")) read_servo(j["servo"], o.program, source);
  if (j.contains("depth")) read_depth(j["depth"], o.program, source);
  if (j.contains("cut")) read_cut(j["cut"], o.program, source);
  check_gesture_name(o.program.command_gesture, "command_gesture", source);
  if (!o.performed_gesture.empty())
    check_gesture_name(o.performed_gesture, "performed_gesture", source);
  std::string why;
  if (!o.is_valid(&why)) throw InputError(source, why);
  return file;
}

ProgramFile read_program_file(const std::filesystem::path& path) {
  return parse_program_file(io::read_file(path), path.string(), path.parent_path());
}

}  // namespace onlinesurg::program

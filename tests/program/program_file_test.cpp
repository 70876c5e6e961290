#include "onlinesurg/program/program_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/testing/data.hpp"

namespace onlinesurg::program {
namespace {

ProgramFile parse(const std::string& text) {
  return parse_program_file(text, "prog.json", "/data/programs");
}

/// The InputError message of parsing `text` ("" when it parses).
std::string refusal(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ProgramFile, AnEmptyObjectIsTheLibrarysDefaults) {
  const ProgramFile f = parse("{}");
  const SimulatedDissectionOptions d;
  EXPECT_EQ(f.program, "guided_dissection");
  EXPECT_EQ(f.devices, "simulated");
  EXPECT_EQ(f.pattern, "");  // the embedded default
  EXPECT_EQ(f.options.program.command_gesture, d.program.command_gesture);
  EXPECT_EQ(f.options.tip_start, d.tip_start);
  EXPECT_EQ(f.options.max_seconds, d.max_seconds);
  EXPECT_EQ(f.options.program.calibration.incision_point, d.program.calibration.incision_point);
  EXPECT_EQ(f.options.program.path_amplitude, d.program.path_amplitude);
  EXPECT_EQ(f.options.program.servo_tolerance_px, d.program.servo_tolerance_px);
}

TEST(ProgramFile, TheShippedExampleSpellsOutTheDefaults) {
  // data/programs/guided_dissection.json lists every key at its default, so it is the reference
  // a user edits; it must stay equal to the library's defaults.
  const ProgramFile f = read_program_file(testing::data_dir() / "programs/guided_dissection.json");
  const SimulatedDissectionOptions d;
  const GuidedDissectionOptions& p = f.options.program;
  EXPECT_EQ(f.pattern, "");
  EXPECT_EQ(p.command_gesture, d.program.command_gesture);
  EXPECT_EQ(f.options.operator_seed, d.operator_seed);
  EXPECT_EQ(f.options.tip_start, d.tip_start);
  EXPECT_EQ(f.options.max_seconds, d.max_seconds);
  EXPECT_EQ(p.seed, d.program.seed);
  EXPECT_EQ(p.vision_rate_hz, d.program.vision_rate_hz);
  EXPECT_EQ(p.calibration.instrument_trocar, d.program.calibration.instrument_trocar);
  EXPECT_EQ(p.calibration.incision_point, d.program.calibration.incision_point);
  EXPECT_EQ(p.calibration.focal_px, d.program.calibration.focal_px);
  EXPECT_EQ(p.calibration.width, d.program.calibration.width);
  EXPECT_EQ(p.calibration.height, d.program.calibration.height);
  EXPECT_EQ(p.calibration.baseline, d.program.calibration.baseline);
  EXPECT_EQ(p.calibration.laparoscope_trocar, d.program.calibration.laparoscope_trocar);
  EXPECT_EQ(f.options.laparoscope_arm, d.laparoscope_arm);
  EXPECT_EQ(p.follow.frames, d.program.follow.frames);
  EXPECT_EQ(p.follow.centre_tolerance_px, d.program.follow.centre_tolerance_px);
  EXPECT_EQ(f.options.follow_to, d.follow_to);
  EXPECT_EQ(f.options.follow_motion_s, d.follow_motion_s);
  EXPECT_EQ(p.follow.occlude_from, d.program.follow.occlude_from);
  EXPECT_EQ(p.follow.occlude_frames, d.program.follow.occlude_frames);
  EXPECT_EQ(p.servo_tolerance_px, d.program.servo_tolerance_px);
  EXPECT_EQ(p.servo_timeout_s, d.program.servo_timeout_s);
  EXPECT_EQ(p.feature_noise_px, d.program.feature_noise_px);
  EXPECT_EQ(p.path_amplitude, d.program.path_amplitude);
  EXPECT_EQ(p.path_wavelength, d.program.path_wavelength);
  EXPECT_EQ(p.path_length, d.program.path_length);
  EXPECT_EQ(p.start_offset, d.program.start_offset);
  EXPECT_EQ(p.blade_vision_noise, d.program.blade_vision_noise);
  EXPECT_EQ(p.cut_timeout_s, d.program.cut_timeout_s);
}

TEST(ProgramFile, EveryKeyReachesItsOption) {
  const ProgramFile f = parse(R"({
    "program": "guided_dissection", "devices": "simulated", "pattern": "../patterns/p.png",
    "command_gesture": "suture", "performed_gesture": "null", "operator_seed": 11, "seed": 4,
    "max_seconds": 60, "vision_rate_hz": 30, "tip_start_mm": [10, 12, 70],
    "calibration": {"instrument_trocar_mm": [80, -30, -5], "incision_point_mm": [1, -2, 90],
                    "focal_px": 700, "width": 320, "height": 240, "baseline_mm": 4.5,
                    "laparoscope_trocar_mm": [1, 2, -30]},
    "follow": {"laparoscope_arm": false, "frames": 9, "centre_tolerance_px": 12,
               "to_mm": [5, 6, 80], "motion_s": 0.3, "occlude_from": 2, "occlude_frames": 3},
    "servo": {"tolerance_px": 0.5, "timeout_s": 20, "feature_noise_px": 0.2},
    "cut": {"amplitude_mm": 5, "wavelength_mm": 50, "length_mm": 40, "start_offset_mm": 0.5,
            "blade_vision_noise_mm": 0.02, "timeout_s": 60}})");
  EXPECT_EQ(f.pattern, std::filesystem::path("/data/patterns/p.png").string());
  const SimulatedDissectionOptions& o = f.options;
  EXPECT_EQ(o.program.command_gesture, "suture");
  EXPECT_EQ(o.performed_gesture, "null");
  EXPECT_EQ(o.operator_seed, 11u);
  EXPECT_EQ(o.program.seed, 4u);
  EXPECT_EQ(o.max_seconds, 60.0);
  EXPECT_EQ(o.program.vision_rate_hz, 30.0);
  EXPECT_EQ(o.tip_start, Eigen::Vector3d(10, 12, 70));
  const GuidedDissectionCalibration& c = o.program.calibration;
  EXPECT_EQ(c.instrument_trocar, Eigen::Vector3d(80, -30, -5));
  EXPECT_EQ(c.incision_point, Eigen::Vector3d(1, -2, 90));
  EXPECT_EQ(c.focal_px, 700.0);
  EXPECT_EQ(c.width, 320);
  EXPECT_EQ(c.height, 240);
  EXPECT_EQ(c.baseline, 4.5);
  EXPECT_EQ(c.laparoscope_trocar, Eigen::Vector3d(1, 2, -30));
  EXPECT_FALSE(o.laparoscope_arm);
  EXPECT_EQ(o.program.follow.frames, 9);
  EXPECT_EQ(o.program.follow.centre_tolerance_px, 12.0);
  EXPECT_EQ(o.follow_to, Eigen::Vector3d(5, 6, 80));
  EXPECT_EQ(o.follow_motion_s, 0.3);
  EXPECT_EQ(o.program.follow.occlude_from, 2);
  EXPECT_EQ(o.program.follow.occlude_frames, 3);
  EXPECT_EQ(o.program.servo_tolerance_px, 0.5);
  EXPECT_EQ(o.program.servo_timeout_s, 20.0);
  EXPECT_EQ(o.program.feature_noise_px, 0.2);
  EXPECT_EQ(o.program.path_amplitude, 5.0);
  EXPECT_EQ(o.program.path_wavelength, 50.0);
  EXPECT_EQ(o.program.path_length, 40.0);
  EXPECT_EQ(o.program.start_offset, 0.5);
  EXPECT_EQ(o.program.blade_vision_noise, 0.02);
  EXPECT_EQ(o.program.cut_timeout_s, 60.0);
  EXPECT_EQ(parse(R"({"pattern": "none"})").pattern, "none");
}

TEST(ProgramFile, RefusesWhatItDoesNotReadNamingTheField) {
  const struct {
    const char* text;
    const char* names;
  } cases[] = {
      {"", "empty"},
      {"{\"max_seconds\": 60,}", "prog.json"},
      {"[1, 2]", "must be a JSON object"},
      {R"({"max_second": 60})", "unknown key 'max_second'"},
      {R"({"cut": {"speed": 3}})", "cut: unknown key 'speed'"},
      {R"({"follow": {"frame": 3}})", "follow: unknown key 'frame'"},
      {R"({"follow": {"frames": 0}})", "frames must be in [1, 10000]"},
      {R"({"calibration": [1]})", "calibration must be a JSON object"},
      {R"({"max_seconds": "long"})", "max_seconds"},
      {R"({"max_seconds": -1})", "max_seconds"},
      {R"({"calibration": {"width": 4}})", "width"},
      {R"({"calibration": {"width": 7.5}})", "width"},
      {R"({"tip_start_mm": [1, 2]})", "'tip_start_mm' must have 3 numbers"},
      {R"({"cut": {"wavelength_mm": 0}})", "wavelength"},
      // Hostile-input finding: a finite but astronomic cut overflowed the path's arc length.
      {R"({"cut": {"length_mm": 1e300}})", "path_length"},
      {R"({"tip_start_mm": [1e300, 0, 1]})", "tip_start"},
      {R"({"calibration": {"incision_point_mm": [0, 0, 1e200]}})", "incision_point"},
      {R"({"program": "suturing"})", "unknown program 'suturing'"},
      {R"({"devices": "dds"})", "devices: 'dds' is not supported"},
      {R"({"pattern": ""})", "pattern: empty"},
      {R"({"command_gesture": "wave"})", "command_gesture"},
      {R"({"performed_gesture": "wave"})", "performed_gesture"},
      {R"({"operator_seed": -3})", "operator_seed"},
  };
  for (const auto& c : cases) {
    const std::string why = refusal(c.text);
    EXPECT_NE(why.find("prog.json"), std::string::npos) << c.text << " -> " << why;
    EXPECT_NE(why.find(c.names), std::string::npos) << c.text << " -> " << why;
  }
}

TEST(ProgramFile, AParsedFileRunsToTheProgramsEnd) {
  // No pattern: step 4 is skipped, so this stays quick; a performed "null" manipulation is
  // rejected without moving anything, a command runs to done.
  const ProgramFile f = parse(R"({"pattern": "none", "cut": {"length_mm": 20}})");
  const SimulatedDissectionRun run = run_simulated_dissection(f.options, nullptr);
  EXPECT_EQ(run.final_state, "done");
  EXPECT_EQ(run.result.steps[3].outcome, "skipped");
  EXPECT_GT(run.result.cut_length_mm, 15.0);
  const ProgramFile n = parse(R"({"pattern": "none", "performed_gesture": "null"})");
  EXPECT_EQ(run_simulated_dissection(n.options, nullptr).final_state, "rejected");
}

}  // namespace
}  // namespace onlinesurg::program

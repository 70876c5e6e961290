#include "onlinesurg/program/program_file.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"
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
  const sim::SurfaceMarking &m = p.depth.scene.marking, &dm = d.program.depth.scene.marking;
  EXPECT_TRUE(m.enabled);
  EXPECT_EQ(m.enabled, dm.enabled);
  EXPECT_EQ(m.amplitude_mm, dm.amplitude_mm);
  EXPECT_EQ(m.wavelength_mm, dm.wavelength_mm);
  EXPECT_EQ(m.phase_rad, dm.phase_rad);
  EXPECT_EQ(m.offset_mm, dm.offset_mm);
  EXPECT_EQ(m.x_min_mm, dm.x_min_mm);
  EXPECT_EQ(m.x_max_mm, dm.x_max_mm);
  EXPECT_EQ(m.width_mm, dm.width_mm);
  EXPECT_EQ(m.darkness, dm.darkness);
  EXPECT_EQ(m.texel_mm, dm.texel_mm);
  const control::StructureExtractionOptions &e = p.extraction, &de = d.program.extraction;
  EXPECT_EQ(e.envelope_px, de.envelope_px);
  EXPECT_EQ(e.smoothing_px, de.smoothing_px);
  EXPECT_EQ(e.background_px, de.background_px);
  EXPECT_EQ(e.threshold, de.threshold);
  EXPECT_EQ(e.min_background, de.min_background);
  EXPECT_EQ(e.min_area_px, de.min_area_px);
  EXPECT_EQ(e.min_length_px, de.min_length_px);
  EXPECT_EQ(e.profile_radius_px, de.profile_radius_px);
  EXPECT_EQ(e.spacing_px, de.spacing_px);
  EXPECT_EQ(e.path_smoothing, de.path_smoothing);
  EXPECT_EQ(e.disparity_radius_px, de.disparity_radius_px);
  EXPECT_EQ(e.depth_smoothing, de.depth_smoothing);
  EXPECT_EQ(e.outlier_factor, de.outlier_factor);
  EXPECT_EQ(e.min_planarity, de.min_planarity);
  EXPECT_EQ(p.point_cloud_stride, d.program.point_cloud_stride);
}

TEST(ProgramFile, EveryDepthKeyReachesItsOption) {
  const ProgramFile f = parse(R"({"depth": {
    "marking": {"enabled": false, "amplitude_mm": 0.5, "wavelength_mm": 6, "phase_rad": 0.25,
                "offset_mm": 0.3, "x_min_mm": -2, "x_max_mm": 2.5, "width_mm": 0.3,
                "darkness": 0.2, "texel_mm": 0.01},
    "extraction": {"envelope_px": 3, "smoothing_px": 2, "background_px": 20, "threshold": 0.6,
                   "min_background": 0.1, "min_area_px": 50, "min_length_px": 20,
                   "profile_radius_px": 5, "spacing_px": 2, "path_smoothing": 1,
                   "disparity_radius_px": 2, "depth_smoothing": 4, "outlier_factor": 2.5,
                   "min_planarity": 0.03},
    "point_cloud_stride": 5}})");
  const GuidedDissectionOptions& p = f.options.program;
  const sim::SurfaceMarking& m = p.depth.scene.marking;
  EXPECT_FALSE(m.enabled);
  EXPECT_EQ(m.amplitude_mm, 0.5);
  EXPECT_EQ(m.wavelength_mm, 6.0);
  EXPECT_EQ(m.phase_rad, 0.25);
  EXPECT_EQ(m.offset_mm, 0.3);
  EXPECT_EQ(m.x_min_mm, -2.0);
  EXPECT_EQ(m.x_max_mm, 2.5);
  EXPECT_EQ(m.width_mm, 0.3);
  EXPECT_EQ(m.darkness, 0.2);
  EXPECT_EQ(m.texel_mm, 0.01);
  const control::StructureExtractionOptions& e = p.extraction;
  EXPECT_EQ(e.envelope_px, 3);
  EXPECT_EQ(e.smoothing_px, 2.0);
  EXPECT_EQ(e.background_px, 20.0);
  EXPECT_EQ(e.threshold, 0.6);
  EXPECT_EQ(e.min_background, 0.1);
  EXPECT_EQ(e.min_area_px, 50);
  EXPECT_EQ(e.min_length_px, 20);
  EXPECT_EQ(e.profile_radius_px, 5);
  EXPECT_EQ(e.spacing_px, 2.0);
  EXPECT_EQ(e.path_smoothing, 1.0);
  EXPECT_EQ(e.disparity_radius_px, 2);
  EXPECT_EQ(e.depth_smoothing, 4.0);
  EXPECT_EQ(e.outlier_factor, 2.5);
  EXPECT_EQ(e.min_planarity, 0.03);
  EXPECT_EQ(p.point_cloud_stride, 5);
  // The rest of step 4 keeps its defaults (one key does not reset its neighbours).
  const ProgramFile g = parse(R"({"depth": {"marking": {"width_mm": 0.5}}})");
  EXPECT_TRUE(g.options.program.depth.scene.marking.enabled);
  EXPECT_EQ(g.options.program.depth.scene.marking.width_mm, 0.5);
  const SimulatedDissectionOptions d;
  EXPECT_EQ(g.options.program.depth.scene.marking.amplitude_mm,
            d.program.depth.scene.marking.amplitude_mm);
  EXPECT_EQ(g.options.program.extraction.threshold, d.program.extraction.threshold);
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
      {R"({"depth": []})", "depth must be a JSON object"},
      {R"({"depth": {"marks": {}}})", "depth: unknown key 'marks'"},
      {R"({"depth": {"marking": {"width": 1}}})", "depth.marking: unknown key 'width'"},
      {R"({"depth": {"extraction": {"tresh": 1}}})", "depth.extraction: unknown key 'tresh'"},
      {R"({"depth": {"marking": {"enabled": "yes"}}})", "enabled"},
      {R"({"depth": {"marking": {"width_mm": 0}}})", "marking: width_mm"},
      {R"({"depth": {"marking": {"x_min_mm": 4}}})", "x_min_mm"},
      {R"({"depth": {"extraction": {"threshold": 1.5}}})", "extraction: threshold"},
      {R"({"depth": {"extraction": {"min_area_px": 2.5}}})", "min_area_px"},
      {R"({"depth": {"extraction": {"background_px": 1}}})", "background_px"},
      {R"({"depth": {"point_cloud_stride": 0}})", "point_cloud_stride"},
  };
  for (const auto& c : cases) {
    const std::string why = refusal(c.text);
    EXPECT_NE(why.find("prog.json"), std::string::npos) << c.text << " -> " << why;
    EXPECT_NE(why.find(c.names), std::string::npos) << c.text << " -> " << why;
  }
}

/// The default pattern and the program of `text` run to the end (step 2 skipped: no render).
SimulatedDissectionRun run_with_pattern(const std::string& text) {
  const ProgramFile f = parse(text);
  auto pattern = std::make_shared<const pattern::Pattern>(
      pattern::read_pattern(testing::data_dir() / "pattern/pattern_125_7_8.png"));
  return run_simulated_dissection(f.options, pattern);
}

TEST(ProgramFile, DepthKeysTakeEffectInStepFour) {
  // No marking on the tissue: nothing to cut along, the program holds in the safe state (with
  // the default marking it runs to done: GuidedDissection.DepthStepRunsTheChainScoredOnThe-
  // SimulatorsTruth). The point cloud keeps every 10th pixel: counted by brute force on the
  // step's own disparity.
  const SimulatedDissectionRun unmarked = run_with_pattern(
      R"({"follow": {"laparoscope_arm": false},
          "depth": {"marking": {"enabled": false}, "point_cloud_stride": 10}})");
  const GuidedDissectionResult& r = unmarked.result;
  EXPECT_EQ(unmarked.final_state, "safe");
  EXPECT_EQ(r.extraction_status, control::StructureStatus::kNoStructure);
  std::size_t valid = 0;
  for (int v = 0; v < r.depth_disparity.rows; v += 10)
    for (int u = 0; u < r.depth_disparity.cols; u += 10) {
      const float d = r.depth_disparity.at<float>(v, u);
      valid += std::isfinite(d) && d > 0.0F ? 1 : 0;
    }
  EXPECT_GT(valid, 300u);  // of 25 × 25: the tissue fills most of the view
  EXPECT_EQ(r.depth_points.size(), valid);
  // An extraction option: the marked line (about 11 px × 250 px) is smaller than a minimum area
  // of 10^6 px, so it is no structure; the message quotes the option's value.
  const SimulatedDissectionRun strict = run_with_pattern(
      R"({"follow": {"laparoscope_arm": false},
          "depth": {"extraction": {"min_area_px": 1000000}}})");
  EXPECT_EQ(strict.final_state, "safe");
  EXPECT_EQ(strict.result.extraction_status, control::StructureStatus::kNoStructure);
  EXPECT_NE(strict.result.extraction_message.find("1000000 px"), std::string::npos)
      << strict.result.extraction_message;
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

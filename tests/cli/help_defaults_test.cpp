// Issue 15.3: every option bound to a library Options field shows that field's default in --help
// (CLI11 captures it once from the field). The reference is the library's Options{} read here,
// not the CLI's code: the test runs the real binary (ONLINESURG_CLI) and compares what --help
// prints after '=' with the default-constructed struct.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <variant>
#include <vector>

#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/gaze_simulation.hpp"
#include "onlinesurg/control/handeye.hpp"
#include "onlinesurg/control/servo_simulation.hpp"
#include "onlinesurg/gesture/hmm.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/sim/decoding_experiment.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/renderer.hpp"
#include "onlinesurg/sim/rig.hpp"
#include "onlinesurg/stereo/matcher.hpp"

namespace onlinesurg {
namespace {

/// stdout of `ONLINESURG_CLI <command> --help`.
std::string help_of(const std::string& command) {
  const std::string line = std::string(ONLINESURG_CLI) + " " + command + " --help";
  FILE* pipe = ::popen(line.c_str(), "r");
  if (pipe == nullptr) return {};
  std::string out;
  std::array<char, 4096> buffer{};
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;)
    out.append(buffer.data(), n);
  ::pclose(pipe);
  return out;
}

/// The default --help shows for `option`: the word after the first '=' of the option's line
/// ("  --tau FLOAT:in [0.001, 100]=0.3   Filter ..." gives "0.3"; CLI11 validators contain no '=',
/// and the description may follow after a single space when the option column is full); empty
/// when the line has none.
std::string shown_default(const std::string& help, const std::string& option) {
  std::size_t at = help.find("\n  " + option + " ");
  if (at == std::string::npos) at = help.find("\n  " + option + "{");
  if (at == std::string::npos) return "<option missing>";
  const std::size_t start = at + 3;
  const std::string line = help.substr(start, help.find('\n', start) - start);
  const std::size_t eq = line.find('=');
  if (eq == std::string::npos) return {};
  return line.substr(eq + 1, line.find_first_of(" \t", eq + 1) - (eq + 1));
}

struct Expected {
  std::string command;
  std::string option;
  std::variant<double, std::string> value;  ///< the library's default
};

std::string describe(const Expected& e) { return e.command + " " + e.option; }

void expect_defaults(const std::vector<Expected>& expected) {
  for (const Expected& e : expected) {
    const std::string shown = shown_default(help_of(e.command), e.option);
    if (const double* number = std::get_if<double>(&e.value)) {
      char* end = nullptr;
      const double parsed = std::strtod(shown.c_str(), &end);
      EXPECT_TRUE(!shown.empty() && *end == '\0') << describe(e) << " shows '" << shown << "'";
      EXPECT_EQ(parsed, *number) << describe(e) << " shows '" << shown << "'";
    } else {
      EXPECT_EQ(shown, std::get<std::string>(e.value)) << describe(e);
    }
  }
}

TEST(HelpDefaults, CutAndHandEyeShowTheControlOptionsDefaults) {
  const control::CutSimulationOptions cut;
  const control::HandEyeOptions he;
  expect_defaults({
      {"cut", "--offset", cut.start_offset},
      {"cut", "--duration", cut.duration},
      {"cut", "--seed", static_cast<double>(cut.seed)},
      {"cut", "--mode", std::string(cut.mode == control::CutMode::kGuided ? "guided" : "manual")},
      {"handeye", "--sigma-camera-rot", he.camera_rotation_sigma},
      {"handeye", "--sigma-camera-trans", he.camera_translation_sigma},
      {"handeye", "--sigma-robot-rot", he.robot_rotation_sigma},
      {"handeye", "--sigma-robot-trans", he.robot_translation_sigma},
  });
}

TEST(HelpDefaults, SimulateShowsTheSceneRenderAndPerturbationDefaults) {
  const sim::ProceduralOptions scene;
  const sim::RenderOptions render;
  const sim::CalibrationPerturbation perturbation;
  expect_defaults({
      {"simulate", "--scene", std::string(sim::to_string(scene.kind))},
      {"simulate", "--distance", scene.distance_mm},
      {"simulate", "--tilt", scene.tilt_deg},
      {"simulate", "--samples", static_cast<double>(render.samples_per_pixel)},
      {"simulate", "--seed", static_cast<double>(render.seed)},
      {"simulate", "--threads", static_cast<double>(render.threads)},
      {"simulate", "--noise", render.sensor.noise_sigma},
      {"simulate", "--gamma", render.sensor.gamma},
      {"simulate", "--bits", static_cast<double>(render.sensor.bit_depth)},
      {"simulate", "--aperture", render.lens.aperture_mm},
      {"simulate", "--focus", render.lens.focus_distance_mm},
      {"simulate", "--perturb-focal", perturbation.focal_px},
      {"simulate", "--perturb-principal", perturbation.principal_px},
      {"simulate", "--perturb-distortion", perturbation.distortion},
      {"simulate", "--perturb-rotation", perturbation.rotation_rad * 180.0 / std::numbers::pi},
      {"simulate", "--perturb-translation", perturbation.translation_mm},
  });
}

TEST(HelpDefaults, ExperimentDecodingShowsTheDecodingExperimentDefaults) {
  const sim::DecodingExperimentOptions o;
  expect_defaults({
      {"experiment decoding", "--distance", o.distance_mm},
      {"experiment decoding", "--pattern-seed", static_cast<double>(o.pattern_seed)},
      {"experiment decoding", "--seed", static_cast<double>(o.seed)},
      {"experiment decoding", "--samples", static_cast<double>(o.samples_per_pixel)},
      {"experiment decoding", "--threads", static_cast<double>(o.threads)},
  });
}

// The commands bound before (servo, gaze, pattern generate, gesture train, hmm train).
TEST(HelpDefaults, ServoGazePatternGestureAndHmmShowTheirOptionsDefaults) {
  const control::ServoSimulationOptions servo;
  const control::GazeSimulationOptions gaze;
  const pattern::GeneratorOptions generator;
  const gesture::RecognizerOptions recognizer;
  const gesture::BaumWelchOptions baum_welch;
  expect_defaults({
      {"servo", "--iterations", static_cast<double>(servo.iterations)},
      {"servo", "--noise-px", servo.feature_noise_px},
      {"gaze", "--tau", gaze.filter.tau},
      {"gaze", "--fixation-s", gaze.fixation_duration},
      {"gaze", "--jitter-px", gaze.jitter_px},
      {"gaze", "--drift-px", gaze.drift_px},
      {"gaze", "--blink-interval", gaze.blink_interval},
      {"pattern generate", "--word", static_cast<double>(generator.word_size)},
      {"pattern generate", "--min-distance", static_cast<double>(generator.min_distance)},
      {"pattern generate", "--max-backtracks", static_cast<double>(generator.max_backtracks)},
      {"pattern generate", "--time-limit", generator.time_limit_s},
      {"gesture train", "--states", static_cast<double>(recognizer.states)},
      {"gesture train", "--symbols", static_cast<double>(recognizer.codebook.size)},
      {"gesture train", "--spacing", recognizer.features.spacing_mm},
      {"gesture train", "--floor", recognizer.training.probability_floor},
      {"hmm train", "--iterations", static_cast<double>(baum_welch.max_iterations)},
      {"hmm train", "--tolerance", baum_welch.tolerance},
      {"hmm train", "--floor", baum_welch.probability_floor},
  });
}

TEST(HelpDefaults, StereoShowsTheStereoOptionsDefaults) {
  const stereo::StereoOptions o;
  expect_defaults({
      {"stereo", "--iterations", static_cast<double>(o.bp.iterations)},
      {"stereo", "--levels", static_cast<double>(o.bp.levels)},
      {"stereo", "--max-disparity", static_cast<double>(o.cost.num_disparities)},
      {"stereo", "--threads", static_cast<double>(o.threads)},
  });
}

// The parser itself: the default is the word after '=', also when the description follows after a
// single space (a full option column).
TEST(HelpDefaults, ShownDefaultReadsTheWordAfterTheEqualsSign) {
  const std::string help =
      "Options:\n  --a FLOAT:in [0, 1]=0.25  Uses x\n  --b FLOAT:in [-5, 5]=1 Lateral\n"
      "  --c{false}                Flag\n  --d TEXT REQUIRED         Needed\n";
  EXPECT_EQ(shown_default(help, "--a"), "0.25");
  EXPECT_EQ(shown_default(help, "--b"), "1");
  EXPECT_EQ(shown_default(help, "--c"), "");
  EXPECT_EQ(shown_default(help, "--d"), "");
  EXPECT_EQ(shown_default(help, "--e"), "<option missing>");
}

}  // namespace
}  // namespace onlinesurg

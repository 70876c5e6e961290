/// `servo`, `cut`, `handeye`, `gaze`: the control component on the command line (Fig. 4.7,
/// Fig. 4.11, Sec. 5.2.3, A.3).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "cli.hpp"
#include "cli_checks.hpp"
#include "onlinesurg/control.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/io/json.hpp"
#include "plot.hpp"

namespace onlinesurg::cli {
namespace {

namespace fs = std::filesystem;

using plot::kBlack;
using plot::kBlue;
using plot::kGreen;
using plot::kGrey;
using plot::kOrange;
using plot::kRed;
using plot::Series;

std::string tick_label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// A 720 × 480 line chart of the control simulations' curves.
cv::Mat line_plot(const std::string& title, const std::string& xlabel, const std::string& ylabel,
                  const std::vector<Series>& series, bool equal_aspect = false,
                  bool flip_y = false) {
  return plot::line_chart({.title = title,
                           .x_label = xlabel,
                           .y_label = ylabel,
                           .series = series,
                           .equal_aspect = equal_aspect,
                           .flip_y = flip_y});
}

// ----------------------------------------------------------------------------------------------
// servo

/// `servo`: the library's ServoSimulationOptions and the plot folder.
struct ServoArgs {
  control::ServoSimulationOptions options;
  std::string output = "onlinesurg-servo";
};

const std::vector<std::pair<std::string, control::ServoTask>> kServoTasks = {
    {"instrument", control::ServoTask::kInstrument}, {"camera", control::ServoTask::kCamera}};

/// "instrument" or "camera".
std::string task_name(control::ServoTask task) {
  return task == control::ServoTask::kCamera ? "camera" : "instrument";
}

void run_servo(const Context& context, const ServoArgs& a) {
  const control::ServoSimulationOptions& o = a.options;
  const std::string task = task_name(o.task);
  const control::ServoSimulationResult r = control::simulate_servo(o, progress_bar(context));
  create_output_folder(a.output);
  Series left{"left image", kRed, {}, {}}, right{"right image", kBlue, {}, {}},
      goal{"goal", kBlack, {}, {}};
  Series err{"pixel error", kRed, {}, {}}, rcm{"RCM distance", kGreen, {}, {}};
  std::vector<Series> twist = {{"v_x", kRed, {}, {}},
                               {"v_y", kGreen, {}, {}},
                               {"v_z", kBlue, {}, {}},
                               {"w_x x10 mm", kOrange, {}, {}},
                               {"w_y x10 mm", kGrey, {}, {}}};
  for (const auto& s : r.samples) {
    left.x.push_back(s.pixel_left.x()), left.y.push_back(s.pixel_left.y());
    right.x.push_back(s.pixel_right.x()), right.y.push_back(s.pixel_right.y());
    err.x.push_back(s.time), err.y.push_back(std::log10(std::max(s.error_px, 1e-6)));
    rcm.x.push_back(s.time), rcm.y.push_back(s.rcm_distance * 1e6);  // nm
    for (int k = 0; k < 5; ++k) {
      twist[k].x.push_back(s.time);
      twist[k].y.push_back(k < 3 ? s.twist(k) : 10.0 * s.twist(k));
    }
  }
  goal.x = {r.goal_left.x()}, goal.y = {r.goal_left.y()};
  std::vector<Series> image_series = {left, goal};
  if (o.task == control::ServoTask::kInstrument)
    image_series.insert(image_series.begin() + 1, right);
  const fs::path p1 = fs::path(a.output) / "servo_image.png",
                 p2 = fs::path(a.output) / "servo_error.png",
                 p3 = fs::path(a.output) / "servo_twist.png",
                 p4 = fs::path(a.output) / "servo_rcm.png";
  io::write_image(p1, line_plot("(a) image trajectory (" + task + ")", "u [px]", "v [px]",
                                image_series, true, true));
  io::write_image(p2, line_plot("(b) error decay", "t [s]", "log10 error [px]", {err}));
  io::write_image(p3, line_plot("(c) velocity screw", "t [s]", "[mm/s], [rad/s x10 mm]", twist));
  io::write_image(p4, line_plot("(d) remote centre of motion", "t [s]", "distance [nm]", {rcm}));
  const bool ok = r.status == control::ServoSimulationStatus::kConverged;
  const nlohmann::json result = {{"task", task},
                                 {"status", control::to_string(r.status)},
                                 {"converged", ok},
                                 {"iterations", o.iterations},
                                 {"iterations_to_1px", r.iterations_to_1px},
                                 {"switch_iteration", r.switch_iteration},
                                 {"final_error_px", r.final_error_px},
                                 {"final_error_mm", r.final_error_3d},
                                 {"max_rcm_distance_mm", r.max_rcm_distance},
                                 {"max_twist_residual_mm_s", r.max_twist_residual},
                                 {"seconds", r.seconds},
                                 {"outputs", {p1.string(), p2.string(), p3.string(), p4.string()}}};
  emit(context, result, [&] {
    std::printf(
        "servo (%s): %s, < 1 px after %d of %d frames, final error %.3g px, max RCM distance %.3g "
        "mm\n",
        task.c_str(), ok ? "converged" : "NOT converged", r.iterations_to_1px, o.iterations,
        r.final_error_px, r.max_rcm_distance);
    std::printf("  wrote %s, %s, %s, %s\n", p1.c_str(), p2.c_str(), p3.c_str(), p4.c_str());
  });
  if (!ok) throw std::runtime_error("the servo did not converge below 1 px");
}

// ----------------------------------------------------------------------------------------------
// cut

/// The --mode name of a cut mode.
std::string cut_mode_name(control::CutMode mode) {
  return mode == control::CutMode::kManual ? "manual" : "guided";
}

/// `cut`: the library's CutSimulationOptions (its mode the default of --mode), the runs and the
/// plot folder.
struct CutArgs {
  control::CutSimulationOptions options;
  std::string path = "sine";
  std::string mode = cut_mode_name(control::CutSimulationOptions{}.mode);  ///< or "both"
  std::string output = "onlinesurg-cut";
};

nlohmann::json cut_json(const control::CutSimulationResult& r) {
  return {{"status", control::to_string(r.status)},
          {"lateral_rms_mm", r.lateral_rms},
          {"lateral_rms_px", r.lateral_rms_px},
          {"lateral_max_mm", r.lateral_max},
          {"angle_rms_deg", r.angle_rms_deg},
          {"max_force_n", r.max_force},
          {"time_on_structure", r.time_on_structure},
          {"completed_length_mm", r.completed_length},
          {"steps", r.steps},
          {"image_frames", r.image_frames},
          {"image_failures", r.image_failures},
          {"path_deviation_rms_px", r.path_deviation_rms_px},
          {"path_deviation_max_px", r.path_deviation_max_px},
          {"seconds", r.seconds}};
}

void run_cut(const Context& context, const CutArgs& a) {
  if (a.path != "sine")
    throw InvalidArgument("--path: only 'sine' (Fig. 4.11) is built in, got '" + a.path + "'");
  std::vector<std::string> modes;
  if (a.mode == "guided" || a.mode == "manual") {
    modes = {a.mode};
  } else if (a.mode == "both") {
    modes = {"guided", "manual"};
  } else {
    throw InvalidArgument("--mode must be guided, manual or both, got '" + a.mode + "'");
  }
  require_valid(a.options, {{"duration", "--duration"}, {"start", "--offset"}});
  create_output_folder(a.output);
  nlohmann::json result = {
      {"path", a.path}, {"runs", nlohmann::json::object()}, {"outputs", nlohmann::json::array()}};
  const control::PlanarPath path = control::make_sine_path();
  Series ref{"cut path", kGrey, {}, {}};
  for (double r = 0; r <= path.length(); r += 0.5) {
    const auto p = path.evaluate(r).position;
    ref.x.push_back(p.x()), ref.y.push_back(p.y());
  }
  std::vector<Series> traj = {ref}, lateral, angle;
  for (const std::string& m : modes) {
    control::CutSimulationOptions o = a.options;
    o.mode = m == "guided" ? control::CutMode::kGuided : control::CutMode::kManual;
    const control::CutSimulationResult r = control::simulate_cut(o, progress_bar(context));
    const plot::Colour c = m == "guided" ? kRed : kBlue;
    Series t{m + " blade", c, {}, {}}, l{m, c, {}, {}}, an{m, c, {}, {}};
    for (const auto& s : r.samples) {
      t.x.push_back(s.blade.x()), t.y.push_back(s.blade.y());
      l.x.push_back(s.time), l.y.push_back(s.lateral_error / o.mm_per_px);
      an.x.push_back(s.time), an.y.push_back(s.angle_error * 180.0 / std::numbers::pi);
    }
    traj.push_back(t), lateral.push_back(l), angle.push_back(an);
    result["runs"][m] = cut_json(r);
  }
  const fs::path p1 = fs::path(a.output) / "cut_trajectory.png",
                 p2 = fs::path(a.output) / "cut_deviation.png",
                 p3 = fs::path(a.output) / "cut_angle.png";
  io::write_image(p1,
                  line_plot("instrument trajectory (Fig. 4.11)", "x [mm]", "y [mm]", traj, true));
  io::write_image(p2, line_plot("deviation blade - cut path", "t [s]", "deviation [px]", lateral));
  io::write_image(p3, line_plot("blade angle error", "t [s]", "angle error [deg]", angle));
  result["outputs"] = {p1.string(), p2.string(), p3.string()};
  emit(context, result, [&] {
    for (const auto& [m, r] : result["runs"].items()) {
      std::printf(
          "cut (%s): lateral RMS %.4f mm (%.2f px), max %.3f mm, blade angle RMS %.3f deg, max "
          "force %.2f N\n",
          m.c_str(), r["lateral_rms_mm"].get<double>(), r["lateral_rms_px"].get<double>(),
          r["lateral_max_mm"].get<double>(), r["angle_rms_deg"].get<double>(),
          r["max_force_n"].get<double>());
      if (r["image_frames"].get<std::size_t>() > 0) {
        std::printf(
            "  path from %zu micro-camera images (%zu without structure): deviation from the "
            "true path %.3f px RMS, %.3f px max\n",
            r["image_frames"].get<std::size_t>(), r["image_failures"].get<std::size_t>(),
            r["path_deviation_rms_px"].get<double>(), r["path_deviation_max_px"].get<double>());
      }
    }
    std::printf("  wrote %s, %s, %s\n", p1.c_str(), p2.c_str(), p3.c_str());
  });
}

// ----------------------------------------------------------------------------------------------
// handeye

/// `handeye`: the files and the library's HandEyeOptions (the noise model of the Ceres estimate;
/// every method is run, so its method field is set per run).
struct HandEyeArgs {
  std::string poses;
  std::string make_example;
  std::string output;
  control::HandEyeOptions options;
};

void run_handeye(const Context& context, const HandEyeArgs& a) {
  if (!a.make_example.empty()) {
    if (!a.poses.empty()) check_output_is_not_input(a.make_example, {a.poses});
    const Eigen::Isometry3d X = make_transform(
        rotation_from_rodrigues(Eigen::Vector3d(0.1, -0.3, 0.2)), Eigen::Vector3d(12, -4, 85));
    const Eigen::Isometry3d Y = make_transform(
        rotation_from_rodrigues(Eigen::Vector3d(0.0, 0.1, 1.2)), Eigen::Vector3d(400, 100, -50));
    control::write_hand_eye_data(a.make_example, control::make_synthetic_hand_eye(X, Y));
    if (a.poses.empty()) {
      emit(context, {{"written", a.make_example}},
           [&] { std::printf("wrote synthetic stations to %s\n", a.make_example.c_str()); });
      return;
    }
  }
  if (a.poses.empty())
    throw InvalidArgument("handeye: give POSES.yaml (or --make-example OUT.yaml)");
  if (!a.output.empty()) check_output_is_not_input(a.output, {a.poses});  // before any work
  require_valid(a.options, {{"camera sigmas", "--sigma-camera-rot, --sigma-camera-trans"},
                            {"robot sigmas", "--sigma-robot-rot, --sigma-robot-trans"}});
  const control::HandEyeData data = control::read_hand_eye_data(a.poses);
  try {  // degenerate data or too many stations: name the file
    control::check_hand_eye_data(data);
  } catch (const InvalidArgument& e) {
    throw InputError(a.poses, e.what());
  }
  nlohmann::json methods = nlohmann::json::array();
  for (control::HandEyeMethod m :
       {control::HandEyeMethod::kCeres, control::HandEyeMethod::kTsai,
        control::HandEyeMethod::kPark, control::HandEyeMethod::kHoraud,
        control::HandEyeMethod::kAndreff, control::HandEyeMethod::kDaniilidis}) {
    control::HandEyeOptions options = a.options;
    options.method = m;
    const control::HandEyeResult r = control::calibrate_hand_eye(data, options);
    const Eigen::Matrix4d M = r.T_gripper_cam.matrix();
    std::vector<std::vector<double>> rows(4, std::vector<double>(4));
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) rows[i][j] = M(i, j);
    methods.push_back({{"method", control::to_string(m)},
                       {"status", control::to_string(r.status)},
                       {"rms_residual_mm", r.rms_residual},
                       {"T_gripper_cam", rows},
                       {"seconds", r.seconds}});
  }
  nlohmann::json result = {
      {"poses", a.poses}, {"stations", data.T_base_gripper.size()}, {"methods", methods}};
  if (!a.output.empty()) {
    io::write_json(a.output, result);
    result["output"] = a.output;
  }
  emit(context, result, [&] {
    std::printf(
        "hand-eye AX = XB on %zu stations of %s (RMS of the virtual target points between "
        "stations):\n",
        data.T_base_gripper.size(), a.poses.c_str());
    for (const auto& m : methods) {
      const auto& t = m["T_gripper_cam"];
      std::printf("  %-10s RMS %.4f mm   t = (%.3f, %.3f, %.3f) mm\n",
                  m["method"].get<std::string>().c_str(), m["rms_residual_mm"].get<double>(),
                  t[0][3].get<double>(), t[1][3].get<double>(), t[2][3].get<double>());
    }
  });
}

// ----------------------------------------------------------------------------------------------
// gaze

/// `gaze`: the library's GazeSimulationOptions and the plot file.
struct GazeArgs {
  control::GazeSimulationOptions options;
  std::string output;
};

void run_gaze(const Context& context, const GazeArgs& a) {
  const control::GazeSimulationOptions& o = a.options;
  if (!a.output.empty() && fs::path(a.output).extension() != ".png")
    throw InvalidArgument("-o: the plot must be a .png file, got '" + a.output + "'");
  const control::GazeSimulationResult r = control::simulate_gaze(o, progress_bar(context));
  const bool ok = r.status == control::GazeSimulationStatus::kConverged;
  nlohmann::json fixations = nlohmann::json::array();
  for (const control::FixationSummary& f : r.fixations) {
    fixations.push_back({{"onset_s", f.onset},
                         {"initial_error_px", f.initial_error_px},
                         {"reaction_time_s", f.reaction_time},
                         {"settle_time_s", f.settle_time},
                         {"final_error_px", f.final_error_px},
                         {"raw_jitter_px", f.raw_jitter_px},
                         {"filtered_jitter_px", f.filtered_jitter_px}});
  }
  nlohmann::json result = {{"status", control::to_string(r.status)},
                           {"aligned", ok},
                           {"tau_s", o.filter.tau},
                           {"raw_jitter_px", r.raw_jitter_px},
                           {"filtered_jitter_px", r.filtered_jitter_px},
                           {"jitter_reduction", r.jitter_reduction},
                           {"white_noise_reduction", r.white_noise_reduction},
                           {"max_reaction_time_s", r.max_reaction_time},
                           {"max_final_error_px", r.max_final_error_px},
                           {"max_rcm_distance_mm", r.max_rcm_distance},
                           {"invalid_samples", r.invalid_samples},
                           {"held_steps", r.held_steps},
                           {"fixations", fixations},
                           {"seconds", r.seconds}};
  if (!a.output.empty()) {
    Series raw_x{"raw gaze u", kGrey, {}, {}}, filt_x{"filtered u", kRed, {}, {}},
        true_x{"true gaze u", kBlack, {}, {}};
    Series raw_y{"raw gaze v", kGrey, {}, {}}, filt_y{"filtered v", kBlue, {}, {}},
        true_y{"true gaze v", kBlack, {}, {}};
    Series err{"target - image centre", kRed, {}, {}};
    for (const control::GazeSample& s : r.samples) {
      raw_x.x.push_back(s.time), raw_x.y.push_back(s.raw_px.x());
      filt_x.x.push_back(s.time), filt_x.y.push_back(s.filtered_px.x());
      true_x.x.push_back(s.time), true_x.y.push_back(s.true_px.x());
      raw_y.x.push_back(s.time), raw_y.y.push_back(s.raw_px.y());
      filt_y.x.push_back(s.time), filt_y.y.push_back(s.filtered_px.y());
      true_y.x.push_back(s.time), true_y.y.push_back(s.true_px.y());
      err.x.push_back(s.time), err.y.push_back(s.centre_error_px);
    }
    cv::Mat picture;
    cv::vconcat(
        std::vector<cv::Mat>{
            line_plot("gaze on screen, horizontal (tau " + tick_label(o.filter.tau) + " s)",
                      "t [s]", "u [px]", {raw_x, true_x, filt_x}),
            line_plot("gaze on screen, vertical", "t [s]", "v [px]", {raw_y, true_y, filt_y}),
            line_plot("laparoscope alignment: fixation target to image "
                      "centre",
                      "t [s]", "error [px]", {err})},
        picture);
    io::write_image(a.output, picture);
    result["output"] = a.output;
  }
  emit(context, result, [&] {
    std::printf(
        "gaze (tau %.3g s): %s; jitter %.1f px raw -> %.2f px filtered (x%.1f, white-noise bound "
        "x%.1f); max reaction (half-way) %.3f s, max final error %.2f px, max RCM distance %.2g "
        "mm\n",
        o.filter.tau, ok ? "aligned with every fixation" : "NOT aligned", r.raw_jitter_px,
        r.filtered_jitter_px, r.jitter_reduction, r.white_noise_reduction, r.max_reaction_time,
        r.max_final_error_px, r.max_rcm_distance);
    if (!a.output.empty()) std::printf("  wrote %s\n", a.output.c_str());
  });
  if (!ok) throw std::runtime_error("the laparoscope did not settle on every fixation");
}

void add_servo_command(CLI::App& app, Context& context) {
  auto servo_args = std::make_shared<ServoArgs>();
  CLI::App* servo = app.add_subcommand(
      "servo", "Visual servoing under the trocar constraint: Fig. 4.7 simulation with PNG plots");
  control::ServoSimulationOptions& o = servo_args->options;
  add_enum_option(*servo, "--task", o.task, kServoTasks,
                  "instrument (stereo IBVS) or camera (laparoscope alignment)");
  servo->add_option("--iterations", o.iterations, "Vision frames to simulate (25 frames/s)")
      ->check(in_range(1, 100000));
  servo->add_option("--noise-px", o.feature_noise_px, "Tracking noise per coordinate, px")
      ->check(in_range(0.0, 100.0));
  servo->add_flag("!--no-predictor", o.use_predictor,
                  "Hold features between frames instead of the Kalman prediction");
  servo->add_option("-o,--output", servo_args->output, "Output folder for the plots");
  add_json_flag(*servo, context);
  servo->callback([&context, servo_args] { run_servo(context, *servo_args); });
}

void add_cut_command(CLI::App& app, Context& context) {
  auto cut_args = std::make_shared<CutArgs>();
  CLI::App* cut = app.add_subcommand(
      "cut", "Guided vs manual cutting with haptic fixtures: Fig. 4.11 simulation with PNG plots");
  cut->add_option("--path", cut_args->path, "Cut path (sine: Fig. 4.11, amplitude 7 mm)");
  cut->add_option("--mode", cut_args->mode, "guided, manual or both");
  control::CutSimulationOptions& o = cut_args->options;
  cut->add_option("--offset", o.start_offset, "Lateral start offset of the blade, mm")
      ->check(in_range(-5.0, 5.0));
  cut->add_option("--duration", o.duration, "Simulated time, s")->check(in_range(0.1, 600.0));
  cut->add_option("--seed", o.seed, "Noise seed")->check(seed_value());
  cut->add_flag("--from-image", o.path_from_image,
                "Guided: re-extract the path from the rendered micro-camera image every frame");
  cut->add_flag("!--hold", o.guide.predict_between_frames,
                "Guided: hold the blade between vision frames instead of the Kalman prediction");
  cut->add_option("-o,--output", cut_args->output, "Output folder for the plots");
  add_json_flag(*cut, context);
  cut->callback([&context, cut_args] { run_cut(context, *cut_args); });
}

void add_handeye_command(CLI::App& app, Context& context) {
  auto he_args = std::make_shared<HandEyeArgs>();
  CLI::App* he = app.add_subcommand(
      "handeye", "Hand-eye calibration AX = XB: Ceres and OpenCV's five methods");
  he->add_option("poses", he_args->poses,
                 "OpenCV YAML: sequence 'stations' of {T_base_gripper, T_cam_target} 4x4, mm");
  he->add_option("--make-example", he_args->make_example,
                 "Write synthetic noisy stations to this YAML file");
  he->add_option("-o,--output", he_args->output, "Also write the JSON result to this file");
  he->add_option("--sigma-camera-rot", he_args->options.camera_rotation_sigma,
                 "Camera pose rotation noise σ for the Ceres ML estimate, rad")
      ->check(positive());
  he->add_option("--sigma-camera-trans", he_args->options.camera_translation_sigma,
                 "Camera pose translation noise σ, mm")
      ->check(positive());
  he->add_option(
        "--sigma-robot-rot", he_args->options.robot_rotation_sigma,
        "Robot pose rotation noise σ, rad (0 with --sigma-robot-trans 0: camera-only model)")
      ->check(in_range(0, 1e300));
  he->add_option("--sigma-robot-trans", he_args->options.robot_translation_sigma,
                 "Robot pose translation noise σ, mm")
      ->check(in_range(0, 1e300));
  add_json_flag(*he, context);
  he->callback([&context, he_args] { run_handeye(context, *he_args); });
}

void add_gaze_command(CLI::App& app, Context& context) {
  auto gz_args = std::make_shared<GazeArgs>();
  CLI::App* gz = app.add_subcommand(
      "gaze",
      "Gaze-contingent laparoscope alignment (A.3): simulated eye tracker, exponential filter "
      "(A.28)-(A.29), camera servo (4.24)");
  gz->add_option("--tau", gz_args->options.filter.tau, "Filter time scale tau of (A.29), s")
      ->check(in_range(1e-3, 100.0));
  gz->add_option("--fixation-s", gz_args->options.fixation_duration,
                 "Time per fixation (4 targets), s")
      ->check(in_range(0.1, 600.0));
  gz->add_option("--jitter-px", gz_args->options.jitter_px, "White eye-tracker noise per axis, px")
      ->check(in_range(0.0, 200.0));
  gz->add_option("--drift-px", gz_args->options.drift_px, "Slow tracker drift (sigma), px")
      ->check(in_range(0.0, 200.0));
  gz->add_option("--blink-interval", gz_args->options.blink_interval,
                 "Time between blinks, s (0: none)")
      ->check(in_range(0.0, 600.0));
  gz->add_option("--seed", gz_args->options.seed, "Noise seed")->check(seed_value());
  gz->add_option("-o,--output", gz_args->output,
                 "Plot (PNG): raw vs filtered gaze and the image-centre error");
  add_json_flag(*gz, context);
  gz->callback([&context, gz_args] { run_gaze(context, *gz_args); });
}

}  // namespace

void add_control_commands(CLI::App& app, Context& context) {
  add_servo_command(app, context);
  add_cut_command(app, context);
  add_handeye_command(app, context);
  add_gaze_command(app, context);
}

}  // namespace onlinesurg::cli

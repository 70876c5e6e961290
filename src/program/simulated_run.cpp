#include "onlinesurg/program/simulated_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

#include "onlinesurg/adapters/simulated_devices.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/synthetic.hpp"

namespace onlinesurg::program {

bool SimulatedDissectionOptions::is_valid(std::string* why) const {
  std::string inner;
  if (!program.is_valid(&inner)) return invalid(why, "program: " + inner);
  if (!(tip_start.allFinite() && tip_start.norm() <= 10000.0))
    return invalid(why, "tip_start must be finite and within 10000 mm of the camera");
  if (!(follow_to.allFinite() && follow_to.norm() <= 10000.0))
    return invalid(why, "follow_to must be finite and within 10000 mm of the camera");
  if (!(follow_motion_s > 0.0 && follow_motion_s < 3600.0))
    return invalid(why, "follow_motion_s must be in (0, 3600) s");
  if (!(max_seconds > 0.0 && max_seconds < 3600.0))
    return invalid(why, "max_seconds must be in (0, 3600) s");
  return true;
}

namespace {

TickTiming tick_timing(std::vector<float> us) {
  TickTiming t;
  t.ticks = us.size();
  if (us.empty()) return t;
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return static_cast<double>(
        us[std::min(us.size() - 1, static_cast<std::size_t>(q * us.size()))]);
  };
  t.p50_us = at(0.5);
  t.p99_us = at(0.99);
  t.p999_us = at(0.999);
  t.max_us = us.back();
  return t;
}

/// The operator's instrument motion of step 2: tip_start → follow_to with a smooth
/// (cosine) profile, as servo_cp setpoints each tick.
void move_instrument(adapters::ArmInterface& arm, const SimulatedDissectionOptions& o,
                     double since_s, adapters::TimePoint now) {
  const double a =
      0.5 - 0.5 * std::cos(std::numbers::pi * std::min(1.0, since_s / o.follow_motion_s));
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  target.translation() = o.tip_start + a * (o.follow_to - o.tip_start);
  (void)arm.servo_cp({target, now});
}

}  // namespace

SimulatedDissectionRun run_simulated_dissection(const SimulatedDissectionOptions& options,
                                                std::shared_ptr<const pattern::Pattern> pattern,
                                                const ProgressCallback& progress) {
  check_options(options, "SimulatedDissectionOptions");
  Stopwatch watch;
  auto clock = std::make_shared<adapters::ManualClock>();
  const auto arm = simulated_instrument_arm(options.program.calibration, options.tip_start, clock);
  // The operator's recorded motion must outlast the program: 240 mm, up to 2 min.
  adapters::SimulatedHapticOptions h;
  h.cut.length = 240.0;
  h.cut.duration = 120.0;
  adapters::SimulatedHapticDevice master(h, clock);
  const std::string performed = options.performed_gesture.empty() ? options.program.command_gesture
                                                                  : options.performed_gesture;
  GuidedDissectionInputs inputs{
      train_synthetic_recognizer(10, 1),
      gesture::synthesize_demo(gesture::gesture_from_name(performed),
                               gesture::teacher_user(options.operator_seed), 3),
      std::move(pattern)};
  const auto laparoscope = options.laparoscope_arm
                               ? simulated_laparoscope_arm(options.program.calibration, clock)
                               : nullptr;
  GuidedDissection program(options.program, {arm.get(), &master, nullptr, laparoscope.get()},
                           std::move(inputs));
  const adapters::TimePoint clock_start = clock->now();
  program.start(clock_start);
  const auto tick = std::chrono::duration_cast<adapters::Duration>(
      std::chrono::duration<double>(1.0 / options.program.guide.rate_hz));
  const auto total =
      static_cast<std::size_t>(std::ceil(options.max_seconds * options.program.guide.rate_hz));
  std::vector<float> cut_tick_us;  // wall time of each cutting tick
  cut_tick_us.reserve(total);
  std::size_t k = 0;
  for (; k < total && !program.finished(); ++k) {
    clock->advance(tick);
    const bool cutting = program.state().starts_with("cut");
    if (program.state().starts_with("follow")) {
      const double since = std::chrono::duration<double>(clock->now() - clock_start).count() -
                           program.result().steps[1].start_s;
      move_instrument(*arm, options, since, clock->now());
    }
    const auto before = std::chrono::steady_clock::now();
    program.step(clock->now());
    if (cutting) {
      cut_tick_us.push_back(
          std::chrono::duration<float, std::micro>(std::chrono::steady_clock::now() - before)
              .count());
    }
    if (k % 1000 == 0) report_progress(progress, k, total, "program");
  }
  SimulatedDissectionRun run;
  run.cut_ticks = tick_timing(std::move(cut_tick_us));
  run.result = program.result();
  run.log = program.machine().log();
  run.final_state = program.state();
  run.simulated_seconds = static_cast<double>(k) / options.program.guide.rate_hz;
  run.wall_seconds = watch.seconds();
  return run;
}

namespace {

/// NaN (a frame without a score) as JSON null.
nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nullptr; }

nlohmann::json follow_json(const GuidedDissectionResult& r) {
  nlohmann::json centre = nlohmann::json::array(), tip = nlohmann::json::array();
  for (const FollowSample& s : r.follow) {
    centre.push_back(finite_or_null(s.centre_error_px));
    tip.push_back(finite_or_null(s.tip_error_px));
  }
  return {{"frames", r.follow.size()},
          {"tracked_frames", r.follow_tracked_frames},
          {"tip_error_rms_px", r.follow_tip_rms_px},
          {"tip_error_max_px", r.follow_tip_max_px},
          {"final_centre_error_px", finite_or_null(r.follow_final_centre_px)},
          {"render_seconds", r.follow_render_seconds},
          {"track_seconds", r.follow_track_seconds},
          {"centre_error_px", centre},
          {"tip_error_px", tip}};
}

/// Step 4's structure extraction and its score against the marking's true curve.
nlohmann::json extraction_json(const GuidedDissectionResult& r) {
  return {{"status", control::to_string(r.extraction_status)},
          {"message", r.extraction_message},
          {"points", r.extracted_px.size()},
          {"error_rms_mm", finite_or_null(r.extraction_rms_mm)},
          {"error_max_mm", finite_or_null(r.extraction_max_mm)},
          {"plane_error_rms_mm", finite_or_null(r.plane_rms_mm)},
          {"plane_error_max_mm", finite_or_null(r.plane_max_mm)},
          {"plane_fit_rms_mm", r.plane_fit_rms_mm},
          {"seconds", r.extraction_seconds}};
}

}  // namespace

nlohmann::json to_json(const SimulatedDissectionRun& run) {
  const GuidedDissectionResult& r = run.result;
  nlohmann::json steps = nlohmann::json::array();
  for (const StepReport& s : r.steps) {
    steps.push_back({{"number", s.number},
                     {"name", s.name},
                     {"outcome", s.outcome},
                     {"start_s", s.start_s},
                     {"end_s", s.end_s},
                     {"seconds", s.end_s - s.start_s},
                     {"wall_seconds", s.wall_s},
                     {"error", s.error},
                     {"error_unit", s.error_unit}});
  }
  nlohmann::json transitions = nlohmann::json::array();
  for (const Transition& t : run.log) {
    transitions.push_back(
        {{"time_s", t.time_s}, {"from", t.from}, {"to", t.to}, {"event", to_string(t.event)}});
  }
  return {{"state", run.final_state},
          {"simulated_seconds", run.simulated_seconds},
          {"wall_seconds", run.wall_seconds},
          {"commands_finite", r.commands_finite},
          {"steps", steps},
          {"transitions", transitions},
          {"gesture",
           {{"status", gesture::to_string(r.gesture.status)},
            {"gesture", r.gesture.gesture},
            {"log_likelihood_ratio", r.gesture.log_likelihood_ratio.value_or(0.0)},
            {"ratio_threshold", r.gesture.ratio_threshold}}},
          {"follow", follow_json(r)},
          {"servo",
           {{"frames", r.servo_frames},
            {"final_error_px", r.servo_final_error_px},
            {"final_error_mm", r.servo_final_error_mm}}},
          {"depth",
           {{"ran", r.depth_ran},
            {"bad_1px_percent", r.depth_metrics.bad_percent},
            {"rms_px", r.depth_metrics.rms},
            {"evaluated_pixels", r.depth_metrics.evaluated},
            {"surface_points", r.depth_points.size()},
            {"seconds", r.depth_seconds},
            {"extraction", extraction_json(r)}}},
          {"cut",
           {{"path", r.path_extracted ? "extracted" : "planned"},
            {"rms_mm", r.cut_rms_mm},
            {"max_mm", r.cut_max_mm},
            {"length_mm", r.cut_length_mm},
            {"max_force_n", r.cut_max_force},
            {"haptic_steps", r.cut_steps},
            {"vision_frames", r.vision_frames}}},
          {"cut_ticks",
           {{"ticks", run.cut_ticks.ticks},
            {"p50_us", run.cut_ticks.p50_us},
            {"p99_us", run.cut_ticks.p99_us},
            {"p999_us", run.cut_ticks.p999_us},
            {"max_us", run.cut_ticks.max_us}}}};
}

}  // namespace onlinesurg::program

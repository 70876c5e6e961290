/// `node robot`, `node guide`, `node track`, `node stereo`: one module of the system as a process
/// on DDS (issue 12, "Processes"), as the dissertation's modules ran (Sec. 5.2.4). Built when
/// onlinesurg::adapters_dds is.
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "cli.hpp"
#include "onlinesurg/adapters/dds/device_server.hpp"
#include "onlinesurg/adapters/dds/guidance.hpp"
#include "onlinesurg/adapters/dds/haptic.hpp"
#include "onlinesurg/adapters/dds/laparoscope.hpp"
#include "onlinesurg/adapters/dds/stereo_node.hpp"
#include "onlinesurg/adapters/dds/tracking.hpp"
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/adapters/simulated_devices.hpp"
#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/program/guided_dissection.hpp"
#include "onlinesurg/robot/arm.hpp"

namespace onlinesurg::cli {
namespace {

/// Set by SIGINT/SIGTERM: the node stops, cleans up and exits 0.
volatile sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGINT, &action, nullptr);
  ::sigaction(SIGTERM, &action, nullptr);
}

/// What every node takes: how long it runs and on which DDS domain.
struct NodeRunArgs {
  double duration_s = 0.0;  ///< 0: until SIGINT/SIGTERM
  unsigned domain = 0;      ///< ROS_DOMAIN_ID
};

void add_run_options(CLI::App& node, NodeRunArgs& run) {
  node.add_option("--duration-s", run.duration_s, "Stop after this many seconds (0 = never)");
  node.add_option("--domain", run.domain, "DDS domain (ROS_DOMAIN_ID)")
      ->check(CLI::Range(0u, 232u));
}

void check_run_args(const NodeRunArgs& run) {
  check_argument(std::isfinite(run.duration_s) && run.duration_s >= 0.0,
                 "--duration-s must be >= 0 (0 = until SIGINT/SIGTERM), got ", run.duration_s);
}

struct RobotArgs {
  std::string arm = "PSM1";
  double rate_hz = adapters_dds::DeviceServerOptions{}.rate_hz;
  std::string haptic;  ///< empty: no master served
  double haptic_rate_hz = adapters_dds::HapticServerOptions{}.rate_hz;
  std::string laparoscope;  ///< empty: no laparoscope arm, no frames
  double camera_rate_hz = adapters_dds::LaparoscopeServerOptions{}.rate_hz;
  std::string image_topic;        ///< empty: /<laparoscope>/left/image_raw
  bool stereo = false;            ///< also the right eye
  std::string right_image_topic;  ///< empty: /<laparoscope>/right/image_raw (with --stereo)
  NodeRunArgs run;
};

struct GuideArgs {
  std::string tool_topic = adapters_dds::GuidanceOptions{}.tool_topic;
  std::string master = adapters_dds::GuidanceOptions{}.master;
  std::string path = "planned";
  double rate_hz = 1000.0;
  double input_timeout_ms = 20.0;
  NodeRunArgs run;
};

/// Runs until SIGINT/SIGTERM or `duration_s` (0 = no limit); returns the seconds it ran.
double wait_for_stop(double duration_s) {
  const auto start = std::chrono::steady_clock::now();
  const auto limit = std::chrono::duration<double>(duration_s);
  while (g_stop_signal == 0 &&
         (duration_s == 0.0 || std::chrono::steady_clock::now() - start < limit)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The simulated master of `node robot --haptic`: control's simulated operator, its motion as
/// long as the run (10 min when the run has no limit; then the master reads stale).
std::shared_ptr<adapters::SimulatedHapticDevice> simulated_master(const RobotArgs& a) {
  adapters::SimulatedHapticOptions options;
  options.name = a.haptic;
  options.cut.duration = a.run.duration_s > 0.0 ? a.run.duration_s + 1.0 : 600.0;
  return std::make_shared<adapters::SimulatedHapticDevice>(options);
}

/// The simulated robot's start pose: the six-axis arm away from its singularities.
Eigen::VectorXd home_position() {
  return (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();
}

nlohmann::json counters_json(const adapters::CommandCounters& c) {
  return {{"accepted", c.accepted},       {"stale", c.stale},
          {"invalid", c.invalid},         {"disconnected", c.disconnected},
          {"not_enabled", c.not_enabled}, {"unsupported", c.unsupported}};
}

/// What the master's server did: the server's counts and the device's own counters.
nlohmann::json haptic_json(const adapters_dds::HapticServer& server,
                           const adapters::HapticInterface& device) {
  const adapters_dds::HapticServerStats h = server.stats();
  return {{"name", server.name()},
          {"published", h.published},
          {"servo_cf", h.servo_cf},
          {"executed", h.executed},
          {"refused", h.refused},
          {"transport_refused", h.transport_refused},
          {"device_counters", counters_json(device.command_counters())}};
}

/// The served instrument arm: the six-axis arm at its home pose, or, with a laparoscope, the
/// rig's instrument arm (the flange carries the needle driver's mount) at the rig's home joints.
std::shared_ptr<adapters::SimulatedArm> robot_arm(const RobotArgs& a,
                                                  const adapters_dds::LaparoscopeRig* rig) {
  adapters::SimulatedArmOptions arm_options;
  arm_options.name = a.arm;
  arm_options.initial_position = rig ? rig->options().arm_home : home_position();
  return std::make_shared<adapters::SimulatedArm>(
      rig ? rig->robot().instrument_arm() : robot::six_axis_arm(), arm_options);
}

std::string image_topic(const RobotArgs& a) {
  return a.image_topic.empty() ? "/" + a.laparoscope + "/left/image_raw" : a.image_topic;
}

/// The right eye's topic, or empty without --stereo / --right-image-topic.
std::string right_image_topic(const RobotArgs& a) {
  if (!a.right_image_topic.empty()) return a.right_image_topic;
  return a.stereo ? "/" + a.laparoscope + "/right/image_raw" : "";
}

/// `node robot --laparoscope ECM`: the camera arm served as ECM and the frames it sees.
struct LaparoscopeNode {
  std::shared_ptr<adapters::SimulatedArm> arm;
  std::unique_ptr<adapters_dds::DeviceServer> server;
  std::unique_ptr<adapters_dds::LaparoscopeServer> images;
};

LaparoscopeNode start_laparoscope(const adapters_dds::Participant& participant,
                                  std::shared_ptr<const adapters_dds::LaparoscopeRig> rig,
                                  std::shared_ptr<adapters::SimulatedArm> instrument,
                                  const RobotArgs& a) {
  LaparoscopeNode node;
  adapters::SimulatedArmOptions o;
  o.name = a.laparoscope;
  o.initial_position = rig->options().camera_home;
  node.arm = std::make_shared<adapters::SimulatedArm>(rig->robot().camera_arm(), o);
  adapters_dds::DeviceServerOptions s;
  s.arm = a.laparoscope;
  s.rate_hz = a.rate_hz;
  node.server = std::make_unique<adapters_dds::DeviceServer>(participant, node.arm, s);
  adapters_dds::LaparoscopeServerOptions l;
  l.image_topic = image_topic(a);
  l.rate_hz = a.camera_rate_hz;
  l.frame_id = a.laparoscope;
  l.right_image_topic = right_image_topic(a);
  check_options(l, "node robot");
  node.images = std::make_unique<adapters_dds::LaparoscopeServer>(
      participant, std::move(rig), std::move(instrument), node.arm, l);
  return node;
}

nlohmann::json laparoscope_json(const RobotArgs& a, const LaparoscopeNode& node) {
  const adapters_dds::LaparoscopeServerStats l = node.images->stats();
  const adapters_dds::DeviceServerStats s = node.server->stats();
  return {{"name", a.laparoscope},
          {"image_topic", image_topic(a)},
          {"camera_rate_hz", a.camera_rate_hz},
          {"frames_published", l.published},
          {"frames_skipped", l.skipped},
          {"right_image_topic", right_image_topic(a)},
          {"right_frames_published", l.right_published},
          {"render_ms_mean", l.published > 0 ? 1e3 * l.render_seconds / l.published : 0.0},
          {"published", s.published},
          {"commands_executed", s.executed},
          {"commands_refused", s.refused}};
}

void check_robot_args(const RobotArgs& a) {
  check_argument(a.rate_hz > 0.0, "--rate-hz must be > 0, got ", a.rate_hz);
  check_argument(a.haptic_rate_hz > 0.0, "--haptic-rate-hz must be > 0, got ", a.haptic_rate_hz);
  check_run_args(a.run);
  check_argument(a.camera_rate_hz > 0.0 && a.camera_rate_hz <= 100.0,
                 "--camera-rate-hz must be in (0, 100], got ", a.camera_rate_hz);
  check_argument(!a.laparoscope.empty() || right_image_topic(a).empty(),
                 "--stereo and --right-image-topic need --laparoscope");
}

void run_robot(const Context& context, const RobotArgs& a) {
  check_robot_args(a);
  std::shared_ptr<const adapters_dds::LaparoscopeRig> rig;
  if (!a.laparoscope.empty()) rig = std::make_shared<const adapters_dds::LaparoscopeRig>();
  auto arm = robot_arm(a, rig.get());
  adapters_dds::DeviceServerOptions options;
  options.arm = a.arm;
  options.rate_hz = a.rate_hz;
  install_stop_handlers();
  const adapters_dds::Participant participant(a.run.domain);
  auto server = std::make_unique<adapters_dds::DeviceServer>(participant, arm, options);
  std::shared_ptr<adapters::SimulatedHapticDevice> master;
  std::unique_ptr<adapters_dds::HapticServer> haptic;
  if (!a.haptic.empty()) {
    master = simulated_master(a);
    adapters_dds::HapticServerOptions h;
    h.rate_hz = a.haptic_rate_hz;
    haptic = std::make_unique<adapters_dds::HapticServer>(participant, master, h);
  }
  LaparoscopeNode laparoscope;
  if (rig) laparoscope = start_laparoscope(participant, rig, arm, a);
  if (!context.quiet)
    std::fprintf(stderr,
                 "node robot: simulated six-axis arm on /%s/{measured_js,measured_cp,measured_cv,"
                 "setpoint_js,setpoint_cp,operating_state} at %g Hz, serving "
                 "/%s/{servo_jp,servo_cp,servo_cv}, DDS domain "
                 "%u; SIGINT/SIGTERM stops\n",
                 a.arm.c_str(), a.rate_hz, a.arm.c_str(), a.run.domain);
  if (!context.quiet && haptic)
    std::fprintf(stderr,
                 "node robot: simulated haptic master on /%s/{measured_cp,measured_cv} at %g Hz, "
                 "serving /%s/servo_cf\n",
                 a.haptic.c_str(), a.haptic_rate_hz, a.haptic.c_str());
  if (!context.quiet && rig)
    std::fprintf(stderr,
                 "node robot: simulated laparoscope arm on /%s/{measured_js,measured_cp,...}, its "
                 "frames on %s%s%s at %g Hz\n",
                 a.laparoscope.c_str(), image_topic(a).c_str(),
                 right_image_topic(a).empty() ? "" : " and ", right_image_topic(a).c_str(),
                 a.camera_rate_hz);
  const double ran_s = wait_for_stop(a.run.duration_s);
  // The master first: its publishing stops at once (a client's zero force depends on that
  // silence), while deleting DDS entities may take a while (~0.2 s seen for the arm's).
  if (haptic) haptic->stop();  // then its counts and the device's are one snapshot
  if (laparoscope.images) laparoscope.images->stop();  // may wait for a frame being rendered
  const nlohmann::json haptic_result =
      haptic ? haptic_json(*haptic, *master) : nlohmann::json(nullptr);
  haptic.reset();
  const adapters_dds::DeviceServerStats s = server->stats();
  server.reset();  // no command reaches the arm after this
  nlohmann::json result = {{"arm", a.arm},
                           {"domain", a.run.domain},
                           {"rate_hz", a.rate_hz},
                           {"ran_s", ran_s},
                           {"stopped_by", g_stop_signal != 0 ? "signal" : "duration"},
                           {"published", s.published},
                           {"commands",
                            {{"servo_jp", s.servo_jp},
                             {"servo_cp", s.servo_cp},
                             {"servo_cv", s.servo_cv},
                             {"executed", s.executed},
                             {"refused", s.refused},
                             {"transport_refused", s.transport_refused}}},
                           {"arm_counters", counters_json(arm->command_counters())}};
  if (master) result["haptic"] = haptic_result;
  if (rig) result["laparoscope"] = laparoscope_json(a, laparoscope);
  emit(context, result, [&] {
    std::printf(
        "node robot %s: %.1f s, %llu samples published; commands executed %llu, refused "
        "%llu (stale %llu), refused by the transport %llu\n",
        a.arm.c_str(), ran_s, static_cast<unsigned long long>(s.published),
        static_cast<unsigned long long>(s.executed), static_cast<unsigned long long>(s.refused),
        static_cast<unsigned long long>(arm->command_counters().stale),
        static_cast<unsigned long long>(s.transport_refused));
  });
}

/// The path of `node guide`: "planned" (the program's planned cut, program::make_planned_path of
/// the default options) or a CSV file of x, y points in the cut plane, mm.
control::PlanarPath guide_path(const std::string& spec) {
  if (spec == "planned") return program::make_planned_path(program::GuidedDissectionOptions{});
  io::CsvOptions csv;
  csv.expected_columns = 2;
  const io::CsvTable table = io::read_csv(spec, csv);
  std::vector<Eigen::Vector2d> points;
  for (const std::vector<double>& row : table.rows) points.emplace_back(row[0], row[1]);
  try {
    return control::PlanarPath(points);
  } catch (const InvalidArgument& e) {
    throw InputError(spec, std::string("not a cut path: ") + e.what());
  }
}

nlohmann::json guidance_json(const GuideArgs& a, const adapters_dds::GuidanceResult& r) {
  return {{"tool_topic", a.tool_topic},
          {"master", a.master},
          {"servo_cf_topic", "/" + a.master + "/servo_cf"},
          {"path", a.path},
          {"path_length_mm", r.path_length_mm},
          {"rate_hz_target", a.rate_hz},
          {"ran_s", r.ran_s},
          {"stopped_by", g_stop_signal != 0 ? "signal" : "duration"},
          {"ticks", r.ticks},
          {"rate_hz", r.rate_hz},
          {"max_gap_ms", r.max_gap_ms},
          {"max_gap_at_s", r.max_gap_at_s},
          {"p99_gap_ms", r.p99_gap_ms},
          {"late_ticks", r.late_ticks},
          {"engaged", r.engaged},
          {"force_sent", r.force_sent},
          {"force_refused", r.force_refused},
          {"zero_sent", r.zero_sent},
          {"tool_samples", r.tool_samples},
          {"disconnections", r.disconnections},
          {"reconnections", r.reconnections},
          {"first_disconnect_s", r.first_disconnect_s},
          {"link_ok_at_end", r.link_ok_at_end},
          {"max_force_n", r.max_force_n},
          {"final_abscissa_mm", r.final_abscissa_mm}};
}

void run_guide(const Context& context, const GuideArgs& a) {
  check_run_args(a.run);
  check_argument(std::isfinite(a.input_timeout_ms), "--input-timeout-ms must be finite");
  adapters_dds::GuidanceOptions options;
  options.tool_topic = a.tool_topic;
  options.master = a.master;
  options.guide.rate_hz = a.rate_hz;
  options.input_timeout = std::chrono::microseconds(std::llround(a.input_timeout_ms * 1e3));
  options.duration = std::chrono::microseconds(std::llround(a.run.duration_s * 1e6));
  check_options(options, "node guide");
  const control::PlanarPath path = guide_path(a.path);
  install_stop_handlers();
  const adapters_dds::Participant participant(a.run.domain);
  adapters_dds::GuidanceNode node(participant, path, options);
  if (!context.quiet)
    std::fprintf(stderr,
                 "node guide: tool pose from %s, master /%s/measured_cp, servo_cf at %g Hz on "
                 "/%s/servo_cf; zero force when the master is silent for %g ms\n",
                 a.tool_topic.c_str(), a.master.c_str(), a.rate_hz, a.master.c_str(),
                 a.input_timeout_ms);
  const bool quiet = context.quiet;
  const adapters_dds::GuidanceResult r =
      node.run([] { return g_stop_signal != 0; },
               [quiet, &a](const adapters_dds::GuidanceEvent& e) {
                 if (quiet) return;
                 std::fprintf(stderr,
                              e.link_ok ? "node guide: %s answering at %.3f s\n"
                                        : "node guide: %s disconnected at %.3f s: zero force\n",
                              a.master.c_str(), e.time_s);
               });
  emit(context, guidance_json(a, r), [&] {
    std::printf(
        "node guide: %.1f s, %llu ticks at %.1f Hz (max gap %.2f ms, p99 %.2f ms); %llu "
        "forces sent, %llu zero; master lost %llu times\n",
        r.ran_s, static_cast<unsigned long long>(r.ticks), r.rate_hz, r.max_gap_ms, r.p99_gap_ms,
        static_cast<unsigned long long>(r.force_sent), static_cast<unsigned long long>(r.zero_sent),
        static_cast<unsigned long long>(r.disconnections));
  });
}

void add_guide_command(CLI::App& group, Context& context) {
  auto args = std::make_shared<GuideArgs>();
  CLI::App* guide = group.add_subcommand(
      "guide",
      "The guidance node (Sec. 4.4): tool pose (PoseStamped) and the haptic master's measured_cp "
      "in, the guide's force out as /MASTER/servo_cf (WrenchStamped) at 1 kHz; engages with the "
      "first tool pose at the path's start. A master silent for --input-timeout-ms is reported "
      "disconnected and sent zero force. Runs until SIGINT/SIGTERM (exit 0) or --duration-s; "
      "prints the loop's rate and largest gap");
  guide->add_option("--tool-topic", args->tool_topic, "Tool pose topic (PoseStamped, m)");
  guide->add_option("--master", args->master, "Haptic master's namespace (MTMR, MTML, …)");
  guide->add_option("--path", args->path,
                    "Cut path: 'planned' (the program's planned cut) or a CSV of x,y mm");
  guide->add_option("--rate-hz", args->rate_hz, "Loop rate, Hz")->check(CLI::Range(1.0, 10000.0));
  guide->add_option("--input-timeout-ms", args->input_timeout_ms,
                    "Master silence that counts as disconnected, ms (0, 1000]");
  add_run_options(*guide, args->run);
  add_json_flag(*guide, context);
  guide->callback([args, &context] { run_guide(context, *args); });
}

struct TrackArgs {
  std::string arm = "PSM1";
  std::string laparoscope = "ECM";
  std::string image_topic;  ///< empty: /<laparoscope>/left/image_raw
  std::string tool_topic;   ///< empty: /<arm>/tool_cp
  double max_joint_skew_ms = 50.0;
  double rotation_error_deg = 0.0;  ///< the believed base-to-base calibration's error
  double translation_error_mm = 0.0;
  bool publish_untrusted = false;
  NodeRunArgs run;
};

adapters_dds::TrackingNodeOptions tracking_options(const TrackArgs& a) {
  check_run_args(a.run);
  check_argument(std::isfinite(a.max_joint_skew_ms), "--max-joint-skew-ms must be finite");
  adapters_dds::TrackingNodeOptions o;
  o.image_topic = a.image_topic.empty() ? "/" + a.laparoscope + "/left/image_raw" : a.image_topic;
  o.arm_js_topic = "/" + a.arm + "/measured_js";
  o.camera_js_topic = "/" + a.laparoscope + "/measured_js";
  o.tool_topic = a.tool_topic.empty() ? "/" + a.arm + "/tool_cp" : a.tool_topic;
  o.max_joint_skew = std::chrono::microseconds(std::llround(a.max_joint_skew_ms * 1e3));
  o.duration = std::chrono::microseconds(std::llround(a.run.duration_s * 1e6));
  o.publish_untrusted = a.publish_untrusted;
  check_options(o, "node track");
  return o;
}

nlohmann::json tracking_json(const adapters_dds::TrackingNodeOptions& o,
                             const adapters_dds::TrackingResult& r) {
  return {{"image_topic", o.image_topic},
          {"arm_js_topic", o.arm_js_topic},
          {"camera_js_topic", o.camera_js_topic},
          {"tool_topic", o.tool_topic},
          {"ran_s", r.ran_s},
          {"stopped_by", g_stop_signal != 0 ? "signal" : "duration"},
          {"frames_received", r.frames_received},
          {"frames_processed", r.frames_processed},
          {"frames_without_joints", r.frames_without_joints},
          {"frames_tracked", r.frames_tracked},
          {"frames_lost", r.frames_lost},
          {"poses_published", r.poses_published},
          {"joint_samples_refused", r.joint_samples_refused},
          {"transport_refused", r.transport_refused},
          {"mean_track_ms", r.mean_track_ms},
          {"last_correction_px", r.last_correction_px},
          {"last_status", r.last_status}};
}

void run_track(const Context& context, const TrackArgs& a) {
  const adapters_dds::TrackingNodeOptions options = tracking_options(a);
  install_stop_handlers();
  const adapters_dds::Participant participant(a.run.domain);
  adapters_dds::LaparoscopeRigOptions rig;
  rig.prediction_rotation_error_deg = a.rotation_error_deg;
  rig.prediction_translation_error_mm = a.translation_error_mm;
  check_options(rig, "node track");
  adapters_dds::TrackingNode node(
      participant, std::make_shared<const adapters_dds::LaparoscopeRig>(rig), options);
  if (!context.quiet)
    std::fprintf(stderr, "node track: frames from %s, joints from %s and %s, tool pose on %s\n",
                 options.image_topic.c_str(), options.arm_js_topic.c_str(),
                 options.camera_js_topic.c_str(), options.tool_topic.c_str());
  const adapters_dds::TrackingResult r = node.run([] { return g_stop_signal != 0; });
  emit(context, tracking_json(options, r), [&] {
    std::printf(
        "node track: %.1f s, %llu frames received, %llu tracked, %llu lost, %llu without joints; "
        "%llu tool poses published (%.1f ms per frame)\n",
        r.ran_s, static_cast<unsigned long long>(r.frames_received),
        static_cast<unsigned long long>(r.frames_tracked),
        static_cast<unsigned long long>(r.frames_lost),
        static_cast<unsigned long long>(r.frames_without_joints),
        static_cast<unsigned long long>(r.poses_published), r.mean_track_ms);
  });
}

void add_track_command(CLI::App& group, Context& context) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* track = group.add_subcommand(
      "track",
      "The tracking node (Sec. 3.2.2): laparoscope frames (Image, sensor-data QoS) and both arms' "
      "measured_js in, the tracked tool pose out (PoseStamped, camera frame, m), on the robot "
      "description of `node robot --laparoscope` (the simulated rig). A frame without joint "
      "readings within --max-joint-skew-ms is not tracked. Runs until SIGINT/SIGTERM (exit 0) "
      "or --duration-s; prints what it tracked");
  track->add_option("--arm", args->arm, "Instrument arm's namespace (PSM1, PSM2, …)");
  track->add_option("--laparoscope", args->laparoscope, "Laparoscope arm's namespace (ECM)");
  track->add_option("--image-topic", args->image_topic,
                    "Frames (default /LAPAROSCOPE/left/image_raw)");
  track->add_option("--tool-topic", args->tool_topic, "Tool pose out (default /ARM/tool_cp)");
  track->add_option("--max-joint-skew-ms", args->max_joint_skew_ms,
                    "Largest joint-to-frame stamp difference, ms (0, 10000]");
  track->add_option("--calibration-error-deg", args->rotation_error_deg,
                    "Rotation error of the base-to-base calibration the prediction believes, deg");
  track->add_option("--calibration-error-mm", args->translation_error_mm,
                    "Translation error of that calibration, mm");
  track->add_flag("--publish-untrusted", args->publish_untrusted,
                  "Also publish the corrected prediction of frames the tracker lost");
  add_run_options(*track, args->run);
  add_json_flag(*track, context);
  track->callback([args, &context] { run_track(context, *args); });
}

struct StereoArgs {
  std::string laparoscope = "ECM";
  std::string left_topic, right_topic;  ///< empty: /<laparoscope>/{left,right}/image_raw
  std::string disparity_topic;          ///< empty: /<laparoscope>/disparity
  std::string points_topic;             ///< empty: /<laparoscope>/points
  std::string calib = "laparoscope";    ///< "laparoscope": `node robot --stereo`'s rig
  bool undistort = false;
  bool dense_cloud = false;
  double max_pair_skew_ms = 5.0;
  std::string optimizer = "bp";
  stereo::StereoOptions matcher = adapters_dds::StereoNodeOptions{}.matcher;
  NodeRunArgs run;
};

std::string or_default(const std::string& value, const std::string& fallback) {
  return value.empty() ? fallback : value;
}

adapters_dds::StereoNodeOptions stereo_node_options(const StereoArgs& a) {
  check_argument(!a.calib.empty(), "--calib must name a calibration YAML or 'laparoscope'");
  check_run_args(a.run);
  check_argument(std::isfinite(a.max_pair_skew_ms), "--max-pair-skew-ms must be finite");
  adapters_dds::StereoNodeOptions o;
  const std::string ns = "/" + a.laparoscope;
  o.left_topic = or_default(a.left_topic, ns + "/left/image_raw");
  o.right_topic = or_default(a.right_topic, ns + "/right/image_raw");
  o.disparity_topic = or_default(a.disparity_topic, ns + "/disparity");
  o.points_topic = or_default(a.points_topic, ns + "/points");
  o.max_pair_skew = std::chrono::microseconds(std::llround(a.max_pair_skew_ms * 1e3));
  o.duration = std::chrono::microseconds(std::llround(a.run.duration_s * 1e6));
  o.undistort = a.undistort;
  o.dense_cloud = a.dense_cloud;
  o.matcher = a.matcher;
  o.matcher.optimizer = stereo::parse_optimizer_type(a.optimizer);
  check_options(o, "node stereo");
  return o;
}

nlohmann::json stereo_node_json(const adapters_dds::StereoNodeOptions& o, const std::string& calib,
                                const adapters_dds::StereoNodeResult& r) {
  return {{"left_topic", o.left_topic},
          {"right_topic", o.right_topic},
          {"disparity_topic", o.disparity_topic},
          {"points_topic", o.points_topic},
          {"calibration", calib},
          {"undistort", o.undistort},
          {"dense_cloud", o.dense_cloud},
          {"ran_s", r.ran_s},
          {"stopped_by", g_stop_signal != 0 ? "signal" : "duration"},
          {"left_received", r.left_received},
          {"right_received", r.right_received},
          {"frames_wrong_size", r.frames_wrong_size},
          {"frames_unpaired", r.frames_unpaired},
          {"pairs_encoding_mismatch", r.pairs_encoding_mismatch},
          {"pairs_formed", r.pairs_formed},
          {"pairs_overwritten", r.pairs_overwritten},
          {"pairs_matched", r.pairs_matched},
          {"pairs_no_valid_pixels", r.pairs_no_valid_pixels},
          {"disparities_published", r.disparities_published},
          {"clouds_published", r.clouds_published},
          {"transport_refused", r.transport_refused},
          {"mean_match_ms", r.mean_match_ms},
          {"max_match_ms", r.max_match_ms},
          {"last_valid_fraction", r.last_valid_fraction},
          {"last_status", r.last_status}};
}

void run_stereo_node(const Context& context, const StereoArgs& a) {
  adapters_dds::StereoNodeOptions options = stereo_node_options(a);
  const bool simulated = a.calib == "laparoscope";
  const camera::StereoRig rig =
      simulated ? adapters_dds::LaparoscopeRig().stereo_rig() : camera::read_stereo_rig(a.calib);
  if (simulated) options.undistort = true;  // the rendered frames have the lens distortion
  const std::string& calib = a.calib;
  install_stop_handlers();
  const adapters_dds::Participant participant(a.run.domain);
  adapters_dds::StereoNode node(participant, rig, options);
  if (!context.quiet)
    std::fprintf(stderr,
                 "node stereo: pairs from %s and %s (%dx%d, %s), disparity on %s, points on %s\n",
                 options.left_topic.c_str(), options.right_topic.c_str(), rig.left.width(),
                 rig.left.height(), calib.c_str(), options.disparity_topic.c_str(),
                 options.points_topic.c_str());
  const adapters_dds::StereoNodeResult r = node.run([] { return g_stop_signal != 0; });
  emit(context, stereo_node_json(options, calib, r), [&] {
    std::printf(
        "node stereo: %.1f s, %llu/%llu frames received, %llu pairs matched (%llu dropped, %llu "
        "frames unpaired, %llu refused); %llu disparities and %llu clouds published (%.1f ms per "
        "pair)\n",
        r.ran_s, static_cast<unsigned long long>(r.left_received),
        static_cast<unsigned long long>(r.right_received),
        static_cast<unsigned long long>(r.pairs_matched),
        static_cast<unsigned long long>(r.pairs_overwritten),
        static_cast<unsigned long long>(r.frames_unpaired),
        static_cast<unsigned long long>(r.frames_wrong_size + r.pairs_encoding_mismatch +
                                        r.transport_refused),
        static_cast<unsigned long long>(r.disparities_published),
        static_cast<unsigned long long>(r.clouds_published), r.mean_match_ms);
  });
}

void add_stereo_command(CLI::App& group, Context& context) {
  auto args = std::make_shared<StereoArgs>();
  CLI::App* cmd = group.add_subcommand(
      "stereo",
      "The stereo node (Sec. 3.3): left and right frames (Image, sensor-data QoS) in, paired by "
      "header stamp within --max-pair-skew-ms; the disparity out as Image 32FC1 (px, NaN = "
      "invalid, depth = f·b/d) and the point cloud as PointCloud2 (x, y, z FLOAT32, m, left "
      "camera frame; organized with NaN, or --dense-cloud). Frames of another size than the "
      "calibration's, or pairs of two encodings, are refused and counted. Runs until "
      "SIGINT/SIGTERM (exit 0) or --duration-s; prints what it matched");
  cmd->add_option("--laparoscope", args->laparoscope, "Camera's namespace (ECM)");
  cmd->add_option("--left-topic", args->left_topic, "Left frames (default /NS/left/image_raw)");
  cmd->add_option("--right-topic", args->right_topic, "Right frames (default /NS/right/image_raw)");
  cmd->add_option("--disparity-topic", args->disparity_topic,
                  "Disparity out (default /NS/disparity)");
  cmd->add_option("--points-topic", args->points_topic, "Point cloud out (default /NS/points)");
  cmd->add_option("--calib", args->calib,
                  "Stereo calibration YAML of the pair (camera calibrate's format), or "
                  "'laparoscope': the simulated stereo laparoscope of `node robot --laparoscope "
                  "--stereo` (its lens distortion removed first)");
  cmd->add_flag("--undistort", args->undistort,
                "Remove each image's lens distortion first (a pair that is rectified but for it)");
  cmd->add_flag("--dense-cloud", args->dense_cloud,
                "Publish only the valid points (height 1, is_dense true)");
  cmd->add_option("--max-pair-skew-ms", args->max_pair_skew_ms,
                  "Largest left-right stamp difference of a pair, ms [0, 1000]");
  cmd->add_option("--optimizer", args->optimizer, "bp, gc or wta")
      ->check(CLI::IsMember({"bp", "gc", "wta"}));
  cmd->add_option("--max-disparity", args->matcher.cost.num_disparities,
                  "Number of disparity labels 0..D-1");
  cmd->add_option("--threads", args->matcher.threads, "Matcher threads (0 = all)");
  add_run_options(*cmd, args->run);
  add_json_flag(*cmd, context);
  cmd->callback([args, &context] { run_stereo_node(context, *args); });
}

}  // namespace

void add_node_commands(CLI::App& app, Context& context) {
  CLI::App* group = app.add_subcommand(
      "node", "Run one module as a process on DDS, speaking ROS 2's wire format (README, Devices)");
  group->require_subcommand(1);
  auto args = std::make_shared<RobotArgs>();
  CLI::App* robot = group->add_subcommand(
      "robot",
      "A simulated robot arm (the six-axis arm) as a DDS device server with the dVRK's topics: "
      "publishes /ARM/measured_js, measured_cp (m), measured_cv, setpoint_js, setpoint_cp and "
      "operating_state, executes /ARM/servo_jp, "
      "servo_cp and servo_cv commands younger than 50 ms (older ones are refused and counted). "
      "Runs until SIGINT/SIGTERM (exit 0) or --duration-s; prints what it did");
  robot->add_option("--arm", args->arm, "Arm name, the topics' namespace (PSM1, PSM2, ECM, …)");
  robot->add_option("--rate-hz", args->rate_hz, "Publishing rate of the measured topics, Hz");
  robot->add_option("--haptic", args->haptic,
                    "Also serve a simulated haptic master (control's simulated operator) under "
                    "this name (MTMR, MTML): measured_cp, measured_cv, servo_cf");
  robot->add_option("--haptic-rate-hz", args->haptic_rate_hz, "Publishing rate of the master, Hz");
  robot->add_option("--laparoscope", args->laparoscope,
                    "Also serve a simulated laparoscope arm under this name (ECM) and publish "
                    "the frames it sees of the instrument (rendered; the arm is then the "
                    "tracking rig's six-axis arm carrying the needle driver)");
  robot->add_option("--camera-rate-hz", args->camera_rate_hz, "Laparoscope frame rate, Hz");
  robot->add_option("--image-topic", args->image_topic,
                    "Topic of the frames (default /LAPAROSCOPE/left/image_raw)");
  robot->add_flag("--stereo", args->stereo,
                  "A stereo laparoscope: also the right eye's frames (5 mm to the right, same "
                  "stamp) on /LAPAROSCOPE/right/image_raw, for `node stereo`");
  robot->add_option("--right-image-topic", args->right_image_topic,
                    "Topic of the right eye's frames (implies --stereo)");
  add_run_options(*robot, args->run);
  add_json_flag(*robot, context);
  robot->callback([args, &context] { run_robot(context, *args); });
  add_guide_command(*group, context);
  add_track_command(*group, context);
  add_stereo_command(*group, context);
}

}  // namespace onlinesurg::cli

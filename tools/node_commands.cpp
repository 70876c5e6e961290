/// `node robot`: one module of the system as a process on DDS (issue 12, "Processes"), as the
/// dissertation's modules ran (Sec. 5.2.4). Built when onlinesurg::adapters_dds is.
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
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/adapters/simulated_devices.hpp"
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

void run_robot(const Context& context, const RobotArgs& a) {
  check_argument(a.rate_hz > 0.0, "--rate-hz must be > 0, got ", a.rate_hz);
  check_argument(a.haptic_rate_hz > 0.0, "--haptic-rate-hz must be > 0, got ", a.haptic_rate_hz);
  check_run_args(a.run);
  adapters::SimulatedArmOptions arm_options;
  arm_options.name = a.arm;
  arm_options.initial_position = home_position();
  auto arm = std::make_shared<adapters::SimulatedArm>(robot::six_axis_arm(), arm_options);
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
  const double ran_s = wait_for_stop(a.run.duration_s);
  // The master first: its publishing stops at once (a client's zero force depends on that
  // silence), while deleting DDS entities may take a while (~0.2 s seen for the arm's).
  if (haptic) haptic->stop();  // then its counts and the device's are one snapshot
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
  add_run_options(*robot, args->run);
  add_json_flag(*robot, context);
  robot->callback([args, &context] { run_robot(context, *args); });
  add_guide_command(*group, context);
}

}  // namespace onlinesurg::cli

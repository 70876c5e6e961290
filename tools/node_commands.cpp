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
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/core/error.hpp"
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

struct RobotArgs {
  std::string arm = "PSM1";
  double rate_hz = adapters_dds::DeviceServerOptions{}.rate_hz;
  double duration_s = 0.0;
  unsigned domain = 0;
};

/// The simulated robot's start pose: the six-axis arm away from its singularities.
Eigen::VectorXd home_position() {
  return (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();
}

nlohmann::json counters_json(const adapters::CommandCounters& c) {
  return {{"accepted", c.accepted},       {"stale", c.stale},
          {"invalid", c.invalid},         {"disconnected", c.disconnected},
          {"not_enabled", c.not_enabled}, {"unsupported", c.unsupported}};
}

void run_robot(const Context& context, const RobotArgs& a) {
  check_argument(a.rate_hz > 0.0, "--rate-hz must be > 0, got ", a.rate_hz);
  check_argument(std::isfinite(a.duration_s) && a.duration_s >= 0.0,
                 "--duration-s must be >= 0 (0 = until SIGINT/SIGTERM), got ", a.duration_s);
  adapters::SimulatedArmOptions arm_options;
  arm_options.name = a.arm;
  arm_options.initial_position = home_position();
  auto arm = std::make_shared<adapters::SimulatedArm>(robot::six_axis_arm(), arm_options);
  adapters_dds::DeviceServerOptions options;
  options.arm = a.arm;
  options.rate_hz = a.rate_hz;
  install_stop_handlers();
  const adapters_dds::Participant participant(a.domain);
  auto server = std::make_unique<adapters_dds::DeviceServer>(participant, arm, options);
  if (!context.quiet)
    std::fprintf(stderr,
                 "node robot: simulated six-axis arm on /%s/{measured_js,measured_cp,"
                 "operating_state} at %g Hz, serving /%s/{servo_jp,servo_cp,servo_cv}, DDS domain "
                 "%u; SIGINT/SIGTERM stops\n",
                 a.arm.c_str(), a.rate_hz, a.arm.c_str(), a.domain);
  const auto start = std::chrono::steady_clock::now();
  const auto limit = std::chrono::duration<double>(a.duration_s);
  while (g_stop_signal == 0 &&
         (a.duration_s == 0.0 || std::chrono::steady_clock::now() - start < limit)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const double ran_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const adapters_dds::DeviceServerStats s = server->stats();
  server.reset();  // no command reaches the arm after this
  const nlohmann::json result = {{"arm", a.arm},
                                 {"domain", a.domain},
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

}  // namespace

void add_node_commands(CLI::App& app, Context& context) {
  CLI::App* group = app.add_subcommand(
      "node", "Run one module as a process on DDS, speaking ROS 2's wire format (README, Devices)");
  group->require_subcommand(1);
  auto args = std::make_shared<RobotArgs>();
  CLI::App* robot = group->add_subcommand(
      "robot",
      "A simulated robot arm (the six-axis arm) as a DDS device server with the dVRK's topics: "
      "publishes /ARM/measured_js, measured_cp (m) and operating_state, executes /ARM/servo_jp, "
      "servo_cp and servo_cv commands younger than 50 ms (older ones are refused and counted). "
      "Runs until SIGINT/SIGTERM (exit 0) or --duration-s; prints what it did");
  robot->add_option("--arm", args->arm, "Arm name, the topics' namespace (PSM1, PSM2, ECM, …)");
  robot->add_option("--rate-hz", args->rate_hz, "Publishing rate of the measured topics, Hz");
  robot->add_option("--duration-s", args->duration_s, "Stop after this many seconds (0 = never)");
  robot->add_option("--domain", args->domain, "DDS domain (ROS_DOMAIN_ID)")
      ->check(CLI::Range(0u, 232u));
  add_json_flag(*robot, context);
  robot->callback([args, &context] { run_robot(context, *args); });
}

}  // namespace onlinesurg::cli

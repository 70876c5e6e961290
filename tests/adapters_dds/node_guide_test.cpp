// Multi-process (issue 12, Tests): the simulated robot server (`node robot --haptic`: the PSM
// and the MTM) and the guidance node (`node guide`) run as separate processes on loopback UDP
// (CYCLONEDDS_URI from CTest) for ONLINESURG_NODE_TEST_SECONDS (10 in the CTest entry
// adapters_dds.multi_process, label multi_process), this process listening to /MTM/servo_cf.
// It checks:
//  1. the guidance loop keeps 1 kHz: the node's own measured rate within 10 % (≥ 900 Hz; a
//     2-core machine shared with other jobs loses a few ticks to descheduling), its largest gap
//     between ticks under the master's command timeout (50 ms: the master never goes without a
//     valid command), p99 gap ≤ 5 ms;
//  2. no command is executed past its timeout: the master's server executed only what its
//     guard accepted (every refusal is a stale one, counted, none executed);
//  3. stopping the robot server (SIGTERM: the process ends, its samples stop) makes the guidance
//     node report the disconnection and command zero force within 50 ms, measured here from the
//     signal to the first zero wrench this subscriber receives; every wrench after it is zero.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "adapters_dds/child_process.hpp"
#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/guide_checks.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using Clock = std::chrono::steady_clock;
using namespace testing;  // dds_test_env.hpp and child_process.hpp: processes, loopback, waiting

TEST(NodeGuideTest, GuidanceKeepsItsRateAndLetsGoWithinFiftyMsOfTheRobotServer) {
  if (const auto why = multi_process_skip("adapters_dds.multi_process")) GTEST_SKIP() << *why;
  const double seconds = node_test_seconds();
  const Participant participant(((void)ensure_loopback_config(), test_domain()));
  const std::string ns = "onlinesurg_guide_" + std::to_string(::getpid());
  const std::string arm = ns + "/PSM1", master = ns + "/MTMR";
  const WrenchLog wrenches(participant, "/" + master + "/servo_cf",
                           static_cast<std::size_t>(seconds * 2000) + 20000);
  const std::filesystem::path dir = onlinesurg::testing::make_temp_dir();
  const std::string robot_out = (dir / "robot.json").string();
  const std::string guide_out = (dir / "guide.json").string();
  const std::string domain = std::to_string(test_domain());
  Child robot({cli_path(), "-q", "node", "robot", "--arm", arm, "--haptic", master, "--domain",
               domain, "--duration-s", "600", "--json"},
              robot_out);
  ASSERT_GT(robot.pid(), 0);
  // The guide runs `seconds` after its start plus the time it takes to see the kill.
  Child guide(
      {cli_path(), "-q", "node", "guide", "--tool-topic", "/" + arm + "/measured_cp", "--master",
       master, "--domain", domain, "--duration-s", std::to_string(seconds + 2.0), "--json"},
      guide_out);
  ASSERT_GT(guide.pid(), 0);
  ASSERT_TRUE(wait_until([&] { return wrenches.nonzero() > 100; }, 30s))
      << "no guide force arrived";
  const auto started = Clock::now();
  std::this_thread::sleep_until(started + std::chrono::duration<double>(seconds - 0.5));

  robot.signal(SIGTERM);
  const auto killed = Clock::now();
  ASSERT_EQ(robot.exit_code(30s), 0) << "robot did not exit cleanly";
  ASSERT_EQ(guide.exit_code(60s), 0) << "guide did not exit cleanly";
  const auto let_go = wrenches.let_go(killed);
  ASSERT_TRUE(let_go.has_value())
      << "the guide did not end on zero force after the robot server stopped";

  const nlohmann::json g = read_json(guide_out);
  const nlohmann::json r = read_json(robot_out);
  std::printf(
      "guide: %.1f s, %.1f Hz, max gap %.2f ms, p99 %.2f ms, %llu late; kill → zero force %.1f "
      "ms (node: disconnected at %.3f s)\n",
      g["ran_s"].get<double>(), g["rate_hz"].get<double>(), g["max_gap_ms"].get<double>(),
      g["p99_gap_ms"].get<double>(), g["late_ticks"].get<unsigned long long>(),
      let_go->kill_to_zero_ms, g["first_disconnect_s"].get<double>());
  expect_guidance_kept_rate_and_let_go(g, r["haptic"], *let_go, seconds);
  const nlohmann::json& h = r["haptic"];
  EXPECT_EQ(h["name"], master);
  EXPECT_LE(h["servo_cf"].get<std::uint64_t>(),
            g["force_sent"].get<std::uint64_t>() + g["zero_sent"].get<std::uint64_t>() + 1);
}

TEST(NodeGuideCli, APathFileIsGuidedAlongAndBadOptionsExitTwo) {
  if (cli_path().empty() || ::access(cli_path().c_str(), X_OK) != 0)
    GTEST_SKIP() << "onlinesurg CLI not built: " << cli_path();
  const std::filesystem::path dir = onlinesurg::testing::make_temp_dir();
  const std::string csv = (dir / "path.csv").string();
  std::ofstream(csv) << "x_mm,y_mm\n0,0\n30,0\n30,40\n";  // chord length 30 + 40 = 70 mm
  const std::string out = (dir / "guide.json").string();
  const std::string ns = "onlinesurg_cli_" + std::to_string(::getpid());
  // No master anywhere: 0.3 s of zero force, exit 0, the path's chord length reported.
  ASSERT_EQ(run_node("guide",
                     {"--path", csv, "--master", ns + "/MTMR", "--tool-topic",
                      "/" + ns + "/PSM1/measured_cp", "--duration-s", "0.3", "--json"},
                     out),
            0);
  const nlohmann::json g = read_json(out);
  EXPECT_NEAR(g["path_length_mm"].get<double>(), 70.0, 1e-9);
  EXPECT_FALSE(g["engaged"].get<bool>());
  EXPECT_EQ(g["force_sent"], 0);
  EXPECT_EQ(g["zero_sent"], g["ticks"]);
  EXPECT_EQ(g["servo_cf_topic"], "/" + ns + "/MTMR/servo_cf");
  const std::string repeated = (dir / "repeated.csv").string();
  std::ofstream(repeated) << "0,0\n0,0\n1,1\n";
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--rate-hz", "0"},
                                              {"--input-timeout-ms", "0"},
                                              {"--input-timeout-ms", "5000"},
                                              {"--duration-s", "-1"},
                                              {"--tool-topic", "no_slash"},
                                              {"--master", "MTM R"},
                                              {"--path", (dir / "missing.csv").string()},
                                              {"--path", repeated}}) {
    EXPECT_EQ(run_node("guide", bad), 2) << bad[0] << " " << bad[1];
  }
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

// Multi-process (issue 12, Tests): the simulated robot server (`node robot --haptic
// --laparoscope`: the PSM, the MTM, the ECM and its rendered frames), the tracking node (`node
// track`: frames + both arms' measured_js in, the tool pose out) and the guidance node (`node
// guide`, taking the tracking node's tool pose) as three processes on loopback UDP
// (CYCLONEDDS_URI from CTest) for ONLINESURG_NODE_TEST_SECONDS (10 in the CTest entry
// adapters_dds.three_process, label multi_process), this process listening to the tool pose and
// to /MTM/servo_cf. The same checks as node_guide_test.cpp, with the tool pose now from vision:
//  1. the guidance loop keeps 1 kHz (≥ 900 Hz measured, largest gap under 50 ms, p99 ≤ 5 ms)
//     while the robot server renders and the tracking node tracks on the same machine;
//  2. no command is executed past its timeout (the master's server executed only what its guard
//     accepted; every refusal a stale one);
//  3. SIGTERM to the robot server: the guidance node reports the disconnection and commands zero
//     force within 50 ms of the signal (measured here), and only zero after that;
//  and the chain carried vision: tool poses were tracked and published, the guide engaged on them.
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
using namespace testing;  // dds_test_env.hpp, child_process.hpp, guide_checks.hpp

TEST(NodeTrackTest, RobotTrackingAndGuidanceAsThreeProcesses) {
  if (const auto why = multi_process_skip("adapters_dds.three_process")) GTEST_SKIP() << *why;
  const double seconds = node_test_seconds();
  const Participant participant(((void)ensure_loopback_config(), test_domain()));
  const std::string ns = "onlinesurg_track_" + std::to_string(::getpid());
  const std::string arm = ns + "/PSM1", master = ns + "/MTMR", ecm = ns + "/ECM";
  const std::string tool_topic = "/" + arm + "/tool_cp";
  const WrenchLog wrenches(participant, "/" + master + "/servo_cf",
                           static_cast<std::size_t>(seconds * 2000) + 40000);
  std::atomic<std::size_t> tool_poses{0};
  Subscriber<PoseStamped> tools(participant, tool_topic, [&](const PoseStamped&) { ++tool_poses; });
  const std::filesystem::path dir = onlinesurg::testing::make_temp_dir();
  const std::string robot_out = (dir / "robot.json").string();
  const std::string track_out = (dir / "track.json").string();
  const std::string guide_out = (dir / "guide.json").string();
  const std::string domain = std::to_string(test_domain());
  // Frames at 2 Hz: a PAL render on one thread takes a few hundred ms (several times that under
  // the sanitizers, so frames come slower and the guide's vision goes stale between them: its
  // fixture fades to zero and back, which the let-go check allows for).
  Child robot({cli_path(), "-q", "node", "robot", "--arm", arm, "--haptic", master, "--laparoscope",
               ecm, "--camera-rate-hz", "2", "--domain", domain, "--duration-s", "600", "--json"},
              robot_out);
  ASSERT_GT(robot.pid(), 0);
  // The tracker predicts with a base-to-base calibration 1.5° and 4 mm off (the program's error).
  Child track({cli_path(), "-q", "node", "track", "--arm", arm, "--laparoscope", ecm,
               "--calibration-error-deg", "1.5", "--calibration-error-mm", "4", "--domain", domain,
               "--duration-s", "600", "--json"},
              track_out);
  ASSERT_GT(track.pid(), 0);
  Child guide({cli_path(), "-q", "node", "guide", "--tool-topic", tool_topic, "--master", master,
               "--domain", domain, "--duration-s", "600", "--json"},
              guide_out);
  ASSERT_GT(guide.pid(), 0);
  ASSERT_TRUE(wait_until([&] { return wrenches.nonzero() > 100; }, 90s))
      << "no guide force arrived (tool poses seen: " << tool_poses.load() << ")";
  const auto started = Clock::now();
  std::this_thread::sleep_until(started + std::chrono::duration<double>(seconds - 0.5));

  robot.signal(SIGTERM);
  const auto killed = Clock::now();
  ASSERT_EQ(robot.exit_code(30s), 0) << "robot did not exit cleanly";
  std::this_thread::sleep_for(500ms);  // the guide sees the silence, sends zero for a while
  guide.signal(SIGTERM);
  track.signal(SIGTERM);
  ASSERT_EQ(guide.exit_code(60s), 0) << "guide did not exit cleanly";
  ASSERT_EQ(track.exit_code(60s), 0) << "track did not exit cleanly";
  const std::size_t poses = tool_poses;
  const auto let_go = wrenches.let_go(killed);
  ASSERT_TRUE(let_go.has_value())
      << "the guide did not end on zero force after the robot server stopped";

  const nlohmann::json g = read_json(guide_out);
  const nlohmann::json t = read_json(track_out);
  const nlohmann::json r = read_json(robot_out);
  std::printf(
      "three processes: guide %.1f s at %.1f Hz (max gap %.2f ms, p99 %.2f ms), kill → zero "
      "force %.1f ms; tracker %llu frames, %llu tracked, %llu poses (%.1f ms per frame); robot "
      "%llu frames rendered (%.0f ms each)\n",
      g["ran_s"].get<double>(), g["rate_hz"].get<double>(), g["max_gap_ms"].get<double>(),
      g["p99_gap_ms"].get<double>(), let_go->kill_to_zero_ms,
      t["frames_received"].get<unsigned long long>(), t["frames_tracked"].get<unsigned long long>(),
      t["poses_published"].get<unsigned long long>(), t["mean_track_ms"].get<double>(),
      r["laparoscope"]["frames_published"].get<unsigned long long>(),
      r["laparoscope"]["render_ms_mean"].get<double>());
  expect_guidance_kept_rate_and_let_go(g, r["haptic"], *let_go, seconds);
  // Vision carried the chain: tracked poses reached the guide, which engaged on them.
  EXPECT_GE(t["poses_published"].get<std::uint64_t>(), 2u);
  EXPECT_EQ(t["poses_published"].get<std::uint64_t>(), poses);
  EXPECT_GE(g["tool_samples"].get<std::uint64_t>(), 2u);
  EXPECT_EQ(t["transport_refused"], 0);
}

TEST(NodeTrackCli, NamesItsTopicsAndBadOptionsExitTwo) {
  if (cli_path().empty() || ::access(cli_path().c_str(), X_OK) != 0)
    GTEST_SKIP() << "onlinesurg CLI not built: " << cli_path();
  const std::filesystem::path dir = onlinesurg::testing::make_temp_dir();
  const std::string out = (dir / "track.json").string();
  const std::string ns = "onlinesurg_cli_" + std::to_string(::getpid());
  // Nothing publishes: 0.3 s, exit 0, nothing tracked, the topics derived from the names.
  ASSERT_EQ(run_node("track",
                     {"--arm", ns + "/PSM2", "--laparoscope", ns + "/ECM", "--duration-s", "0.3",
                      "--json"},
                     out),
            0);
  const nlohmann::json t = read_json(out);
  EXPECT_EQ(t["image_topic"], "/" + ns + "/ECM/left/image_raw");
  EXPECT_EQ(t["arm_js_topic"], "/" + ns + "/PSM2/measured_js");
  EXPECT_EQ(t["camera_js_topic"], "/" + ns + "/ECM/measured_js");
  EXPECT_EQ(t["tool_topic"], "/" + ns + "/PSM2/tool_cp");
  EXPECT_EQ(t["frames_received"], 0);
  EXPECT_EQ(t["poses_published"], 0);
  EXPECT_EQ(t["stopped_by"], "duration");
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--tool-topic", "no_slash"},
                                              {"--arm", "PSM 1"},
                                              {"--max-joint-skew-ms", "0"},
                                              {"--duration-s", "-1"},
                                              {"--calibration-error-deg", "90"},
                                              {"--calibration-error-mm", "-1"}}) {
    EXPECT_EQ(run_node("track", bad), 2) << bad[0] << " " << bad[1];
  }
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

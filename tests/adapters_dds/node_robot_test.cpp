// Multi-process (issue 12, Tests): `onlinesurg node robot` runs as its own process on loopback
// UDP (CYCLONEDDS_URI from CTest), this test process drives it through a DdsArm. The robot is
// read and moved; a stale command is not executed across the process boundary; a killed server
// reads kStale, then kDisconnected, within the documented timeouts, and a command after that is
// refused, counted and never sent. SIGTERM and --duration-s end the node cleanly (exit 0).
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "adapters_dds/child_process.hpp"
#include "adapters_dds/dds_test_env.hpp"
#include "onlinesurg/adapters/dds/dds_arm.hpp"
#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

extern char** environ;

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp and child_process.hpp: processes, loopback, waiting

/// The node's start pose (tools/node_commands.cpp, home_position).
/// `T` is `target`: position to 1e-6 mm and orientation to 1e-9 (the wrist turns after the
/// position is reached, so both are needed).
bool at(const Eigen::Isometry3d& T, const Eigen::Isometry3d& target) {
  return (T.translation() - target.translation()).norm() < 1e-6 &&
         (T.linear() - target.linear()).norm() < 1e-9;
}

const Eigen::VectorXd kHome = (Eigen::VectorXd(6) << 0.0, -0.6, 0.5, 0.0, 0.6, 0.0).finished();

class NodeRobotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (cli_path().empty() || ::access(cli_path().c_str(), X_OK) != 0)
      GTEST_SKIP() << "onlinesurg CLI not built (ONLINESURG_BUILD_TOOLS=OFF): " << cli_path();
  }
  /// `onlinesurg -q node robot --arm ARM --domain D <extra>`, stdout to `stdout_path`.
  std::unique_ptr<Child> start_node(const std::vector<std::string>& extra,
                                    const std::string& stdout_path = "") {
    std::vector<std::string> args = {
        cli_path(), "-q",      "node",     "robot",
        "--arm",    arm_name_, "--domain", std::to_string(test_domain())};
    args.insert(args.end(), extra.begin(), extra.end());
    auto child = std::make_unique<Child>(args, stdout_path);
    EXPECT_GT(child->pid(), 0) << "could not start " << cli_path();
    return child;
  }
  /// A DdsArm on the node's topics, once it reads kOk (discovery across processes).
  std::unique_ptr<DdsArm> connect() {
    DdsArmOptions options;
    options.arm = arm_name_;
    auto arm = std::make_unique<DdsArm>(participant_, options);
    EXPECT_TRUE(wait_until(
        [&] {
          return arm->measured_cp().ok() && arm->measured_js().ok() && arm->operating_state().ok();
        },
        30s))
        << "the node's samples did not arrive";
    return arm;
  }
  /// Streams fresh servo_cp commands every 10 ms (as a servo loop does: on a loaded machine one
  /// may arrive past the node's 50 ms timeout and be refused) until the arm is at `target`.
  static bool drive_to(DdsArm& arm, const Eigen::Isometry3d& target) {
    return wait_until(
        [&] {
          if (at(arm.measured_cp().value, target)) return true;
          (void)arm.servo_cp({target, SteadyClock::now()});
          std::this_thread::sleep_for(10ms);
          return false;
        },
        20s);
  }
  static Time stamp_aged(adapters::Duration age) {
    const ClockPair now = ClockPair::now();
    return ros_time(now.steady - age, now);
  }

  Participant participant_{((void)ensure_loopback_config(), test_domain())};
  std::string arm_name_ = "onlinesurg_node_" + std::to_string(::getpid()) + "/PSM1";
  /// Sends commands past DdsArm's guard (as any ROS 2 node could), to test the node's own.
  ArmProxy raw_{participant_, ArmProxyOptions{.arm = arm_name_, .limits = {}}};
};

TEST_F(NodeRobotTest, ServesTheArmAndAKilledServerReadsStaleThenDisconnected) {
  auto node = start_node({"--rate-hz", "200", "--duration-s", "300"});
  std::atomic<int> sent_cp{0};  // every servo_cp that left this process
  Subscriber<PoseStamped> sent(participant_, "/" + arm_name_ + "/servo_cp",
                               [&](const PoseStamped&) { ++sent_cp; });
  const std::unique_ptr<DdsArm> arm = connect();
  ASSERT_TRUE(arm->measured_cp().ok());

  // At rest: measured_cp on the topic is the forward kinematics of measured_js, in m.
  const robot::SerialChain chain = robot::six_axis_arm();
  const JointState js_ros = arm->proxy().latest_measured_js()->value;
  const PoseStamped cp_ros = arm->proxy().latest_measured_cp()->value;
  ASSERT_EQ(js_ros.position.size(), 6);
  EXPECT_TRUE(js_ros.position.isApprox(kHome, 1e-15));
  const Eigen::Isometry3d fk = chain.forward_kinematics(js_ros.position);  // mm
  EXPECT_TRUE(cp_ros.pose.translation().isApprox(fk.translation() / 1000.0, 1e-12));
  EXPECT_TRUE(cp_ros.pose.linear().isApprox(fk.linear(), 1e-12));
  EXPECT_TRUE(arm->measured_cp().value.isApprox(fk, 1e-12)) << "DdsArm reads mm";

  // servo_cp moves the robot in the other process.
  Eigen::Isometry3d target = arm->measured_cp().value;
  target.translation() += Eigen::Vector3d(5.0, -4.0, 3.0);
  ASSERT_TRUE(drive_to(*arm, target)) << "the arm did not reach the commanded pose";
  EXPECT_GE(arm->command_counters().accepted, 1u);

  // A command 1 s old (sent raw, past DdsArm's own guard) is not executed by the node (50 ms).
  Eigen::Isometry3d away = target;
  away.translation().x() += 20.0;
  const int accepted = static_cast<int>(arm->command_counters().accepted);
  ASSERT_TRUE(wait_until([&] { return sent_cp.load() == accepted; }, 10s));
  ASSERT_TRUE(raw_.servo_cp(pose_to_ros(away), stamp_aged(1s)));
  ASSERT_TRUE(wait_until([&] { return sent_cp.load() == accepted + 1; }, 10s));
  std::this_thread::sleep_for(500ms);
  EXPECT_LT((arm->measured_cp().value.translation() - target.translation()).norm(), 1e-6)
      << "the stale command moved the arm";
  ASSERT_TRUE(arm->measured_cp().ok());

  // Kill the server: no goodbye, the samples just stop.
  node->signal(SIGKILL);
  const auto killed = SteadyClock::now();
  std::vector<std::pair<SteadyClock::time_point, ReadStatus>> seen;
  while (SteadyClock::now() - killed < 5s) {
    const ReadStatus status = arm->measured_cp().status;
    if (seen.empty() || seen.back().second != status) seen.emplace_back(SteadyClock::now(), status);
    if (status == ReadStatus::kDisconnected) break;
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(node->wait(10s).has_value());
  const auto last = arm->proxy().latest_measured_cp()->received_at;
  const adapters::SafetyOptions safety;  // DdsArm's defaults: stale 100 ms, disconnected 500 ms
  ASSERT_EQ(seen.size(), 3u) << "expected ok, stale, disconnected in that order";
  EXPECT_EQ(seen[0].second, ReadStatus::kOk);
  EXPECT_EQ(seen[1].second, ReadStatus::kStale);
  EXPECT_EQ(seen[2].second, ReadStatus::kDisconnected);
  EXPECT_LT(last - killed, 50ms) << "samples arrived long after the kill";
  EXPECT_GE(seen[1].first - last, safety.stale_after);
  EXPECT_LE(seen[1].first - last, safety.stale_after + 150ms);
  EXPECT_GE(seen[2].first - last, safety.disconnect_after);
  EXPECT_LE(seen[2].first - last, safety.disconnect_after + 150ms);

  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::printf("last sample %.1f ms after the kill; stale %.1f ms, disconnected %.1f ms after it\n",
              ms(last - killed), ms(seen[1].first - last), ms(seen[2].first - last));

  // A command now is refused and counted, never sent (so never executed).
  const int sent_before = sent_cp.load();
  const adapters::CommandCounters before = arm->command_counters();
  EXPECT_EQ(arm->servo_cp({target, SteadyClock::now()}), CommandStatus::kDisconnected);
  EXPECT_EQ(arm->servo_jp({kHome, SteadyClock::now()}), CommandStatus::kDisconnected);
  EXPECT_EQ(arm->command_counters().disconnected, before.disconnected + 2);
  EXPECT_EQ(arm->command_counters().accepted, before.accepted);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(sent_cp.load(), sent_before);
}

TEST_F(NodeRobotTest, SigtermEndsTheNodeCleanlyWithItsCounts) {
  const std::filesystem::path dir = onlinesurg::testing::make_temp_dir();
  const std::string out = (dir / "node.json").string();
  auto node = start_node({"--json", "--duration-s", "300"}, out);
  const std::unique_ptr<DdsArm> arm = connect();
  Eigen::Isometry3d target = arm->measured_cp().value;
  target.translation().z() += 2.0;
  ASSERT_TRUE(drive_to(*arm, target));
  const std::uint64_t sent = arm->command_counters().accepted + 1;
  ASSERT_TRUE(raw_.servo_cp(pose_to_ros(target), stamp_aged(1s)));
  std::this_thread::sleep_for(1s);  // every command is delivered (reliable QoS)
  node->signal(SIGTERM);
  const std::optional<int> status = node->wait(20s);
  ASSERT_TRUE(status.has_value()) << "the node did not stop on SIGTERM";
  ASSERT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0);
  std::ifstream in(out);
  const nlohmann::json r = nlohmann::json::parse(in);
  EXPECT_EQ(r["stopped_by"], "signal");
  EXPECT_EQ(r["arm"], arm_name_);
  EXPECT_GT(r["published"].get<int>(), 0);
  // Every command sent arrived (reliable QoS) and was either executed or refused; the one sent
  // 1 s old (and any fresh one that a loaded machine delivered past 50 ms) as stale.
  const nlohmann::json& c = r["commands"];
  EXPECT_EQ(c["servo_cp"].get<std::uint64_t>(), sent);
  EXPECT_GE(c["executed"].get<std::uint64_t>(), 1u);
  EXPECT_GE(c["refused"].get<std::uint64_t>(), 1u);
  EXPECT_EQ(c["executed"].get<std::uint64_t>() + c["refused"].get<std::uint64_t>(), sent);
  EXPECT_EQ(r["arm_counters"]["stale"], c["refused"]);
  EXPECT_EQ(r["arm_counters"]["accepted"], c["executed"]);
}

TEST_F(NodeRobotTest, DurationEndsTheNodeAndBadOptionsExitTwo) {
  auto node = start_node({"--duration-s", "0.5"});
  const std::optional<int> status = node->wait(30s);
  ASSERT_TRUE(status.has_value());
  ASSERT_TRUE(WIFEXITED(*status));
  EXPECT_EQ(WEXITSTATUS(*status), 0);
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--rate-hz", "0"},
                                              {"--rate-hz", "20000"},
                                              {"--duration-s", "-1"},
                                              {"--domain", "300"}}) {
    auto refused = start_node(bad);
    const std::optional<int> s = refused->wait(30s);
    ASSERT_TRUE(s.has_value());
    ASSERT_TRUE(WIFEXITED(*s));
    EXPECT_EQ(WEXITSTATUS(*s), 2) << bad[0] << " " << bad[1];
  }
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

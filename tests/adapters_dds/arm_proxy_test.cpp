// ArmProxy against a fake arm made of the library's own publishers and subscribers on the dVRK's
// topic names: measured values arrive (and bad ones do not), servo commands leave on
// /<arm>/servo_cp and /<arm>/servo_cf.
#include "onlinesurg/adapters/dds/arm_proxy.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include "adapters_dds/dds_test_env.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

/// "onlinesurg_test_<pid>_<n>/PSM1": the arm's namespace, unique to the test.
std::string unique_arm() {
  const std::string topic = unique_topic("PSM1");
  return topic.substr(1);
}

TEST(ArmProxyOptions, ArmNameChecked) {
  ArmProxyOptions options;
  std::string why;
  EXPECT_TRUE(options.is_valid(&why)) << why;
  options.arm = "PSM 1";
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("arm"), std::string::npos);
  options.arm = "";
  EXPECT_FALSE(options.is_valid(nullptr));
}

class ArmProxyTest : public ::testing::Test {
 protected:
  Participant participant_{((void)ensure_loopback_config(), test_domain())};
};

TEST_F(ArmProxyTest, MeasuredTopicsArriveAndBadOnesAreRefused) {
  ArmProxyOptions options;
  options.arm = unique_arm();
  std::atomic<int> js_calls{0};
  std::atomic<int> cp_calls{0};
  ArmProxy proxy(
      participant_, options, [&](const JointState&) { ++js_calls; },
      [&](const PoseStamped&) { ++cp_calls; });
  EXPECT_FALSE(proxy.latest_measured_js().has_value());
  const std::string ns = "/" + options.arm + "/";
  Publisher<JointState> js(participant_, ns + "measured_js");
  Publisher<PoseStamped> cp(participant_, ns + "measured_cp");
  Publisher<OperatingState> state(participant_, ns + "operating_state");

  JointState joints;
  joints.name = {"outer_yaw", "outer_pitch", "outer_insertion"};
  joints.position = Eigen::Vector3d(0.1, -0.2, 0.05);
  ASSERT_TRUE(js.publish(joints));
  PoseStamped pose;
  pose.pose =
      Eigen::Translation3d(0.01, 0.02, -0.1) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(cp.publish(pose));
  PoseStamped nan_pose = pose;
  nan_pose.pose.translation().x() = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(cp.publish(nan_pose));  // the publisher sends it; the proxy must refuse it
  OperatingState enabled;
  enabled.state = "ENABLED";
  enabled.is_homed = true;
  ASSERT_TRUE(state.publish(enabled));

  ASSERT_TRUE(wait_until([&] {
    return proxy.measured_cp_stats().received == 2 && js_calls == 1 &&
           proxy.latest_operating_state().has_value();
  }));
  EXPECT_EQ(cp_calls, 1);
  EXPECT_EQ(proxy.measured_cp_stats().count(Refusal::kNonFinite), 1u);
  const auto latest_cp = proxy.latest_measured_cp();
  ASSERT_TRUE(latest_cp.has_value());
  EXPECT_TRUE(latest_cp->value.pose.isApprox(pose.pose, 1e-12));  // the NaN one did not replace it
  EXPECT_LE(latest_cp->received_at, std::chrono::steady_clock::now());
  EXPECT_EQ(proxy.latest_measured_js()->value.position, joints.position);
  EXPECT_EQ(proxy.latest_operating_state()->value, enabled);
}

TEST_F(ArmProxyTest, ServoCommandsLeaveOnServoTopics) {
  ArmProxyOptions options;
  options.arm = unique_arm();
  ArmProxy proxy(participant_, options);
  const std::string ns = "/" + options.arm + "/";
  std::mutex mutex;
  std::vector<PoseStamped> poses;
  std::vector<WrenchStamped> wrenches;
  Subscriber<PoseStamped> servo_cp(participant_, ns + "servo_cp", [&](const PoseStamped& p) {
    std::lock_guard lock(mutex);
    poses.push_back(p);
  });
  Subscriber<WrenchStamped> servo_cf(participant_, ns + "servo_cf", [&](const WrenchStamped& w) {
    std::lock_guard lock(mutex);
    wrenches.push_back(w);
  });
  EXPECT_EQ(proxy.servo_cp_readers(), 1u);
  EXPECT_EQ(proxy.servo_cf_readers(), 1u);
  const Eigen::Isometry3d T = Eigen::Translation3d(0.0, 0.01, -0.12) *
                              Eigen::AngleAxisd(-0.4, Eigen::Vector3d(1, 1, 0).normalized());
  ASSERT_TRUE(proxy.servo_cp(T, Time{12, 34}, "PSM1_base"));
  Eigen::Matrix<double, 6, 1> w;
  w << 0.5, -0.25, 1.0, 0.0, 0.0, 0.01;
  ASSERT_TRUE(proxy.servo_cf(w, Time{56, 78}));
  ASSERT_TRUE(wait_until([&] {
    std::lock_guard lock(mutex);
    return poses.size() == 1 && wrenches.size() == 1;
  }));
  EXPECT_TRUE(poses[0].pose.isApprox(T, 1e-12));
  EXPECT_EQ(poses[0].header.stamp, (Time{12, 34}));
  EXPECT_EQ(poses[0].header.frame_id, "PSM1_base");
  EXPECT_EQ(wrenches[0].wrench, w);
  EXPECT_THROW(proxy.servo_cf(w * std::nan(""), Time{}), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

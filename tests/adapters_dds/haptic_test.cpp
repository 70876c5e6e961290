// HapticServer and DdsHaptic in one process (Cyclone delivers locally): a fake master with a
// known pose, velocity and a record of the wrenches it executed is served on /<name>/...; the
// topics carry it in m, DdsHaptic reads it back in mm; servo_cf reaches the device in N·mm with
// its stamp's age intact, so a stale wrench is refused by the device and a NaN one never gets
// there; a server that goes away reads stale, then disconnected, and commands are refused.
#include "onlinesurg/adapters/dds/haptic.hpp"

#include <gtest/gtest.h>

#include <thread>

#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/fake_haptic.hpp"
#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

/// The master of these tests: a general pose and velocity, so that units and frames show.
std::shared_ptr<testing::FakeHaptic> make_master() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0, 1, 1).normalized()).matrix();
  pose.translation() << 12.0, -34.0, 56.0;  // mm
  Vector6d velocity;
  velocity << 5.0, -6.0, 7.0, 0.1, 0.2, -0.3;  // mm/s, rad/s
  return std::make_shared<testing::FakeHaptic>(pose, velocity);
}

HapticServerOptions server_options(const std::string& name, double rate_hz) {
  HapticServerOptions o;
  o.name = name;
  o.rate_hz = rate_hz;
  return o;
}

DdsHapticOptions client_options(const std::string& name) {
  DdsHapticOptions o;
  o.name = name;
  return o;
}

Time stamp_aged(adapters::Duration age) {
  const ClockPair now = ClockPair::now();
  return ros_time(now.steady - age, now);
}

class HapticTest : public ::testing::Test {
 protected:
  HapticTest() {
    name_ = unique_topic("MTMR").substr(1);
    device_ = make_master();
    server_ = std::make_unique<HapticServer>(participant_, device_, server_options(name_, 500.0));
    client_ = std::make_unique<DdsHaptic>(participant_, client_options(name_));
    raw_cp_ = std::make_unique<Subscriber<PoseStamped>>(participant_, "/" + name_ + "/measured_cp",
                                                        [this](const PoseStamped& m) {
                                                          const std::scoped_lock lock(raw_mutex_);
                                                          raw_pose_ = m.pose;
                                                          raw_cp_seen_ = true;
                                                        });
    raw_cf_ = std::make_unique<Subscriber<WrenchStamped>>(participant_, "/" + name_ + "/servo_cf",
                                                          [this](const WrenchStamped& m) {
                                                            const std::scoped_lock lock(raw_mutex_);
                                                            raw_wrench_ = m.wrench;
                                                            ++sent_cf_;
                                                          });
  }
  /// Both readers of measured_cp (the client's and raw_cp_: discovery matches them one by one)
  /// have a sample, and servo_cf has both its readers.
  bool ready() {
    {
      const std::scoped_lock lock(raw_mutex_);
      if (!raw_cp_seen_) return false;
    }
    return client_->measured_cp().ok() && client_->measured_cv().ok() &&
           client_->servo_cf_readers() >= 2;  // the server's reader and raw_cf_
  }

  Participant participant_{((void)ensure_loopback_config(), test_domain())};
  std::string name_;
  std::shared_ptr<testing::FakeHaptic> device_;
  std::unique_ptr<HapticServer> server_;
  std::unique_ptr<DdsHaptic> client_;
  std::mutex raw_mutex_;
  Eigen::Isometry3d raw_pose_ = Eigen::Isometry3d::Identity();
  bool raw_cp_seen_ = false;
  Vector6d raw_wrench_ = Vector6d::Zero();
  std::atomic<int> sent_cf_{0};
  std::unique_ptr<Subscriber<PoseStamped>> raw_cp_;
  std::unique_ptr<Subscriber<WrenchStamped>> raw_cf_;
};

TEST(HapticOptions, Checked) {
  EXPECT_TRUE(HapticServerOptions{}.is_valid(nullptr));
  EXPECT_FALSE(server_options("", -1.0).is_valid(nullptr));
  EXPECT_FALSE(server_options("", 20000.0).is_valid(nullptr));
  std::string why;
  EXPECT_FALSE(server_options("MTM R", 100.0).is_valid(&why));
  EXPECT_NE(why.find("name"), std::string::npos);
  EXPECT_TRUE(DdsHapticOptions{}.is_valid(nullptr));
  EXPECT_EQ(DdsHapticOptions{}.name, "MTMR");  // the dVRK's right master
  EXPECT_FALSE(client_options("1MTM").is_valid(nullptr));
}

TEST_F(HapticTest, MeasuredTopicsCarryTheMasterInMetresAndReadBackInMillimetres) {
  ASSERT_TRUE(wait_until([&] { return ready(); }, 20s));
  {
    const std::scoped_lock lock(raw_mutex_);
    EXPECT_TRUE(raw_pose_.translation().isApprox(Eigen::Vector3d(0.012, -0.034, 0.056), 1e-12));
    EXPECT_TRUE(raw_pose_.linear().isApprox(device_->pose_.linear(), 1e-12));
  }
  const auto cp = client_->measured_cp();
  EXPECT_TRUE(cp.value.isApprox(device_->pose_, 1e-12));
  EXPECT_GT(cp.sequence, 0u);
  EXPECT_LT(SteadyClock::now() - cp.stamp, 1s);  // the device's stamp, mapped across
  const auto cv = client_->measured_cv();
  EXPECT_TRUE(cv.value.isApprox(device_->velocity_, 1e-12)) << cv.value.transpose();
  EXPECT_EQ(client_->name(), name_);
}

TEST_F(HapticTest, ServoCfReachesTheDeviceInNewtonMillimetres) {
  ASSERT_TRUE(wait_until([&] { return ready(); }, 20s));
  Vector6d w;
  w << 1.0, -2.0, 0.5, 300.0, -20.0, 4.0;  // N, N·mm
  ASSERT_EQ(client_->servo_cf({w, SteadyClock::now()}), CommandStatus::kAccepted);
  ASSERT_TRUE(wait_until([&] { return server_->stats().executed == 1; }, 10s));
  EXPECT_TRUE(device_->executed().isApprox(w, 1e-12)) << device_->executed().transpose();
  Vector6d on_topic;
  on_topic << 1.0, -2.0, 0.5, 0.3, -0.02, 0.004;  // N, N m
  ASSERT_TRUE(wait_until([&] { return sent_cf_.load() == 1; }, 10s));
  {
    const std::scoped_lock lock(raw_mutex_);
    EXPECT_TRUE(raw_wrench_.isApprox(on_topic, 1e-12)) << raw_wrench_.transpose();
  }
  EXPECT_EQ(client_->command_counters().accepted, 1u);
  EXPECT_EQ(device_->command_counters().accepted, 1u);
}

TEST_F(HapticTest, StopEndsServingAndKeepsTheCounts) {
  ASSERT_TRUE(wait_until([&] { return ready(); }, 20s));
  const Vector6d w = Vector6d::Constant(0.25);
  ASSERT_EQ(client_->servo_cf({w, SteadyClock::now()}), CommandStatus::kAccepted);
  ASSERT_TRUE(wait_until([&] { return server_->stats().executed == 1; }, 10s));
  server_->stop();
  server_->stop();  // idempotent
  const HapticServerStats stopped = server_->stats();
  EXPECT_EQ(stopped.executed, device_->command_counters().accepted);  // one snapshot
  EXPECT_EQ(server_->servo_cf_writers(), 0u);
  // A command after stop() is sent by the client but reaches nobody.
  (void)client_->servo_cf({w, SteadyClock::now()});
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(server_->stats().executed, stopped.executed);
  EXPECT_EQ(server_->stats().published, stopped.published);
  EXPECT_EQ(device_->command_counters().accepted, 1u);
}

TEST_F(HapticTest, StaleAndNonFiniteWrenchesAreNeverExecuted) {
  ASSERT_TRUE(wait_until([&] { return ready(); }, 20s));
  const Vector6d w = Vector6d::Constant(0.5);
  // This side's guard: a 1 s old command and a NaN one are refused and not sent.
  EXPECT_EQ(client_->servo_cf({w, SteadyClock::now() - 1s}), CommandStatus::kStale);
  Vector6d nan = w;
  nan(4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(client_->servo_cf({nan, SteadyClock::now()}), CommandStatus::kInvalid);
  Vector6d too_strong = Vector6d::Zero();
  too_strong(0) = 100.0;  // over SafetyOptions::max_force_n (40 N)
  EXPECT_EQ(client_->servo_cf({too_strong, SteadyClock::now()}), CommandStatus::kInvalid);
  EXPECT_EQ(client_->command_counters().stale, 1u);
  EXPECT_EQ(client_->command_counters().invalid, 2u);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(sent_cf_.load(), 0);

  // Another sender, past DdsHaptic's guard: the device refuses the stale one (its own timeout,
  // 500 ms), the transport refuses the NaN one before the device sees it.
  Publisher<WrenchStamped> raw(participant_, "/" + name_ + "/servo_cf");
  WrenchStamped m;
  m.header.stamp = stamp_aged(1s);
  m.wrench = w;
  ASSERT_TRUE(wait_until([&] { return raw.matched_readers() >= 2; }, 20s));
  ASSERT_TRUE(raw.publish(m));
  m.header.stamp = stamp_aged(0s);
  m.wrench(2) = std::numeric_limits<double>::infinity();
  ASSERT_TRUE(raw.publish(m));
  ASSERT_TRUE(wait_until(
      [&] { return server_->stats().refused == 1 && server_->stats().transport_refused == 1; },
      10s));
  const HapticServerStats s = server_->stats();
  EXPECT_EQ(s.servo_cf, 1u);  // only the finite one reached the device
  EXPECT_EQ(s.executed, 0u);
  EXPECT_EQ(device_->command_counters().stale, 1u);
  EXPECT_EQ(device_->command_counters().accepted, 0u);
  EXPECT_EQ(device_->executed(), Vector6d::Constant(-1.0));  // nothing executed, ever
}

TEST_F(HapticTest, AServerThatGoesAwayReadsStaleThenDisconnectedAndReleaseStillSends) {
  ASSERT_TRUE(wait_until([&] { return ready(); }, 20s));
  device_->set_responding(false);  // the server publishes nothing from now on
  const auto stopped = SteadyClock::now();
  const adapters::SafetyOptions safety;
  ASSERT_TRUE(wait_until([&] { return client_->measured_cp().status == ReadStatus::kStale; }, 5s));
  const auto stale_at = SteadyClock::now();
  ASSERT_TRUE(
      wait_until([&] { return client_->measured_cp().status == ReadStatus::kDisconnected; }, 5s));
  const auto disconnected_at = SteadyClock::now();
  // The last sample was stamped before it arrived, so its stamp bounds the arrival from below
  // (`stopped` does not: the last sample may have left a loaded server well before it). 2 ms
  // for mapping the sender's stamp onto this clock.
  const auto last_stamp = client_->measured_cp().stamp;
  EXPECT_GE(stale_at - last_stamp, safety.stale_after - 2ms);
  EXPECT_GE(disconnected_at - last_stamp, safety.disconnect_after - 2ms);
  EXPECT_LE(disconnected_at - stopped, safety.disconnect_after + 200ms);
  EXPECT_EQ(client_->servo_cf({Vector6d::Zero(), SteadyClock::now()}),
            CommandStatus::kDisconnected);
  EXPECT_EQ(client_->command_counters().disconnected, 1u);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(sent_cf_.load(), 0);
  // release(): a zero wrench goes out whatever the link, uncounted.
  ASSERT_TRUE(client_->release());
  ASSERT_TRUE(wait_until([&] { return sent_cf_.load() == 1; }, 10s));
  {
    const std::scoped_lock lock(raw_mutex_);
    EXPECT_EQ(raw_wrench_, Vector6d::Zero());
  }
  EXPECT_EQ(client_->command_counters().accepted, 0u);
}

TEST(HapticServer, RefusesANullDevice) {
  const Participant participant(((void)ensure_loopback_config(), test_domain()));
  EXPECT_THROW(HapticServer(participant, nullptr), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

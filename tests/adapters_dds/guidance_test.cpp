// GuidanceNode in one process (Cyclone delivers locally): a master with a fixed stylus served by
// a HapticServer, a tool pose published by the test. With the stylus at rest and the tool moved
// by Δ in the cut plane after engagement, the force sent is the fixture's k_p·Δ (4.42) — the
// closed form, the damping (4.40) being zero at rest; the loop runs at its rate; a master that
// stops answering makes the node send zero force within input_timeout plus a tick, and report it.
#include "onlinesurg/adapters/dds/guidance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "adapters_dds/dds_test_env.hpp"
#include "adapters_dds/fake_haptic.hpp"
#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace testing;  // dds_test_env.hpp: loopback configuration, domain, topics, waiting

TEST(GuidanceOptions, Checked) {
  GuidanceOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why)) << why;
  EXPECT_EQ(o.tool_topic, "/PSM1/measured_cp");
  EXPECT_EQ(o.master, "MTMR");
  EXPECT_EQ(o.guide.rate_hz, 1000.0);
  o.tool_topic = "PSM1/measured_cp";  // not fully qualified
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("tool_topic"), std::string::npos);
  o = {};
  o.input_timeout = 0us;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.guide.rate_hz = 0.0;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.master = "MTM R";
  EXPECT_FALSE(o.is_valid(nullptr));
}

class GuidanceTest : public ::testing::Test {
 protected:
  GuidanceTest() {
    ns_ = unique_topic("x").substr(1);
    ns_ = ns_.substr(0, ns_.size() - 2);  // "onlinesurg_test_<pid>_<n>"
    options_.tool_topic = "/" + ns_ + "/PSM1/measured_cp";
    options_.master = ns_ + "/MTMR";
    master_ = std::make_shared<testing::FakeHaptic>(
        Eigen::Isometry3d(Eigen::Translation3d(3.0, -4.0, 0.0)));  // still, at (3, -4, 0) mm
    server_ = std::make_unique<HapticServer>(participant_, master_, [&] {
      HapticServerOptions o;
      o.name = options_.master;
      o.rate_hz = 1000.0;
      return o;
    }());
    wrenches_ = std::make_unique<Subscriber<WrenchStamped>>(
        participant_, "/" + options_.master + "/servo_cf", [this](const WrenchStamped& m) {
          const std::scoped_lock lock(mutex_);
          seen_.push_back({SteadyClock::now(), m.wrench});
        });
    tool_ = std::make_unique<Publisher<PoseStamped>>(participant_, options_.tool_topic);
  }
  ~GuidanceTest() override {
    stop_ = true;
    if (publisher_.joinable()) publisher_.join();
  }
  /// Publishes the tool at `tool_m_` (m) at 100 Hz until the test ends.
  void publish_tool() {
    publisher_ = std::thread([this] {
      while (!stop_) {
        PoseStamped p;
        p.header.stamp = ros_time(SteadyClock::now(), ClockPair::now());
        p.pose.translation() =
            tool_m_.load() * Eigen::Vector3d(1.0, 1.0, 0.0) + Eigen::Vector3d(0.01, 0.02, 0.05);
        (void)tool_->publish(p);
        std::this_thread::sleep_for(10ms);
      }
    });
  }
  struct Seen {
    SteadyClock::time_point at;
    Vector6d wrench;
  };
  std::vector<Seen> seen() {
    const std::scoped_lock lock(mutex_);
    return seen_;
  }

  Participant participant_{((void)ensure_loopback_config(), test_domain())};
  std::string ns_;
  GuidanceOptions options_;
  std::shared_ptr<testing::FakeHaptic> master_;
  std::unique_ptr<HapticServer> server_;
  std::mutex mutex_;
  std::vector<Seen> seen_;
  std::unique_ptr<Subscriber<WrenchStamped>> wrenches_;
  std::unique_ptr<Publisher<PoseStamped>> tool_;
  std::atomic<double> tool_m_{0.0};  // the tool's offset along x and y, m
  std::atomic<bool> stop_{false};
  std::thread publisher_;
};

TEST_F(GuidanceTest, ForceIsTheFixtureOfTheToolOffsetAndZeroOnceTheMasterStops) {
  const control::PlanarPath path = control::make_sine_path();
  GuidanceNode node(participant_, path, options_);
  publish_tool();
  std::atomic<bool> stop_run{false};
  std::vector<GuidanceEvent> events;
  GuidanceResult result;
  std::thread loop([&] {
    result = node.run([&] { return stop_run.load(); },
                      [&](const GuidanceEvent& e) { events.push_back(e); });
  });
  // Engaged with the tool still: no force.
  ASSERT_TRUE(wait_until([&] { return node.master().command_counters().accepted > 300; }, 20s));
  std::this_thread::sleep_for(300ms);
  ASSERT_FALSE(seen().empty());
  EXPECT_LT(seen().back().wrench.norm(), 1e-3) << seen().back().wrench.transpose();
  // The tool 2 mm further in x and y: the proxy moves by Δ = (2, 2) mm, f = k_p Δ.
  tool_m_ = 0.002;
  std::this_thread::sleep_for(1500ms);
  const double kp = options_.guide.force.kp;
  const Vector6d f = seen().back().wrench;
  EXPECT_NEAR(f(0), kp * 2.0, 0.05) << f.transpose();
  EXPECT_NEAR(f(1), kp * 2.0, 0.05) << f.transpose();
  EXPECT_EQ(f.tail<4>().norm(), 0.0);

  // The master stops answering: zero force within input_timeout (20 ms) plus a tick.
  master_->set_responding(false);
  const auto stopped = SteadyClock::now();
  ASSERT_TRUE(wait_until(
      [&] {
        const auto s = seen();
        return !s.empty() && s.back().at > stopped && s.back().wrench.isZero();
      },
      5s));
  std::this_thread::sleep_for(200ms);
  stop_run = true;
  loop.join();
  const std::vector<Seen> all = seen();
  const auto first_zero = std::find_if(
      all.begin(), all.end(), [&](const Seen& s) { return s.at > stopped && s.wrench.isZero(); });
  ASSERT_NE(first_zero, all.end());
  const double latency_ms =
      std::chrono::duration<double, std::milli>(first_zero->at - stopped).count();
  // The zero can only come input_timeout after the master's last answer, which came before
  // `stopped` (on a loaded machine possibly well before), so the lower bound counts from it.
  const double since_last_answer_ms =
      std::chrono::duration<double, std::milli>(first_zero->at - master_->last_answer()).count();
  std::printf("stop → first zero force seen %.1f ms; %llu ticks at %.1f Hz, max gap %.2f ms\n",
              latency_ms, static_cast<unsigned long long>(result.ticks), result.rate_hz,
              result.max_gap_ms);
  // 50 ms is the claim (bench and the multi-process test measure it on a quiet machine); the
  // unit test allows the scheduling of a loaded one.
  EXPECT_LT(latency_ms, 150.0);
  EXPECT_GE(since_last_answer_ms, 15.0) << "zero before the input could have timed out";
  for (auto it = first_zero; it != all.end(); ++it) EXPECT_TRUE(it->wrench.isZero());

  EXPECT_TRUE(result.engaged);
  EXPECT_EQ(result.disconnections, 1u);
  EXPECT_FALSE(result.link_ok_at_end);
  EXPECT_GT(result.zero_sent, 100u);
  ASSERT_EQ(events.size(), 2u);  // connected, lost
  EXPECT_TRUE(events[0].link_ok);
  EXPECT_FALSE(events[1].link_ok);
  EXPECT_NEAR(events[1].time_s, result.first_disconnect_s, 1e-12);
  // At least the settled k_p‖Δ‖; the step itself reaches the saturation (k_d times the
  // predictor's velocity jump), never more.
  EXPECT_GE(result.max_force_n, kp * 2.0 * std::sqrt(2.0) - 0.05);
  EXPECT_LE(result.max_force_n, options_.guide.force.max_force + 1e-9);
  EXPECT_GT(result.tool_samples, 100u);
  // The loop rate (the benchmark measures it; here within 30 %: a 2-core machine shared with
  // other jobs loses ticks to descheduling) and the counters' sum.
  EXPECT_NEAR(result.rate_hz, 1000.0, 300.0);
  EXPECT_EQ(result.force_sent + result.force_refused + result.zero_sent, result.ticks);
  EXPECT_GE(result.p99_gap_ms, 0.9);
  EXPECT_LE(result.p99_gap_ms, result.max_gap_ms + 0.05);
}

TEST_F(GuidanceTest, NoMasterMeansZeroForceAndDurationEndsTheRun) {
  server_.reset();  // nobody serves the master
  const control::PlanarPath path = control::make_sine_path();
  options_.duration = 300ms;
  GuidanceNode node(participant_, path, options_);
  publish_tool();
  const GuidanceResult r = node.run();
  EXPECT_NEAR(r.ran_s, 0.3, 0.1);
  EXPECT_FALSE(r.engaged);
  EXPECT_EQ(r.force_sent, 0u);
  EXPECT_EQ(r.zero_sent, r.ticks);
  EXPECT_EQ(r.disconnections, 0u);  // never connected: nothing lost
  EXPECT_EQ(r.first_disconnect_s, -1.0);
  for (const Seen& s : seen()) EXPECT_TRUE(s.wrench.isZero());
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

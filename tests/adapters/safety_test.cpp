// The safety contract (adapters/safety.hpp) for every device implementation through one typed
// test, and the CommandGuard rules on their own.
#include <gtest/gtest.h>

#include <chrono>

#include "adapters/harness.hpp"
#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::adapters {
namespace {

using namespace std::chrono_literals;
using test::HarnessBase;

template <typename Harness>
class DeviceSafetyContract : public ::testing::Test {
 protected:
  Harness h;
  Duration ms(int n) { return std::chrono::milliseconds(n); }
};

/// Every implementation: the read side of the contract.
using Harnesses = ::testing::Types<test::SimulatedArmHarness, test::CsvReplayArmHarness,
                                   test::SimulatedHapticHarness, test::SimulatedCameraHarness,
                                   test::ImageFolderHarness, test::SimulatedEyeTrackerHarness
#ifdef ONLINESURG_TEST_VIDEO
                                   ,
                                   test::VideoCameraHarness
#endif
                                   >;
/// Every implementation that takes commands: the command side.
using CommandHarnesses = ::testing::Types<test::SimulatedArmHarness, test::CsvReplayArmHarness,
                                          test::SimulatedHapticHarness>;

template <typename Harness>
class CommandSafetyContract : public DeviceSafetyContract<Harness> {};

struct HarnessName {
  template <typename Harness>
  static std::string GetName(int) {
    return Harness::kName;
  }
};
TYPED_TEST_SUITE(DeviceSafetyContract, Harnesses, HarnessName);
TYPED_TEST_SUITE(CommandSafetyContract, CommandHarnesses, HarnessName);

TYPED_TEST(DeviceSafetyContract, ReadsOkWhileTheDeviceAnswers) {
  EXPECT_EQ(this->h.read(), ReadStatus::kOk);
}

TYPED_TEST(DeviceSafetyContract, SilenceIsReportedWithinTheTimeoutAndNeverWaitedOn) {
  ASSERT_EQ(this->h.read(), ReadStatus::kOk);
  this->h.stop();
  const SafetyOptions& s = this->h.safety;
  // Past stale_after at the latest the reading is no longer ok; past disconnect_after it is
  // disconnected (a replay at its end may report disconnected at once: end of stream).
  this->h.clock->advance(s.stale_after + this->ms(1));
  Stopwatch watch;
  const ReadStatus stale = this->h.read();
  EXPECT_LT(watch.seconds(), 1.0) << "a read of a silent device must not wait for it";
  EXPECT_NE(stale, ReadStatus::kOk);
  this->h.clock->advance(s.disconnect_after - s.stale_after);
  EXPECT_EQ(this->h.read(), ReadStatus::kDisconnected);
}

TYPED_TEST(CommandSafetyContract, FreshValidCommandIsExecutedOrRefusedAsUnsupported) {
  const auto before = this->h.effect();
  EXPECT_EQ(this->h.valid(this->h.clock->now()), TypeParam::kValidStatus);
  const CommandCounters c = this->h.counters();
  if (TypeParam::kValidStatus == CommandStatus::kAccepted) {
    EXPECT_EQ(c.accepted, 1u);
    EXPECT_FALSE(this->h.effect().isApprox(before)) << "the accepted command changes the device";
  } else {
    EXPECT_EQ(c.unsupported, 1u);
    EXPECT_EQ(c.accepted, 0u);
  }
}

TYPED_TEST(CommandSafetyContract, StaleCommandIsNotExecuted) {
  const auto before = this->h.effect();
  const TimePoint old = this->h.clock->now() - this->h.safety.command_timeout - this->ms(1);
  EXPECT_EQ(this->h.valid(old), CommandStatus::kStale);
  EXPECT_TRUE(this->h.effect().isApprox(before));
  // Exactly at the timeout it is still executed (the bound is inclusive).
  const TimePoint edge = this->h.clock->now() - this->h.safety.command_timeout;
  EXPECT_EQ(this->h.valid(edge), TypeParam::kValidStatus);
  const CommandCounters c = this->h.counters();
  EXPECT_EQ(c.stale, 1u);
  EXPECT_EQ(c.refused(), TypeParam::kValidStatus == CommandStatus::kAccepted ? 1u : 2u);
}

TYPED_TEST(CommandSafetyContract, NanAndMalformedCommandsAreRefusedCountedNotForwarded) {
  const auto before = this->h.effect();
  const TimePoint now = this->h.clock->now();
  EXPECT_EQ(this->h.nan(now), CommandStatus::kInvalid);
  EXPECT_EQ(this->h.malformed(now), CommandStatus::kInvalid);
  // Invalid beats stale: a NaN command from long ago is counted as invalid.
  EXPECT_EQ(this->h.nan(now - 10s), CommandStatus::kInvalid);
  // A command stamped in the future (clocks disagree) is refused too.
  EXPECT_EQ(this->h.valid(now + this->h.safety.future_tolerance + this->ms(1)),
            CommandStatus::kInvalid);
  EXPECT_TRUE(this->h.effect().isApprox(before));
  const CommandCounters c = this->h.counters();
  EXPECT_EQ(c.invalid, 4u);
  EXPECT_EQ(c.accepted, 0u);
}

TYPED_TEST(CommandSafetyContract, CommandsToASilentDeviceAreRefused) {
  this->h.stop();
  this->h.clock->advance(this->h.safety.stale_after + this->ms(1));
  const auto before = this->h.effect();
  EXPECT_EQ(this->h.valid(this->h.clock->now()), CommandStatus::kDisconnected);
  EXPECT_TRUE(this->h.effect().isApprox(before));
  EXPECT_EQ(this->h.counters().disconnected, 1u);
}

// ---- CommandGuard on its own ----------------------------------------------------------------

TEST(CommandGuard, ClassifiesByAgeWithInclusiveBounds) {
  auto clock = std::make_shared<ManualClock>();
  const SafetyOptions o{.stale_after = 100ms, .disconnect_after = 500ms};
  CommandGuard guard(o, clock);
  const TimePoint t = clock->now();
  EXPECT_EQ(guard.classify(TimePoint{}), ReadStatus::kDisconnected) << "never received";
  EXPECT_EQ(guard.link_status(), ReadStatus::kDisconnected);
  guard.heard_from_device(t);
  clock->advance(100ms);
  EXPECT_EQ(guard.classify(t), ReadStatus::kOk);
  clock->advance(1ns);
  EXPECT_EQ(guard.classify(t), ReadStatus::kStale);
  clock->advance(400ms - 1ns);  // exactly disconnect_after: still stale
  EXPECT_EQ(guard.classify(t), ReadStatus::kStale);
  clock->advance(1ns);
  EXPECT_EQ(guard.classify(t), ReadStatus::kDisconnected);
  EXPECT_EQ(guard.link_status(), ReadStatus::kDisconnected);
  guard.heard_from_device(t - 1s);  // an older sample does not make the link younger
  EXPECT_EQ(guard.link_status(), ReadStatus::kDisconnected);
}

TEST(CommandGuard, ChecksBoundsOrientationAndReadiness) {
  auto clock = std::make_shared<ManualClock>();
  CommandGuard guard({}, clock);
  guard.heard_from_device(clock->now());
  const TimePoint now = clock->now();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  EXPECT_EQ(guard.check_pose({T, now}, Readiness::kReady), CommandStatus::kAccepted);
  T.linear() *= 1.01;  // not a rotation
  EXPECT_EQ(guard.check_pose({T, now}, Readiness::kReady), CommandStatus::kInvalid);
  T = Eigen::Isometry3d::Identity();
  T.translation().x() = 2e4;  // beyond max_position_mm = 1e4
  EXPECT_EQ(guard.check_pose({T, now}, Readiness::kReady), CommandStatus::kInvalid);
  Vector6d v = Vector6d::Zero();
  v(0) = 999.0;
  EXPECT_EQ(guard.check_twist({v, now}, Readiness::kReady), CommandStatus::kAccepted);
  v(0) = 1001.0;  // beyond max_linear_speed = 1000 mm/s
  EXPECT_EQ(guard.check_twist({v, now}, Readiness::kReady), CommandStatus::kInvalid);
  v.setZero();
  v(5) = 10.5;  // beyond max_angular_speed = 10 rad/s
  EXPECT_EQ(guard.check_twist({v, now}, Readiness::kReady), CommandStatus::kInvalid);
  const Eigen::VectorXd lower = Eigen::VectorXd::Constant(2, -1.0), upper = -lower;
  EXPECT_EQ(
      guard.check_joints({Eigen::VectorXd::Constant(2, 1.0), now}, lower, upper, Readiness::kReady),
      CommandStatus::kAccepted);
  EXPECT_EQ(guard.check_joints({Eigen::VectorXd::Constant(2, 1.001), now}, lower, upper,
                               Readiness::kReady),
            CommandStatus::kInvalid)
      << "outside the joint limits";
  EXPECT_EQ(guard.check_joints({Eigen::VectorXd(), now}, Eigen::VectorXd(), Eigen::VectorXd(),
                               Readiness::kReady),
            CommandStatus::kInvalid)
      << "empty";
  EXPECT_EQ(guard.check_twist({Vector6d::Zero(), now}, Readiness::kNotEnabled),
            CommandStatus::kNotEnabled);
  EXPECT_EQ(guard.check_twist({Vector6d::Zero(), now}, Readiness::kReadOnly),
            CommandStatus::kUnsupported);
  const CommandCounters c = guard.counters();
  EXPECT_EQ(c.accepted, 3u);
  EXPECT_EQ(c.invalid, 6u);
  EXPECT_EQ(c.not_enabled, 1u);
  EXPECT_EQ(c.unsupported, 1u);
  EXPECT_EQ(c.refused(), 8u);
}

TEST(CommandGuard, RefusesInvalidOptions) {
  EXPECT_THROW(CommandGuard(SafetyOptions{.command_timeout = Duration::zero()}), InvalidArgument);
  const SafetyOptions inverted{.stale_after = 1s, .disconnect_after = 10ms};
  EXPECT_THROW(CommandGuard{inverted}, InvalidArgument);
  EXPECT_THROW(CommandGuard(SafetyOptions{.max_force_n = std::nan("")}), InvalidArgument);
  EXPECT_THROW(CommandGuard({}, nullptr), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::adapters

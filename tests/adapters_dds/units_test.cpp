// The one place where mm meets m and the steady clock meets ROS 2 stamps: hand-computed values.
#include "onlinesurg/adapters/dds/units.hpp"

#include <gtest/gtest.h>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using namespace std::chrono_literals;

TEST(Units, PoseAndTwistLengthsScaleAnglesDoNot) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() << 120.0, -35.5, 2.0;  // mm
  const Eigen::Isometry3d R = pose_to_ros(T);
  EXPECT_EQ(R.translation(), Eigen::Vector3d(0.12, -0.0355, 0.002));
  EXPECT_EQ(R.linear(), T.linear());
  EXPECT_TRUE(pose_from_ros(R).isApprox(T, 1e-15));
  Vector6d v;
  v << 10.0, 20.0, -30.0, 0.1, 0.2, 0.3;  // mm/s, rad/s
  Vector6d expected;
  expected << 0.01, 0.02, -0.03, 0.1, 0.2, 0.3;
  EXPECT_TRUE(twist_to_ros(v).isApprox(expected, 1e-15));
  EXPECT_TRUE(twist_from_ros(expected).isApprox(v, 1e-15));
}

TEST(Units, WrenchTorqueScalesForceDoesNot) {
  Vector6d w;
  w << 1.5, -2.0, 3.0, 250.0, -40.0, 8.0;  // N, N·mm
  Vector6d expected;
  expected << 1.5, -2.0, 3.0, 0.25, -0.04, 0.008;  // N, N m
  EXPECT_TRUE(wrench_to_ros(w).isApprox(expected, 1e-15));
  EXPECT_TRUE(wrench_from_ros(expected).isApprox(w, 1e-15));
}

TEST(Units, OnlyPrismaticJointsScaleAndEffortsTheOtherWay) {
  const Eigen::VectorXd q = (Eigen::VectorXd(3) << 0.5, -0.25, 150.0).finished();  // rad rad mm
  const std::vector<bool> prismatic{false, false, true};
  EXPECT_EQ(joints_to_ros(q, prismatic), (Eigen::VectorXd(3) << 0.5, -0.25, 0.15).finished());
  EXPECT_TRUE(joints_from_ros(joints_to_ros(q, prismatic), prismatic).isApprox(q, 1e-15));
  EXPECT_EQ(joints_to_ros(q, {}), q) << "no mask: every joint revolute";
  const Eigen::VectorXd tau = (Eigen::VectorXd(3) << 2000.0, 500.0, 3.0).finished();  // N·mm, N
  EXPECT_TRUE(efforts_to_ros(tau, prismatic).isApprox(Eigen::Vector3d(2.0, 0.5, 3.0), 1e-15));
  EXPECT_TRUE(efforts_from_ros(Eigen::Vector3d(2.0, 0.5, 3.0), prismatic).isApprox(tau, 1e-15));
  EXPECT_THROW((void)joints_to_ros(q, {true, false}), InvalidArgument);
}

TEST(Units, StampsKeepTheirAgeToTheNanosecond) {
  ClockPair now;
  now.steady = adapters::TimePoint(5000s + 123ns);
  now.system = std::chrono::system_clock::time_point(
      std::chrono::duration_cast<std::chrono::system_clock::duration>(1'700'000'000s +
                                                                      999'999'999ns));
  // 80 ms before "now" on the steady clock = 80 ms before now on the system clock.
  const Time t = ros_time(now.steady - 80ms, now);
  EXPECT_EQ(t.sec, 1'700'000'000 - 0);
  EXPECT_EQ(t.nanosec, 919'999'999u);
  EXPECT_EQ(steady_time(t, now), now.steady - 80ms);
  const Time later = ros_time(now.steady + 2ms, now);  // carries into the next second
  EXPECT_EQ(later.sec, 1'700'000'001);
  EXPECT_EQ(later.nanosec, 1'999'999u);
  // An unset stamp (0) is 1.7e9 s old.
  EXPECT_EQ(steady_time(Time{}, now), now.steady - (1'700'000'000s + 999'999'999ns));
  EXPECT_THROW((void)ros_time(now.steady - 1'800'000'000s, now), InvalidArgument);
  EXPECT_THROW((void)ros_time(now.steady + 1'000'000'000s, now), InvalidArgument);
}

TEST(Units, ClockPairNowMapsTheSteadyClockOntoTheSystemClock) {
  const ClockPair a = ClockPair::now();
  const Time t = ros_time(a.steady, a);
  const auto system_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(a.system.time_since_epoch()).count();
  EXPECT_EQ(static_cast<std::int64_t>(t.sec) * 1'000'000'000 + t.nanosec, system_ns);
}

}  // namespace
}  // namespace onlinesurg::adapters_dds

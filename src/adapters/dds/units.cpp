#include "onlinesurg/adapters/dds/units.hpp"

#include <cstdint>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

constexpr double kMetresPerMillimetre = 1.0 / kMillimetresPerMetre;
constexpr std::int64_t kNanosecondsPerSecond = 1'000'000'000;

/// `v` with the entries where `scaled[i] == when` multiplied by `factor`.
Eigen::VectorXd scale_where(const Eigen::VectorXd& v, const std::vector<bool>& scaled, bool when,
                            double factor) {
  if (scaled.empty()) return when ? v : Eigen::VectorXd(v * factor);
  check_argument(static_cast<Eigen::Index>(scaled.size()) == v.size(), "joint vector of ", v.size(),
                 " values for ", scaled.size(), " joints");
  Eigen::VectorXd out = v;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (scaled[static_cast<std::size_t>(i)] == when) out(i) *= factor;
  }
  return out;
}

std::int64_t nanoseconds(std::chrono::nanoseconds d) { return d.count(); }

/// `v` with its three entries from `first` (the part measured in lengths: a twist's linear
/// velocity, a wrench's torque) converted from mm to m (`to_metres`) or back.
Vector6d metres_in(Vector6d v, int first, bool to_metres) {
  if (to_metres) {
    v.segment<3>(first) /= kMillimetresPerMetre;
  } else {
    v.segment<3>(first) *= kMillimetresPerMetre;
  }
  return v;
}

}  // namespace

Eigen::Isometry3d pose_to_ros(const Eigen::Isometry3d& T_mm) {
  Eigen::Isometry3d T = T_mm;
  T.translation() /= kMillimetresPerMetre;
  return T;
}

Eigen::Isometry3d pose_from_ros(const Eigen::Isometry3d& T_m) {
  Eigen::Isometry3d T = T_m;
  T.translation() *= kMillimetresPerMetre;
  return T;
}

Vector6d twist_to_ros(const Vector6d& twist_mm) { return metres_in(twist_mm, 0, true); }
Vector6d twist_from_ros(const Vector6d& twist_m) { return metres_in(twist_m, 0, false); }
Vector6d wrench_to_ros(const Vector6d& wrench_nmm) { return metres_in(wrench_nmm, 3, true); }
Vector6d wrench_from_ros(const Vector6d& wrench_nm) { return metres_in(wrench_nm, 3, false); }

Eigen::VectorXd joints_to_ros(const Eigen::VectorXd& q, const std::vector<bool>& prismatic) {
  return scale_where(q, prismatic, true, kMetresPerMillimetre);
}

Eigen::VectorXd joints_from_ros(const Eigen::VectorXd& q, const std::vector<bool>& prismatic) {
  return scale_where(q, prismatic, true, kMillimetresPerMetre);
}

Eigen::VectorXd efforts_to_ros(const Eigen::VectorXd& effort, const std::vector<bool>& prismatic) {
  return scale_where(effort, prismatic, false, kMetresPerMillimetre);
}

Eigen::VectorXd efforts_from_ros(const Eigen::VectorXd& effort,
                                 const std::vector<bool>& prismatic) {
  return scale_where(effort, prismatic, false, kMillimetresPerMetre);
}

ClockPair ClockPair::now() {
  return ClockPair{adapters::SteadyClock::now(), std::chrono::system_clock::now()};
}

Time ros_time(adapters::TimePoint t, const ClockPair& now) {
  const std::int64_t ns = nanoseconds(now.system.time_since_epoch()) + nanoseconds(t - now.steady);
  const std::int64_t sec = ns >= 0 ? ns / kNanosecondsPerSecond : -1;  // int32 range checked next
  check_argument(ns >= 0 && sec <= std::numeric_limits<std::int32_t>::max(),
                 "time point outside builtin_interfaces/Time (", ns, " ns since 1970)");
  return Time{static_cast<std::int32_t>(sec),
              static_cast<std::uint32_t>(ns - sec * kNanosecondsPerSecond)};
}

adapters::TimePoint steady_time(const Time& stamp, const ClockPair& now) {
  const std::int64_t stamp_ns =
      static_cast<std::int64_t>(stamp.sec) * kNanosecondsPerSecond + stamp.nanosec;
  const std::int64_t offset_ns = stamp_ns - nanoseconds(now.system.time_since_epoch());
  return now.steady +
         std::chrono::duration_cast<adapters::Duration>(std::chrono::nanoseconds(offset_ns));
}

}  // namespace onlinesurg::adapters_dds

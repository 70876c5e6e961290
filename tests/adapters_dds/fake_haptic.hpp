#pragma once
/// A haptic master for the DDS tests: a fixed pose and velocity, a new sample at every read, the
/// contract's guard (a generous 500 ms command timeout: a loaded machine delays delivery), the
/// last wrench it executed, when it last answered, and a switch that makes it stop answering.
#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include "onlinesurg/adapters/interfaces.hpp"
#include "onlinesurg/adapters/safety.hpp"

namespace onlinesurg::adapters_dds::testing {

class FakeHaptic final : public adapters::HapticInterface {
 public:
  explicit FakeHaptic(const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity(),
                      const Vector6d& velocity = Vector6d::Zero())
      : pose_(pose),
        velocity_(velocity),
        guard_(adapters::SafetyOptions{.command_timeout = std::chrono::milliseconds(500)}) {}
  [[nodiscard]] std::string name() const override { return "MTMR"; }
  adapters::Sample<Eigen::Isometry3d> measured_cp() override {
    const std::scoped_lock lock(mutex_);
    if (!responding_) return {pose_, {}, sequence_, adapters::ReadStatus::kDisconnected};
    const auto now = adapters::SteadyClock::now();
    guard_.heard_from_device(now);
    last_answer_ = now;
    return {pose_, now, ++sequence_, adapters::ReadStatus::kOk};
  }
  adapters::Sample<Vector6d> measured_cv() override {
    const std::scoped_lock lock(mutex_);
    const auto now = adapters::SteadyClock::now();
    if (responding_) last_answer_ = now;
    return {velocity_, now, sequence_,
            responding_ ? adapters::ReadStatus::kOk : adapters::ReadStatus::kDisconnected};
  }
  adapters::CommandStatus servo_cf(const adapters::WrenchCommand& command) override {
    const std::scoped_lock lock(mutex_);
    const adapters::CommandStatus status =
        guard_.check_wrench(command, adapters::Readiness::kReady);
    if (status == adapters::CommandStatus::kAccepted) executed_ = command.value;
    return status;
  }
  [[nodiscard]] adapters::CommandCounters command_counters() const override {
    const std::scoped_lock lock(mutex_);
    return guard_.counters();
  }
  /// The last wrench executed (all −1 before the first).
  Vector6d executed() const {
    const std::scoped_lock lock(mutex_);
    return executed_;
  }
  /// When the device last answered a read (what a timeout downstream counts from).
  adapters::TimePoint last_answer() const {
    const std::scoped_lock lock(mutex_);
    return last_answer_;
  }
  void set_responding(bool responding) {
    const std::scoped_lock lock(mutex_);
    responding_ = responding;
  }
  const Eigen::Isometry3d pose_;
  const Vector6d velocity_;

 private:
  mutable std::mutex mutex_;
  adapters::CommandGuard guard_;
  std::uint64_t sequence_ = 0;
  Vector6d executed_ = Vector6d::Constant(-1.0);
  bool responding_ = true;
  adapters::TimePoint last_answer_{};
};

}  // namespace onlinesurg::adapters_dds::testing

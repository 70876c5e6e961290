#pragma once
/// What the multi-process guidance tests (node_guide_test.cpp, node_track_test.cpp) share: the
/// run's length, the nodes' JSON, the master's wrenches as this process receives them, and the
/// issue's three checks on a guidance node whose robot server was stopped.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "adapters_dds/child_process.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"

namespace onlinesurg::adapters_dds::testing {

/// The run's length from ONLINESURG_NODE_TEST_SECONDS; 0 when unset (the test is then skipped:
/// the CTest entries of label multi_process set it, so that the discovered copy does not run the
/// same 10 s twice).
inline double node_test_seconds() {
  const char* s = std::getenv("ONLINESURG_NODE_TEST_SECONDS");
  return s != nullptr ? std::atof(s) : 0.0;
}

/// Why the multi-process test run by the CTest entry `entry` cannot run here; nullopt when it can
/// (the entry set the run's length, the CLI is built).
inline std::optional<std::string> multi_process_skip(const std::string& entry) {
  if (node_test_seconds() <= 0.0)
    return "run by ctest -L multi_process (" + entry + " sets ONLINESURG_NODE_TEST_SECONDS)";
  if (cli_path().empty() || ::access(cli_path().c_str(), X_OK) != 0)
    return "onlinesurg CLI not built: " + cli_path();
  return std::nullopt;
}

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

/// Every wrench on `topic` (the master's servo_cf), with its arrival time here.
class WrenchLog {
 public:
  using Clock = std::chrono::steady_clock;
  struct Wrench {
    Clock::time_point at;
    bool zero = false;
  };
  /// What happened after the robot server was stopped at `killed`.
  struct LetGo {
    /// From the signal to the start of the final run of zero wrenches (0 when the guide was
    /// already sending zero at the signal, e.g. its vision had gone stale between frames).
    double kill_to_zero_ms = 0.0;
    std::size_t zeros_after = 0;  ///< zero wrenches received after the signal
  };

  WrenchLog(const Participant& participant, const std::string& topic, std::size_t reserve)
      : subscriber_(participant, topic, [this](const WrenchStamped& m) {
          const std::scoped_lock lock(mutex_);
          seen_.push_back({Clock::now(), m.wrench.isZero()});
        }) {
    seen_.reserve(reserve);
  }
  [[nodiscard]] long nonzero() const {
    const std::scoped_lock lock(mutex_);
    return std::count_if(seen_.begin(), seen_.end(), [](const Wrench& w) { return !w.zero; });
  }
  /// nullopt when the last wrench received is not zero or none arrived after `killed`. A zero
  /// between non-zero ones (stale vision fading the fixture, then a new frame) is not the let-go:
  /// the final zero run is.
  [[nodiscard]] std::optional<LetGo> let_go(Clock::time_point killed) const {
    const std::scoped_lock lock(mutex_);
    const auto last_nonzero =
        std::find_if(seen_.rbegin(), seen_.rend(), [](const Wrench& w) { return !w.zero; });
    const auto final_zeros = last_nonzero.base();  // first wrench of the final zero run
    const auto after_kill =
        std::find_if(seen_.begin(), seen_.end(), [&](const Wrench& w) { return w.at > killed; });
    if (final_zeros == seen_.end() || after_kill == seen_.end()) return std::nullopt;
    const auto start = std::max(final_zeros, after_kill);
    LetGo out;
    out.kill_to_zero_ms =
        final_zeros < after_kill
            ? 0.0
            : std::chrono::duration<double, std::milli>(start->at - killed).count();
    out.zeros_after = static_cast<std::size_t>(seen_.end() - after_kill);
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Wrench> seen_;
  Subscriber<WrenchStamped> subscriber_;  // last: destroyed first, before what it writes to
};

/// The checks on the guidance node `g` (its JSON) and the robot server's haptic master
/// `h` (robot JSON "haptic") after a run of `seconds` whose robot server was stopped:
///  1. the loop keeps 1 kHz: ≥ 900 Hz (a shared 2-core machine loses a few ticks), largest gap
///     under the master's 50 ms command timeout, p99 gap ≤ 5 ms;
///  2. no command executed past its timeout: the master executed only what its guard accepted,
///     every refusal a stale one;
///  3. the disconnection reported and zero force within 50 ms of the signal, only zero after
///     (the let-go: the final run of zero wrenches, which the guide keeps sending).
inline void expect_guidance_kept_rate_and_let_go(const nlohmann::json& g, const nlohmann::json& h,
                                                 const WrenchLog::LetGo& let_go, double seconds) {
  EXPECT_LT(let_go.kill_to_zero_ms, 50.0) << "a non-zero force later than 50 ms after the signal";
  EXPECT_GT(let_go.zeros_after, 10u) << "the guide went silent instead of commanding zero";
  EXPECT_GE(g["disconnections"].get<int>(), 1);
  EXPECT_FALSE(g["link_ok_at_end"].get<bool>());
  EXPECT_TRUE(g["engaged"].get<bool>());
  EXPECT_GE(g["rate_hz"].get<double>(), 900.0);
  EXPECT_LE(g["rate_hz"].get<double>(), 1010.0);
  EXPECT_LT(g["max_gap_ms"].get<double>(), 50.0);
  EXPECT_LE(g["p99_gap_ms"].get<double>(), 5.0);
  EXPECT_GT(h["executed"].get<std::uint64_t>(), static_cast<std::uint64_t>(900 * (seconds - 1)));
  EXPECT_EQ(h["executed"], h["device_counters"]["accepted"]);
  EXPECT_EQ(h["executed"].get<std::uint64_t>() + h["refused"].get<std::uint64_t>(),
            h["servo_cf"].get<std::uint64_t>());
  EXPECT_EQ(h["refused"], h["device_counters"]["stale"]);
  EXPECT_EQ(h["transport_refused"], 0);
}

}  // namespace onlinesurg::adapters_dds::testing

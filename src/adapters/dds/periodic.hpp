#pragma once
/// Private: the publishing loop of the device servers and the run loop of the processing nodes.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <stop_token>

#include "onlinesurg/adapters/types.hpp"

namespace onlinesurg::adapters_dds {

/// Calls `tick` at `rate_hz` until `stop` is requested (which also ends the wait at once). After an
/// overrun (a loaded machine) the next tick is now: no burst of ticks to catch up.
template <typename Tick>
void run_at_rate(const std::stop_token& stop, double rate_hz, Tick&& tick) {
  const auto period =
      std::chrono::duration_cast<adapters::Duration>(std::chrono::duration<double>(1.0 / rate_hz));
  std::mutex m;
  std::condition_variable_any wake;
  auto next = adapters::SteadyClock::now();
  while (!stop.stop_requested()) {
    tick();
    next += period;
    const auto now = adapters::SteadyClock::now();
    if (next < now) next = now;
    std::unique_lock lock(m);
    wake.wait_until(lock, stop, next, [] { return false; });
  }
}

/// Calls `step` until `stop` returns true or `duration` (0: no limit) has passed, and returns the
/// seconds it ran. `step` waits for its input with a timeout, so that both are seen soon.
template <typename Step>
double run_until(const std::function<bool()>& stop, std::chrono::microseconds duration,
                 Step&& step) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  while (!(stop && stop()) && (duration.count() == 0 || Clock::now() - start < duration)) step();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace onlinesurg::adapters_dds

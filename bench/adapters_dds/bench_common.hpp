#pragma once
// Pieces the two-process DDS benchmarks share (latency_bench.cpp, stream_bench.cpp): the clock
// both processes of one machine read (CLOCK_MONOTONIC through steady_clock), its value as a ROS
// stamp, percentiles and their JSON, and the signal flag that ends a run.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <vector>

#include "onlinesurg/adapters/dds/messages.hpp"

namespace onlinesurg_bench_dds {

using Clock = std::chrono::steady_clock;

/// Set by SIGTERM / SIGINT: a run ends early and still prints what it has.
inline std::atomic<bool> g_stop{false};
inline void on_signal(int) { g_stop = true; }
inline void install_signal_handlers() {
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
}

/// A benchmark program's main(): the signal handlers, then `body`; an exception is printed as
/// "NAME: what" and ends the program with exit 2 (bad usage).
template <typename Body>
int run_main(const char* name, Body&& body) {
  install_signal_handlers();
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 2;
  }
}

/// steady_clock in ns: CLOCK_MONOTONIC on Linux, one clock for every process of the machine.
inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

/// A monotonic time (ns) as a ROS stamp, and back.
inline onlinesurg::adapters_dds::Time stamp_of(std::int64_t t_ns) {
  return {static_cast<std::int32_t>(t_ns / 1'000'000'000),
          static_cast<std::uint32_t>(t_ns % 1'000'000'000)};
}
inline std::int64_t ns_of(const onlinesurg::adapters_dds::Time& t) {
  return std::int64_t{t.sec} * 1'000'000'000 + t.nanosec;
}

/// The p-th percentile (0..100) by nearest rank of the sorted values; -1 for none.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  const auto k = static_cast<std::size_t>(p / 100.0 * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(k, v.size() - 1)];
}

/// `"name": {"p50": .., "p90": .., "p99": .., "max": .., "mean": ..}` (+ a comma).
inline void print_stats(const char* name, const std::vector<double>& v, bool comma) {
  double mean = 0;
  for (double x : v) mean += x;
  mean = v.empty() ? -1 : mean / static_cast<double>(v.size());
  std::printf(
      "  \"%s\": {\"p50\": %.3f, \"p90\": %.3f, \"p99\": %.3f, \"max\": %.3f, \"mean\": %.3f}%s\n",
      name, percentile(v, 50), percentile(v, 90), percentile(v, 99), percentile(v, 100), mean,
      comma ? "," : "");
}

}  // namespace onlinesurg_bench_dds

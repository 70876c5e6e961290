// PoseStamped latency through onlinesurg::adapters_dds between two processes, measured the way
// Cyclone's ddsperf measures its own (ping/pong): `latency_bench pong` echoes every sample of
// <prefix>/ping on <prefix>/pong, stamping its receive time; `latency_bench ping` publishes at a
// fixed rate and prints JSON with the one-way latency (publish -> the pong's callback,
// CLOCK_MONOTONIC is shared by the processes of one machine) and half the round trip (what ddsperf
// reports). Run by bench/onlinesurg_bench/adapters_dds.py with a loopback-only CYCLONEDDS_URI.
//
// usage: bench_adapters_dds_latency ping|pong [--seconds S=10] [--rate HZ=1000] [--domain D=78]
//                                   [--prefix /TOPIC_PREFIX=/onlinesurg_bench]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"

namespace dds = onlinesurg::adapters_dds;
using onlinesurg_bench_dds::Clock;
using onlinesurg_bench_dds::g_stop;
using onlinesurg_bench_dds::now_ns;
using onlinesurg_bench_dds::percentile;
using onlinesurg_bench_dds::print_stats;
using onlinesurg_bench_dds::stamp_of;

namespace {

struct Args {
  std::string role;
  double seconds = 10;
  double rate_hz = 1000;
  std::uint32_t domain = 78;
  std::string prefix = "/onlinesurg_bench";
};

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw std::invalid_argument("usage: ping|pong [--seconds S] [--rate HZ] ...");
  a.role = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (key == "--seconds")
      a.seconds = std::atof(value);
    else if (key == "--rate")
      a.rate_hz = std::atof(value);
    else if (key == "--domain")
      a.domain = static_cast<std::uint32_t>(std::atoi(value));
    else if (key == "--prefix")
      a.prefix = value;
    else
      throw std::invalid_argument("unknown option " + key);
  }
  if ((a.role != "ping" && a.role != "pong") || !(a.seconds > 0) || !(a.rate_hz > 0))
    throw std::invalid_argument("role must be ping or pong, seconds and rate positive");
  return a;
}

/// The echo: the sample back unchanged but for translation.y = its receive time (s, monotonic).
int run_pong(const Args& args) {
  dds::Participant participant(args.domain);
  dds::Publisher<dds::PoseStamped> back(participant, args.prefix + "/pong");
  dds::Subscriber<dds::PoseStamped> in(participant, args.prefix + "/ping",
                                       [&](const dds::PoseStamped& m) {
                                         dds::PoseStamped echo = m;
                                         echo.pose.translation().y() = 1e-9 * now_ns();
                                         back.publish(echo);
                                       });
  const auto end = Clock::now() + std::chrono::duration<double>(args.seconds);
  while (!g_stop && Clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return 0;
}

struct Record {
  double one_way_us = -1;
  double half_rtt_us = -1;
  double t_send_s = 0;  // seconds since the first measured ping
};

/// Medians over the whole seconds of the run of each second's p50 and p99 (ddsperf's statistic).
std::pair<double, double> per_second_medians(const std::vector<Record>& records, double seconds) {
  std::vector<double> p50s;
  std::vector<double> p99s;
  for (int s = 0; s < static_cast<int>(seconds); ++s) {
    std::vector<double> in_second;
    for (const auto& r : records)
      if (r.half_rtt_us >= 0 && static_cast<int>(r.t_send_s) == s)
        in_second.push_back(r.half_rtt_us);
    if (in_second.empty()) continue;
    p50s.push_back(percentile(in_second, 50));
    p99s.push_back(percentile(in_second, 99));
  }
  return {percentile(p50s, 50), percentile(p99s, 50)};
}

/// Publishes `count` samples at the rate (absolute schedule); returns the sends over 100 us late.
std::size_t send_at_rate(dds::Publisher<dds::PoseStamped>& out, std::size_t first,
                         std::size_t count, double rate_hz) {
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = Clock::now();
  std::size_t late = 0;
  dds::PoseStamped m;
  m.header.frame_id = "PSM1_base";
  for (std::size_t i = first; i < first + count && !g_stop; ++i) {
    std::this_thread::sleep_until(next);
    if (Clock::now() - next > std::chrono::microseconds(100)) ++late;
    const std::int64_t t = now_ns();
    m.header.stamp = stamp_of(t);
    m.pose.translation() = Eigen::Vector3d(static_cast<double>(i), 0, 0);
    out.publish(m);
    next += period;
  }
  return late;
}

int run_ping(const Args& args) {
  dds::Participant participant(args.domain);
  dds::Publisher<dds::PoseStamped> out(participant, args.prefix + "/ping");
  const auto warmup = static_cast<std::size_t>(args.rate_hz / 2);  // 0.5 s, not recorded
  const auto count = static_cast<std::size_t>(args.rate_hz * args.seconds);
  std::vector<Record> records(warmup + count);
  std::mutex mutex;
  std::atomic<std::int64_t> t0_ns{0};
  dds::Subscriber<dds::PoseStamped> in(
      participant, args.prefix + "/pong", [&](const dds::PoseStamped& m) {
        const std::int64_t t = now_ns();
        const double sent_ns = 1e9 * m.header.stamp.sec + m.header.stamp.nanosec;
        const auto i = static_cast<std::size_t>(m.pose.translation().x());
        std::lock_guard lock(mutex);
        if (i >= records.size()) return;
        records[i] = {1e-3 * (1e9 * m.pose.translation().y() - sent_ns),
                      0.5e-3 * (static_cast<double>(t) - sent_ns),
                      1e-9 * (sent_ns - static_cast<double>(t0_ns.load()))};
      });
  const auto deadline = Clock::now() + std::chrono::seconds(15);
  while ((out.matched_readers() == 0 || in.matched_writers() == 0) && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (out.matched_readers() == 0 || in.matched_writers() == 0) {
    std::fprintf(stderr, "ping: no pong matched within 15 s\n");
    return 1;
  }
  send_at_rate(out, 0, warmup, args.rate_hz);
  t0_ns = now_ns();
  const std::size_t late = send_at_rate(out, warmup, count, args.rate_hz);
  std::this_thread::sleep_for(std::chrono::seconds(1));  // drain
  std::lock_guard lock(mutex);
  std::vector<Record> measured(records.begin() + static_cast<std::ptrdiff_t>(warmup),
                               records.end());
  std::vector<double> one_way;
  std::vector<double> half_rtt;
  for (const auto& r : measured)
    if (r.half_rtt_us >= 0) {
      one_way.push_back(r.one_way_us);
      half_rtt.push_back(r.half_rtt_us);
    }
  const auto [p50_median, p99_median] = per_second_medians(measured, args.seconds);
  std::printf("{\n  \"rate_hz\": %.1f,\n  \"seconds\": %.1f,\n  \"sent\": %zu,\n", args.rate_hz,
              args.seconds, count);
  std::printf("  \"received\": %zu,\n  \"lost\": %zu,\n  \"late_sends\": %zu,\n", half_rtt.size(),
              count - half_rtt.size(), late);
  print_stats("one_way_us", one_way, true);
  print_stats("half_rtt_us", half_rtt, true);
  std::printf("  \"half_rtt_us_per_second_median\": {\"p50\": %.3f, \"p99\": %.3f}\n}\n",
              p50_median, p99_median);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return onlinesurg_bench_dds::run_main("bench_adapters_dds_latency", [&] {
    const Args args = parse(argc, argv);
    return args.role == "ping" ? run_ping(args) : run_pong(args);
  });
}

#pragma once
/// Test helpers of the DDS transport: a loopback-only Cyclone configuration (set before the first
/// participant when CYCLONEDDS_URI is unset), topic names unique to the process, waiting, and the
/// adapters' vocabulary every DDS test speaks (a test's `using namespace testing` brings it in).

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <thread>

#include "onlinesurg/adapters/types.hpp"

namespace onlinesurg::adapters_dds::testing {

using namespace std::chrono_literals;
using adapters::CommandStatus;
using adapters::ReadStatus;
using adapters::SteadyClock;

/// The same loopback configuration as cyclonedds-loopback.xml (interface lo, no multicast, unicast
/// discovery on 127.0.0.1).
inline constexpr const char* kLoopbackConfig =
    "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
    "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
    "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>119"
    "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>";

/// Sets CYCLONEDDS_URI to the loopback configuration unless it is set (CTest sets it to the file);
/// call before creating any participant. Returns the value in effect.
inline std::string ensure_loopback_config() {
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') return uri;
  ::setenv("CYCLONEDDS_URI", kLoopbackConfig, 0);
  return kLoopbackConfig;
}

/// Domain of the tests (ONLINESURG_DDS_TEST_DOMAIN, default 77: away from ROS 2's default 0).
inline std::uint32_t test_domain() {
  const char* d = std::getenv("ONLINESURG_DDS_TEST_DOMAIN");
  return d != nullptr ? static_cast<std::uint32_t>(std::atoi(d)) : 77u;
}

/// "/onlinesurg_test_<pid>_<n>/<name>": no two test processes (ctest -j) share a topic.
inline std::string unique_topic(const std::string& name) {
  static std::atomic<int> counter{0};
  return "/onlinesurg_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "/" +
         name;
}

/// Polls `done` every millisecond until true or `timeout`; returns its last value.
inline bool wait_until(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace onlinesurg::adapters_dds::testing

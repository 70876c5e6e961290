#pragma once
/// The guidance module as a DDS process (issue 12, "Processes"; dissertation Sec. 4.4, 5.2.4):
/// path + tool pose in, haptic servo_cf out at 1 kHz. The loop of `onlinesurg node guide`.
///
/// Inputs: the tool pose (geometry_msgs/PoseStamped on `tool_topic`, m; e.g. /PSM1/measured_cp
/// of an arm, or a tracking node's output) is the blade measurement of control::HapticGuide (the
/// vision input, any rate: each new sample is one measurement, the guide's Kalman predictor
/// bridges the gaps); the master's /<MTM>/measured_cp (DdsHaptic) is the stylus position. Output:
/// /<MTM>/servo_cf, the guide's force (4.43) as [f_x, f_y, 0; 0, 0, 0] N in the stylus frame,
/// once per tick.
///
/// Geometry: the cut plane is the x–y plane of both frames (the arm's base frame for the tool,
/// the master's for the stylus); guidance engages on the first tick that has both a tool pose and
/// a master reading, with the blade at the path's start point c(0) along its tangent: the tool
/// position at that moment is mapped onto c(0) (a translation in the plane, kept for the run).
///
/// Safety: the master's measured_cp older than `input_timeout` (the device server stopped
/// answering) is a lost link: from that tick on, every tick sends a zero wrench (DdsHaptic::
/// release, not subject to the guard) until readings come back, and the loss is counted and
/// reported through the event callback. A tool pose that stops arriving is the guide's own
/// business (stale vision: the blade stops, the fixture fades, HapticGuideOptions::stale_after).
///
/// Timing: the loop sleeps until each tick's due time (steady clock, no catch-up burst after an
/// overrun) and measures the interval between ticks (GuidanceResult). Per tick it allocates
/// nothing after the first (the guide is allocation free; the DDS write reuses its message).
/// Thread safety: run() blocks the calling thread; one run at a time per node.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "onlinesurg/adapters/dds/haptic.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/path.hpp"

namespace onlinesurg::adapters_dds {

struct GuidanceOptions {
  /// default "/PSM1/measured_cp"; ROS 2 topic of the tool pose (PoseStamped, m)
  std::string tool_topic = "/PSM1/measured_cp";
  /// default "MTMR"; the master's namespace (dVRK names)
  std::string master = "MTMR";
  /// default 20 ms; a master reading older than this is a lost link (zero force), > 0, ≤ 1 s.
  /// 20 ms is 20 haptic ticks and 4 periods of a 200 Hz device server: a late sample is not a
  /// loss, and the zero force follows a dead server within the 50 ms of issue 12
  std::chrono::microseconds input_timeout{20'000};
  /// default 0 = until the stop predicate says so; run time, ≥ 0
  std::chrono::microseconds duration{0};
  /// default Sec. 4.4's gains at 1 kHz; guide.rate_hz is the loop rate, Hz, in (0, 10000]
  control::HapticGuideOptions guide{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What happened during a run.
struct GuidanceResult {
  double ran_s = 0.0;               ///< wall time of the loop, s
  std::uint64_t ticks = 0;          ///< loop iterations (each sent one wrench)
  double rate_hz = 0.0;             ///< (ticks − 1) / (last tick − first tick), Hz
  double max_gap_ms = 0.0;          ///< longest interval between two ticks, ms
  double max_gap_at_s = 0.0;        ///< when the longest interval ended, s since the start
  double p99_gap_ms = 0.0;          ///< 99th percentile of the intervals (0.05 ms bins), ms
  std::uint64_t late_ticks = 0;     ///< intervals over twice the period
  std::uint64_t force_sent = 0;     ///< guide wrenches the master's guard accepted and sent
  std::uint64_t force_refused = 0;  ///< guide wrenches refused by the guard (then zero is sent)
  /// zero wrenches sent because the master's link was not ok (lost, or not up yet)
  std::uint64_t zero_sent = 0;
  std::uint64_t tool_samples = 0;    ///< tool poses received (vision measurements)
  std::uint64_t disconnections = 0;  ///< times the master's link was lost
  std::uint64_t reconnections = 0;   ///< times it came back (the first connection not counted)
  /// seconds from the start to the first loss (the tick that sent the first zero), −1 if none
  double first_disconnect_s = -1.0;
  bool engaged = false;            ///< guidance engaged (tool pose and master reading both seen)
  bool link_ok_at_end = false;     ///< the master read kOk on the last tick
  double max_force_n = 0.0;        ///< largest ‖f‖ of a wrench sent, N
  double path_length_mm = 0.0;     ///< the path guided along
  double final_abscissa_mm = 0.0;  ///< the guide's virtual target at the end, mm along the path
};

/// A change of the master's link, reported from the loop's thread as it happens.
struct GuidanceEvent {
  bool link_ok = false;  ///< false: lost (zero force from this tick on), true: back
  double time_s = 0.0;   ///< since the start of the run, s
};

class GuidanceNode {
 public:
  using EventCallback = std::function<void(const GuidanceEvent&)>;
  /// Subscribes the tool pose and the master. `path` must outlive the node. Throws
  /// InvalidArgument for invalid options, IoError when Cyclone cannot create the endpoints.
  GuidanceNode(const Participant& participant, const control::PlanarPath& path,
               const GuidanceOptions& options = {});
  ~GuidanceNode();
  GuidanceNode(const GuidanceNode&) = delete;
  GuidanceNode& operator=(const GuidanceNode&) = delete;

  /// Runs the loop until options.duration has passed (if set) or `stop` returns true (polled
  /// every tick; may be empty), then sends one zero wrench (the node lets go when it ends).
  GuidanceResult run(const std::function<bool()>& stop = {}, const EventCallback& on_event = {});
  /// The master as the node sees it (counters, matched readers).
  [[nodiscard]] const DdsHaptic& master() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds

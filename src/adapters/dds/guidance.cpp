#include "onlinesurg/adapters/dds/guidance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <mutex>
#include <optional>
#include <thread>

#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using adapters::CommandStatus;
using adapters::SteadyClock;
using adapters::TimePoint;

constexpr double kMaxRateHz = 10000.0;
constexpr double kGapBinMs = 0.05;
constexpr std::size_t kGapBins = 4000;  // 0 … 200 ms; longer gaps go in the last bin

double seconds(SteadyClock::duration d) { return std::chrono::duration<double>(d).count(); }

/// Intervals between ticks: maximum, count over a threshold and a histogram for the percentile,
/// in fixed storage (nothing allocated in the loop).
class GapStats {
 public:
  void add(double gap_ms, double late_ms, double at_s) {
    if (gap_ms > max_ms_) {
      max_ms_ = gap_ms;
      max_at_s_ = at_s;
    }
    if (gap_ms > late_ms) ++late_;
    const auto bin = static_cast<std::size_t>(std::max(0.0, gap_ms) / kGapBinMs);
    ++bins_[std::min(bin, kGapBins - 1)];
    ++count_;
  }
  [[nodiscard]] double max_ms() const { return max_ms_; }
  [[nodiscard]] double max_at_s() const { return max_at_s_; }
  [[nodiscard]] std::uint64_t late() const { return late_; }
  /// Upper edge of the bin holding the q-quantile.
  [[nodiscard]] double quantile_ms(double q) const {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kGapBins; ++i) {
      seen += bins_[i];
      if (seen >= rank) return static_cast<double>(i + 1) * kGapBinMs;
    }
    return max_ms_;
  }

 private:
  std::array<std::uint64_t, kGapBins> bins_{};
  std::uint64_t count_ = 0;
  std::uint64_t late_ = 0;
  double max_ms_ = 0.0;
  double max_at_s_ = 0.0;
};

}  // namespace

bool GuidanceOptions::is_valid(std::string* why) const {
  try {
    (void)dds_topic_name(tool_topic);
  } catch (const InvalidArgument& e) {
    return invalid(why, std::string("tool_topic: ") + e.what());
  }
  DdsHapticOptions m;
  m.name = master;
  if (!m.is_valid(why)) return false;
  if (!(input_timeout > std::chrono::microseconds(0) && input_timeout <= std::chrono::seconds(1)))
    return invalid(why, "input_timeout must be in (0, 1] s");
  if (duration < std::chrono::microseconds(0)) return invalid(why, "duration must be >= 0");
  if (!(guide.rate_hz > 0.0 && guide.rate_hz <= kMaxRateHz))
    return invalid(why, detail::concat("guide.rate_hz must be in (0, ", kMaxRateHz, "]"));
  return guide.is_valid(why);
}

struct GuidanceNode::Impl {
  Impl(const control::PlanarPath& p, const GuidanceOptions& o)
      : path(p), options(o), guide(p, o.guide) {}

  const control::PlanarPath& path;
  GuidanceOptions options;
  control::HapticGuide guide;
  std::mutex tool_mutex;  // guards tool_xy_mm and tool_sequence (listener thread vs loop)
  Eigen::Vector2d tool_xy_mm = Eigen::Vector2d::Zero();
  std::uint64_t tool_sequence = 0;
  std::unique_ptr<DdsHaptic> master;
  std::unique_ptr<Subscriber<PoseStamped>> tool_sub;  // last: destroyed first

  // State of one run.
  std::uint64_t used_sequence = 0;
  Eigen::Vector2d plane_offset = Eigen::Vector2d::Zero();  // tool xy (mm) + this = path frame
  bool link_ok = false;
  bool ever_connected = false;
  GuidanceResult result;
  GapStats gaps;

  void on_tool(const PoseStamped& m) {
    const Eigen::Vector2d xy = pose_from_ros(m.pose).translation().head<2>();
    const std::scoped_lock lock(tool_mutex);
    tool_xy_mm = xy;
    ++tool_sequence;
  }

  /// The newest tool position if it is new since the last tick.
  std::optional<Eigen::Vector2d> new_tool_sample() {
    const std::scoped_lock lock(tool_mutex);
    if (tool_sequence == used_sequence) return std::nullopt;
    used_sequence = tool_sequence;
    return tool_xy_mm;
  }

  /// The first reading connects (reported, not counted); later changes are counted.
  void link_changed(bool ok, double t, const EventCallback& on_event) {
    link_ok = ok;
    if (ok) {
      if (ever_connected) ++result.reconnections;
      ever_connected = true;
    } else {
      ++result.disconnections;
      if (result.first_disconnect_s < 0.0) result.first_disconnect_s = t;
    }
    if (on_event) on_event({ok, t});
  }

  /// One tick: read the master, step the guide, send the wrench (or zero on a lost link).
  void tick(TimePoint now, double t, const EventCallback& on_event) {
    const adapters::Sample<Eigen::Isometry3d> cp = master->measured_cp();
    const bool ok = cp.ok() && now - cp.stamp <= options.input_timeout;
    if (ok != link_ok) link_changed(ok, t, on_event);
    const std::optional<Eigen::Vector2d> tool = new_tool_sample();
    if (tool) ++result.tool_samples;
    if (!ok) {
      (void)master->release();
      ++result.zero_sent;
      return;
    }
    const Eigen::Vector2d device = cp.value.translation().head<2>();
    if (!result.engaged && tool) {
      const control::PathPoint start = path.evaluate(0.0);
      plane_offset = start.position - *tool;
      guide.engage(start.position, start.tangent_angle(), device);
      result.engaged = true;
    }
    control::HapticInput input;
    input.device_position = device;
    input.has_vision = result.engaged && tool.has_value();
    if (input.has_vision) input.vision_blade = *tool + plane_offset;
    const control::HapticOutput out = guide.step(input);
    Vector6d wrench = Vector6d::Zero();
    wrench.head<2>() = out.force;
    if (master->servo_cf({wrench, now}) == CommandStatus::kAccepted) {
      ++result.force_sent;
      result.max_force_n = std::max(result.max_force_n, out.force.norm());
    } else {
      ++result.force_refused;
      (void)master->release();
    }
  }
};

GuidanceNode::GuidanceNode(const Participant& participant, const control::PlanarPath& path,
                           const GuidanceOptions& options)
    : impl_(std::make_unique<Impl>(path, (check_options(options, "GuidanceOptions"), options))) {
  Impl& s = *impl_;
  DdsHapticOptions m;
  m.name = options.master;
  // The guard's link check at the node's own timeout: a wrench never goes to a master that
  // stopped answering (the node sends zero instead).
  m.safety.stale_after = std::chrono::duration_cast<adapters::Duration>(options.input_timeout);
  m.safety.disconnect_after = std::max(m.safety.disconnect_after, m.safety.stale_after);
  s.master = std::make_unique<DdsHaptic>(participant, m);
  s.tool_sub = std::make_unique<Subscriber<PoseStamped>>(
      participant, options.tool_topic, [&s](const PoseStamped& p) { s.on_tool(p); });
}

GuidanceNode::~GuidanceNode() { impl_->tool_sub.reset(); }

const DdsHaptic& GuidanceNode::master() const { return *impl_->master; }

GuidanceResult GuidanceNode::run(const std::function<bool()>& stop, const EventCallback& on_event) {
  Impl& s = *impl_;
  s.result = GuidanceResult{};
  s.result.path_length_mm = s.path.length();
  s.gaps = GapStats{};
  s.link_ok = s.ever_connected = false;
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(1.0 / s.options.guide.rate_hz));
  const double period_ms = 1e3 / s.options.guide.rate_hz;
  const TimePoint start = SteadyClock::now();
  TimePoint next = start;
  TimePoint previous{};
  while (!(stop && stop()) &&
         (s.options.duration.count() == 0 || SteadyClock::now() - start < s.options.duration)) {
    const TimePoint now = SteadyClock::now();
    if (s.result.ticks > 0)
      s.gaps.add(1e3 * seconds(now - previous), 2.0 * period_ms, seconds(now - start));
    previous = now;
    s.tick(now, seconds(now - start), on_event);
    ++s.result.ticks;
    next += period;
    if (next < SteadyClock::now()) next = SteadyClock::now();  // overrun: no catch-up burst
    std::this_thread::sleep_until(next);
  }
  (void)s.master->release();  // the node lets go when it ends
  GuidanceResult& r = s.result;
  r.ran_s = seconds(SteadyClock::now() - start);
  const double span_s = seconds(previous - start);
  r.rate_hz = r.ticks > 1 && span_s > 0.0 ? static_cast<double>(r.ticks - 1) / span_s : 0.0;
  r.max_gap_ms = s.gaps.max_ms();
  r.max_gap_at_s = s.gaps.max_at_s();
  r.p99_gap_ms = s.gaps.quantile_ms(0.99);
  r.late_ticks = s.gaps.late();
  r.link_ok_at_end = s.link_ok;
  r.final_abscissa_mm = s.guide.abscissa();
  return r;
}

}  // namespace onlinesurg::adapters_dds

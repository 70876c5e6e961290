// Streams through onlinesurg::adapters_dds between two processes, at the rates a dVRK system
// runs them:
//   joints  sensor_msgs/JointState of a PSM (6 named joints, position, velocity, effort) on
//           <prefix>/measured_js at the arm's 1.5 kHz, reliable QoS (ROS 2's default);
//   stereo  a stereo camera's pairs on two sensor_msgs/Image topics, <prefix>/left/image_raw and
//           <prefix>/right/image_raw (one stamp per pair, as ROS 2 stereo drivers publish them),
//           60 Hz, sensor-data QoS (best effort; the transport's default for Image).
// `stream_bench sub` records the arrival of every sample in its callback; `stream_bench pub`
// publishes on an absolute schedule (0.5 s of warm-up first, not measured) and prints what it
// sent. ROS 2 headers carry no sequence number, so it travels in the payload (JointState:
// position[0]; Image: the first 8 bytes of the pixels); the stamp is the publisher's
// CLOCK_MONOTONIC at the publish call, the clock the subscriber on the same machine reads too
// (one-way latency publish -> callback). Run by bench/onlinesurg_bench/adapters_dds.py with a
// loopback-only CYCLONEDDS_URI.
//
// usage: bench_adapters_dds_stream pub|sub --kind joints|stereo [--seconds S=10]
//            [--rate HZ (joints 1500, stereo 60)] [--width W=250] [--height H=250]
//            [--encoding mono8|bgr8|rgb8 = mono8] [--domain D=78] [--prefix /P=/onlinesurg_bench]
// Both sides take the same options. The subscriber prints its JSON on SIGTERM / SIGINT, when
// every expected sample has arrived, 5 s after the last sample, or --seconds + 60 s after start.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"

namespace dds = onlinesurg::adapters_dds;
using onlinesurg_bench_dds::Clock;
using onlinesurg_bench_dds::g_stop;
using onlinesurg_bench_dds::now_ns;
using onlinesurg_bench_dds::print_stats;

namespace {

struct Args {
  std::string role;  // pub | sub
  std::string kind;  // joints | stereo
  double seconds = 10;
  double rate_hz = 0;  // 0 until parsed: the kind's rate
  int width = 250;
  int height = 250;
  dds::PixelEncoding encoding = dds::PixelEncoding::kMono8;
  std::uint32_t domain = 78;
  std::string prefix = "/onlinesurg_bench";

  [[nodiscard]] bool stereo() const { return kind == "stereo"; }
  [[nodiscard]] int sides() const { return stereo() ? 2 : 1; }
  [[nodiscard]] std::size_t warmup() const { return static_cast<std::size_t>(0.5 * rate_hz + 0.5); }
  [[nodiscard]] std::size_t count() const {
    return static_cast<std::size_t>(seconds * rate_hz + 0.5);
  }
  [[nodiscard]] std::size_t total() const { return warmup() + count(); }
  [[nodiscard]] int channels() const { return encoding == dds::PixelEncoding::kMono8 ? 1 : 3; }
};

void set_option(Args& a, const std::string& key, const char* value) {
  if (key == "--kind") {
    a.kind = value;
  } else if (key == "--seconds") {
    a.seconds = std::atof(value);
  } else if (key == "--rate") {
    a.rate_hz = std::atof(value);
  } else if (key == "--width") {
    a.width = std::atoi(value);
  } else if (key == "--height") {
    a.height = std::atoi(value);
  } else if (key == "--encoding") {
    const auto e = dds::parse_encoding(value);
    if (!e) throw std::invalid_argument(std::string("unsupported encoding ") + value);
    a.encoding = *e;
  } else if (key == "--domain") {
    a.domain = static_cast<std::uint32_t>(std::atoi(value));
  } else if (key == "--prefix") {
    a.prefix = value;
  } else {
    throw std::invalid_argument("unknown option " + key);
  }
}

Args parse(int argc, char** argv) {
  Args a;
  if (argc < 2) throw std::invalid_argument("usage: pub|sub --kind joints|stereo [options]");
  a.role = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) set_option(a, argv[i], argv[i + 1]);
  if (a.rate_hz == 0) a.rate_hz = a.stereo() ? 60 : 1500;
  if ((a.role != "pub" && a.role != "sub") || (a.kind != "joints" && a.kind != "stereo"))
    throw std::invalid_argument("role must be pub or sub, --kind joints or stereo");
  if (!(a.seconds > 0) || !(a.rate_hz > 0) || a.width < 1 || a.height < 1 ||
      std::int64_t{a.width} * a.height < 8)
    throw std::invalid_argument("seconds and rate must be positive, images at least 8 pixels");
  return a;
}

std::vector<std::string> image_topics(const Args& a) {
  return {a.prefix + "/left/image_raw", a.prefix + "/right/image_raw"};
}

// ------------------------------------------------------------------------------- publisher --
struct Sent {
  std::size_t sent = 0;  // measured samples (pairs) sent
  std::size_t failed = 0;
  std::size_t late = 0;  // measured sends more than 100 us behind the schedule
  std::int64_t first_ns = 0;
  std::int64_t last_ns = 0;
  std::vector<double> publish_us;  // duration of the publish call(s) of each measured sample
};

/// Calls send(seq, stamp_ns) for the warm-up and measured samples on an absolute schedule.
template <typename Send>
Sent publish_at_rate(const Args& args, Send&& send) {
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1 / args.rate_hz));
  Sent s;
  s.publish_us.reserve(args.count());
  auto next = Clock::now();
  for (std::size_t i = 0; i < args.total() && !g_stop; ++i, next += period) {
    std::this_thread::sleep_until(next);
    const bool measured = i >= args.warmup();
    if (measured && Clock::now() - next > std::chrono::microseconds(100)) ++s.late;
    const std::int64_t t = now_ns();
    const bool ok = send(i, t);
    if (!ok) ++s.failed;
    if (!measured) continue;
    s.publish_us.push_back(1e-3 * static_cast<double>(now_ns() - t));
    if (s.sent++ == 0) s.first_ns = t;
    s.last_ns = t;
  }
  return s;
}

/// Waits up to 15 s until every publisher has a matched reader.
template <typename Publisher>
bool wait_for_readers(const std::vector<Publisher*>& publishers) {
  const auto deadline = Clock::now() + std::chrono::seconds(15);
  auto matched = [&] {
    return std::all_of(publishers.begin(), publishers.end(),
                       [](auto* p) { return p->matched_readers() > 0; });
  };
  while (!matched() && Clock::now() < deadline && !g_stop)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return matched();
}

void print_sent(const Args& args, const Sent& s) {
  const double span_s = 1e-9 * static_cast<double>(s.last_ns - s.first_ns);
  std::printf("{\n  \"kind\": \"%s\",\n  \"rate_hz\": %.1f,\n  \"seconds\": %.1f,\n",
              args.kind.c_str(), args.rate_hz, args.seconds);
  std::printf("  \"warmup\": %zu,\n  \"sent\": %zu,\n  \"failed_writes\": %zu,\n", args.warmup(),
              s.sent, s.failed);
  std::printf("  \"late_sends\": %zu,\n  \"send_rate_hz\": %.3f,\n", s.late,
              s.sent > 1 && span_s > 0 ? static_cast<double>(s.sent - 1) / span_s : 0.0);
  print_stats("publish_us", s.publish_us, false);
  std::printf("}\n");
}

dds::JointState psm_joint_state() {
  dds::JointState m;
  m.name = {"outer_yaw",  "outer_pitch",       "outer_insertion",
            "outer_roll", "outer_wrist_pitch", "outer_wrist_yaw"};
  m.position = Eigen::VectorXd::LinSpaced(6, 0.1, 0.6);
  m.velocity = Eigen::VectorXd::Constant(6, 0.01);
  m.effort = Eigen::VectorXd::Constant(6, 0.2);
  return m;
}

int publish_joints(const Args& args, const dds::Participant& participant) {
  dds::Publisher<dds::JointState> out(participant, args.prefix + "/measured_js");
  if (!wait_for_readers<dds::Publisher<dds::JointState>>({&out})) {
    std::fprintf(stderr, "pub: no subscriber matched within 15 s\n");
    return 1;
  }
  dds::JointState m = psm_joint_state();
  const Sent s = publish_at_rate(args, [&](std::size_t seq, std::int64_t t_ns) {
    m.header.stamp = onlinesurg_bench_dds::stamp_of(t_ns);
    m.position[0] = static_cast<double>(seq);
    return out.publish(m);
  });
  print_sent(args, s);
  return 0;
}

int publish_stereo(const Args& args, const dds::Participant& participant) {
  const auto topics = image_topics(args);
  dds::Publisher<dds::Image> left(participant, topics[0]);
  dds::Publisher<dds::Image> right(participant, topics[1]);
  if (!wait_for_readers<dds::Publisher<dds::Image>>({&left, &right})) {
    std::fprintf(stderr, "pub: no subscriber matched both image topics within 15 s\n");
    return 1;
  }
  std::array<dds::Image, 2> images;
  for (auto& im : images) {
    im.encoding = args.encoding;
    im.image.create(args.height, args.width, CV_8UC(args.channels()));
    cv::randu(im.image, 0, 256);  // texture; DDS does not compress, any content costs the same
  }
  images[0].header.frame_id = "left_camera_optical_frame";
  images[1].header.frame_id = "right_camera_optical_frame";
  const Sent s = publish_at_rate(args, [&](std::size_t seq, std::int64_t t_ns) {
    const auto n = static_cast<std::uint64_t>(seq);
    bool ok = true;
    for (int side = 0; side < 2; ++side) {
      images[side].header.stamp = onlinesurg_bench_dds::stamp_of(t_ns);
      std::memcpy(images[side].image.data, &n, sizeof n);
      ok = (side == 0 ? left : right).publish(images[side]) && ok;
    }
    return ok;
  });
  print_sent(args, s);
  return 0;
}

// ------------------------------------------------------------------------------ subscriber --
/// Arrivals by sequence number, recorded from the listener threads.
class Recorder {
 public:
  explicit Recorder(const Args& args) : args_(args), arrivals_(args.total()) {}

  /// One sample of `side` (0; stereo: 0 left, 1 right) with sequence number `seq`.
  void record(int side, double seq, std::int64_t stamp_ns) {
    const std::int64_t t = now_ns();
    std::lock_guard lock(mutex_);
    last_arrival_ns_ = t;
    if (!(seq >= 0 && seq < static_cast<double>(arrivals_.size()))) {
      ++unexpected_;
      return;
    }
    const auto i = static_cast<std::size_t>(seq);
    Arrival& a = arrivals_[i];
    if (a.at_ns[side] >= 0) {
      ++duplicates_;
      return;
    }
    if (a.stamp_ns >= 0 && a.stamp_ns != stamp_ns) ++stamp_mismatch_;
    a.stamp_ns = stamp_ns;
    a.at_ns[side] = t;
    if (static_cast<std::int64_t>(i) < last_seq_[side]) ++out_of_order_;
    last_seq_[side] = std::max(last_seq_[side], static_cast<std::int64_t>(i));
    if (complete(a)) ++complete_;
  }

  /// Every expected sample arrived, or none came for 5 s after the first.
  [[nodiscard]] bool finished() const {
    std::lock_guard lock(mutex_);
    return complete_ == arrivals_.size() ||
           (last_arrival_ns_ > 0 && now_ns() - last_arrival_ns_ > 5'000'000'000);
  }

  void print(const std::vector<dds::SubscriberStats>& stats) const;

 private:
  struct Arrival {
    std::int64_t stamp_ns = -1;
    std::array<std::int64_t, 2> at_ns{-1, -1};
  };
  [[nodiscard]] bool complete(const Arrival& a) const {
    return a.at_ns[0] >= 0 && (args_.sides() == 1 || a.at_ns[1] >= 0);
  }
  void print_losses() const;
  void print_latencies() const;

  Args args_;
  mutable std::mutex mutex_;
  std::vector<Arrival> arrivals_;
  std::size_t complete_ = 0;
  std::size_t unexpected_ = 0;
  std::size_t duplicates_ = 0;
  std::size_t out_of_order_ = 0;
  std::size_t stamp_mismatch_ = 0;
  std::array<std::int64_t, 2> last_seq_{-1, -1};
  std::int64_t last_arrival_ns_ = 0;
};

/// Lost measured samples, the runs of consecutive lost ones (sequence gaps), per side.
void Recorder::print_losses() const {
  std::size_t lost = 0;
  std::size_t gaps = 0;
  std::size_t run = 0;
  std::size_t largest = 0;
  std::size_t warmup_lost = 0;
  std::array<std::size_t, 2> side_lost{0, 0};
  for (std::size_t i = 0; i < arrivals_.size(); ++i) {
    const bool ok = complete(arrivals_[i]);
    if (i < args_.warmup()) {
      warmup_lost += ok ? 0 : 1;
      continue;
    }
    for (int side = 0; side < args_.sides(); ++side)
      side_lost[side] += arrivals_[i].at_ns[side] < 0 ? 1 : 0;
    run = ok ? 0 : run + 1;
    if (run == 1) ++gaps;
    largest = std::max(largest, run);
    lost += ok ? 0 : 1;
  }
  std::printf("  \"expected\": %zu,\n  \"received\": %zu,\n  \"lost\": %zu,\n", args_.count(),
              args_.count() - lost, lost);
  std::printf("  \"gaps\": %zu,\n  \"largest_gap\": %zu,\n  \"warmup_lost\": %zu,\n", gaps, largest,
              warmup_lost);
  if (args_.stereo())
    std::printf("  \"lost_left\": %zu,\n  \"lost_right\": %zu,\n", side_lost[0], side_lost[1]);
  std::printf("  \"duplicates\": %zu,\n  \"out_of_order\": %zu,\n  \"unexpected\": %zu,\n",
              duplicates_, out_of_order_, unexpected_);
  std::printf("  \"stamp_mismatch\": %zu,\n", stamp_mismatch_);
}

/// Latency (us) of each side and of the whole sample (the later side), the delivered rate and
/// the gaps between deliveries (ms), over the measured samples that arrived whole.
void Recorder::print_latencies() const {
  std::array<std::vector<double>, 2> side_us;
  std::vector<double> whole_us;
  std::vector<std::int64_t> delivered_ns;
  for (std::size_t i = args_.warmup(); i < arrivals_.size(); ++i) {
    const Arrival& a = arrivals_[i];
    for (int side = 0; side < args_.sides(); ++side)
      if (a.at_ns[side] >= 0)
        side_us[side].push_back(1e-3 * static_cast<double>(a.at_ns[side] - a.stamp_ns));
    if (!complete(a)) continue;
    const std::int64_t at = std::max(a.at_ns[0], args_.sides() == 2 ? a.at_ns[1] : a.at_ns[0]);
    whole_us.push_back(1e-3 * static_cast<double>(at - a.stamp_ns));
    delivered_ns.push_back(at);
  }
  std::sort(delivered_ns.begin(), delivered_ns.end());
  std::vector<double> gaps_ms;
  for (std::size_t i = 1; i < delivered_ns.size(); ++i)
    gaps_ms.push_back(1e-6 * static_cast<double>(delivered_ns[i] - delivered_ns[i - 1]));
  const double span_s = delivered_ns.size() > 1
                            ? 1e-9 * static_cast<double>(delivered_ns.back() - delivered_ns[0])
                            : 0.0;
  std::printf("  \"delivered_rate_hz\": %.3f,\n",
              span_s > 0 ? static_cast<double>(delivered_ns.size() - 1) / span_s : 0.0);
  print_stats("interarrival_ms", gaps_ms, true);
  if (args_.stereo()) {
    print_stats("left_latency_us", side_us[0], true);
    print_stats("right_latency_us", side_us[1], true);
  }
  print_stats("latency_us", whole_us, false);
}

void Recorder::print(const std::vector<dds::SubscriberStats>& stats) const {
  std::lock_guard lock(mutex_);
  std::uint64_t refused = 0;
  std::uint64_t exceptions = 0;
  for (const auto& s : stats) {
    refused += s.refused;
    exceptions += s.callback_exceptions;
  }
  std::printf("{\n  \"kind\": \"%s\",\n  \"rate_hz\": %.1f,\n  \"seconds\": %.1f,\n",
              args_.kind.c_str(), args_.rate_hz, args_.seconds);
  if (args_.stereo())
    std::printf("  \"width\": %d,\n  \"height\": %d,\n  \"encoding\": \"%s\",\n", args_.width,
                args_.height, std::string(dds::to_string(args_.encoding)).c_str());
  std::printf("  \"warmup\": %zu,\n  \"refused\": %llu,\n  \"callback_exceptions\": %llu,\n",
              args_.warmup(), static_cast<unsigned long long>(refused),
              static_cast<unsigned long long>(exceptions));
  print_losses();
  print_latencies();
  std::printf("}\n");
}

void wait_until_done(const Args& args, const Recorder& recorder) {
  const auto end = Clock::now() + std::chrono::duration<double>(args.seconds + 60);
  while (!g_stop && Clock::now() < end && !recorder.finished())
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

int subscribe_joints(const Args& args, const dds::Participant& participant) {
  Recorder recorder(args);
  dds::Subscriber<dds::JointState> in(
      participant, args.prefix + "/measured_js", [&](const dds::JointState& m) {
        const double seq = m.position.size() > 0 ? m.position[0] : -1.0;
        recorder.record(0, seq, onlinesurg_bench_dds::ns_of(m.header.stamp));
      });
  wait_until_done(args, recorder);
  recorder.print({in.stats()});
  return 0;
}

int subscribe_stereo(const Args& args, const dds::Participant& participant) {
  Recorder recorder(args);
  auto on_image = [&recorder](int side) {
    return [&recorder, side](const dds::Image& m) {
      std::uint64_t n = 0;
      const bool whole = m.image.isContinuous() && m.image.total() * m.image.elemSize() >= 8;
      if (whole) std::memcpy(&n, m.image.data, sizeof n);
      recorder.record(side, whole ? static_cast<double>(n) : -1.0,
                      onlinesurg_bench_dds::ns_of(m.header.stamp));
    };
  };
  const auto topics = image_topics(args);
  dds::Subscriber<dds::Image> left(participant, topics[0], on_image(0));
  dds::Subscriber<dds::Image> right(participant, topics[1], on_image(1));
  wait_until_done(args, recorder);
  recorder.print({left.stats(), right.stats()});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return onlinesurg_bench_dds::run_main("bench_adapters_dds_stream", [&] {
    const Args args = parse(argc, argv);
    const dds::Participant participant(args.domain);
    if (args.role == "pub")
      return args.stereo() ? publish_stereo(args, participant) : publish_joints(args, participant);
    return args.stereo() ? subscribe_stereo(args, participant)
                         : subscribe_joints(args, participant);
  });
}

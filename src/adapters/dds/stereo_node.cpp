#include "onlinesurg/adapters/dds/stereo_node.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <optional>

#include "onlinesurg/core/error.hpp"
#include "periodic.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using Clock = std::chrono::steady_clock;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void check_topic(const std::string& topic, const char* field) {
  try {
    (void)dds_topic_name(topic);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(field) + ": " + e.what());
  }
}

/// A frame waiting for its partner.
struct Waiting {
  Image frame;
  double stamp_s = 0.0;
};

struct Pair {
  Image left, right;
};

}  // namespace

bool StereoNodeOptions::is_valid(std::string* why) const {
  try {
    check_topic(left_topic, "left_topic");
    check_topic(right_topic, "right_topic");
    check_topic(disparity_topic, "disparity_topic");
    check_topic(points_topic, "points_topic");
  } catch (const InvalidArgument& e) {
    return invalid(why, e.what());
  }
  if (left_topic == right_topic) return invalid(why, "left_topic and right_topic must differ");
  if (!(max_pair_skew >= std::chrono::microseconds(0) && max_pair_skew <= std::chrono::seconds(1)))
    return invalid(why, "max_pair_skew must be in [0, 1] s");
  if (duration < std::chrono::microseconds(0)) return invalid(why, "duration must be >= 0");
  std::string inner;
  if (!matcher.is_valid(&inner)) return invalid(why, "matcher: " + inner);
  if (!limits.is_valid(&inner)) return invalid(why, "limits: " + inner);
  return true;
}

cv::Mat points_from_disparity(const camera::StereoRig& rig, cv::Mat& disparity) {
  check_argument(disparity.type() == CV_32FC1 && disparity.cols == rig.left.width() &&
                     disparity.rows == rig.left.height(),
                 "points_from_disparity: the disparity must be CV_32FC1 of the rig's ",
                 rig.left.width(), "x", rig.left.height(), ", got ", disparity.cols, "x",
                 disparity.rows, " of type ", disparity.type());
  const camera::Intrinsics& K = rig.left.intrinsics();
  const double offset_px = K.cx - rig.right.intrinsics().cx;  // stereo_msgs/DisparityImage's
  const double b_mm = rig.baseline();
  cv::Mat points(disparity.size(), CV_32FC3, cv::Scalar::all(kNaN));
  for (int v = 0; v < disparity.rows; ++v) {
    auto* d_row = disparity.ptr<float>(v);
    auto* p_row = points.ptr<cv::Vec3f>(v);
    const double y_n = (v - K.cy) / K.fy;
    for (int u = 0; u < disparity.cols; ++u) {
      const double d = static_cast<double>(d_row[u]) - offset_px;
      if (!(d > 0.0) || !std::isfinite(d)) {  // NaN fails d > 0 too
        d_row[u] = kNaN;
        continue;
      }
      d_row[u] = static_cast<float>(d);
      const double z_m = 1e-3 * camera::depth_from_disparity(K.fx, b_mm, d);  // (2.10)
      const double x_n = (u - K.cx - K.skew * y_n) / K.fx;
      p_row[u] = cv::Vec3f(static_cast<float>(x_n * z_m), static_cast<float>(y_n * z_m),
                           static_cast<float>(z_m));
    }
  }
  return points;
}

struct StereoNode::Impl {
  camera::StereoRig rig;
  StereoNodeOptions options;
  double skew_s = 0.0;
  std::atomic<std::uint64_t> left_received{0}, right_received{0}, wrong_size{0};
  std::mutex mutex;  // guards the waiting frames, the newest pair and the pairing counts
  std::condition_variable pair_arrived;
  std::deque<Waiting> left_wait, right_wait;
  std::optional<Pair> newest;  // not yet taken by the loop
  std::uint64_t unpaired = 0, encoding_mismatch = 0, formed = 0, overwritten = 0;
  std::unique_ptr<Publisher<FloatImage>> disparity_pub;
  std::unique_ptr<Publisher<PointCloud2>> points_pub;
  std::unique_ptr<Subscriber<Image>> left_sub, right_sub;  // last: destroyed first
  StereoNodeResult result;
  double match_seconds = 0.0;

  Impl(const camera::StereoRig& r, const StereoNodeOptions& o)
      : rig(r), options(o), skew_s(std::chrono::duration<double>(o.max_pair_skew).count()) {}

  /// Pairs `m` with the nearest waiting frame of the other side, or lets it wait.
  void on_frame(bool is_left, const Image& m) {
    ++(is_left ? left_received : right_received);
    if (m.image.cols != rig.left.width() || m.image.rows != rig.left.height()) {
      ++wrong_size;
      return;
    }
    const double stamp_s = m.header.stamp.seconds();
    bool notify = false;
    {
      const std::scoped_lock lock(mutex);
      std::deque<Waiting>& others = is_left ? right_wait : left_wait;
      auto best = others.end();
      double best_skew = std::numeric_limits<double>::infinity();
      for (auto it = others.begin(); it != others.end(); ++it) {
        const double d = std::abs(it->stamp_s - stamp_s);
        if (d <= skew_s && d < best_skew) {
          best_skew = d;
          best = it;
        }
      }
      if (best == others.end()) {
        std::deque<Waiting>& own = is_left ? left_wait : right_wait;
        own.push_back({m, stamp_s});
        if (own.size() > kPairWait) {
          own.pop_front();
          ++unpaired;
        }
        return;
      }
      Image partner = std::move(best->frame);
      others.erase(best);
      if (partner.encoding != m.encoding) {
        ++encoding_mismatch;
        return;
      }
      if (newest) ++overwritten;
      newest = is_left ? Pair{m, std::move(partner)} : Pair{std::move(partner), m};
      ++formed;
      notify = true;
    }
    if (notify) pair_arrived.notify_one();
  }

  /// The newest pair if one was formed since the last call, waiting up to 10 ms for it.
  std::optional<Pair> next_pair() {
    std::unique_lock lock(mutex);
    pair_arrived.wait_for(lock, std::chrono::milliseconds(10), [&] { return newest.has_value(); });
    std::optional<Pair> out = std::move(newest);
    newest.reset();
    return out;
  }

  void process(const Pair& pair) {
    const auto start = Clock::now();
    stereo::StereoInput input{pair.left.image, pair.right.image, {}};
    if (options.undistort) input = stereo::undistort_pair(rig, input);
    stereo::StereoResult matched = stereo::compute_disparity(input, options.matcher);
    FloatImage disparity{pair.left.header, matched.disparity};
    const cv::Mat points = points_from_disparity(rig, disparity.image);
    const PointCloud2 cloud = make_xyz_cloud(pair.left.header, points, !options.dense_cloud);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    match_seconds += seconds;
    result.max_match_ms = std::max(result.max_match_ms, 1e3 * seconds);
    ++result.pairs_matched;
    const int valid = cv::countNonZero(disparity.image == disparity.image);  // NaN ≠ NaN
    result.last_valid_fraction = static_cast<double>(valid) / static_cast<double>(points.total());
    if (valid == 0) ++result.pairs_no_valid_pixels;
    result.last_status = valid == 0 ? stereo::to_string(stereo::StereoStatus::kNoValidPixels)
                                    : stereo::to_string(matched.status);
    if (disparity_pub->publish(disparity)) ++result.disparities_published;
    if (points_pub->publish(cloud)) ++result.clouds_published;
  }
};

StereoNode::StereoNode(const Participant& participant, const camera::StereoRig& rig,
                       const StereoNodeOptions& options) {
  check_options(options, "StereoNodeOptions");
  check_options(rig, "StereoNode rig");
  check_argument(rig.left.width() == rig.right.width() && rig.left.height() == rig.right.height(),
                 "StereoNode: the rig's cameras must have one image size, got ", rig.left.width(),
                 "x", rig.left.height(), " and ", rig.right.width(), "x", rig.right.height());
  check_argument(options.matcher.cost.num_disparities < rig.left.width(),
                 "StereoNode: matcher num_disparities must be < the image width ",
                 rig.left.width());
  stereo::check_cost_volume_budget(rig.left.width(), rig.left.height(), options.matcher);
  impl_ = std::make_unique<Impl>(rig, options);
  Impl& s = *impl_;
  EndpointOptions output;
  output.qos = options.output_qos;
  s.disparity_pub =
      std::make_unique<Publisher<FloatImage>>(participant, options.disparity_topic, output);
  s.points_pub =
      std::make_unique<Publisher<PointCloud2>>(participant, options.points_topic, output);
  EndpointOptions input;
  input.limits = options.limits;
  s.left_sub = std::make_unique<Subscriber<Image>>(
      participant, options.left_topic, [&s](const Image& m) { s.on_frame(true, m); }, input);
  s.right_sub = std::make_unique<Subscriber<Image>>(
      participant, options.right_topic, [&s](const Image& m) { s.on_frame(false, m); }, input);
}

StereoNode::~StereoNode() {
  impl_->left_sub.reset();  // no callback after these
  impl_->right_sub.reset();
}

StereoNodeResult StereoNode::run(const std::function<bool()>& stop) {
  Impl& s = *impl_;
  s.result = StereoNodeResult{};
  s.match_seconds = 0.0;
  const double ran_s = run_until(stop, s.options.duration, [&s] {
    if (const std::optional<Pair> pair = s.next_pair()) s.process(*pair);
  });
  StereoNodeResult& r = s.result;
  r.ran_s = ran_s;
  r.left_received = s.left_received.load();
  r.right_received = s.right_received.load();
  r.frames_wrong_size = s.wrong_size.load();
  {
    const std::scoped_lock lock(s.mutex);
    r.frames_unpaired = s.unpaired + s.left_wait.size() + s.right_wait.size();
    r.pairs_encoding_mismatch = s.encoding_mismatch;
    r.pairs_formed = s.formed;
    r.pairs_overwritten = s.overwritten + (s.newest ? 1 : 0);
  }
  r.transport_refused = s.left_sub->stats().refused + s.right_sub->stats().refused;
  r.mean_match_ms =
      r.pairs_matched > 0 ? 1e3 * s.match_seconds / static_cast<double>(r.pairs_matched) : 0.0;
  return r;
}

}  // namespace onlinesurg::adapters_dds

#include "onlinesurg/adapters/dds/tracking.hpp"

#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "onlinesurg/adapters/dds/units.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/tracking/evaluation.hpp"
#include "periodic.hpp"

namespace onlinesurg::adapters_dds {
namespace {

using Clock = std::chrono::steady_clock;

/// The newest kJointHistory readings of one arm (stamp s, six positions rad), in fixed storage.
class JointRing {
 public:
  void push(double stamp_s, const Eigen::VectorXd& q) {
    const std::scoped_lock lock(mutex_);
    entries_[next_] = {stamp_s, q};
    next_ = (next_ + 1) % kJointHistory;
    size_ = std::min(size_ + 1, kJointHistory);
  }
  /// The reading nearest in time to `stamp_s` if it is within `skew_s`.
  std::optional<Eigen::Matrix<double, 6, 1>> nearest(double stamp_s, double skew_s) const {
    const std::scoped_lock lock(mutex_);
    double best = std::numeric_limits<double>::infinity();
    std::size_t at = 0;
    for (std::size_t i = 0; i < size_; ++i) {
      const double d = std::abs(entries_[i].stamp_s - stamp_s);
      if (d < best) {
        best = d;
        at = i;
      }
    }
    if (!(best <= skew_s)) return std::nullopt;
    return entries_[at].q;
  }

 private:
  struct Entry {
    double stamp_s = 0.0;
    Eigen::Matrix<double, 6, 1> q = Eigen::Matrix<double, 6, 1>::Zero();
  };
  mutable std::mutex mutex_;
  std::array<Entry, kJointHistory> entries_{};
  std::size_t next_ = 0, size_ = 0;
};

void check_topic(const std::string& topic, const char* field) {
  try {
    (void)dds_topic_name(topic);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string(field) + ": " + e.what());
  }
}

/// A received frame as the tracker takes it: CV_8UC3 BGR.
cv::Mat to_bgr(const Image& m) {
  cv::Mat out;
  switch (m.encoding) {
    case PixelEncoding::kBgr8:
      out = m.image;  // the value owns its pixels (a copy of Cyclone's buffer): shared
      break;
    case PixelEncoding::kRgb8:
      cv::cvtColor(m.image, out, cv::COLOR_RGB2BGR);
      break;
    case PixelEncoding::kMono8:
      cv::cvtColor(m.image, out, cv::COLOR_GRAY2BGR);
      break;
  }
  return out;
}

}  // namespace

bool TrackingNodeOptions::is_valid(std::string* why) const {
  try {
    check_topic(image_topic, "image_topic");
    check_topic(arm_js_topic, "arm_js_topic");
    check_topic(camera_js_topic, "camera_js_topic");
    check_topic(tool_topic, "tool_topic");
  } catch (const InvalidArgument& e) {
    return invalid(why, e.what());
  }
  if (!(max_joint_skew > std::chrono::microseconds(0) &&
        max_joint_skew <= std::chrono::seconds(10)))
    return invalid(why, "max_joint_skew must be in (0, 10] s");
  if (duration < std::chrono::microseconds(0)) return invalid(why, "duration must be >= 0");
  std::string inner;
  if (!tracker.is_valid(&inner)) return invalid(why, "tracker: " + inner);
  return true;
}

struct TrackingNode::Impl {
  std::shared_ptr<const LaparoscopeRig> rig;
  TrackingNodeOptions options;
  tracking::InstrumentTracker tracker;
  std::function<std::optional<cv::Mat>(std::size_t)> undistort;  // of `frame`
  cv::Mat frame;                                                 // the frame being undistorted
  JointRing arm_joints, camera_joints;
  std::atomic<std::uint64_t> frames_received{0}, joints_refused{0};
  std::mutex image_mutex;  // guards the newest image (listener thread vs loop)
  std::condition_variable image_arrived;
  Image newest;
  std::uint64_t newest_sequence = 0;
  std::uint64_t used_sequence = 0;
  PoseStamped pose;
  std::unique_ptr<Publisher<PoseStamped>> tool_pub;
  std::unique_ptr<Subscriber<JointState>> arm_sub, camera_sub;
  std::unique_ptr<Subscriber<Image>> image_sub;  // last: destroyed first
  TrackingResult result;
  double track_seconds = 0.0;
  std::optional<double> first_stamp_s;

  Impl(std::shared_ptr<const LaparoscopeRig> r, const TrackingNodeOptions& o)
      : rig(std::move(r)), options(o), tracker(o.tracker) {
    undistort = tracking::undistorted_frames(
        [this](std::size_t) -> std::optional<cv::Mat> { return frame; }, rig->lens());
  }

  void on_joints(JointRing& ring, const JointState& m) {
    if (m.position.size() != tracking::kArmJoints) {
      ++joints_refused;
      return;
    }
    ring.push(m.header.stamp.seconds(), m.position);
  }

  void on_image(const Image& m) {
    ++frames_received;
    {
      const std::scoped_lock lock(image_mutex);
      newest.header = m.header;
      newest.encoding = m.encoding;
      newest.image = to_bgr(m);
      ++newest_sequence;
    }
    image_arrived.notify_one();
  }

  /// The newest frame if one arrived since the last call, waiting up to 10 ms for it.
  std::optional<Image> next_frame() {
    std::unique_lock lock(image_mutex);
    image_arrived.wait_for(lock, std::chrono::milliseconds(10),
                           [&] { return newest_sequence != used_sequence; });
    if (newest_sequence == used_sequence) return std::nullopt;
    used_sequence = newest_sequence;
    return newest;
  }

  /// The tool pose in the camera frame (mm): the jaw frame's orientation from the kinematics, its
  /// position on the ray of the tracked tip at the kinematic tip's depth.
  Eigen::Isometry3d tool_pose(const tracking::InstrumentPose& kinematic,
                              const tracking::FrameResult& tracked) const {
    const camera::Intrinsics& K = rig->robot().camera().intrinsics();
    const Eigen::Vector3d ray((tracked.tip.x() - K.cx) / K.fx, (tracked.tip.y() - K.cy) / K.fy,
                              1.0);
    Eigen::Isometry3d T = kinematic.T_C_W;
    T.translation() = kinematic.axis.tip_mm.z() * ray;
    return T;
  }

  void process(const Image& image) {
    ++result.frames_processed;
    const double stamp_s = image.header.stamp.seconds();
    const double skew_s = std::chrono::duration<double>(options.max_joint_skew).count();
    const auto q_arm = arm_joints.nearest(stamp_s, skew_s);
    const auto q_camera = camera_joints.nearest(stamp_s, skew_s);
    if (!q_arm || !q_camera) {
      ++result.frames_without_joints;
      return;
    }
    if (!first_stamp_s) first_stamp_s = stamp_s;
    const tracking::JointReadings q = rig->readings(*q_arm, *q_camera, stamp_s - *first_stamp_s);
    const std::optional<tracking::InstrumentPose> kinematic = rig->robot().instrument_in_camera(q);
    tracking::KinematicPrediction prediction;
    prediction.time_s = q.time_s;
    prediction.k1.setConstant(std::numeric_limits<double>::quiet_NaN());  // invalid input
    if (const auto p = rig->robot().predict(q)) prediction = *p;
    const auto start = Clock::now();
    frame = image.image;
    const cv::Mat undistorted = undistort(0).value_or(cv::Mat());
    const tracking::FrameResult tracked = tracker.track(undistorted, prediction);
    track_seconds += std::chrono::duration<double>(Clock::now() - start).count();
    result.last_status = tracking::to_string(tracked.status);
    const bool trusted = tracked.good() && tracked.tip.allFinite();
    if (trusted) {
      ++result.frames_tracked;
      result.last_correction_px = (tracked.tip - tracked.predicted_tip).norm();
    } else {
      ++result.frames_lost;
    }
    if (!kinematic || !tracked.tip.allFinite() || (!trusted && !options.publish_untrusted)) return;
    pose.header = image.header;
    pose.pose = pose_to_ros(tool_pose(*kinematic, tracked));
    if (tool_pub->publish(pose)) ++result.poses_published;
  }
};

TrackingNode::TrackingNode(const Participant& participant,
                           std::shared_ptr<const LaparoscopeRig> rig,
                           const TrackingNodeOptions& options) {
  check_options(options, "TrackingNodeOptions");
  check_argument(rig != nullptr, "TrackingNode: the rig is required");
  impl_ = std::make_unique<Impl>(std::move(rig), options);
  Impl& s = *impl_;
  s.tool_pub = std::make_unique<Publisher<PoseStamped>>(participant, options.tool_topic);
  s.arm_sub = std::make_unique<Subscriber<JointState>>(
      participant, options.arm_js_topic,
      [&s](const JointState& m) { s.on_joints(s.arm_joints, m); });
  s.camera_sub = std::make_unique<Subscriber<JointState>>(
      participant, options.camera_js_topic,
      [&s](const JointState& m) { s.on_joints(s.camera_joints, m); });
  s.image_sub = std::make_unique<Subscriber<Image>>(participant, options.image_topic,
                                                    [&s](const Image& m) { s.on_image(m); });
}

TrackingNode::~TrackingNode() {
  impl_->image_sub.reset();  // no callback after this
  impl_->arm_sub.reset();
  impl_->camera_sub.reset();
}

TrackingResult TrackingNode::run(const std::function<bool()>& stop) {
  Impl& s = *impl_;
  s.result = TrackingResult{};
  s.track_seconds = 0.0;
  const double ran_s = run_until(stop, s.options.duration, [&s] {
    if (const std::optional<Image> image = s.next_frame()) s.process(*image);
  });
  TrackingResult& r = s.result;
  r.ran_s = ran_s;
  r.frames_received = s.frames_received.load();
  r.joint_samples_refused = s.joints_refused.load();
  r.transport_refused =
      s.image_sub->stats().refused + s.arm_sub->stats().refused + s.camera_sub->stats().refused;
  const std::uint64_t tracked = r.frames_tracked + r.frames_lost;
  r.mean_track_ms = tracked > 0 ? 1e3 * s.track_seconds / static_cast<double>(tracked) : 0.0;
  return r;
}

}  // namespace onlinesurg::adapters_dds

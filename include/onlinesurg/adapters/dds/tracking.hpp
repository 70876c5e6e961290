#pragma once
/// The tracking module as a DDS process (issue 12, "Processes"; dissertation Sec. 3.2.2): the
/// laparoscope's frames and both arms' measured_js in, the tool pose out. The loop of
/// `onlinesurg node track`.
///
/// Inputs: sensor_msgs/Image on `image_topic` (sensor-data QoS; bgr8, rgb8 or mono8), the
/// instrument arm's and the camera arm's sensor_msgs/JointState (six positions each, rad). Each
/// frame is paired with the joint readings whose stamps are nearest to the frame's (a ring of
/// the last kJointHistory readings per arm): a frame without readings within `max_joint_skew`
/// of it is not tracked (counted), as the kinematic prediction (3.3)–(3.5) would belong to
/// another instant. The frame is undistorted with the rig's lens and tracked by
/// tracking::InstrumentTracker on the rig's prediction (LaparoscopeRig::robot()).
///
/// Output: geometry_msgs/PoseStamped on `tool_topic`, in the camera frame (header.frame_id of
/// the image, header.stamp of the image, m): the jaw frame's orientation from the kinematics,
/// its position the tracked tip (3.30) back-projected to the kinematic tip's depth (the image
/// corrects the calibration error across the view; the depth is the kinematics', as the
/// program's camera servo takes it). Frames the tracker does not trust are not published unless
/// `publish_untrusted` (then the corrected prediction goes out).
///
/// Thread safety: run() blocks the calling thread (it tracks there); Cyclone's listener threads
/// only store the newest frame and the readings. One run at a time per node.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "onlinesurg/adapters/dds/laparoscope.hpp"
#include "onlinesurg/adapters/dds/transport.hpp"
#include "onlinesurg/tracking/tracker.hpp"

namespace onlinesurg::adapters_dds {

/// Joint readings kept per arm to pair with a frame (1.28 s at the 200 Hz of a DeviceServer).
inline constexpr std::size_t kJointHistory = 256;

struct TrackingNodeOptions {
  std::string image_topic = "/ECM/left/image_raw";   ///< default "/ECM/left/image_raw"
  std::string arm_js_topic = "/PSM1/measured_js";    ///< default "/PSM1/measured_js"
  std::string camera_js_topic = "/ECM/measured_js";  ///< default "/ECM/measured_js"
  std::string tool_topic = "/PSM1/tool_cp";          ///< default "/PSM1/tool_cp"; PoseStamped out
  /// default 50 ms; largest |joint stamp − frame stamp| of the readings a frame is tracked with,
  /// > 0, ≤ 10 s
  std::chrono::microseconds max_joint_skew{50'000};
  /// default 0 = until the stop predicate says so; run time, ≥ 0
  std::chrono::microseconds duration{0};
  bool publish_untrusted = false;      ///< default false; also publish frames the tracker lost
  tracking::TrackerOptions tracker{};  ///< default: the tracker's defaults (tuned at PAL)
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What happened during a run.
struct TrackingResult {
  double ran_s = 0.0;                       ///< wall time of the loop, s
  std::uint64_t frames_received = 0;        ///< images delivered by the transport
  std::uint64_t frames_processed = 0;       ///< of those, taken by the loop (newer ones overwrite)
  std::uint64_t frames_without_joints = 0;  ///< no readings within max_joint_skew of the frame
  std::uint64_t frames_tracked = 0;         ///< the tracker trusted them (kTracking, kRecovered)
  std::uint64_t frames_lost = 0;      ///< tracked but not trusted (lost, out of view, invalid)
  std::uint64_t poses_published = 0;  ///< tool poses sent
  std::uint64_t joint_samples_refused = 0;  ///< JointStates without six positions
  std::uint64_t transport_refused = 0;      ///< samples the transport's checks refused (all inputs)
  double mean_track_ms = 0.0;               ///< undistortion + tracking per processed frame, ms
  /// the tracked tip minus the kinematic prediction's on the last trusted frame, px
  double last_correction_px = 0.0;
  std::string last_status = "none";  ///< tracking::to_string of the last frame's status
};

class TrackingNode {
 public:
  /// Subscribes the frames and both arms' joints, publishes the tool pose. `rig` describes the
  /// robots (the same rig the frames come from, or the calibrated description of real ones).
  /// Throws InvalidArgument for invalid options or a null rig, IoError when Cyclone cannot create
  /// the endpoints.
  TrackingNode(const Participant& participant, std::shared_ptr<const LaparoscopeRig> rig,
               const TrackingNodeOptions& options = {});
  ~TrackingNode();
  TrackingNode(const TrackingNode&) = delete;
  TrackingNode& operator=(const TrackingNode&) = delete;

  /// Tracks each new frame until options.duration has passed (if set) or `stop` returns true
  /// (polled at least every 10 ms; may be empty).
  TrackingResult run(const std::function<bool()>& stop = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds

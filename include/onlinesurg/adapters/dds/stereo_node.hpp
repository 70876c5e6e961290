#pragma once
/// The stereo module as a DDS process (issue 12, "Processes"; dissertation Sec. 3.3, Fig. 3.9):
/// left and right frames in, the disparity and the point cloud out. The loop of
/// `onlinesurg node stereo`.
///
/// Inputs: sensor_msgs/Image on `left_topic` and `right_topic` (sensor-data QoS; mono8, rgb8 or
/// bgr8, the rig's image size, both of one encoding). A left and a right frame form a pair when
/// their header stamps differ by at most `max_pair_skew` (the nearest waiting partner is taken;
/// a synchronised camera stamps both alike); a frame that finds no partner waits among the last
/// kPairWait frames of its side and is dropped (counted) when pushed out. Frames of another size
/// than the rig's are refused at arrival, pairs of two encodings when paired (counted, never
/// matched). The newest pair is matched by stereo::compute_disparity; a pair replaced by a newer
/// one before the matcher was free is dropped (counted), as a live node keeps up with the camera.
///
/// The pair must be rectified (rows are epipolar lines), or become so by removing each image's
/// lens distortion (`undistort`, the NanEye's case, Sec. 3.3.7: one die, R ≈ I).
///
/// Outputs, both with the left frame's header (stamp and frame_id: the left camera's optical
/// frame, x right, y down, z forward):
/// - `disparity_topic`: sensor_msgs/Image "32FC1" (FloatImage), the left image's size, px, with
///   the principal points' offset removed as stereo_msgs/DisparityImage does
///   (d = x_l − x_r − (cx_l − cx_r)), so that depth = f·b/d (2.10) with f = fx of the left camera;
///   NaN where the matcher found no disparity or d ≤ 0 (REP 118's convention for float images;
///   there is no 0 = invalid). A plain Image rather than stereo_msgs/DisparityImage: every ROS
///   image tool reads it, and f, b come from the calibration the user already has.
/// - `points_topic`: sensor_msgs/PointCloud2 with FLOAT32 fields x, y, z in metres (ROS's unit),
///   triangulated on the rectified rig: z = f·b/d, x = (u − cx)·z/fx, y = (v − cy)·z/fy.
///   Organized by default (height × width of the left image, NaN for the invalid pixels,
///   is_dense false, as stereo_image_proc's point_cloud2 publishes); `dense_cloud`: the valid
///   points only, height 1, is_dense true.
/// Both go out with `output_qos` (reliable by default: every reader matches).
///
/// Thread safety: run() blocks the calling thread (matching runs there); Cyclone's listener
/// threads only check and pair the frames. One run at a time per node. Each pair allocates (the
/// matcher's volume, the outputs): not a real-time loop.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "onlinesurg/adapters/dds/transport.hpp"
#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/stereo/matcher.hpp"

namespace onlinesurg::adapters_dds {

/// Unpaired frames kept per side while waiting for a partner.
inline constexpr std::size_t kPairWait = 4;

struct StereoNodeOptions {
  std::string left_topic = "/ECM/left/image_raw";    ///< default "/ECM/left/image_raw"
  std::string right_topic = "/ECM/right/image_raw";  ///< default "/ECM/right/image_raw"
  std::string disparity_topic = "/ECM/disparity";    ///< default "/ECM/disparity"; 32FC1 out
  std::string points_topic = "/ECM/points";          ///< default "/ECM/points"; PointCloud2 out
  /// default 5 ms (under a third of a 60 Hz frame period, so a frame never pairs with its
  /// neighbour's partner); largest |left stamp − right stamp| of a pair, ≥ 0, ≤ 1 s
  std::chrono::microseconds max_pair_skew{5'000};
  /// default 0 = until the stop predicate says so; run time, ≥ 0
  std::chrono::microseconds duration{0};
  /// default false; remove each image's lens distortion with its own calibration before matching
  bool undistort = false;
  /// default false: organized cloud with NaN for invalid points; true: valid points only
  bool dense_cloud = false;
  /// default kDefault (reliable, keep last 10): a reliable writer matches every reader, a
  /// best-effort one too, and a reliable reader gets a multi-megabyte cloud whole although UDP
  /// drops fragments of it (a PAL cloud is 5 MB; one lost fragment loses a best-effort sample).
  /// A slow reliable reader can then hold a publish up to 100 ms. kSensorData: never waits.
  QosProfile output_qos = QosProfile::kDefault;
  /// default: the matcher's defaults (64 disparities, census + BP, refinement) on one thread (the
  /// node shares its machine with the other modules); num_disparities < the rig's width
  stereo::StereoOptions matcher = [] {
    stereo::StereoOptions o;
    o.threads = 1;
    return o;
  }();
  /// default: ReceiveLimits' defaults; checks on the received frames (max_image_bytes refuses
  /// oversized ones)
  ReceiveLimits limits{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What happened during a run.
struct StereoNodeResult {
  double ran_s = 0.0;                   ///< wall time of the loop, s
  std::uint64_t left_received = 0;      ///< left frames delivered by the transport
  std::uint64_t right_received = 0;     ///< right frames delivered by the transport
  std::uint64_t frames_wrong_size = 0;  ///< refused: not the rig's image size (either side)
  /// dropped: no partner within max_pair_skew (pushed out of the wait, or waiting at the end)
  std::uint64_t frames_unpaired = 0;
  std::uint64_t pairs_encoding_mismatch = 0;  ///< refused: left and right of two encodings
  std::uint64_t pairs_formed = 0;             ///< pairs within max_pair_skew, same encoding
  /// dropped: a newer pair came before the matcher was free (or the run ended)
  std::uint64_t pairs_overwritten = 0;
  std::uint64_t pairs_matched = 0;          ///< pairs the matcher ran on
  std::uint64_t pairs_no_valid_pixels = 0;  ///< of those, with no valid disparity at all
  std::uint64_t disparities_published = 0;  ///< disparity images sent
  std::uint64_t clouds_published = 0;       ///< point clouds sent
  std::uint64_t transport_refused = 0;  ///< samples the transport's checks refused (both inputs)
  double mean_match_ms = 0.0;           ///< undistortion + matching + cloud per pair, ms
  double max_match_ms = 0.0;            ///< the slowest pair, ms
  double last_valid_fraction = 0.0;     ///< valid disparities of the last matched pair, [0, 1]
  std::string last_status = "none";     ///< stereo::to_string of the last pair's status
};

/// The points of a disparity map on a rectified rig (left camera frame, m; NaN where `disparity`
/// is NaN or ≤ 0 after removing cx_l − cx_r): CV_32FC3 of its size. Also the adjusted disparity
/// (in place: NaN where invalid). Throws InvalidArgument unless `disparity` is CV_32FC1 of the
/// rig's left image size.
[[nodiscard]] cv::Mat points_from_disparity(const camera::StereoRig& rig, cv::Mat& disparity);

class StereoNode {
 public:
  /// Subscribes both frames and publishes the disparity and the cloud. `rig`: the calibration of
  /// the pair (camera::read_stereo_rig, mm); its image size is the one frames must have. Throws
  /// InvalidArgument for invalid options, an invalid rig, or a cost volume over the matcher's
  /// max_cost_volume at the rig's size; IoError when Cyclone cannot create the endpoints.
  StereoNode(const Participant& participant, const camera::StereoRig& rig,
             const StereoNodeOptions& options = {});
  ~StereoNode();
  StereoNode(const StereoNode&) = delete;
  StereoNode& operator=(const StereoNode&) = delete;

  /// Matches each new pair until options.duration has passed (if set) or `stop` returns true
  /// (polled at least every 10 ms; may be empty).
  StereoNodeResult run(const std::function<bool()>& stop = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace onlinesurg::adapters_dds

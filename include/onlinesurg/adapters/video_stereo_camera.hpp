#pragma once
/// A stereo camera on cv::VideoCapture (target onlinesurg::adapters_opencv, built when OpenCV's
/// videoio is found; CMake option ONLINESURG_WITH_VIDEO): two capture sources (left, right) or one
/// side-by-side stream (left half, right half). A source is a device index ("0", "1": V4L2 and
/// the like) or any string cv::VideoCapture opens: a video file, a URL, a GStreamer pipeline
/// (with api_preference = cv::CAP_GSTREAMER), passed through unchanged.
///
/// Capture modes:
/// - kOnDemand: read() grabs the next frame of every source (grab all, then retrieve, so two
///   devices are taken as close together as the backend allows). Right for files, where every
///   frame is wanted; a live device blocks read() until its next frame (at most one period).
/// - kBackground: a thread grabs continuously and read() returns the newest pair at once, never
///   waiting; pairs overwritten before a read are counted as dropped. Right for live cameras.
/// End of stream or a failed grab closes the camera: reads report kDisconnected (with the last
/// pair). Stamps are the clock's time when the pair was grabbed; source_time_s is the first
/// source's CAP_PROP_POS_MSEC / 1000 (NaN when the backend reports none).
///
/// Thread safety: read() and dropped_frames() lock an internal mutex. The destructor waits for a
/// grab in progress (backends time out on a dead device, V4L2 after about 10 s).

#include <atomic>
#include <memory>
#include <mutex>
#include <opencv2/videoio.hpp>
#include <string>
#include <thread>
#include <vector>

#include "onlinesurg/adapters/interfaces.hpp"

namespace onlinesurg::adapters {

enum class CaptureMode { kOnDemand, kBackground };

struct VideoStereoOptions {
  std::string name = "stereo";  ///< default "stereo"
  /// one source (side by side, even width) or two (left, right); a string of digits is a device
  /// index. Required: no default.
  std::vector<std::string> sources{};
  int api_preference = cv::CAP_ANY;  ///< default CAP_ANY; e.g. cv::CAP_V4L2, cv::CAP_GSTREAMER
  CaptureMode mode = CaptureMode::kOnDemand;  ///< default kOnDemand
  int width = 0;     ///< default 0 = as the device delivers; requested frame width per source, px
  int height = 0;    ///< default 0 = as delivered; requested frame height, px
  double fps = 0.0;  ///< default 0 = as delivered; requested frame rate, Hz, ≥ 0
  SafetyOptions safety{};
  [[nodiscard]] bool is_valid(std::string* why) const;
};

class VideoStereoCamera final : public StereoCameraInterface {
 public:
  /// Opens the sources. Throws InvalidArgument for invalid options, InputError naming a file
  /// that does not exist (checked first for plain file names: no '!', "://" or '%') or a source
  /// that does not open, IoError for a device index that does not open.
  explicit VideoStereoCamera(const VideoStereoOptions& options,
                             std::shared_ptr<const Clock> clock = steady_clock_source());
  ~VideoStereoCamera() override;
  VideoStereoCamera(const VideoStereoCamera&) = delete;
  VideoStereoCamera& operator=(const VideoStereoCamera&) = delete;

  [[nodiscard]] std::string name() const override { return options_.name; }
  Sample<StereoImages> read() override;
  [[nodiscard]] std::uint64_t dropped_frames() const override;

 private:
  /// Grabs and decodes one pair; false at the end of the stream or on a failed grab.
  bool capture(StereoImages* images);
  void run();  // kBackground thread

  VideoStereoOptions options_;
  std::vector<cv::VideoCapture> captures_;
  std::mutex capture_mutex_;  // kOnDemand: one capture at a time
  mutable std::mutex mutex_;  // everything below
  CommandGuard guard_;
  Sample<StereoImages> last_;     // newest pair delivered
  Sample<StereoImages> pending_;  // kBackground: newest pair grabbed, not yet delivered
  bool has_pending_ = false;
  bool ended_ = false;  // kBackground: the stream ended or a grab failed
  std::uint64_t grabbed_ = 0;
  std::uint64_t dropped_ = 0;
  double last_position_ = -1.0;  // CAP_PROP_POS_FRAMES of the previous grab
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace onlinesurg::adapters

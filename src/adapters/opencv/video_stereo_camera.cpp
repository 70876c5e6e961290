#include "onlinesurg/adapters/video_stereo_camera.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::adapters {

namespace {

bool is_device_index(const std::string& s) {
  return !s.empty() && s.size() < 6 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

/// A source that can only be a file name: no GStreamer pipeline ('!'), URL ("://") or image
/// sequence pattern ('%').
bool is_plain_file(const std::string& s) {
  return s.find('!') == std::string::npos && s.find("://") == std::string::npos &&
         s.find('%') == std::string::npos;
}

cv::VideoCapture open_source(const std::string& source, const VideoStereoOptions& o) {
  cv::VideoCapture capture;
  if (is_device_index(source)) {
    capture.open(std::stoi(source), o.api_preference);
    if (!capture.isOpened()) throw IoError("cannot open video device " + source);
  } else {
    // A missing file is named as such, before every backend is asked to open it.
    std::error_code ec;
    if (is_plain_file(source) && !std::filesystem::exists(source, ec))
      throw InputError(source, "no such file");
    capture.open(source, o.api_preference);
    if (!capture.isOpened()) throw InputError(source, "cv::VideoCapture cannot open it");
  }
  if (o.width > 0) capture.set(cv::CAP_PROP_FRAME_WIDTH, o.width);
  if (o.height > 0) capture.set(cv::CAP_PROP_FRAME_HEIGHT, o.height);
  if (o.fps > 0.0) capture.set(cv::CAP_PROP_FPS, o.fps);
  return capture;
}

}  // namespace

bool VideoStereoOptions::is_valid(std::string* why) const {
  if (name.empty()) return invalid(why, "name must not be empty");
  if (sources.size() != 1 && sources.size() != 2)
    return invalid(why, "sources must hold one (side by side) or two (left, right) entries");
  for (const std::string& s : sources)
    if (s.empty()) return invalid(why, "sources must not be empty strings");
  if (width < 0 || height < 0) return invalid(why, "width and height must be >= 0");
  if (!(std::isfinite(fps) && fps >= 0.0)) return invalid(why, "fps must be finite and >= 0");
  return safety.is_valid(why);
}

VideoStereoCamera::VideoStereoCamera(const VideoStereoOptions& options,
                                     std::shared_ptr<const Clock> clock)
    : options_(options), guard_(options.safety, std::move(clock)) {
  check_options(options_, "VideoStereoOptions");
  for (const std::string& s : options_.sources) captures_.push_back(open_source(s, options_));
  if (options_.mode == CaptureMode::kBackground) thread_ = std::thread([this] { run(); });
}

VideoStereoCamera::~VideoStereoCamera() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool VideoStereoCamera::capture(StereoImages* images) {
  for (cv::VideoCapture& c : captures_)  // grab every source first: the closest pair in time
    if (!c.grab()) return false;
  cv::Mat first;
  if (!captures_[0].retrieve(first) || first.empty()) return false;
  const double msec = captures_[0].get(cv::CAP_PROP_POS_MSEC);
  const double position = captures_[0].get(cv::CAP_PROP_POS_FRAMES);
  images->source_time_s =
      msec >= 0.0 && std::isfinite(msec) ? msec / 1000.0 : std::numeric_limits<double>::quiet_NaN();
  if (captures_.size() == 2) {
    images->left = first;
    if (!captures_[1].retrieve(images->right) || images->right.empty()) return false;
  } else {
    const int half = first.cols / 2;
    images->left = first.colRange(0, half).clone();
    images->right = first.colRange(half, 2 * half).clone();
  }
  // Frames the backend skipped (its frame counter jumped) are dropped too.
  const std::scoped_lock lock(mutex_);
  if (last_position_ > 0.0 && position > last_position_ + 1.0)
    dropped_ += static_cast<std::uint64_t>(position - last_position_ - 1.0);
  last_position_ = position;
  return true;
}

void VideoStereoCamera::run() {
  while (!stop_) {
    StereoImages images;
    if (!capture(&images)) {
      const std::scoped_lock lock(mutex_);
      ended_ = true;  // read() closes the camera once the pairs grabbed before are delivered
      return;
    }
    const std::scoped_lock lock(mutex_);
    if (has_pending_) ++dropped_;  // the previous pair was never read
    pending_.value = std::move(images);
    pending_.stamp = guard_.now();
    pending_.sequence = ++grabbed_;
    has_pending_ = true;
    guard_.heard_from_device(pending_.stamp);
  }
}

Sample<StereoImages> VideoStereoCamera::read() {
  if (options_.mode == CaptureMode::kOnDemand) {
    const std::scoped_lock capturing(capture_mutex_);
    StereoImages images;
    const bool ok = !guard_.closed() && capture(&images);
    const std::scoped_lock lock(mutex_);
    if (!ok) {
      guard_.mark_closed();
      last_.status = ReadStatus::kDisconnected;
      return last_;
    }
    last_.value = std::move(images);
    last_.stamp = guard_.now();
    last_.sequence = ++grabbed_;
    guard_.heard_from_device(last_.stamp);
    last_.status = guard_.classify(last_.stamp);
    return last_;
  }
  const std::scoped_lock lock(mutex_);
  if (has_pending_) {
    last_ = std::move(pending_);
    has_pending_ = false;
  } else if (ended_) {
    guard_.mark_closed();
  }
  last_.status = guard_.classify(last_.stamp);
  return last_;
}

std::uint64_t VideoStereoCamera::dropped_frames() const {
  const std::scoped_lock lock(mutex_);
  return dropped_;
}

}  // namespace onlinesurg::adapters

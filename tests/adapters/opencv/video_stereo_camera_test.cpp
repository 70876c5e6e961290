// onlinesurg::adapters_opencv: a video written here with cv::VideoWriter (MJPG in AVI) read back
// as a stereo stream.
#include "onlinesurg/adapters/video_stereo_camera.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "adapters/harness.hpp"

namespace onlinesurg::adapters {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr int kFrames = 8, kWidth = 64, kHeight = 48;
constexpr double kFps = 25.0;

/// Mean absolute difference of an 8-bit image from the value the writer put at each column.
double mean_error(const cv::Mat& image, int base) {
  cv::Mat expected(image.size(), image.type());
  for (int c = 0; c < image.cols; ++c) expected.col(c).setTo(cv::Scalar::all(base + c / 4));
  return cv::norm(image, expected, cv::NORM_L1) / static_cast<double>(image.total() * 3);
}

TEST(VideoStereoCamera, SideBySideFileIsReadBackWithStampsAndSequenceNumbers) {
  const fs::path dir = testing::make_temp_dir();
  const fs::path path = test::write_side_by_side_avi(dir, kFrames, kWidth, kHeight, kFps);
  ASSERT_FALSE(path.empty()) << "cv::VideoWriter cannot write MJPG/AVI";
  auto clock = std::make_shared<ManualClock>();
  VideoStereoCamera camera({.sources = {path.string()}}, clock);
  for (int i = 0; i < kFrames; ++i) {
    clock->advance(40ms);
    const Sample<StereoImages> s = camera.read();
    ASSERT_EQ(s.status, ReadStatus::kOk) << i;
    EXPECT_EQ(s.sequence, static_cast<std::uint64_t>(i + 1));
    EXPECT_EQ(s.stamp, clock->now());
    ASSERT_EQ(s.value.left.size(), cv::Size(kWidth, kHeight));
    ASSERT_EQ(s.value.right.size(), cv::Size(kWidth, kHeight));
    // JPEG keeps a smooth ramp within a few grey levels; frames differ by 20, sides by 10.
    EXPECT_LT(mean_error(s.value.left, 20 * i), 2.0) << "frame " << i;
    EXPECT_LT(mean_error(s.value.right, 20 * i + 10), 2.0) << "frame " << i;
    EXPECT_GT(mean_error(s.value.left, 20 * i + 10), 8.0) << "left and right not swapped";
    if (std::isfinite(s.value.source_time_s)) {
      EXPECT_NEAR(s.value.source_time_s, i / kFps, 0.5 / kFps) << "video time of frame " << i;
    }
  }
  const Sample<StereoImages> end = camera.read();
  EXPECT_EQ(end.status, ReadStatus::kDisconnected) << "end of the file";
  EXPECT_EQ(end.sequence, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(camera.dropped_frames(), 0u);
  fs::remove_all(dir);
}

TEST(VideoStereoCamera, TwoFilesAreReadAsLeftAndRight) {
  const fs::path dir = testing::make_temp_dir();
  const fs::path one = test::write_side_by_side_avi(dir, kFrames, kWidth, kHeight, kFps);
  ASSERT_FALSE(one.empty());
  const fs::path left = dir / "left.avi", right = dir / "right.avi";
  fs::rename(one, left);
  fs::copy_file(left, right);
  VideoStereoCamera camera({.sources = {left.string(), right.string()}});
  const Sample<StereoImages> s = camera.read();
  ASSERT_EQ(s.status, ReadStatus::kOk);
  EXPECT_EQ(s.value.left.size(), cv::Size(2 * kWidth, kHeight));
  EXPECT_EQ(cv::norm(s.value.left, s.value.right, cv::NORM_INF), 0.0) << "the same file twice";
  fs::remove_all(dir);
}

TEST(VideoStereoCamera, BackgroundCaptureNeverBlocksAndCountsOverwrittenPairs) {
  const fs::path dir = testing::make_temp_dir();
  const fs::path path = test::write_side_by_side_avi(dir, kFrames, kWidth, kHeight, kFps);
  ASSERT_FALSE(path.empty());
  VideoStereoCamera camera({.sources = {path.string()}, .mode = CaptureMode::kBackground});
  // The thread decodes the file as fast as it can; read whenever, until the end is reported.
  std::uint64_t delivered = 0, last_sequence = 0;
  for (int k = 0; k < 200000; ++k) {
    const Sample<StereoImages> s = camera.read();
    if (s.sequence != last_sequence) {
      EXPECT_GT(s.sequence, last_sequence);
      last_sequence = s.sequence;
      ++delivered;
    }
    if (s.status == ReadStatus::kDisconnected && s.sequence > 0) break;
    std::this_thread::sleep_for(100us);
  }
  EXPECT_EQ(last_sequence, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(delivered + camera.dropped_frames(), static_cast<std::uint64_t>(kFrames));
  fs::remove_all(dir);
}

TEST(VideoStereoCamera, UnopenableSourcesAndBadOptionsAreRefused) {
  const fs::path dir = testing::make_temp_dir();
  try {
    VideoStereoCamera camera({.sources = {(dir / "missing.avi").string()}});
    ADD_FAILURE() << "a missing file opened";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), (dir / "missing.avi").string());
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(VideoStereoCamera(VideoStereoOptions{}), InvalidArgument) << "no source";
  EXPECT_THROW(VideoStereoCamera({.sources = {"a", "b", "c"}}), InvalidArgument);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace onlinesurg::adapters

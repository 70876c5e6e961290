#include "onlinesurg/sim/output.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <set>
#include <string>

#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/sim/rig.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::sim {
namespace {

TEST(CellMapPicture, ColoursAreTheDocumentedRampAndUnlitIsBlack) {
  // Fig. 3.19's coding: red = 40 + 215 (col + 0.5)/cols, green likewise for the row, blue 96.
  cv::Mat coords(1, 3, CV_32FC2);
  coords.at<cv::Vec2f>(0, 0) = {0.0f, 9.0f};
  coords.at<cv::Vec2f>(0, 1) = {std::numeric_limits<float>::quiet_NaN(), 1.0f};
  coords.at<cv::Vec2f>(0, 2) = {19.5f, 100.0f};  // beyond the pattern: clamped to 255
  const cv::Mat picture = cell_map_picture(coords, 20, 10);
  ASSERT_EQ(picture.type(), CV_8UC3);
  const auto channel = [](double v, int n) {
    return static_cast<int>(std::min(255.0, 40.0 + 215.0 * (v + 0.5) / n));
  };
  const cv::Vec3b a = picture.at<cv::Vec3b>(0, 0);
  EXPECT_EQ(a[0], 96);
  EXPECT_EQ(a[1], channel(9.0, 10));  // green: row
  EXPECT_EQ(a[2], channel(0.0, 20));  // red: column
  EXPECT_EQ(picture.at<cv::Vec3b>(0, 1), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(picture.at<cv::Vec3b>(0, 2)[1], 255);
  EXPECT_THROW((void)cell_map_picture(cv::Mat(1, 1, CV_32FC1), 20, 10), InvalidArgument);
  EXPECT_THROW((void)cell_map_picture(coords, 0, 10), InvalidArgument);
}

TEST(WriteStereoFrame, WritesTheDocumentedFilesThatReadBackEqual) {
  // A hand-made 4×3 frame (no renderer needed): what is written is what reads back.
  StereoFrame frame;
  for (ViewImages* view : {&frame.left, &frame.right}) {
    view->image = cv::Mat(3, 4, CV_8UC1, cv::Scalar(77));
    view->depth = cv::Mat(3, 4, CV_32FC1, cv::Scalar(12.5f));
    view->pattern_coords = cv::Mat(3, 4, CV_32FC2, cv::Scalar(1.0f, 2.0f));
    view->cells = cv::Mat(3, 4, CV_32SC1, cv::Scalar(-1));
  }
  frame.left.depth.at<float>(1, 2) = std::numeric_limits<float>::quiet_NaN();
  frame.disparity = cv::Mat(3, 4, CV_32FC1, cv::Scalar(3.25f));
  frame.visible_right = cv::Mat(3, 4, CV_8UC1, cv::Scalar(255));
  const camera::StereoRig rig = naneye_stereo_rig();
  const std::filesystem::path dir = testing::make_temp_dir() / "frame";  // created when missing
  const auto written = write_stereo_frame(dir, frame, rig, rig, nullptr);
  std::set<std::string> names;
  for (const auto& p : written) {
    EXPECT_TRUE(std::filesystem::exists(p)) << p;
    names.insert(p.filename().string());
  }
  const std::set<std::string> want = {
      "left.png",         "right.png",         "depth_left.pfm",    "depth_right.pfm",
      "disparity.pfm",    "disparity.png",     "visible_right.png", "calibration_true.yaml",
      "calibration.yaml", "rectification.yaml"};
  EXPECT_EQ(names, want);  // no cells_* or pattern.png without a projector
  const cv::Mat depth = io::read_pfm(dir / "depth_left.pfm");
  EXPECT_FLOAT_EQ(depth.at<float>(0, 0), 12.5f);
  EXPECT_TRUE(std::isnan(depth.at<float>(1, 2)));
  EXPECT_FLOAT_EQ(io::read_pfm(dir / "disparity.pfm").at<float>(2, 3), 3.25f);
  const cv::Mat left = io::read_image(dir / "left.png", io::ImageMode::kGray);
  EXPECT_EQ(left.at<uint8_t>(2, 1), 77);
  const camera::StereoRig back = camera::read_stereo_rig(dir / "calibration.yaml");
  EXPECT_NEAR(back.left.intrinsics().fx, rig.left.intrinsics().fx, 1e-9);
}

}  // namespace
}  // namespace onlinesurg::sim

#include "onlinesurg/tracking/ground_truth.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::tracking {
namespace {
namespace fs = std::filesystem;

/// Three entries as the EndoVis pose annotation lays them out (absolute file names, 1-based).
const char* const kPoseJson = R"([
  {"annotations": [
     {"class": "LeftClasperPoint", "id": "tool1", "x": 50, "y": 190},
     {"class": "RightClasperPoint", "id": "tool1", "x": 50, "y": 210},
     {"class": "HeadPoint", "id": "tool1", "x": 100, "y": 200},
     {"class": "ShaftPoint", "id": "tool1", "x": 200, "y": 300},
     {"class": "TrackedPoint", "id": "tool1", "x": 250, "y": 350},
     {"class": "EndPoint", "id": "tool1", "x": 400, "y": 500},
     {"class": "HeadPoint", "id": "tool2", "x": 600, "y": 100}],
   "class": "image", "filename": "/data/Dataset1/Raw/img_000001_raw.png"},
  {"annotations": [], "class": "image", "filename": "/data/Dataset1/Raw/img_000002_raw.png"},
  {"annotations": [{"class": "HeadPoint", "id": "tool1", "x": 10.5, "y": 20.25}],
   "class": "image", "filename": "/data/Dataset1/Raw/img_000004_raw.png"}
])";

TEST(EndoVisPoseJson, MapsTheLabelledPointsOntoTheShaftModel) {
  const std::vector<EndoVisFrame> f = parse_endovis_pose_json(kPoseJson, "labels.json");
  ASSERT_EQ(f.size(), 4u);  // img_000004 is frame 3; frame 2 not listed
  EXPECT_EQ(f[0].shaft_end, Eigen::Vector2d(100, 200));
  EXPECT_EQ(f[0].head, Eigen::Vector2d(50, 200));  // clasper midpoint
  EXPECT_NEAR(f[0].rotation, std::atan2(100.0, 100.0), 1e-12);
  EXPECT_NEAR(f[0].clasper, 2.0 * std::atan(10.0 / 50.0), 1e-12);  // ∠(left, head, right)
  EXPECT_TRUE(f[0].visible());
  for (const int i : {1, 2}) {
    EXPECT_FALSE(f[i].head.allFinite()) << i;
    EXPECT_FALSE(f[i].shaft_end.allFinite()) << i;
  }
  EXPECT_EQ(f[3].shaft_end, Eigen::Vector2d(10.5, 20.25));
  EXPECT_FALSE(f[3].head.allFinite());  // no clasper points: no tip
  const std::vector<EndoVisFrame> g = parse_endovis_pose_json(kPoseJson, "labels.json", "tool2");
  ASSERT_EQ(g.size(), 4u);
  EXPECT_EQ(g[0].shaft_end, Eigen::Vector2d(600, 100));
  EXPECT_FALSE(g[3].shaft_end.allFinite());
}

/// The InputError message of parsing `text`, "" when it parsed.
std::string pose_error(const std::string& text, const std::string& tool = "tool1") {
  try {
    (void)parse_endovis_pose_json(text, "labels.json", tool);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EndoVisPoseJson, BadFilesNameTheFileAndTheField) {
  EXPECT_NE(pose_error("{}").find("array"), std::string::npos);
  EXPECT_NE(pose_error("[{\"filename\": \"a_1.png\"}]").find("annotations"), std::string::npos);
  EXPECT_NE(pose_error(R"([{"annotations": [{"class": "HeadPoint", "id": "tool1", "x": "1",
                          "y": 2}]}])")
                .find("x"),
            std::string::npos);
  EXPECT_NE(
      pose_error(R"([{"annotations": [{"class": "HeadPoint", "id": "tool1", "y": 2}]}])").find("x"),
      std::string::npos);
  EXPECT_NE(pose_error(R"([{"annotations": [{"class": "HeadPoint", "id": "tool1", "x": 1, "y": 2},
                          {"class": "HeadPoint", "id": "tool1", "x": 1, "y": 2}]}])")
                .find("twice"),
            std::string::npos);
  EXPECT_NE(pose_error(kPoseJson, "tool7").find("tool7"), std::string::npos);
  EXPECT_NE(pose_error(R"([{"filename": "img_99999999999.png", "annotations": [
                          {"class": "HeadPoint", "id": "tool1", "x": 1, "y": 2}]}])")
                .find("frame index"),
            std::string::npos);
  EXPECT_NE(pose_error("[{\"annotations\": 3}]").find("annotations"), std::string::npos);
  EXPECT_NE(pose_error("[").find("labels.json"), std::string::npos);
  EXPECT_NE(pose_error("[3]").find("labels.json"), std::string::npos);
  EXPECT_EQ(pose_error(kPoseJson), "");
}

TEST(TipCsv, ReadsNamedColumnsInAnyFrameOrder) {
  const std::vector<EndoVisFrame> f = parse_tip_csv(
      "frame,tip_x,tip_y,shaft_end_x,shaft_end_y\n"
      "3,30.5,31,1,2\n"
      "0,10,11,nan,nan\n",
      "tips.csv");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0].head, Eigen::Vector2d(10, 11));
  EXPECT_FALSE(f[0].shaft_end.allFinite());
  EXPECT_EQ(f[3].head, Eigen::Vector2d(30.5, 31));
  EXPECT_EQ(f[3].shaft_end, Eigen::Vector2d(1, 2));
  EXPECT_FALSE(f[1].head.allFinite());
  const std::vector<EndoVisFrame> g = parse_tip_csv("tip_y,tip_x\n1,2\n3,4\n", "tips.csv");
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[1].head, Eigen::Vector2d(4, 3));  // line order, columns by name
}

TEST(TipCsv, BadFilesNameTheColumnOrLine) {
  auto error = [](const std::string& text) -> std::string {
    try {
      (void)parse_tip_csv(text, "tips.csv");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error("1,2\n3,4\n").find("header"), std::string::npos);
  EXPECT_NE(error("tip_x,tip_z\n1,2\n").find("tip_z"), std::string::npos);
  EXPECT_NE(error("tip_x,shaft_end_x\n1,2\n").find("tip_y"), std::string::npos);
  EXPECT_NE(error("frame,tip_x,tip_y\n1,2,3\n1,2,3\n").find("twice"), std::string::npos);
  EXPECT_NE(error("frame,tip_x,tip_y\n1.5,2,3\n").find("integer"), std::string::npos);
  EXPECT_NE(error("frame,tip_x,tip_y\n-1,2,3\n").find("frame index"), std::string::npos);
  EXPECT_NE(error("frame,tip_x,tip_y\n1e12,2,3\n").find("frame index"), std::string::npos);
  EXPECT_NE(error("frame,tip_x,tip_y\n1e300,2,3\n").find("frame index"), std::string::npos);
  EXPECT_NE(error("frame,tip_x,tip_y\n1,2\n").find("tips.csv"), std::string::npos);
}

class GroundTruthFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("onlinesurg_gt_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
  }
  fs::path dir_;
};

TEST_F(GroundTruthFolder, ReadGroundTruthPicksTheFormatByContent) {
  write("labels.json", kPoseJson);
  write("tips.csv", "frame,tip_x,tip_y\n0,5,6\n");
  write("endovis.csv", "1,2,0.5,3,4,0.1\nnan,nan,nan,nan,nan,nan\n");
  EXPECT_EQ(read_ground_truth(dir_ / "labels.json")[0].head, Eigen::Vector2d(50, 200));
  EXPECT_EQ(read_ground_truth(dir_ / "tips.csv")[0].head, Eigen::Vector2d(5, 6));
  const auto e = read_ground_truth(dir_ / "endovis.csv");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].head, Eigen::Vector2d(3, 4));
  EXPECT_THROW((void)read_ground_truth(dir_ / "missing.json"), InputError);
}

/// A synthetic sequence folder scored against its own truth rewritten as a pose annotation JSON
/// (clasper points either side of the tip) gives the same tip errors as ground_truth.csv.
TEST_F(GroundTruthFolder, TrackingScoresThePoseJsonLikeTheCsv) {
  SyntheticOptions o;
  o.frames = 12;
  const SyntheticSequence seq(o);
  write_sequence(dir_, seq);
  io::Json entries = io::Json::array();
  for (int i = 0; i < seq.size(); ++i) {
    const SyntheticTruth& t = seq.truth(i);
    io::Json annotations = io::Json::array();
    if (t.visible && i != 4) {  // frame 4 left unlabelled
      const Eigen::Vector2d n = t.state.side();
      const Eigen::Vector2d l = t.tip + 3.0 * n, r = t.tip - 3.0 * n;
      const Eigen::Vector2d s = t.state.end() + 50.0 * t.state.axis();
      for (const auto& [cls, p] :
           std::vector<std::pair<std::string, Eigen::Vector2d>>{{"LeftClasperPoint", l},
                                                                {"RightClasperPoint", r},
                                                                {"HeadPoint", t.state.end()},
                                                                {"ShaftPoint", s}})
        annotations.push_back({{"class", cls}, {"id", "tool1"}, {"x", p.x()}, {"y", p.y()}});
    }
    char name[64];
    std::snprintf(name, sizeof(name), "/x/Raw/img_%06d_raw.png", i + 1);
    entries.push_back({{"annotations", annotations}, {"class", "image"}, {"filename", name}});
  }
  write("labels.json", entries.dump());
  const auto kinematics = read_kinematics_csv(dir_ / "kinematics.csv");
  const auto csv = evaluate_sequence(folder_frames(dir_), kinematics,
                                     read_endovis_csv(dir_ / "ground_truth.csv"));
  const auto json =
      evaluate_sequence(folder_frames(dir_), kinematics, read_ground_truth(dir_ / "labels.json"));
  ASSERT_GT(csv.tip_error.count, 5);
  EXPECT_EQ(json.tip_error.count, csv.tip_error.count - 1);
  for (int i = 0; i < seq.size(); ++i) {
    if (i == 4 || !std::isfinite(csv.series.error_x[i])) continue;
    EXPECT_NEAR(json.series.error_x[i], csv.series.error_x[i], 1e-9) << i;
    EXPECT_NEAR(json.series.error_y[i], csv.series.error_y[i], 1e-9) << i;
  }
}

TEST(UndistortedFrames, MovesEachPointToItsIdealPixel) {
  const camera::PinholeCamera lens(160, 120, camera::Intrinsics{100, 100, 79.5, 59.5},
                                   camera::Distortion{-0.25, 0.05, 0, 0, 0});
  const Eigen::Vector2d ideal(140.0, 20.0);  // a corner, where the lens moves it most
  const Eigen::Vector2d xn((ideal.x() - 79.5) / 100.0, (ideal.y() - 59.5) / 100.0);
  const Eigen::Vector2d seen = lens.normalized_to_pixel(xn);
  ASSERT_GT((seen - ideal).norm(), 5.0);
  cv::Mat image(120, 160, CV_8UC3, cv::Scalar::all(0));
  cv::circle(image, cv::Point(std::lround(seen.x() * 16), std::lround(seen.y() * 16)), 3 * 16,
             cv::Scalar::all(255), cv::FILLED, cv::LINE_AA, 4);
  const FrameSource undistorted = undistorted_frames([&](std::size_t) { return image; }, lens);
  const cv::Mat out = *undistorted(0);
  cv::Mat grey;
  cv::cvtColor(out, grey, cv::COLOR_BGR2GRAY);
  const cv::Moments m = cv::moments(grey);
  ASSERT_GT(m.m00, 0.0);
  // The blob is stretched by the inverse lens, its centre lands within a pixel of `ideal`.
  EXPECT_LT((Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00) - ideal).norm(), 1.0);
  const camera::PinholeCamera pinhole(160, 120, camera::Intrinsics{100, 100, 79.5, 59.5});
  EXPECT_EQ(cv::norm(*undistorted_frames([&](std::size_t) { return image; }, pinhole)(0), image),
            0.0);
}

}  // namespace
}  // namespace onlinesurg::tracking

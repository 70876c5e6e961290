#include "onlinesurg/adapters/replay.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "adapters/harness.hpp"
#include "onlinesurg/robot/arm.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::adapters {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

/// InputError whose message names the file and contains `what`.
void expect_input_error(const std::function<void()>& f, const fs::path& path,
                        const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), path.string());
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(ReplayArm, KinematicsCsvIsPlayedBackInRealTime) {
  const fs::path dir = testing::make_temp_dir();
  const robot::SerialChain chain = robot::six_axis_arm();
  const ArmRecording rec = read_kinematics_csv(test::write_six_axis_csv(dir, 20), chain);
  ASSERT_EQ(rec.records.size(), 20u);
  ASSERT_EQ(rec.dof, 6);
  auto clock = std::make_shared<ManualClock>();
  ReplayArm arm(rec, {.name = "PSM3"}, clock);
  const TimePoint start = clock->now();
  EXPECT_NEAR(arm.duration_s(), 0.19, 1e-12);
  clock->advance(55ms);  // record 5 (t = 0.05 s) is the newest due
  const Sample<JointState> js = arm.measured_js();
  EXPECT_EQ(js.sequence, 6u);
  EXPECT_EQ(js.status, ReadStatus::kOk);
  EXPECT_NEAR(std::chrono::duration<double>(js.stamp - start).count(), 0.05, 1e-9);
  for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(js.value.position(j), 0.1 * (j + 1) + 0.05);
  // q̇ = 0.01 rad per 10 ms = 1 rad/s on every joint; cv = J q̇.
  EXPECT_TRUE(js.value.velocity.isApprox(Eigen::VectorXd::Constant(6, 1.0), 1e-9));
  const Sample<Eigen::Isometry3d> cp = arm.measured_cp();
  EXPECT_TRUE(cp.value.isApprox(chain.forward_kinematics(js.value.position), 1e-15));
  const robot::JointVector q(js.value.position);
  EXPECT_TRUE(arm.measured_cv().value.isApprox(
      chain.jacobian_world(q) * robot::JointVector::Constant(6, 1.0), 1e-9));
  fs::remove_all(dir);
}

TEST(ReplayArm, BrokenKinematicsCsvFailsNamingFileAndField) {
  const fs::path dir = testing::make_temp_dir();
  const robot::SerialChain chain = robot::six_axis_arm();
  const fs::path p = dir / "bad.csv";
  write_text(p, "time_s,q1,q2,q3,q4,q5,q6\n0,1,2,3,4,5,6\n0.1,1,2,3,4,5\n");
  expect_input_error([&] { static_cast<void>(read_kinematics_csv(p, chain)); }, p, "line 3");
  write_text(p, "0,1,2,3,4,5,6\n0.1,1,2,nan,4,5,6\n");
  expect_input_error([&] { static_cast<void>(read_kinematics_csv(p, chain)); }, p,
                     "data row 2, column 4");
  write_text(p, "0.2,1,2,3,4,5,6\n0.1,1,2,3,4,5,6\n");
  expect_input_error([&] { static_cast<void>(read_kinematics_csv(p, chain)); }, p,
                     "goes back in time");
  write_text(p, "time_s,q1,q2,q3,q4,q5,q6\n");
  expect_input_error([&] { static_cast<void>(read_kinematics_csv(p, chain)); }, p, "no kinematics");
  const fs::path missing = dir / "missing.csv";
  EXPECT_THROW(static_cast<void>(read_kinematics_csv(missing, chain)), InputError);
  fs::remove_all(dir);
}

/// A JIGSAWS line: arm a's 19 values are 100·a + k (k = 0…18), then a rotation about z by 0.1·(a+1)
/// in place of k = 3…11.
std::string jigsaws_line(double offset) {
  std::string line;
  for (int a = 0; a < 4; ++a) {
    double v[19];
    for (int k = 0; k < 19; ++k) v[k] = 0.001 * (100 * a + k) + offset;
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(0.1 * (a + 1), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) v[3 + 3 * r + c] = R(r, c);
    for (double x : v) line += std::to_string(x) + "    ";
  }
  return line + "\n";
}

TEST(ReplayArm, JigsawsArmReturnsTheFilesPoseTwistAndGripper) {
  const fs::path dir = testing::make_temp_dir();
  const fs::path p = dir / "Suturing_B001.txt";
  write_text(p, jigsaws_line(0.0) + jigsaws_line(0.5));
  const ArmRecording rec = read_jigsaws_arm(p, JigsawsArm::kSlaveRight);  // arm index 3
  ASSERT_EQ(rec.records.size(), 2u);
  EXPECT_EQ(rec.dof, 1);
  const ArmRecord& r1 = rec.records[1];
  EXPECT_NEAR(r1.time_s, 1.0 / 30.0, 1e-15);
  // xyz: 0.001·(300 + k) + 0.5 m → mm.
  EXPECT_TRUE(r1.pose.translation().isApprox(1000.0 * Eigen::Vector3d(0.8, 0.801, 0.802), 1e-5));
  EXPECT_TRUE(r1.pose.linear().isApprox(
      Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-5));
  EXPECT_NEAR(r1.twist(0), 1000.0 * (0.312 + 0.5), 1e-3);  // linear velocity, mm/s
  EXPECT_NEAR(r1.twist(3), 0.315 + 0.5, 1e-6);             // angular velocity, rad/s
  EXPECT_NEAR(r1.joints.position(0), 0.318 + 0.5, 1e-6);   // gripper angle
  auto clock = std::make_shared<ManualClock>();
  ReplayArm arm(rec, {}, clock);
  EXPECT_EQ(arm.measured_cp().sequence, 1u);
  clock->advance(40ms);
  EXPECT_TRUE(arm.measured_cp().value.isApprox(r1.pose));
  // Broken files: a short line, a non-finite value.
  write_text(p, jigsaws_line(0.0) + "1 2 3\n");
  expect_input_error([&] { static_cast<void>(read_jigsaws_arm(p, JigsawsArm::kSlaveLeft)); }, p,
                     "line 2");
  std::string bad = jigsaws_line(0.0);
  bad.replace(0, bad.find(' '), "inf");
  write_text(p, bad);
  EXPECT_THROW(static_cast<void>(read_jigsaws_arm(p, JigsawsArm::kMasterLeft)), InputError);
  fs::remove_all(dir);
}

TEST(ImageFolderStereoCamera, DeliversThePairsInOrderThenReportsTheEnd) {
  const fs::path dir = testing::make_temp_dir();
  const fs::path folder = test::write_pair_folder(dir, 3);
  // The sub-folder layout too: d/left.png, d/right.png sorts after the p* files.
  fs::create_directories(folder / "q_sub");
  cv::imwrite((folder / "q_sub" / "left.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(200)));
  cv::imwrite((folder / "q_sub" / "right.png").string(), cv::Mat(6, 8, CV_8UC1, cv::Scalar(205)));
  auto clock = std::make_shared<ManualClock>();
  ImageFolderStereoCamera camera(folder, {}, clock);
  ASSERT_EQ(camera.pairs().size(), 4u);
  for (int i = 0; i < 4; ++i) {
    clock->advance(1ms);
    const Sample<StereoImages> s = camera.read();
    ASSERT_EQ(s.status, ReadStatus::kOk);
    EXPECT_EQ(s.sequence, static_cast<std::uint64_t>(i + 1));
    EXPECT_EQ(s.stamp, clock->now());
    const int left = i < 3 ? 10 * i : 200;
    EXPECT_EQ(s.value.left.at<std::uint8_t>(2, 3), left);
    EXPECT_EQ(s.value.right.at<std::uint8_t>(2, 3), left + 5);
  }
  const Sample<StereoImages> end = camera.read();
  EXPECT_EQ(end.status, ReadStatus::kDisconnected);
  EXPECT_EQ(end.sequence, 4u);
  EXPECT_EQ(camera.dropped_frames(), 0u);
  fs::remove_all(dir);
}

TEST(ImageFolderStereoCamera, RealTimeReplayCountsSkippedPairsAsDropped) {
  const fs::path dir = testing::make_temp_dir();
  auto clock = std::make_shared<ManualClock>();
  ImageFolderStereoCamera camera(test::write_pair_folder(dir, 6),
                                 {.timing = ReplayTiming::kRealTime, .frame_rate_hz = 10.0}, clock);
  EXPECT_EQ(camera.read().sequence, 1u);
  clock->advance(350ms);  // pair 3 is due; pairs 1 and 2 were never read
  const Sample<StereoImages> s = camera.read();
  EXPECT_EQ(s.sequence, 4u);
  EXPECT_DOUBLE_EQ(s.value.source_time_s, 0.3);
  EXPECT_EQ(s.value.left.at<std::uint8_t>(0, 0), 30);
  EXPECT_EQ(camera.dropped_frames(), 2u);
  fs::remove_all(dir);
}

TEST(ImageFolderStereoCamera, BrokenFolderAndImagesFailCleanly) {
  const fs::path dir = testing::make_temp_dir();
  EXPECT_THROW(ImageFolderStereoCamera(dir / "missing"), InputError);
  expect_input_error([&] { ImageFolderStereoCamera c(dir); }, dir, "no stereo pairs");
  write_text(dir / "x_left.png", "not a png");
  write_text(dir / "x_right.png", "not a png");
  ImageFolderStereoCamera camera(dir);
  expect_input_error([&] { static_cast<void>(camera.read()); }, dir / "x_left.png", "");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace onlinesurg::adapters

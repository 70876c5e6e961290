#include "onlinesurg/gesture/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "test_trajectories.hpp"

namespace onlinesurg::gesture {
namespace {

using test::helix;

TEST(TrajectoryCsv, RoundTripsAndRejectsBadFiles) {
  Trajectory t = helix(5, 0.1);
  t.samples[2].instrument[kLeft].force_n = {0.1, 0.2, 0.3};
  t.samples[2].instrument[kLeft].gripper = 1;
  const std::string text = io::format_csv(trajectory_table(t));
  const Trajectory back = parse_trajectory_csv(text, "t.csv");
  ASSERT_EQ(back.size(), t.size());
  EXPECT_EQ(back.samples[2].instrument[kLeft].force_n, t.samples[2].instrument[kLeft].force_n);
  EXPECT_EQ(back.samples[4].instrument[kRight].position_mm,
            t.samples[4].instrument[kRight].position_mm);
  const std::string row = "0,1,2,3,0,0,0,0,4,5,6,0,0,0,1\n";
  EXPECT_NO_THROW((void)parse_trajectory_csv(row, "x"));
  EXPECT_THROW((void)parse_trajectory_csv(row + "0.1,1,2,3,0,0,0,0,4,5,6,0,0\n", "x"), InputError);
  EXPECT_THROW((void)parse_trajectory_csv("1,1,2,3,0,0,0,0,4,5,6,0,0,0,1\n" + row, "x"),
               InputError);
  EXPECT_THROW((void)parse_trajectory_csv("0,nan,2,3,0,0,0,0,4,5,6,0,0,0,1\n", "x"), InputError);
  EXPECT_THROW((void)parse_trajectory_csv("t,lx\n", "x"), InputError);
  EXPECT_THROW((void)read_trajectory_csv("/nonexistent/demo.csv"), InputError);
}

TEST(Jigsaws, PositionsThatOverflowWhenScaledNameTheFile) {
  std::string text;
  for (int c = 1; c <= 76; ++c) text += (c == 39 ? std::string("1e308") : std::string("0")) + " ";
  try {
    (void)parse_jigsaws_kinematics(text + "\n", "k.txt");  // 1e308 m × 1000 = inf mm
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.txt"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos);
  }
}

TEST(Jigsaws, NonFiniteSampleNamesFileAndLine) {
  std::string text;
  for (int n = 0; n < 3; ++n) {
    for (int c = 1; c <= 76; ++c) text += (n == 1 && c == 40 ? std::string("1e308") : "0.5") + " ";
    text += "\n";
  }
  try {
    (void)parse_jigsaws_kinematics(text, "Suturing_B001.txt");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "Suturing_B001.txt");
    EXPECT_NE(std::string(e.what()).find("line 2: slave left position"), std::string::npos)
        << e.what();
  }
}

TEST(Jigsaws, ReadsSlavePositionsAndGrippers) {
  std::string text;
  for (int n = 0; n < 3; ++n) {
    for (int c = 1; c <= 76; ++c)
      text += std::to_string(c == 57 ? -0.5 : c == 76 ? 0.5 : 0.001 * c + n) + " ";
    text += "\n";
  }
  const Trajectory t = parse_jigsaws_kinematics(text, "k.txt");
  ASSERT_EQ(t.size(), 3U);
  EXPECT_NEAR(t.samples[1].time_s, 1.0 / 30.0, 1e-12);
  EXPECT_NEAR(t.samples[0].instrument[kLeft].position_mm.x(), 39.0, 1e-9);  // column 39, m -> mm
  EXPECT_NEAR(t.samples[2].instrument[kRight].position_mm.z(), 60.0 + 2000.0, 1e-9);  // column 60
  EXPECT_EQ(t.samples[0].instrument[kLeft].gripper, 1.0);  // angle -0.5 < 0: closed
  EXPECT_EQ(t.samples[0].instrument[kRight].gripper, 0.0);
  EXPECT_EQ(t.samples[0].instrument[kLeft].force_n, Eigen::Vector3d::Zero());
  EXPECT_THROW((void)parse_jigsaws_kinematics("1 2 3\n", "k.txt"), InputError);
  const auto seg = parse_jigsaws_transcription("1 50 G1 \n51 120 G12\n", "t.txt");
  ASSERT_EQ(seg.size(), 2U);
  EXPECT_EQ(seg[1].gesture, "G12");
  EXPECT_EQ(seg[1].end_frame, 120);
  EXPECT_THROW((void)parse_jigsaws_transcription("10 5 G1\n", "t.txt"), InputError);
  EXPECT_THROW((void)parse_jigsaws_transcription("1 5 X\n", "t.txt"), InputError);
}

}  // namespace
}  // namespace onlinesurg::gesture

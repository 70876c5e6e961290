#include "onlinesurg/gesture/jigsaws.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::gesture {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

using testing::TempDir;

/// Both slave tool tips (m) and gripper angles (rad) for one frame.
struct Frame {
  Eigen::Vector3d left;
  Eigen::Vector3d right;
  double grip_left = 0.3;
  double grip_right = 0.3;
};

/// One 76-column JIGSAWS line: master columns and rotations/velocities are filled with plausible
/// constants (the reader ignores them), slave xyz in 39-41 / 58-60, grippers in 57 / 76.
std::string jigsaws_line(const Frame& f) {
  double v[76] = {};
  for (int base : {0, 19, 38, 57}) {
    v[base + 3] = v[base + 7] = v[base + 11] = 1.0;  // rotation matrix = identity
  }
  for (int k = 0; k < 3; ++k) {
    v[38 + k] = f.left[k];
    v[57 + k] = f.right[k];
    v[k] = 0.5 * f.left[k];  // master positions: anything
    v[19 + k] = 0.5 * f.right[k];
  }
  v[56] = f.grip_left;
  v[75] = f.grip_right;
  std::string line;
  char buf[32];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "    %.7e", x);
    line += buf;
  }
  return line + "\n";
}

/// A JIGSAWS-format task folder with three gesture kinds that differ in motion:
/// G1 one circular loop of the right hand, G2 a straight push of the left hand out and back, G3
/// both hands toward each other and back. Users differ in scale, speed and tremor. Returns the
/// number of labelled frames per user (an independent count for the frame-wise accuracy).
std::map<std::string, std::size_t> write_synthetic_jigsaws(const fs::path& dir,
                                                           const std::string& task,
                                                           std::uint32_t seed,
                                                           bool add_unseen_label = false) {
  fs::create_directories(dir / "kinematics" / "AllGestures");
  fs::create_directories(dir / "transcriptions");
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> normal(0, 1);
  std::map<std::string, std::size_t> labelled_frames;
  const std::vector<std::string> users = {"B", "C", "D"};
  for (std::size_t u = 0; u < users.size(); ++u) {
    const double scale = 0.8 + 0.4 * uni(rng);
    const double speed = 0.8 + 0.4 * uni(rng);
    const double tremor = 0.0001 + 0.0002 * uni(rng);  // 0.1-0.3 mm
    for (int trial = 1; trial <= 2; ++trial) {
      char stem[64];
      std::snprintf(stem, sizeof stem, "%s_%s%03d", task.c_str(), users[u].c_str(), trial);
      std::string kin;
      std::string tr;
      Eigen::Vector3d left(-0.02, 0.05, -0.1);
      Eigen::Vector3d right(0.02, 0.05, -0.1);
      int frame = 0;
      auto emit = [&](const Eigen::Vector3d& l, const Eigen::Vector3d& r) {
        Frame f{l + tremor * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)),
                r + tremor * Eigen::Vector3d(normal(rng), normal(rng), normal(rng))};
        kin += jigsaws_line(f);
        ++frame;
      };
      for (int k = 0; k < 8; ++k) emit(left, right);  // unlabelled frames before the first
      std::vector<int> plan = {1, 2, 3, 1, 2, 3, 1, 2, 3, 3, 1, 2};
      std::shuffle(plan.begin(), plan.end(), rng);
      if (add_unseen_label && u == 0 && trial == 1) plan.push_back(9);
      for (const int g : plan) {
        const int frames = static_cast<int>(std::lround((45 + 20 * uni(rng)) / speed));
        const int start = frame + 1;
        const Eigen::Vector3d l0 = left;
        const Eigen::Vector3d r0 = right;
        const Eigen::Vector3d push =
            Eigen::Vector3d(0.3 * normal(rng), 1.0, 0.2 * normal(rng)).normalized();
        for (int n = 1; n <= frames; ++n) {
          const double s = static_cast<double>(n) / frames;
          const double smooth = s * s * (3 - 2 * s);
          if (g == 1) {  // one loop, radius 12 mm
            const double th = 2 * kPi * smooth;
            right = r0 + scale * 0.012 * Eigen::Vector3d(std::cos(th) - 1, std::sin(th), 0);
          } else if (g == 2) {  // 30 mm straight out and back
            left = l0 + scale * 0.03 * std::sin(kPi * smooth) * push;
          } else if (g == 3) {  // toward each other by 12 mm each, and back
            const double v = std::sin(kPi * smooth);
            left = l0 + scale * 0.012 * v * Eigen::Vector3d::UnitX();
            right = r0 - scale * 0.012 * v * Eigen::Vector3d::UnitX();
          } else {  // the unseen label: both hands up and down
            const double v = std::sin(kPi * smooth);
            left = l0 + scale * 0.02 * v * Eigen::Vector3d::UnitZ();
            right = r0 + scale * 0.02 * v * Eigen::Vector3d::UnitZ();
          }
          emit(left, right);
        }
        tr +=
            std::to_string(start) + " " + std::to_string(frame) + " G" + std::to_string(g) + " \n";
        labelled_frames[users[u]] += static_cast<std::size_t>(frames);
        for (int k = 0; k < 3; ++k) emit(left, right);  // short unlabelled pause
      }
      std::ofstream(dir / "kinematics" / "AllGestures" / (std::string(stem) + ".txt")) << kin;
      std::ofstream(dir / "transcriptions" / (std::string(stem) + ".txt")) << tr;
    }
  }
  // A kinematics file without transcription (JIGSAWS has such trials): skipped and counted.
  std::ofstream(dir / "kinematics" / "AllGestures" / (task + "_D005.txt"))
      << jigsaws_line({Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()});
  return labelled_frames;
}

TEST(JigsawsLouo, ReadsTheTaskFolderLayout) {
  TempDir tmp;
  (void)write_synthetic_jigsaws(tmp.path(), "Suturing", 3);
  const JigsawsDataset data = read_jigsaws_task(tmp.path(), "Suturing");
  ASSERT_EQ(data.trials.size(), 6U);
  EXPECT_EQ(data.users(), (std::vector<std::string>{"B", "C", "D"}));
  EXPECT_EQ(data.trials[0].name, "Suturing_B001");
  EXPECT_EQ(data.trials[0].trial, "001");
  EXPECT_EQ(data.trials[5].user, "D");
  EXPECT_EQ(data.kinematics_without_transcription, 1U);
  EXPECT_EQ(data.transcription_without_kinematics, 0U);
  EXPECT_EQ(data.trials[0].segments.size(), 12U);
  EXPECT_EQ(data.trials[0].segments[0].start_frame, 9);  // after 8 unlabelled frames
}

TEST(JigsawsLouo, ClassifiesDistinguishableSyntheticGesturesAbove90Percent) {
  TempDir tmp;
  const auto frames = write_synthetic_jigsaws(tmp.path(), "Suturing", 7, true);
  const JigsawsDataset data = read_jigsaws_task(tmp.path(), "Suturing");
  const JigsawsEvaluation e = evaluate_jigsaws_louo(data);
  ASSERT_EQ(e.users.size(), 3U);
  EXPECT_EQ(e.confusion.labels, (std::vector<std::string>{"G1", "G2", "G3", "G9"}));
  std::size_t segments = 0;
  for (const JigsawsUserResult& u : e.users) {
    EXPECT_EQ(u.frames, frames.at(u.user)) << u.user;  // only frames inside segments count
    EXPECT_EQ(u.segments, u.user == "B" ? 25U : 24U);
    EXPECT_EQ(u.unseen_label_segments, u.user == "B" ? 1U : 0U);  // G9: only B performs it
    EXPECT_GE(u.segment_accuracy(), 0.9) << u.user << "\n" << e.confusion.counts;
    EXPECT_GE(u.frame_accuracy(), 0.9) << u.user;
    EXPECT_GT(u.training_segments, 40U);
    segments += u.segments;
  }
  EXPECT_GE(e.mean_segment_accuracy(), 0.9);
  EXPECT_GE(e.mean_frame_accuracy(), 0.9);
  EXPECT_EQ(e.confusion.total(), segments);
  // The G9 segment of B cannot be predicted when B is held out: counted wrong (not "G9").
  EXPECT_EQ(e.confusion.counts(3, 3), 0);
  // Pooled segment accuracy from the confusion matrix equals the per-user counts.
  std::size_t correct = 0;
  for (const auto& u : e.users) correct += u.correct_segments;
  EXPECT_NEAR(e.confusion.gesture_accuracy(),
              static_cast<double>(correct) / static_cast<double>(segments), 1e-12);
}

TEST(JigsawsLouo, BadInputGivesClearErrors) {
  TempDir tmp;
  EXPECT_THROW((void)read_jigsaws_task(tmp.path() / "absent", "Suturing"), InputError);
  EXPECT_THROW((void)read_jigsaws_task(tmp.path(), "Suturing"), InputError);  // no sub-folders
  (void)write_synthetic_jigsaws(tmp.path(), "Suturing", 11);
  EXPECT_THROW((void)read_jigsaws_task(tmp.path(), "Knot_Tying"), InputError);  // no such trial
  const fs::path kin = tmp.path() / "kinematics" / "AllGestures" / "Suturing_C002.txt";
  const fs::path tr = tmp.path() / "transcriptions" / "Suturing_C002.txt";
  std::string text;
  {
    std::ifstream in(kin);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  // A ragged line: 75 numbers.
  {
    std::string ragged = text;
    const std::size_t end = ragged.find('\n');
    const std::size_t last = ragged.rfind("    ", end);
    ragged.erase(last, end - last);
    std::ofstream(kin) << ragged;
  }
  try {
    (void)read_jigsaws_task(tmp.path(), "Suturing");
    ADD_FAILURE() << "ragged line accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Suturing_C002"), std::string::npos) << e.what();
  }
  std::ofstream(kin) << text;
  // A transcription segment past the last frame.
  const std::size_t frames = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  std::ofstream(tr, std::ios::app) << frames - 5 << " " << frames + 3 << " G2\n";
  try {
    (void)read_jigsaws_task(tmp.path(), "Suturing");
    ADD_FAILURE() << "segment outside the trial accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ends after"), std::string::npos) << e.what();
  }
  std::ofstream(tr) << "1 x G2\n";
  EXPECT_THROW((void)read_jigsaws_task(tmp.path(), "Suturing"), InputError);
  // One user only: leave-one-user-out is impossible.
  JigsawsDataset one;
  one.task = "Suturing";
  one.trials.push_back({"Suturing_B001", "B", "001", {}, {}});
  EXPECT_THROW((void)evaluate_jigsaws_louo(one), InvalidArgument);
  JigsawsEvaluationOptions bad;
  bad.recognizer.states = 0;
  EXPECT_FALSE(bad.is_valid(nullptr));
}

}  // namespace
}  // namespace onlinesurg::gesture

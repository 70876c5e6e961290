#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/gesture/jigsaws.hpp"
#include "onlinesurg/gesture/jigsaws_synthetic.hpp"
#include "onlinesurg/gesture/kinematics.hpp"
#include "onlinesurg/testing/temp_dir.hpp"

namespace onlinesurg::gesture {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

std::vector<SyntheticSurgeon> surgeons(int n, std::uint64_t seed) {
  std::vector<SyntheticSurgeon> out;
  for (int k = 0; k < n; ++k) {
    out.push_back(random_surgeon(seed + static_cast<std::uint64_t>(k), std::string(1, 'B' + k)));
  }
  return out;
}

TEST(JigsawsKinematics, FeaturesOfAKnownLine) {
  // Slave right: rotation Rz(0.5) about the tool axis, angular velocity R·(0, 0, 2) rad/s.
  Eigen::RowVectorXd line = Eigen::RowVectorXd::Zero(kJigsawsColumns);
  const Eigen::Matrix3d base = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int arm = 0; arm < 4; ++arm) {
    Eigen::Matrix3d r = base;
    if (arm == kSlaveRight) r = base * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) line[arm * kJigsawsArmColumns + 3 + 3 * i + j] = r(i, j);
    }
  }
  const int b = kSlaveRight * kJigsawsArmColumns;
  line.segment<3>(b) << 0.01, 0.02, 0.03;
  line.segment<3>(b + 12) << 0.1, 0.2, 0.3;
  const Eigen::Matrix3d r = base * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  line.segment<3>(b + 15) = (r * Eigen::Vector3d(0, 0, 2)).transpose();
  line[b + 18] = 0.8;
  // Reference = `base` for every arm: fit on a trial whose left/right share it... here fit on two
  // lines with the right arm at ±0.5 so its chordal mean is `base`.
  Eigen::MatrixXd trial(2, kJigsawsColumns);
  trial.row(0) = line;
  trial.row(1) = line;
  const Eigen::Matrix3d r2 = base * Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitZ());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) trial(1, b + 3 + 3 * i + j) = r2(i, j);
  }
  const KinematicNormalizer n = KinematicNormalizer::fit(trial, {.decimation = 1});
  EXPECT_EQ(n.options().dimension(), 26);
  Eigen::RowVectorXd f(26);
  n.frame_features(line, f);
  const int k = 13;  // the right arm's block
  EXPECT_LT((f.segment<3>(k) - Eigen::RowVector3d(0.01, 0.02, 0.03)).norm(), 1e-12);
  EXPECT_LT((f.segment<3>(k + 3) - Eigen::RowVector3d(0, 0, 0.5)).norm(), 1e-9);
  EXPECT_LT((f.segment<3>(k + 6) - Eigen::RowVector3d(0.1, 0.2, 0.3)).norm(), 1e-12);
  EXPECT_LT((f.segment<3>(k + 9) - Eigen::RowVector3d(0, 0, 2)).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(f[k + 12], 0.8);
  // Standardised over the two lines: every varying feature is ±1, constant ones 0.
  const Eigen::MatrixXd z = n.apply(trial);
  EXPECT_NEAR(z(0, k + 5), 1.0, 1e-9);
  EXPECT_NEAR(z(1, k + 5), -1.0, 1e-9);
  EXPECT_EQ(z(0, k), 0.0);
}

TEST(JigsawsKinematics, DecimationAveragesBlocks) {
  Eigen::MatrixXd trial = Eigen::MatrixXd::Zero(7, kJigsawsColumns);
  for (int arm = 0; arm < 4; ++arm) {
    for (int t = 0; t < 7; ++t) {
      trial(t, arm * kJigsawsArmColumns + 3) = trial(t, arm * kJigsawsArmColumns + 7) =
          trial(t, arm * kJigsawsArmColumns + 11) = 1;
      trial(t, arm * kJigsawsArmColumns + 18) = t;  // gripper 0..6
    }
  }
  KinematicFeatureOptions o{.positions = false,
                            .rotations = false,
                            .linear_velocities = false,
                            .angular_velocities = false,
                            .decimation = 3};
  const KinematicNormalizer n = KinematicNormalizer::fit(trial, o);
  const Eigen::MatrixXd f = n.apply(trial);
  ASSERT_EQ(f.rows(), 3);  // blocks {0,1,2} {3,4,5} {6}: means 1, 4, 6
  const double mean = (1 + 4 + 6) / 3.0;
  const double sd = std::sqrt(
      ((1 - mean) * (1 - mean) + (4 - mean) * (4 - mean) + (6 - mean) * (6 - mean)) / 3.0);
  EXPECT_NEAR(f(0, 0), (1 - mean) / sd, 1e-12);
  EXPECT_NEAR(f(2, 1), (6 - mean) / sd, 1e-12);
}

TEST(JigsawsKinematics, SyntheticFolderReadsAsTheRealLayout) {
  TempDir dir;
  const auto us = surgeons(2, 40);
  EXPECT_EQ(write_synthetic_jigsaws(dir.path(), "Suturing", us, 2, 1), 4U);
  EXPECT_TRUE(fs::exists(dir.path() / "kinematics" / "AllGestures" / "Suturing_B001.txt"));
  EXPECT_TRUE(fs::exists(dir.path() / "transcriptions" / "Suturing_C002.txt"));
  const JigsawsDataset data = read_jigsaws_task(dir.path(), "Suturing");
  ASSERT_EQ(data.trials.size(), 4U);
  const SyntheticKinematics k = synthesize_jigsaws_trial(us[0], 1, 1);
  ASSERT_EQ(data.trials[0].columns.rows(), k.columns.rows());
  EXPECT_LT((data.trials[0].columns - k.columns).cwiseAbs().maxCoeff(), 1e-6);
  ASSERT_EQ(data.trials[0].segments.size(), k.segments.size());
  EXPECT_EQ(data.trials[0].segments[1].gesture, "G2");
  // The slave positions become the trajectory (mm), as parse_jigsaws_kinematics gives them.
  EXPECT_NEAR(data.trials[0].kinematics.samples[5].instrument[kRight].position_mm.x(),
              1000 * k.columns(5, kSlaveRight * kJigsawsArmColumns), 1e-3);
}

TEST(JigsawsKinematics, KinematicFeaturesAndGaussianHmmBeatPathFeaturesLouo) {
  TempDir dir;
  write_synthetic_jigsaws(dir.path(), "Suturing", surgeons(5, 70), 2, 3);
  const JigsawsDataset data = read_jigsaws_task(dir.path(), "Suturing");
  const auto t0 = std::chrono::steady_clock::now();
  JigsawsKinematicOptions options;
  options.decimation_candidates = {2, 4};  // the default {2, 3, 5} costs twice as much
  const JigsawsKinematicEvaluation fresh = evaluate_jigsaws_kinematic_louo(data, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const JigsawsEvaluation old = evaluate_jigsaws_louo(data);
  std::printf("kinematic: given %.3f (segments %.3f), unsegmented %.3f in %.1f s; path: %.3f\n",
              fresh.mean_given_frame_accuracy(), fresh.mean_given_segment_accuracy(),
              fresh.mean_unsegmented_frame_accuracy(), seconds, old.mean_frame_accuracy());
  for (const auto& u : fresh.users) {
    std::printf("  %s d=%d cv %.3f given %.3f unsegmented %.3f\n", u.user.c_str(), u.decimation,
                u.cv_frame_accuracy, u.given.frame_accuracy(), u.unsegmented.frame_accuracy());
  }
  // G1/G2 and G3/G4 share their paths, G6 hardly moves: the path features cannot tell them.
  EXPECT_LT(old.mean_frame_accuracy(), 0.75);
  EXPECT_GE(fresh.mean_given_frame_accuracy(), 0.90);
  EXPECT_GE(fresh.mean_given_frame_accuracy(), old.mean_frame_accuracy() + 0.2);
  EXPECT_GE(fresh.mean_unsegmented_frame_accuracy(), 0.80);
  for (const auto& u : fresh.users) {
    EXPECT_GE(u.given.frame_accuracy(), 0.8) << u.user;
    EXPECT_EQ(u.given.frames, u.unsegmented.frames) << u.user;
  }
  EXPECT_EQ(static_cast<std::size_t>(fresh.given_confusion.counts.sum()),
            static_cast<std::size_t>(fresh.unsegmented_confusion.counts.sum()));
}

TEST(JigsawsKinematics, PerUserNormalisationAndOneSpacing) {
  TempDir dir;
  write_synthetic_jigsaws(dir.path(), "Suturing", surgeons(3, 90), 2, 2);
  const JigsawsDataset data = read_jigsaws_task(dir.path(), "Suturing");
  JigsawsKinematicOptions o;
  o.normalization = KinematicNormalization::kPerUser;
  o.decimation_candidates = {3};
  const JigsawsKinematicEvaluation e = evaluate_jigsaws_kinematic_louo(data, o);
  ASSERT_EQ(e.users.size(), 3U);
  for (const auto& u : e.users) {
    EXPECT_EQ(u.decimation, 3);
    EXPECT_EQ(u.cv_frame_accuracy, 0.0);  // one candidate: no cross-validation
    EXPECT_GE(u.given.frame_accuracy(), 0.85) << u.user;
    EXPECT_GE(u.unsegmented.frame_accuracy(), 0.75) << u.user;
  }
}

TEST(JigsawsKinematics, OptionsAreChecked) {
  JigsawsKinematicOptions o;
  EXPECT_TRUE(o.is_valid(nullptr));
  o.decimation_candidates = {};
  EXPECT_FALSE(o.is_valid(nullptr));
  o.decimation_candidates = {0};
  EXPECT_FALSE(o.is_valid(nullptr));
  EXPECT_FALSE((KinematicFeatureOptions{.slave = false}).is_valid(nullptr));
}

}  // namespace
}  // namespace onlinesurg::gesture

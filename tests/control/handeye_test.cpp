#include "onlinesurg/control/handeye.hpp"

#include <gtest/gtest.h>

#include <tuple>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"

namespace onlinesurg::control {
namespace {

Eigen::Isometry3d true_x() {
  return make_transform(rotation_from_rodrigues(Eigen::Vector3d(0.1, -0.3, 0.2)),
                        Eigen::Vector3d(12, -4, 85));
}
Eigen::Isometry3d true_y() {
  return make_transform(rotation_from_rodrigues(Eigen::Vector3d(0.0, 0.1, 1.2)),
                        Eigen::Vector3d(400, 100, -50));
}

constexpr HandEyeMethod kAll[] = {HandEyeMethod::kCeres,   HandEyeMethod::kTsai,
                                  HandEyeMethod::kPark,    HandEyeMethod::kHoraud,
                                  HandEyeMethod::kAndreff, HandEyeMethod::kDaniilidis};

TEST(HandEye, AllMethodsRecoverTheTruthWithoutNoise) {
  const HandEyeData data = make_synthetic_hand_eye(true_x(), true_y(),
                                                   {.camera_rotation_noise = 0,
                                                    .camera_translation_noise = 0,
                                                    .robot_rotation_noise = 0,
                                                    .robot_translation_noise = 0});
  for (HandEyeMethod m : kAll) {
    const HandEyeResult r = calibrate_hand_eye(data, {.method = m});
    const PoseError e = pose_error(r.T_gripper_cam, true_x());
    EXPECT_LT(e.rotation, 1e-6) << to_string(m);
    EXPECT_LT(e.translation, 1e-4) << to_string(m);
  }
  const HandEyeResult ceres = calibrate_hand_eye(data);
  EXPECT_LT(ceres.rms_residual, 1e-6);
  EXPECT_LT(pose_error(ceres.T_base_target, true_y()).translation, 1e-5);
}

TEST(HandEye, CeresComparableToOpenCvOnNoisyData) {
  // Mean errors over 60 noisy data sets of 15 stations (camera and robot poses noisy, the default
  // σ) plus 30 sets with the robot as noisy as the camera; "best" is the OpenCV method with the
  // lowest mean. The joint maximum-likelihood estimate (true σ given) is at least as accurate as
  // the best closed form in both rotation (clearly: ×0.85, 4–5 standard errors of the paired
  // difference per level in the 150-set runs of bench/control/report.sh) and translation
  // (×0.97–0.99 there, 1.5–3.4 standard errors per level; the closed forms are close to
  // efficient in translation, so the margin is small).
  struct Level {
    SyntheticHandEyeOptions noise;
    int sets;
  };
  const Level levels[] = {{{}, 60},
                          {{.camera_rotation_noise = 1e-3,
                            .camera_translation_noise = 0.1,
                            .robot_rotation_noise = 1e-3,
                            .robot_translation_noise = 0.2},
                           30}};
  for (const Level& level : levels) {
    double t[6] = {}, r[6] = {};
    for (int seed = 1; seed <= level.sets; ++seed) {
      SyntheticHandEyeOptions so = level.noise;
      so.seed = 500u + static_cast<unsigned>(seed);
      const HandEyeData data = make_synthetic_hand_eye(true_x(), true_y(), so);
      for (int m = 0; m < 6; ++m) {
        const HandEyeResult res =
            calibrate_hand_eye(data, {.method = kAll[m],
                                      .camera_rotation_sigma = so.camera_rotation_noise,
                                      .camera_translation_sigma = so.camera_translation_noise,
                                      .robot_rotation_sigma = so.robot_rotation_noise,
                                      .robot_translation_sigma = so.robot_translation_noise});
        const PoseError e = pose_error(res.T_gripper_cam, true_x());
        t[m] += e.translation / level.sets;
        r[m] += e.rotation / level.sets;
      }
    }
    const double best_t = *std::min_element(t + 1, t + 6);
    const double best_r = *std::min_element(r + 1, r + 6);
    EXPECT_LE(r[0], 0.9 * best_r) << "rotation " << r[0] << " vs " << best_r;
    EXPECT_LE(t[0], best_t) << "translation " << t[0] << " vs " << best_t;
    std::printf("hand-eye %d sets: ceres/best rotation %.3f, translation %.3f\n", level.sets,
                r[0] / best_r, t[0] / best_t);
  }
}

TEST(HandEye, CameraOnlyModelWithoutRobotNoise) {
  // σ_robot = 0 selects the 12-parameter model; on data without robot noise it beats the best
  // closed form too.
  double t[6] = {}, r[6] = {};
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const HandEyeData data = make_synthetic_hand_eye(
        true_x(), true_y(),
        {.robot_rotation_noise = 0, .robot_translation_noise = 0, .seed = seed});
    for (int m = 0; m < 6; ++m) {
      const PoseError e = pose_error(
          calibrate_hand_eye(
              data, {.method = kAll[m], .robot_rotation_sigma = 0, .robot_translation_sigma = 0})
              .T_gripper_cam,
          true_x());
      t[m] += e.translation / 20;
      r[m] += e.rotation / 20;
    }
  }
  EXPECT_LE(r[0], *std::min_element(r + 1, r + 6));
  EXPECT_LE(t[0], 1.02 * *std::min_element(t + 1, t + 6));
  EXPECT_THROW((void)calibrate_hand_eye(make_synthetic_hand_eye(true_x(), true_y()),
                                        {.robot_rotation_sigma = 0}),
               InvalidArgument);
  EXPECT_THROW((void)calibrate_hand_eye(make_synthetic_hand_eye(true_x(), true_y()),
                                        {.camera_translation_sigma = 0}),
               InvalidArgument);
}

TEST(HandEye, RejectsBadInput) {
  HandEyeData data = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 5});
  HandEyeData two = data;
  two.T_base_gripper.resize(2);
  two.T_cam_target.resize(2);
  EXPECT_THROW((void)calibrate_hand_eye(two), InvalidArgument);
  HandEyeData mismatched = data;
  mismatched.T_cam_target.pop_back();
  EXPECT_THROW((void)calibrate_hand_eye(mismatched), InvalidArgument);
  data.T_cam_target[1].matrix()(0, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)calibrate_hand_eye(data), InvalidArgument);
}

TEST(HandEye, FileRoundTripAndMalformedFiles) {
  const auto dir = std::filesystem::temp_directory_path() / "onlinesurg_handeye_test";
  std::filesystem::create_directories(dir);
  const HandEyeData data = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 4});
  write_hand_eye_data(dir / "poses.yaml", data);
  const HandEyeData back = read_hand_eye_data(dir / "poses.yaml");
  ASSERT_EQ(back.T_base_gripper.size(), 4u);
  EXPECT_LT((back.T_cam_target[2].matrix() - data.T_cam_target[2].matrix()).norm(), 1e-9);
  std::ofstream(dir / "bad.yaml") << "%YAML:1.0\nstations:\n  - { T_base_gripper: 3 }\n";
  EXPECT_THROW((void)read_hand_eye_data(dir / "bad.yaml"), InputError);
  std::ofstream(dir / "scalar.yaml") << "%YAML:1.0\nstations:\n  - 3\n  - [1, 2]\n";
  EXPECT_THROW((void)read_hand_eye_data(dir / "scalar.yaml"), InputError);  // fuzzer finding
  std::ofstream(dir / "none.yaml") << "%YAML:1.0\nfoo: 1\n";
  EXPECT_THROW((void)read_hand_eye_data(dir / "none.yaml"), InputError);
  EXPECT_THROW((void)read_hand_eye_data(dir / "missing.yaml"), InputError);
  std::filesystem::remove_all(dir);
}

TEST(HandEye, PosesWithABadBottomRowOrHugeTranslationAreRefused) {
  const auto dir = std::filesystem::temp_directory_path() / "onlinesurg_handeye_rows_test";
  std::filesystem::create_directories(dir);
  for (const auto& [row, col, value] : {std::tuple{3, 0, 1.0}, std::tuple{0, 3, 1e308}}) {
    HandEyeData data = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 4});
    data.T_cam_target[2].matrix()(row, col) = value;
    write_hand_eye_data(dir / "poses.yaml", data);
    try {
      (void)read_hand_eye_data(dir / "poses.yaml");
      ADD_FAILURE() << row << "," << col;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("station 2"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace onlinesurg::control

namespace onlinesurg::control {
namespace {

/// Expects InvalidArgument whose message contains `part`.
void expect_refused(const HandEyeData& data, const std::string& part,
                    const HandEyeOptions& options = {}) {
  try {
    (void)calibrate_hand_eye(data, options);
    ADD_FAILURE() << "accepted, expected: " << part;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(HandEye, RefusesIdenticalStationsAsDegenerate) {
  const HandEyeData one = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 3});
  HandEyeData same;
  for (int i = 0; i < 6; ++i) {
    same.T_base_gripper.push_back(one.T_base_gripper[0]);
    same.T_cam_target.push_back(one.T_cam_target[0]);
  }
  expect_refused(same, "degenerate");
  // Rotations about one axis only do not determine X either.
  HandEyeData one_axis = same;
  for (int i = 0; i < 6; ++i) {
    const Eigen::Isometry3d turn =
        make_transform(rotation_from_rodrigues(Eigen::Vector3d(0, 0, 0.2 * i)), {0, 0, 0});
    one_axis.T_base_gripper[static_cast<std::size_t>(i)] = one.T_base_gripper[0] * turn;
  }
  expect_refused(one_axis, "degenerate");
}

TEST(HandEye, RefusesHugeTranslationsBadBottomRowsAndTooManyStations) {
  const HandEyeData data = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 5});
  HandEyeData far = data;
  far.T_cam_target[2].matrix()(1, 3) = 1e308;
  expect_refused(far, "kMaxHandEyeTranslationMm");
  HandEyeData row = data;
  row.T_base_gripper[1].matrix().row(3) << 1, 2, 3, 4;
  expect_refused(row, "bottom row");
  HandEyeData sheared = data;
  sheared.T_base_gripper[3].matrix()(0, 1) += 0.1;
  expect_refused(sheared, "orthonormal");
  const HandEyeData many = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 20});
  expect_refused(many, "max_stations = 10", {.max_stations = 10});
  EXPECT_NO_THROW((void)calibrate_hand_eye(many, {.method = HandEyeMethod::kPark}));
}

TEST(HandEye, ReaderRefusesBottomRowAndHugeTranslation) {
  const auto dir = std::filesystem::temp_directory_path() / "onlinesurg_handeye_reader_test";
  std::filesystem::create_directories(dir);
  HandEyeData data = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 4});
  data.T_base_gripper[2].matrix().row(3) << 1, 2, 3, 4;
  write_hand_eye_data(dir / "row.yaml", data);
  EXPECT_THROW((void)read_hand_eye_data(dir / "row.yaml"), InputError);
  data = make_synthetic_hand_eye(true_x(), true_y(), {.stations = 4});
  data.T_cam_target[0].matrix()(2, 3) = 1e308;
  write_hand_eye_data(dir / "far.yaml", data);
  try {
    (void)read_hand_eye_data(dir / "far.yaml");
    ADD_FAILURE() << "1e308 mm accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("far.yaml"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace onlinesurg::control

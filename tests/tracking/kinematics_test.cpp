#include "onlinesurg/tracking/kinematics.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/robot/trocar.hpp"
#include "onlinesurg/testing/arms.hpp"
#include "onlinesurg/testing/temp_dir.hpp"
#include "onlinesurg/tracking/synthetic.hpp"

namespace onlinesurg::tracking {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

using testing::hand_composed_puma;
using testing::random_q;
using testing::translation;

// A robot pair whose instrument, at the PUMA nominal configuration, holds its distal end at
// `end` (camera frame) with the shaft pointing from the trocar side into the view.
HybridKinematics make_robot(const camera::PinholeCamera& cam, const Eigen::Vector3d& end,
                            JointReadings* nominal) {
  const robot::InstrumentGeometry wrist;
  const robot::SerialChain arm = robot::six_axis_arm(translation(0, 0, 80));
  const robot::SerialChain camera_arm = robot::six_axis_arm(translation(0, 0, 380));
  JointReadings q;
  q.instrument << 0.0, kPi / 4, kPi, 0.0, kPi / 4, 0.0, 0.2, -0.3, 0.4, 0.1;
  q.camera << 0.3, kPi / 4, kPi, 0.0, kPi / 4, 0.0;
  const Eigen::Vector3d z = (end - Eigen::Vector3d(-80, -95, 70)).normalized();
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z.x() * z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  const Eigen::Isometry3d T_C_M = make_transform(R, end - wrist.shaft_length_mm * z);
  const Eigen::Isometry3d T_C_IB =
      T_C_M * arm.forward_kinematics(robot::JointVector(q.instrument.head<6>())).inverse();
  const Eigen::Isometry3d T_CB_IB =
      camera_arm.forward_kinematics(robot::JointVector(q.camera)) * T_C_IB;
  if (nominal) *nominal = q;
  return HybridKinematics(arm, wrist, camera_arm, T_CB_IB, cam);
}

TEST(HybridKinematics, NeedleDriverMatchesClosedFormWristAndJaws) {
  const camera::PinholeCamera cam = synthetic_camera();
  JointReadings q0;
  const HybridKinematics robot = make_robot(cam, {5, 8, 100}, &q0);
  const robot::InstrumentGeometry& g = robot.wrist();
  std::mt19937 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    JointReadings q = q0;
    const robot::JointVector dq = random_q(rng, 6, 0.1);
    for (int i = 0; i < 6; ++i) q.instrument(i) += dq(i);
    const robot::JointVector w = random_q(rng, 4, 1.2);
    for (int i = 0; i < 4; ++i) q.instrument(6 + i) = w(i);
    const auto pose = robot.instrument_in_camera(q);
    ASSERT_TRUE(pose);
    // (3.3) composed by hand: (ᶜᴮT_C)⁻¹ · ᶜᴮT_IB · ᴵᴮT_M.
    const Eigen::Isometry3d T_C_M =
        hand_composed_puma(robot::JointVector(q.camera), translation(0, 0, 380)).inverse() *
        robot.base_to_base() *
        hand_composed_puma(robot::JointVector(q.instrument.head<6>()), translation(0, 0, 80));
    EXPECT_LT((pose->T_C_M.matrix() - T_C_M.matrix()).norm(), 1e-8);
    // The wrist in closed form, in the mount frame.
    const double r = w(0), p = w(1), psi1 = w(2), psi2 = w(3), psi = 0.5 * (psi1 + psi2);
    const Eigen::Vector3d xE(std::cos(r), std::sin(r), 0), yE(-std::sin(r), std::cos(r), 0);
    const Eigen::Vector3d zE = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d E = g.shaft_length_mm * zE;
    const Eigen::Vector3d u = std::cos(p) * zE - std::sin(p) * yE;  // pitched wrist link
    const Eigen::Vector3d W = E + g.wrist_length_mm * u;
    auto jaw = [&](double a, double len) {
      return Eigen::Vector3d(W + len * (std::cos(a) * u + std::sin(a) * xE));
    };
    EXPECT_LT((pose->axis.distal_end_mm - T_C_M * E).norm(), 1e-8);
    EXPECT_LT((pose->axis.direction + T_C_M.linear() * zE).norm(), 1e-10);
    EXPECT_LT((pose->T_C_E.linear() - T_C_M.linear() * Eigen::AngleAxisd(r, zE)).norm(), 1e-10);
    EXPECT_LT((pose->T_C_W.translation() - T_C_M * W).norm(), 1e-8);
    EXPECT_LT((pose->axis.tip_mm - T_C_M * jaw(psi, 0.5 * g.jaw_length_mm)).norm(), 1e-8);
    EXPECT_LT((pose->jaw_tip_1 - T_C_M * jaw(psi1, g.jaw_length_mm)).norm(), 1e-8);
    EXPECT_LT((pose->jaw_tip_2 - T_C_M * jaw(psi2, g.jaw_length_mm)).norm(), 1e-8);
    EXPECT_NEAR(pose->clasper_rad, std::abs(psi1 - psi2), 1e-12);
  }
}

TEST(HybridKinematics, PredictionIsPinholeProjectionOfForwardKinematicsPoints) {
  // A distorted laparoscope: the remap of (3.4) is part of g.
  const camera::PinholeCamera cam(720, 576, {520.0, 515.0, 361.0, 286.0, 0.0},
                                  {-0.18, 0.04, 0.001, -0.0008, 0.0});
  JointReadings q0;
  const HybridKinematics robot = make_robot(cam, {-10, 12, 110}, &q0);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 10; ++trial) {
    JointReadings q = q0;
    q.time_s = 0.04 * trial;
    const robot::JointVector dq = random_q(rng, 6, 0.03);
    for (int i = 0; i < 6; ++i) q.instrument(i) += dq(i);
    const auto pose = robot.instrument_in_camera(q);
    const auto pred = robot.predict(q);
    ASSERT_TRUE(pose && pred);
    const Eigen::Vector3d E = pose->T_C_E.translation();
    const Eigen::Vector3d up = -pose->T_C_E.linear().col(2);
    const Eigen::Vector3d side = up.cross(E).normalized();
    const Eigen::Vector2d c1 = *cam.project(E + 4.0 * side), c2 = *cam.project(E - 4.0 * side);
    const Eigen::Vector2d k3 = *cam.project(E + 60.0 * up);
    const Eigen::Vector2d tip = *cam.project(pose->axis.tip_mm);
    const bool same = (pred->k1 - c1).norm() < (pred->k1 - c2).norm();
    EXPECT_LT((pred->k1 - (same ? c1 : c2)).norm(), 1e-9);
    EXPECT_LT((pred->k2 - (same ? c2 : c1)).norm(), 1e-9);
    EXPECT_LT((pred->k3 - k3).norm(), 1e-9);
    EXPECT_LT((pred->tip - tip).norm(), 1e-9);
    EXPECT_LT((pred->position_mm - E).norm(), 1e-9);
    EXPECT_DOUBLE_EQ(pred->time_s, q.time_s);
    // θ of s̃ points from the distal end towards k3.
    const ShaftState s = state_from_prediction(*pred);
    const Eigen::Vector2d mid = 0.5 * (c1 + c2);
    EXPECT_NEAR(s.theta, std::atan2(k3.y() - mid.y(), k3.x() - mid.x()), 1e-9);
  }
}

TEST(HybridKinematics, BadInputIsRejected) {
  const camera::PinholeCamera cam = synthetic_camera();
  JointReadings q;
  const HybridKinematics robot = make_robot(cam, {5, 8, 100}, &q);
  JointReadings bad = q;
  bad.instrument(3) = std::nan("");
  EXPECT_FALSE(robot.instrument_in_camera(bad));
  EXPECT_FALSE(robot.predict(bad));
  bad = q;
  bad.camera(0) = INFINITY;
  EXPECT_FALSE(robot.predict(bad));
  bad = q;
  bad.time_s = std::nan("");
  EXPECT_FALSE(robot.predict(bad));
  const robot::SerialChain arm = robot::six_axis_arm();
  const robot::SerialChain short_arm({robot::DhJoint{}, robot::DhJoint{}});
  EXPECT_THROW(HybridKinematics(short_arm, {}, arm, Eigen::Isometry3d::Identity(), cam),
               InvalidArgument);
  EXPECT_THROW(HybridKinematics(arm, {}, short_arm, Eigen::Isometry3d::Identity(), cam),
               InvalidArgument);
  Eigen::Isometry3d sheared = Eigen::Isometry3d::Identity();
  sheared.linear()(0, 1) = 0.5;
  EXPECT_THROW(HybridKinematics(arm, {}, arm, sheared, cam), InvalidArgument);
  robot::InstrumentGeometry g;
  g.shaft_radius_mm = 0.0;
  EXPECT_THROW(HybridKinematics(arm, g, arm, Eigen::Isometry3d::Identity(), cam), InvalidArgument);
  // The instrument mirrored behind the camera (x, y, z) → (x, −y, −z): no prediction.
  const Eigen::Isometry3d T_CB_C = robot.camera_pose(q);
  const HybridKinematics behind = robot.with_base_to_base(
      T_CB_C *
      make_transform(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                     Eigen::Vector3d::Zero()) *
      T_CB_C.inverse() * robot.base_to_base());
  EXPECT_FALSE(behind.predict(q));
}

using testing::TempDir;

void expect_input_error(const fs::path& path, const std::string& field) {
  try {
    (void)read_robot_description(path);
    ADD_FAILURE() << "no error for " << field;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(field), std::string::npos) << what;
  }
}

TEST(RobotDescription, JsonRoundTripAndErrorsNameFileAndField) {
  TempDir dir;
  const camera::PinholeCamera cam(720, 576, {520.0, 515.0, 361.0, 286.0, 0.0},
                                  {-0.18, 0.04, 0.001, -0.0008, 0.0});
  JointReadings q;
  const HybridKinematics robot = make_robot(cam, {5, 8, 100}, &q);
  const fs::path file = dir.path() / "robot.json";
  write_robot_description(file, robot);
  const HybridKinematics back = read_robot_description(file);
  const auto a = robot.predict(q), b = back.predict(q);
  ASSERT_TRUE(a && b);
  EXPECT_LT((a->k1 - b->k1).norm() + (a->k3 - b->k3).norm() + (a->tip - b->tip).norm(), 1e-8);
  EXPECT_LT((robot.base_to_base().matrix() - back.base_to_base().matrix()).norm(), 1e-12);

  const io::Json good = io::read_json(file);
  auto write_variant = [&](const std::string& name, const std::function<void(io::Json&)>& edit) {
    io::Json j = good;
    edit(j);
    const fs::path p = dir.path() / name;
    std::ofstream(p) << j.dump();
    return p;
  };
  expect_input_error(write_variant("a.json", [](io::Json& j) { j.erase("base_to_base"); }),
                     "base_to_base");
  expect_input_error(
      write_variant("b.json", [](io::Json& j) { j["instrument_arm"]["dh"].erase(0); }), "dh");
  expect_input_error(write_variant("c.json",
                                   [](io::Json& j) {
                                     j["base_to_base"]["translation_mm"] = {1.0, 2.0};
                                   }),
                     "translation_mm");
  expect_input_error(
      write_variant("d.json", [](io::Json& j) { j["camera_arm"]["dh"][2]["type"] = "spherical"; }),
      "type");
  expect_input_error(
      write_variant("e.json", [](io::Json& j) { j["endowrist"]["shaft_radius_mm"] = -1.0; }),
      "shaft_radius_mm");
  expect_input_error(write_variant("f.json", [](io::Json& j) { j["camera"]["fx"] = "wide"; }),
                     "fx");
  expect_input_error(write_variant("g.json", [](io::Json& j) { j["camera"]["width"] = 0; }),
                     "camera");
  const fs::path broken = dir.path() / "broken.json";
  std::ofstream(broken) << "{ \"instrument_arm\": ";
  EXPECT_THROW((void)read_robot_description(broken), InputError);
  EXPECT_THROW((void)read_robot_description(dir.path() / "missing.json"), InputError);
}

TEST(JointCsv, RoundTripKeepsNanAndRejectsWrongColumns) {
  TempDir dir;
  std::vector<JointReadings> rows(3);
  for (int i = 0; i < 3; ++i) {
    rows[static_cast<std::size_t>(i)].time_s = 0.04 * i;
    rows[static_cast<std::size_t>(i)].instrument.setLinSpaced(0.1 * i, 1.0 + i);
    rows[static_cast<std::size_t>(i)].camera.setConstant(-0.5 * i);
  }
  rows[1].instrument(4) = std::nan("");
  const fs::path file = dir.path() / "joints.csv";
  write_joint_csv(file, rows);
  const std::vector<JointReadings> back = read_joint_csv(file);
  ASSERT_EQ(back.size(), 3U);
  EXPECT_TRUE(std::isnan(back[1].instrument(4)));
  EXPECT_FALSE(back[1].finite());
  EXPECT_EQ(back[2].instrument, rows[2].instrument);
  EXPECT_EQ(back[2].camera, rows[2].camera);
  EXPECT_EQ(back[2].time_s, rows[2].time_s);
  EXPECT_EQ(joint_csv_header().size(), static_cast<std::size_t>(kJointColumns));
  const fs::path bad = dir.path() / "bad.csv";
  std::ofstream(bad) << "0,1,2,3\n";
  try {
    (void)read_joint_csv(bad);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos) << e.what();
  }
}

TEST(RobotDescription, DeeplyNestedJsonIsRefusedNotCopied) {
  // 150,000 deep crashed (stack overflow) while the tree was copied.
  TempDir dir;
  const fs::path file = dir.path() / "deep_robot.json";
  io::write_file_atomic(
      file, "{\"instrument_arm\": " + std::string(150000, '[') + std::string(150000, ']') + "}");
  try {
    (void)read_robot_description(file);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("deep_robot.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("max_nesting_depth"), std::string::npos) << e.what();
  }
}

TEST(JointCsv, HugeOrInfiniteJointsAreRefusedNamingTheFile) {
  TempDir dir;
  for (const char* value : {"1e308", "inf"}) {
    std::vector<JointReadings> rows(2);
    const fs::path file = dir.path() / "huge.csv";
    write_joint_csv(file, rows);
    std::string text = io::read_file(file);
    text.replace(text.rfind(",0\n"), 3, std::string(",") + value + "\n");
    io::write_file_atomic(file, text);
    try {
      (void)read_joint_csv(file);
      ADD_FAILURE() << value;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("huge.csv"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("data row 2, column 17"), std::string::npos) << e.what();
    }
  }
}

TEST(SyntheticJointSpace, InverseKinematicsReproducesTheDesignedMotionThroughTheTrocar) {
  SyntheticOptions image_space;
  image_space.frames = 60;
  SyntheticOptions joint = image_space;
  joint.joint_space = true;
  const SyntheticSequence a(image_space), b(joint);
  ASSERT_TRUE(b.joint_space());
  EXPECT_FALSE(a.joint_space());
  EXPECT_THROW((void)a.joints(0), InvalidArgument);
  const Eigen::Vector3d trocar(-80.0, -95.0, 70.0);
  for (int i = 0; i < b.size(); ++i) {
    // The exact joint values through the true robot give the motion the image-space sequence
    // designs directly (distal end, shaft direction), and the shaft passes through the trocar.
    const auto pose = b.true_robot().instrument_in_camera(b.true_joints(i));
    ASSERT_TRUE(pose);
    EXPECT_LT((pose->axis.distal_end_mm - a.truth(i).axis.distal_end_mm).norm(), 1e-6) << i;
    EXPECT_LT((pose->axis.direction - a.truth(i).axis.direction).norm(), 1e-8) << i;
    EXPECT_LT(robot::rcm_distance(pose->T_C_E, trocar), 1e-6) << i;
    EXPECT_NEAR(b.truth(i).clasper_rad, pose->clasper_rad, 1e-12);
    // The prediction is the calibrated robot's forward kinematics of the noisy readings.
    const auto p = b.calibrated_robot().predict(b.joints(i));
    ASSERT_TRUE(p);
    EXPECT_LT((p->tip - b.prediction(i).tip).norm(), 1e-12);
  }
}

TEST(SyntheticJointSpace, BiasComesFromTheBaseToBaseCalibrationError) {
  SyntheticOptions o;
  o.frames = 60;
  o.joint_space = true;
  o.occlusion = o.exit_view = false;
  auto tip_errors = [](const SyntheticSequence& s) {
    std::vector<double> e;
    for (int i = 0; i < s.size(); ++i) e.push_back((s.prediction(i).tip - s.truth(i).tip).norm());
    return e;
  };
  const std::vector<double> biased = tip_errors(SyntheticSequence(o));
  SyntheticOptions exact = o;
  exact.base_rotation_error_deg = exact.base_translation_error_mm = 0.0;
  const std::vector<double> calibrated = tip_errors(SyntheticSequence(exact));
  exact.encoder_noise_rad = 0.0;
  const std::vector<double> noiseless = tip_errors(SyntheticSequence(exact));
  double mean_biased = 0, mean_calibrated = 0, max_noiseless = 0, max_step = 0;
  for (std::size_t i = 0; i < biased.size(); ++i) {
    mean_biased += biased[i] / static_cast<double>(biased.size());
    mean_calibrated += calibrated[i] / static_cast<double>(biased.size());
    max_noiseless = std::max(max_noiseless, noiseless[i]);
    if (i > 0) max_step = std::max(max_step, std::abs(biased[i] - biased[i - 1]));
  }
  std::printf(
      "[ joint space ] prediction tip error: mean %.1f px (0.4 deg, 2 mm), %.2f px "
      "(encoder noise only), max %.1e px (exact), largest frame-to-frame change %.2f px\n",
      mean_biased, mean_calibrated, max_noiseless, max_step);
  // The default calibration error gives the 10-40 px of the issue; encoder noise alone ~1 px;
  // exact readings and calibration give the truth.
  EXPECT_GT(mean_biased, 10.0);
  EXPECT_LT(mean_biased, 40.0);
  EXPECT_LT(mean_calibrated, 2.0);
  EXPECT_LT(max_noiseless, 1e-6);
  EXPECT_LT(max_step, 4.0);  // smooth, position dependent
}

}  // namespace
}  // namespace onlinesurg::tracking

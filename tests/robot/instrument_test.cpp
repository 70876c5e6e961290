#include "onlinesurg/robot/instrument.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/robot/trocar.hpp"

namespace onlinesurg::robot {
namespace {

TEST(InstrumentGeometry, DefaultsAreTheTrackersNeedleDriverAndValid) {
  const InstrumentGeometry g;
  std::string why;
  EXPECT_TRUE(g.is_valid(&why)) << why;
  EXPECT_EQ(g.shaft_length_mm, 300.0);
  EXPECT_EQ(g.shaft_radius_mm, 4.0);
  EXPECT_EQ(g.wrist_length_mm, 5.0);
  EXPECT_EQ(g.jaw_length_mm, 11.0);
  EXPECT_EQ(g.model_length_mm, 60.0);
  EXPECT_EQ(g.min_depth_mm, 5.0);
  EXPECT_EQ(g.max_depth_mm, 300.0);
}

TEST(InstrumentGeometry, InvalidFieldsAreNamed) {
  const auto why_of = [](const InstrumentGeometry& g) {
    std::string why;
    EXPECT_FALSE(g.is_valid(&why));
    return why;
  };
  EXPECT_NE(why_of({.shaft_length_mm = 0.0}).find("shaft_length_mm"), std::string::npos);
  EXPECT_NE(why_of({.shaft_radius_mm = -1.0}).find("shaft_radius_mm"), std::string::npos);
  EXPECT_NE(why_of({.wrist_length_mm = -0.1}).find("wrist_length_mm"), std::string::npos);
  EXPECT_NE(why_of({.jaw_length_mm = 0.0}).find("jaw_length_mm"), std::string::npos);
  EXPECT_NE(why_of({.model_length_mm = NAN}).find("model_length_mm"), std::string::npos);
  EXPECT_NE(why_of({.min_depth_mm = 0.0}).find("min_depth_mm"), std::string::npos);
  EXPECT_NE(why_of({.min_depth_mm = 10.0, .max_depth_mm = 10.0}).find("max_depth_mm"),
            std::string::npos);
  EXPECT_THROW((void)endowrist_chain({.jaw_length_mm = -1.0}), InvalidArgument);
}

// The wrist in closed form, in the mount frame M (Fig. 3.3): E = L·z, the pitched wrist link
// u = cos(p)·z − sin(p)·y_E, W = E + w·u, and the jaw direction cos(ψ)·u + sin(ψ)·x_E.
TEST(EndowristChain, MatchesClosedFormShaftWristAndJawFrames) {
  const InstrumentGeometry g{.shaft_length_mm = 250.0, .wrist_length_mm = 7.0};
  const SerialChain chain = endowrist_chain(g);
  ASSERT_EQ(chain.dof(), 3);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  for (int trial = 0; trial < 20; ++trial) {
    const double r = angle(rng), p = angle(rng), psi = angle(rng);
    JointVector q(3);
    q << r, p, psi;
    const Eigen::Vector3d xE(std::cos(r), std::sin(r), 0), yE(-std::sin(r), std::cos(r), 0);
    const Eigen::Vector3d zE = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d E = g.shaft_length_mm * zE;
    const Eigen::Vector3d u = std::cos(p) * zE - std::sin(p) * yE;
    const Eigen::Vector3d W = E + g.wrist_length_mm * u;
    const Eigen::Isometry3d F1 = chain.frame(q, 1), F3 = chain.frame(q, 3);
    EXPECT_LT((F1.translation() - E).norm(), 1e-10) << trial;
    EXPECT_LT((F1.linear().col(2) - xE).norm(), 1e-12) << trial;  // z_1 = pitch axis x_E
    EXPECT_LT((F3.translation() - W).norm(), 1e-10) << trial;
    EXPECT_LT((F3.linear().col(0) - (std::cos(psi) * u + std::sin(psi) * xE)).norm(), 1e-12)
        << trial;
  }
}

// The RCM chain with the wrist takes its wrist and jaw lengths from the same geometry: shaft end
// (DH frame 3) → yaw axis (frame 5) is the wrist, yaw axis → tip the jaw, in every configuration.
TEST(EndowristChain, RcmInstrumentUsesTheSameWristAndJawLengths) {
  const InstrumentGeometry g{.wrist_length_mm = 9.0, .jaw_length_mm = 10.0};
  const SerialChain rcm = make_rcm_instrument(Eigen::Isometry3d::Identity(), g, true);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  for (int trial = 0; trial < 10; ++trial) {
    JointVector q(6);
    q << angle(rng), angle(rng), 50.0, angle(rng), angle(rng), angle(rng);
    const Eigen::Vector3d E = rcm.frame(q, 3).translation(), W = rcm.frame(q, 5).translation();
    const Eigen::Vector3d tip = rcm.forward_kinematics(q).translation();
    EXPECT_NEAR((W - E).norm(), 9.0, 1e-9) << trial;
    EXPECT_NEAR((tip - W).norm(), 10.0, 1e-9) << trial;
  }
}

}  // namespace
}  // namespace onlinesurg::robot

#include "onlinesurg/core/se3.hpp"

#include <gtest/gtest.h>

#include "onlinesurg/core/random.hpp"

namespace onlinesurg {
namespace {

Eigen::Isometry3d random_transform(Random& rng) {
  const Eigen::Vector3d r(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
  const Eigen::Vector3d t(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
  return make_transform(rotation_from_rodrigues(r), t);
}

TEST(Skew, EqualsCrossProduct) {
  Random rng(3);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d a(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d b(rng.normal(), rng.normal(), rng.normal());
    EXPECT_LT((skew(a) * b - a.cross(b)).norm(), 1e-14);
    EXPECT_EQ((skew(a) + skew(a).transpose()).norm(), 0.0);
  }
}

TEST(Adjoint, TransformsRigidBodyVelocities) {
  // A body moving with twist_b (frame b attached to it): a point p_b fixed in b has velocity
  // v_b + w_b × p_b in b. Expressed in a, this must equal v_a + w_a × p_a with twist_a = Ad(T_a_b)
  // twist_b.
  Random rng(5);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Isometry3d T_a_b = random_transform(rng);
    Vector6d twist_b;
    for (int k = 0; k < 6; ++k) twist_b(k) = rng.normal();
    const Vector6d twist_a = adjoint(T_a_b) * twist_b;
    const Eigen::Vector3d p_b(rng.normal(), rng.normal(), rng.normal());
    const Eigen::Vector3d velocity_b = twist_b.head<3>() + twist_b.tail<3>().cross(p_b);
    const Eigen::Vector3d p_a = T_a_b * p_b;
    const Eigen::Vector3d velocity_a = twist_a.head<3>() + twist_a.tail<3>().cross(p_a);
    EXPECT_LT((velocity_a - T_a_b.linear() * velocity_b).norm(), 1e-10);
  }
}

TEST(Adjoint, ComposesLikeTransforms) {
  Random rng(7);
  const Eigen::Isometry3d T_a_b = random_transform(rng);
  const Eigen::Isometry3d T_b_c = random_transform(rng);
  EXPECT_LT((adjoint(T_a_b * T_b_c) - adjoint(T_a_b) * adjoint(T_b_c)).norm(), 1e-10);
  EXPECT_LT((adjoint(T_a_b.inverse()) - adjoint(T_a_b).inverse()).norm(), 1e-10);
}

TEST(ExpSe3, LogInvertsExp) {
  Random rng(11);
  for (int i = 0; i < 200; ++i) {
    Vector6d twist;
    for (int k = 0; k < 6; ++k) twist(k) = rng.uniform(-1.5, 1.5);
    if (i % 10 == 0) twist.tail<3>() *= 1e-10;  // the small-angle branch
    const Vector6d back = log_se3(exp_se3(twist));
    EXPECT_LT((back - twist).norm(), 1e-9) << "twist " << twist.transpose();
  }
}

TEST(ExpSe3, MatchesNumericalIntegration) {
  // exp of a constant body twist equals integrating dT/dt = T [twist] with small steps.
  Vector6d twist;
  twist << 0.3, -0.2, 0.5, 0.4, -0.7, 0.2;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const int steps = 20000;
  for (int i = 0; i < steps; ++i) T = T * exp_se3(twist / steps);
  Eigen::Isometry3d T_euler = Eigen::Isometry3d::Identity();
  for (int i = 0; i < steps; ++i) {
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.linear() = Eigen::Matrix3d::Identity() + skew(Eigen::Vector3d(twist.tail<3>() / steps));
    step.translation() = twist.head<3>() / steps;
    T_euler = T_euler * step;
  }
  EXPECT_LT((exp_se3(twist).matrix() - T.matrix()).norm(), 1e-9);
  EXPECT_LT((exp_se3(twist).matrix() - T_euler.matrix()).norm(), 1e-3);
}

TEST(Rodrigues, RoundTrip) {
  Random rng(13);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d r(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
    EXPECT_LT((rodrigues_from_rotation(rotation_from_rodrigues(r)) - r).norm(), 1e-10);
  }
  EXPECT_TRUE(rotation_from_rodrigues(Eigen::Vector3d::Zero()).isIdentity());
}

}  // namespace
}  // namespace onlinesurg

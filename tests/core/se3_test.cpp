#include "onlinesurg/core/se3.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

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

// ---- the templates on float and double, against closed forms -------------------------------

template <typename Scalar>
class Se3Typed : public ::testing::Test {
 protected:
  // Relative accuracy expected of a few chained operations.
  static constexpr double kTol = std::is_same_v<Scalar, float> ? 2e-5 : 1e-12;
};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(Se3Typed, Scalars);

TYPED_TEST(Se3Typed, ExpOfAScrewIsRotationAboutItsAxisPlusTranslationAlongIt) {
  using Scalar = TypeParam;
  using V3 = Eigen::Matrix<Scalar, 3, 1>;
  // ξ = [v; θ·a] with v ∥ a: R = rotation by θ about a, t = V(ω) v = v (W v = 0).
  const V3 axis = V3(Scalar(1), Scalar(-2), Scalar(2)) / Scalar(3);
  for (const double angle : {0.3, 1.2, 2.5, 1e-10}) {
    Vector6<Scalar> twist;
    twist.template head<3>() = Scalar(1.5) * axis;
    twist.template tail<3>() = Scalar(angle) * axis;
    const Isometry3<Scalar> T = exp_se3<Scalar>(twist);
    const Eigen::Matrix3d R_expected =
        Eigen::AngleAxisd(angle, axis.template cast<double>()).toRotationMatrix();
    EXPECT_LT((T.linear().template cast<double>() - R_expected).norm(), TestFixture::kTol) << angle;
    EXPECT_LT((T.translation() - Scalar(1.5) * axis).template cast<double>().norm(),
              TestFixture::kTol * 10)
        << angle;
  }
}

TYPED_TEST(Se3Typed, ExpOfARotationAboutZIsTheRotationMatrixAndLogInvertsIt) {
  using Scalar = TypeParam;
  // Rotation by θ about z with translation (x, 0, 0): the closed form of V(ω) gives
  // t = (sin θ/θ · x, (1 − cos θ)/θ · x, 0).
  const double theta = 0.8, x = 2.0;
  Vector6<Scalar> twist;
  twist.setZero();
  twist(0) = Scalar(x);
  twist(5) = Scalar(theta);
  const Isometry3<Scalar> T = exp_se3<Scalar>(twist);
  Eigen::Matrix3d Rz;
  Rz << std::cos(theta), -std::sin(theta), 0, std::sin(theta), std::cos(theta), 0, 0, 0, 1;
  EXPECT_LT((T.linear().template cast<double>() - Rz).norm(), TestFixture::kTol);
  const Eigen::Vector3d t(std::sin(theta) / theta * x, (1 - std::cos(theta)) / theta * x, 0.0);
  EXPECT_LT((T.translation().template cast<double>() - t).norm(), TestFixture::kTol * 10);
  const Vector6<Scalar> back = log_se3<Scalar>(T);
  EXPECT_LT((back - twist).template cast<double>().norm(), TestFixture::kTol * 10);
}

TYPED_TEST(Se3Typed, LogInvertsExpAndAdjointMatchesTheDoubleVersion) {
  using Scalar = TypeParam;
  Random rng(13);
  for (int i = 0; i < 100; ++i) {
    Vector6d twist;
    for (int k = 0; k < 6; ++k) twist(k) = rng.uniform(-1.5, 1.5);
    if (i % 10 == 0) twist.tail<3>() *= 1e-10;  // the small-angle branch
    const Vector6<Scalar> xi = twist.cast<Scalar>();
    const Isometry3<Scalar> T = exp_se3<Scalar>(xi);
    EXPECT_LT((log_se3<Scalar>(T) - xi).template cast<double>().norm(), TestFixture::kTol * 100)
        << i;
    EXPECT_LT((adjoint<Scalar>(T).template cast<double>() - adjoint(exp_se3(twist))).norm(),
              TestFixture::kTol * 100)
        << i;
    const Isometry3<Scalar> M = make_transform<Scalar>(T.linear(), T.translation());
    EXPECT_EQ(M.matrix(), T.matrix());
  }
}

TEST(Se3Double, TemplateAndDoubleOverloadsGiveTheSameBits) {
  Random rng(17);
  for (int i = 0; i < 50; ++i) {
    Vector6d twist;
    for (int k = 0; k < 6; ++k) twist(k) = rng.uniform(-2.0, 2.0);
    const Eigen::Isometry3d T = exp_se3(twist);
    EXPECT_EQ(T.matrix(), exp_se3<double>(twist).matrix());
    EXPECT_EQ(log_se3(T), log_se3<double>(T));
    EXPECT_EQ(adjoint(T), adjoint<double>(T));
  }
}

// ---- automatic differentiation with ceres::Jet ------------------------------------------------

using Jet6 = ceres::Jet<double, 6>;

TEST(Se3Jet, LogOfExpHasTheIdentityJacobian) {
  Random rng(19);
  for (int i = 0; i < 20; ++i) {
    Vector6<Jet6> xi;
    for (int k = 0; k < 6; ++k) xi(k) = Jet6(rng.uniform(-1.2, 1.2), k);
    const Vector6<Jet6> back = log_se3<Jet6>(exp_se3<Jet6>(xi));
    for (int r = 0; r < 6; ++r) {
      EXPECT_NEAR(back(r).a, xi(r).a, 1e-12) << i;
      for (int c = 0; c < 6; ++c) EXPECT_NEAR(back(r).v(c), r == c ? 1.0 : 0.0, 1e-9) << i;
    }
  }
}

// At the exact identity (where hand-eye residuals of perfect data sit) the derivative of log
// must survive: d log(exp(ξ))/dξ = I at ξ = 0, and d log(T·exp(ξ)) at a translated identity
// rotation has the rotation block I (Eigen::AngleAxis alone returns a constant zero there).
TEST(Se3Jet, LogKeepsItsDerivativeAtTheIdentityRotation) {
  Vector6<Jet6> xi;
  for (int k = 0; k < 6; ++k) xi(k) = Jet6(0.0, k);
  const Vector6<Jet6> back = log_se3<Jet6>(exp_se3<Jet6>(xi));
  for (int r = 0; r < 6; ++r) {
    EXPECT_EQ(back(r).a, 0.0);
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(back(r).v(c), r == c ? 1.0 : 0.0, 1e-15) << r << c;
  }
  // A pure translation t composed with a small motion: the rotation part of log is ω itself.
  const Isometry3<Jet6> T =
      make_transform<Jet6>(Eigen::Matrix<Jet6, 3, 3>::Identity(),
                           Eigen::Matrix<Jet6, 3, 1>(Jet6(10.0), Jet6(-4.0), Jet6(85.0))) *
      exp_se3<Jet6>(xi);
  const Vector6<Jet6> log_T = log_se3<Jet6>(T);
  for (int r = 3; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(log_T(r).v(c), r == c ? 1.0 : 0.0, 1e-15) << r << c;
  }
}

// The double overload agrees with Eigen::AngleAxis bit for bit away from the identity.
TEST(Se3, LogRotationIsEigensAngleAxisToTheBit) {
  Random rng(23);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d r(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    const Eigen::Isometry3d T =
        make_transform(rotation_from_rodrigues(r), Eigen::Vector3d(1, 2, 3));
    const Eigen::AngleAxisd aa(T.linear());
    const Eigen::Vector3d w = log_se3(T).tail<3>();
    EXPECT_EQ(w, Eigen::Vector3d(aa.axis() * aa.angle())) << i;
  }
}

TEST(Se3Jet, ExpDerivativeMatchesCentralDifferences) {
  Vector6d twist;
  twist << 0.3, -0.2, 0.5, 0.4, -0.7, 0.2;
  Vector6<Jet6> xi;
  for (int k = 0; k < 6; ++k) xi(k) = Jet6(twist(k), k);
  const Isometry3<Jet6> T = exp_se3<Jet6>(xi);
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Vector6d plus = twist, minus = twist;
    plus(k) += h;
    minus(k) -= h;
    const Eigen::Matrix4d numeric = (exp_se3(plus).matrix() - exp_se3(minus).matrix()) / (2.0 * h);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(T.matrix()(r, c).v(k), numeric(r, c), 1e-7);
    }
  }
}

}  // namespace
}  // namespace onlinesurg

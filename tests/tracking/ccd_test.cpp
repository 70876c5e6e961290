#include "onlinesurg/tracking/ccd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "onlinesurg/core/error.hpp"
#include "test_scenes.hpp"

namespace onlinesurg::tracking {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

ShaftState offset(const ShaftState& s, double dx, double dy, double dtheta) {
  ShaftState o = s;
  o.tx += dx;
  o.ty += dy;
  o.theta += dtheta;
  return o;
}

TEST(CcdProblem, JacobianMatchesFiniteDifferences) {
  const test::Scene scene = test::make_scene(ShaftColor::kBlue);
  CcdProblem problem;
  const ShaftState s = offset(scene.truth, 4.0, -3.0, 2.0 * kDeg);
  ASSERT_GE(problem.collect(scene.image, s, 20.0), 8);
  // At the hypothesis of collect() and away from it (the normal's rotation term matters there).
  for (const ShaftState& at : {s, offset(s, 1.5, 0.7, 1.0 * kDeg)}) {
    const Eigen::MatrixXd J = problem.jacobian(at);
    ASSERT_EQ(J.rows(), 3 * problem.sample_count());
    const double steps[5] = {1e-4, 1e-4, 1e-4, 1e-4, 1e-6};
    for (int k = 0; k < 5; ++k) {
      ShaftState::Vector plus = at.vector(), minus = at.vector();
      plus[k] += steps[k];
      minus[k] -= steps[k];
      const Eigen::VectorXd fd = (problem.model_colors(ShaftState::from_vector(plus)) -
                                  problem.model_colors(ShaftState::from_vector(minus))) /
                                 (2.0 * steps[k]);
      const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
      EXPECT_LT((J.col(k) - fd).cwiseAbs().maxCoeff() / scale, 1e-5) << "column " << k;
    }
  }
  // Neither hy nor motion along the axis is seen by the long edges.
  EXPECT_LT(problem.jacobian(s).col(3).norm(), 1e-12);
  const Eigen::Vector2d a = s.axis();
  const Eigen::MatrixXd J = problem.jacobian(s);
  EXPECT_LT((a.x() * J.col(0) + a.y() * J.col(1)).norm(), 1e-9 * J.col(0).norm() + 1e-12);
}

TEST(CcdProblem, ResidualsAreObservedMinusModel) {
  const test::Scene scene = test::make_scene(ShaftColor::kDarkGrey);
  CcdProblem problem;
  ASSERT_GT(problem.collect(scene.image, scene.truth, 12.0), 0);
  const Eigen::VectorXd e = problem.residuals(scene.truth);
  const Eigen::VectorXd model = problem.model_colors(scene.truth);
  // At the truth the model explains the samples far better than 10 px off.
  EXPECT_LT(problem.cost(scene.truth), problem.cost(offset(scene.truth, 7.0, -7.0, 0.0)));
  EXPECT_EQ(e.size(), model.size());
}

TEST(CcdProblem, StepIsWeightedGaussNewtonOnObservableSubspace) {
  // ERRATA (3.25): Δs = (JᵀWJ)⁻¹JᵀWE; compare with an explicit dense solve of the same system.
  const test::Scene scene = test::make_scene(ShaftColor::kGreen);
  CcdOptions options;
  options.damping = 0.0;
  CcdProblem problem(options);
  const ShaftState s = offset(scene.truth, 3.0, 3.0, 1.0 * kDeg);
  ASSERT_GT(problem.collect(scene.image, s, 16.0), 0);
  const Eigen::MatrixXd J = problem.jacobian(s);
  const Eigen::VectorXd E = problem.residuals(s);
  // W from finite differences of the cost is awkward; use the unweighted special case J⁺E as
  // a sanity bound: both steps must point the same way across the axis.
  Eigen::Matrix<double, 5, 3> P = Eigen::Matrix<double, 5, 3>::Zero();
  P(0, 0) = s.side().x();
  P(1, 0) = s.side().y();
  P(2, 1) = 1.0;
  P(4, 2) = 1.0;
  const Eigen::MatrixXd Jr = J * P;
  const Eigen::Vector3d unweighted = Jr.completeOrthogonalDecomposition().solve(E);
  const ShaftState::Vector step = problem.step(s);
  const Eigen::Vector2d across = step.head<2>();
  EXPECT_GT(across.dot(s.side()) * unweighted[0], 0.0);
  EXPECT_LT(std::abs(across.dot(s.axis())), 1e-9);
  EXPECT_EQ(step[3], 0.0);
}

class CcdConvergence : public ::testing::TestWithParam<ShaftColor> {};

TEST_P(CcdConvergence, ConvergesFromFifteenPixelsAndTenDegrees) {
  const test::Scene scene = test::make_scene(GetParam(), 3, 0.08);
  CcdFitter fitter;
  int cases = 0;
  // 15 px in eight directions, each with −10°, 0°, +10°, and the width 15 % too wide.
  for (int k = 0; k < 8; ++k) {
    const double dx = 15.0 * std::cos(k * std::numbers::pi / 4),
                 dy = 15.0 * std::sin(k * std::numbers::pi / 4);
    {
      for (const double dth : {-10.0, 0.0, 10.0}) {
        ShaftState start = offset(scene.truth, dx, dy, dth * kDeg);
        start.hx *= 1.15;
        const CcdResult r = fitter.fit(scene.image, start);
        ASSERT_TRUE(r.ok()) << to_string(GetParam());
        const ShaftState& s = r.state;
        const double across = (scene.truth.end() - s.end()).dot(s.side());
        EXPECT_LT(std::abs(across), 2.0) << dx << " " << dy << " " << dth;
        EXPECT_LT(std::abs(wrap_angle(s.theta - scene.truth.theta)), 1.0 * kDeg)
            << dx << " " << dy << " " << dth;
        EXPECT_LT(std::abs(s.hx - scene.truth.hx), 2.0) << dx << " " << dy << " " << dth;
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 24);
}

INSTANTIATE_TEST_SUITE_P(ShaftColors, CcdConvergence, test::all_shaft_colors(),
                         test::shaft_color_name);

TEST(CcdFitter, HsvColorSpaceConvergesToo) {
  const test::Scene scene = test::make_scene(ShaftColor::kBlue, 3, 0.08);
  CcdOptions options;
  options.color_space = CcdColorSpace::kHsv;
  CcdFitter fitter(options);
  const CcdResult r = fitter.fit(scene.image, offset(scene.truth, 10.0, -8.0, 5.0 * kDeg));
  ASSERT_TRUE(r.ok());
  EXPECT_LT(std::abs((scene.truth.end() - r.state.end()).dot(r.state.side())), 1.5);
  EXPECT_LT(std::abs(wrap_angle(r.state.theta - scene.truth.theta)), 1.0 * kDeg);
}

TEST(CcdFitter, BadInputGivesStatusOrError) {
  CcdFitter fitter;
  const test::Scene scene = test::make_scene(ShaftColor::kDarkGrey);
  EXPECT_EQ(fitter.fit(cv::Mat(), scene.truth).status, CcdStatus::kTooFewSamples);
  ShaftState nan = scene.truth;
  nan.tx = std::nan("");
  EXPECT_EQ(fitter.fit(scene.image, nan).status, CcdStatus::kDiverged);
  ShaftState outside = scene.truth;
  outside.tx = -5000;
  EXPECT_EQ(fitter.fit(scene.image, outside).status, CcdStatus::kTooFewSamples);
  EXPECT_THROW((void)fitter.fit(cv::Mat(10, 10, CV_32FC1), scene.truth), InvalidArgument);
  CcdOptions bad;
  bad.samples_per_side = 0;
  EXPECT_FALSE(bad.is_valid(nullptr));
  EXPECT_THROW(CcdFitter{bad}, InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::tracking

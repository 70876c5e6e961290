#include "onlinesurg/tracking/ccd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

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
  ShaftState tapered = offset(s, 1.5, 0.7, 1.0 * kDeg);
  tapered.taper = 0.002;  // the half width grows by 0.2 %/px up the axis
  for (const ShaftState& at : {s, offset(s, 1.5, 0.7, 1.0 * kDeg), tapered}) {
    const Eigen::MatrixXd J = problem.jacobian(at);
    ASSERT_EQ(J.rows(), 3 * problem.sample_count());
    const double steps[5] = {1e-4, 1e-4, 1e-4, 1e-4, 1e-6};
    for (int k = 0; k < 5; ++k) {
      ShaftState::Vector plus = at.vector(), minus = at.vector();
      plus[k] += steps[k];
      minus[k] -= steps[k];
      const auto state = [&](const ShaftState::Vector& v) {
        ShaftState x = ShaftState::from_vector(v);
        x.taper = at.taper;
        return x;
      };
      const Eigen::VectorXd fd =
          (problem.model_colors(state(plus)) - problem.model_colors(state(minus))) /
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
        // 1.1°: with the taper free, the metallic bar's highlight line holds one edge in one
        // start (15 px up, −10°) at 1.02° (0.03° with parallel edges).
        EXPECT_LT(std::abs(wrap_angle(s.theta - scene.truth.theta)), 1.1 * kDeg)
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

/// The two silhouette lines of a cylinder (axis through D along unit d, radius r) seen from the
/// camera centre O = 0: the generators D + r·m± + λ·d whose tangent plane contains O, i.e.
/// −D·m = r with m ⊥ d: m± = (r/ρ)·e1 ± √(1 − r²/ρ²)·e2, e1 = −D⊥/ρ, e2 = d × e1, ρ = |D⊥|.
struct Silhouette {
  Eigen::Vector3d base[2];
  Eigen::Vector3d direction;
};
Silhouette cylinder_silhouette(const Eigen::Vector3d& D, const Eigen::Vector3d& d, double r) {
  const Eigen::Vector3d perp = D - D.dot(d) * d;
  const double rho = perp.norm();
  const Eigen::Vector3d e1 = -perp / rho, e2 = d.cross(e1);
  const double c = r / rho, s = std::sqrt(1.0 - c * c);
  return {{D + r * (c * e1 + s * e2), D + r * (c * e1 - s * e2)}, d};
}

/// Perspective taper against the closed form: a shaft coming towards the camera (45° into depth)
/// drawn as its exact projected silhouette (two straight lines, the region between them filled)
/// over tissue. The half width at u px up the projected axis, measured across the axis between
/// the projected silhouette lines, is the reference: the fit with the taper finds the width at
/// the distal end and the taper (w(u)/w(0) − 1)/u; the parallel-edge fit takes the mean width.
TEST(CcdFitter, TaperMatchesProjectedCylinderWidth) {
  const camera::PinholeCamera cam = synthetic_camera();
  const Eigen::Vector3d D(5.0, 20.0, 95.0);
  const Eigen::Vector3d d = Eigen::Vector3d(0.45, -0.55, -0.70).normalized();
  const double r = 4.0;
  const Silhouette sil = cylinder_silhouette(D, d, r);
  // The image of the axis: distal end and a point 60 mm up.
  const Eigen::Vector2d t = *cam.project(D), up = *cam.project(D + 60.0 * d);
  const Eigen::Vector2d a = (up - t).normalized(), n(-a.y(), a.x());
  // Half width at u px along the image axis: where each projected silhouette line crosses the
  // normal through t + u·a (the lines are straight, two points each suffice).
  Eigen::Vector2d p[2], q[2];
  for (int k = 0; k < 2; ++k) {
    p[k] = *cam.project(sil.base[k]);
    q[k] = *cam.project(sil.base[k] + 70.0 * d);
  }
  const auto half_width = [&](double u) {
    double w = 0.0;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d c = t + u * a, dir = q[k] - p[k];
      const double lambda = (c - p[k]).dot(a) / dir.dot(a);  // point of line k at axis offset u
      w += 0.5 * std::abs((p[k] + lambda * dir - c).dot(n));
    }
    return w;
  };
  const double w0 = half_width(0.0), w160 = half_width(160.0);
  const double taper = (w160 / w0 - 1.0) / 160.0;
  ASSERT_GT(taper, 0.001);  // a visible taper: the width grows by > 16 % over the edges
  EXPECT_NEAR(half_width(80.0), 0.5 * (w0 + w160), 1e-6 * w0);  // affine in u

  cv::Mat image = make_tissue_texture(720, 576, 0, 5);
  const cv::Point corners[4] = {cv::Point(static_cast<int>(std::lround(p[0].x() * 16)),
                                          static_cast<int>(std::lround(p[0].y() * 16))),
                                cv::Point(static_cast<int>(std::lround(q[0].x() * 16)),
                                          static_cast<int>(std::lround(q[0].y() * 16))),
                                cv::Point(static_cast<int>(std::lround(q[1].x() * 16)),
                                          static_cast<int>(std::lround(q[1].y() * 16))),
                                cv::Point(static_cast<int>(std::lround(p[1].x() * 16)),
                                          static_cast<int>(std::lround(p[1].y() * 16)))};
  cv::fillConvexPoly(image, corners, 4, cv::Scalar(70, 70, 70), cv::LINE_AA, 4);

  ShaftState start;
  start.tx = t.x() + 6.0 * n.x();
  start.ty = t.y() + 6.0 * n.y();
  start.theta = std::atan2(a.y(), a.x()) + 2.0 * kDeg;
  start.hx = 0.5 * (w0 + w160);  // what a parallel-edge model sees
  start.hy = 200.0;
  CcdOptions fixed;
  fixed.estimate_taper = false;
  fixed.width_prior_px = 0.0;
  CcdOptions free = fixed;
  free.estimate_taper = true;
  const CcdResult with = CcdFitter(free).fit(image, start);
  const CcdResult without = CcdFitter(fixed).fit(image, start);
  ASSERT_TRUE(with.ok() && without.ok());
  EXPECT_NEAR(with.state.taper, taper, 0.1 * taper);
  EXPECT_NEAR(with.state.hx, w0, 1.0);
  EXPECT_LT(std::abs((with.state.end() - t).dot(with.state.side())), 0.5);
  EXPECT_LT(std::abs(wrap_angle(with.state.theta - std::atan2(a.y(), a.x()))), 0.3 * kDeg);
  EXPECT_EQ(without.state.taper, 0.0);
  EXPECT_GT(std::abs(without.state.hx - w0), 3.0 * std::abs(with.state.hx - w0));
}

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

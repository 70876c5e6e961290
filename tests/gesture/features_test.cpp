#include "onlinesurg/gesture/features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/gesture/trajectory.hpp"
#include "test_trajectories.hpp"

namespace onlinesurg::gesture {
namespace {

using test::helix;
using test::sample_at;

TEST(Resampling, ConsecutivePointsAreExactlyTheSpacingApart) {
  const Trajectory raw = helix(200, 0.1);
  const double l = 1.5;
  const Trajectory r = resample_equidistant(raw, l);
  ASSERT_GT(r.size(), 50U);
  for (std::size_t n = 1; n < r.size(); ++n) {
    Eigen::Matrix<double, 6, 1> a;
    Eigen::Matrix<double, 6, 1> b;
    a << r.samples[n - 1].instrument[0].position_mm, r.samples[n - 1].instrument[1].position_mm;
    b << r.samples[n].instrument[0].position_mm, r.samples[n].instrument[1].position_mm;
    EXPECT_NEAR((b - a).norm(), l, 1e-9) << n;  // (4.1)
    EXPECT_GE(r.samples[n].time_s, r.samples[n - 1].time_s);
  }
  // Every new point lies on the recorded helix: its radius is 20 mm up to the chord sagitta.
  for (const auto& s : r.samples) {
    EXPECT_NEAR(s.instrument[kRight].position_mm.head<2>().norm(), 20.0, 0.03);
  }
}

TEST(Resampling, InterpolatesTimestampsOnAStraightLineAtConstantSpeed) {
  Trajectory raw;
  for (int n = 0; n <= 10; ++n)
    raw.samples.push_back(sample_at(0.1 * n, {0, 0, 0}, {7.0 * n, 0, 0}));
  const Trajectory r = resample_equidistant(raw, 2.0);
  ASSERT_EQ(r.size(), 36U);  // 0, 2, …, 70 mm
  for (std::size_t n = 0; n < r.size(); ++n) {
    EXPECT_NEAR(r.samples[n].instrument[kRight].position_mm.x(), 2.0 * n, 1e-9);
    EXPECT_NEAR(r.samples[n].time_s, 2.0 * n / 70.0, 1e-12);  // 70 mm/s
  }
}

TEST(Resampling, RemovesPausesAndIsIndependentOfSpeed) {
  Trajectory slow;
  Trajectory fast;
  for (int n = 0; n <= 40; ++n)
    slow.samples.push_back(sample_at(0.1 * n, {0, 0, 0}, {n * 1.0, 0, 0}));
  for (int n = 0; n <= 10; ++n)
    fast.samples.push_back(sample_at(0.1 * n, {0, 0, 0}, {n * 4.0, 0, 0}));
  for (int n = 0; n < 20; ++n)
    fast.samples.push_back(sample_at(1.1 + 0.1 * n, {0, 0, 0}, {40, 0, 0}));
  const Trajectory a = resample_equidistant(slow, 3.0);
  const Trajectory b = resample_equidistant(fast, 3.0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t n = 0; n < a.size(); ++n) {
    EXPECT_NEAR(a.samples[n].instrument[kRight].position_mm.x(),
                b.samples[n].instrument[kRight].position_mm.x(), 1e-9);
  }
}

TEST(Resampling, RejectsBadInput) {
  Trajectory t = helix(10, 0.1);
  EXPECT_THROW((void)resample_equidistant(t, 0.0), InvalidArgument);
  EXPECT_THROW((void)resample_equidistant(t, std::nan("")), InvalidArgument);
  t.samples[5].time_s = 0.0;  // backwards
  EXPECT_THROW((void)resample_equidistant(t, 1.0), InvalidArgument);
  t = helix(10, 0.1);
  t.samples[3].instrument[kLeft].position_mm.y() = std::nan("");
  EXPECT_THROW((void)resample_equidistant(t, 1.0), InvalidArgument);
  EXPECT_TRUE(resample_equidistant(Trajectory{}, 1.0).empty());
}

TEST(Resampling, RefusesTinySpacingAndTooManyPointsBeforeAllocating) {
  const Trajectory t = helix(10, 0.1);
  EXPECT_THROW((void)resample_equidistant(t, 1e-300),
               InvalidArgument);  // allocated until bad_alloc
  EXPECT_THROW((void)resample_equidistant(t, 1e300), InvalidArgument);
  EXPECT_FALSE((FeatureOptions{.spacing_mm = 1e-300}).is_valid(nullptr));
  // A 1 km path at the smallest spacing: 10⁹ points, more than max_items (10⁷).
  Trajectory far;
  far.samples.push_back(sample_at(0, {0, 0, 0}, {0, 0, 0}));
  far.samples.push_back(sample_at(1, {0, 0, 0}, {1e6, 0, 0}));
  try {
    (void)resample_equidistant(far, kMinSpacingMm);
    ADD_FAILURE() << "10^9 resampled points accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_items"), std::string::npos) << e.what();
  }
  EXPECT_NEAR(static_cast<double>(resample_equidistant(far, 1e3).size()), 1001.0, 1.0);
}

TEST(Features, MatchHandComputedValuesWithCorrectedSinCos) {
  // Right hand: a right-angle turn; left hand still at the origin. Timestamps 0.5 s apart.
  Trajectory t;
  t.samples.push_back(sample_at(0.0, {0, 0, 0}, {10, 0, 0}));
  t.samples.push_back(sample_at(0.5, {0, 0, 0}, {12, 0, 0}));
  t.samples.push_back(sample_at(1.0, {0, 0, 0}, {12, 2, 0}));
  t.samples[1].instrument[kRight].force_n = {3, 4, 0};
  t.samples[1].instrument[kRight].gripper = 1;
  const Eigen::MatrixXd f = compute_features(t);
  ASSERT_EQ(f.rows(), 1);
  ASSERT_EQ(f.cols(), kFeatureCount);
  EXPECT_NEAR(f(0, 0), 0.0, 1e-12);  // cos 90° from the dot product (ERRATA (4.2))
  EXPECT_NEAR(f(0, 1), 1.0, 1e-12);  // sin 90° from the cross product (ERRATA (4.3))
  // β between Δp_i = (0,2,0) and v = p_left − p_right = (−12,0,0): 90°.
  EXPECT_NEAR(f(0, 2), 0.0, 1e-12);
  EXPECT_NEAR(f(0, 3), 1.0, 1e-12);
  EXPECT_NEAR(f(0, 4), 2.0 / 0.5, 1e-12);  // (4.4) right = dominant
  EXPECT_NEAR(f(0, 5), 0.0, 1e-12);
  EXPECT_NEAR(f(0, 6), 12.0, 1e-12);  // (4.5)
  EXPECT_NEAR(f(0, 7), 2.0, 1e-12);   // (4.6)
  EXPECT_EQ(f(0, 8), 1.0);            // (4.7)
  EXPECT_EQ(f(0, 9), 0.0);
  EXPECT_NEAR(f(0, 10), 5.0, 1e-12);  // (4.8)
  EXPECT_NEAR(f(0, 11), 0.0, 1e-12);
}

TEST(Features, AngleFeaturesAreCosAndSinOfTheTurn) {
  for (const double angle : {0.1, 0.7, 1.4, 2.5, 3.0}) {
    Trajectory t;
    t.samples.push_back(sample_at(0.0, {0, 0, 0}, {0, 0, 0}));
    t.samples.push_back(sample_at(0.1, {0, 0, 0}, {0, 0, 1}));
    t.samples.push_back(sample_at(0.2, {0, 0, 0}, {0, std::sin(angle), 1 + std::cos(angle)}));
    const Eigen::MatrixXd f = compute_features(t);
    EXPECT_NEAR(f(0, 0), std::cos(angle), 1e-12);
    EXPECT_NEAR(f(0, 1), std::sin(angle), 1e-12);
    EXPECT_NEAR(f(0, 0) * f(0, 0) + f(0, 1) * f(0, 1), 1.0, 1e-12);
  }
}

TEST(Features, MirroredHandsGiveTheSameFeatures) {
  Trajectory right = helix(60, 0.1);
  Trajectory left = right;
  for (auto& s : left.samples) std::swap(s.instrument[0], s.instrument[1]);
  const Eigen::MatrixXd a = extract_features(right);
  const Eigen::MatrixXd b = extract_features(left);
  ASSERT_EQ(a.rows(), b.rows());
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
  const Eigen::MatrixXd fixed = extract_features(right, {.order_by_activity = false});
  EXPECT_GT((a - fixed).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(FeatureNormalizer, MapsTrainingRangeToUnitInterval) {
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(20, kFeatureCount) * 5;
  Eigen::MatrixXd b = Eigen::MatrixXd::Random(10, kFeatureCount) * 3;
  a.col(11).setConstant(2.0);
  b.col(11).setConstant(2.0);
  const FeatureNormalizer n = FeatureNormalizer::fit({a, b});
  const Eigen::MatrixXd na = n.apply(a);
  const Eigen::MatrixXd nb = n.apply(b);
  for (int k = 0; k < 11; ++k) {
    EXPECT_NEAR(std::min(na.col(k).minCoeff(), nb.col(k).minCoeff()), 0.0, 1e-12);
    EXPECT_NEAR(std::max(na.col(k).maxCoeff(), nb.col(k).maxCoeff()), 1.0, 1e-12);
  }
  EXPECT_EQ(na.col(11).cwiseAbs().maxCoeff(), 0.0);  // constant feature -> 0
  const FeatureNormalizer back = FeatureNormalizer::from_json(n.to_json(), "t");
  EXPECT_EQ((back.apply(a) - na).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW((void)FeatureNormalizer::fit({}), InvalidArgument);
  EXPECT_THROW((void)n.apply(Eigen::MatrixXd::Zero(3, 5)), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::gesture

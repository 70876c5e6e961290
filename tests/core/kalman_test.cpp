#include "onlinesurg/core/kalman.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "onlinesurg/core/random.hpp"

namespace onlinesurg {
namespace {

TEST(KalmanFilter, ScalarRandomWalkReachesClosedFormSteadyState) {
  // s_t = s_{t-1} + w (var q), z = s + v (var r): the prior variance solves P² − qP − qr = 0.
  const double q = 0.3;
  const double r = 2.0;
  KalmanFilter<1, 1> filter(Eigen::Matrix<double, 1, 1>(0.0), KalmanOptions{q, r, 100.0});
  Random rng(1);
  for (int i = 0; i < 200; ++i) {
    filter.predict();
    ASSERT_EQ(filter.update(Eigen::Matrix<double, 1, 1>(rng.normal())).status,
              KalmanUpdateStatus::kOk);
  }
  const double prior = 0.5 * (q + std::sqrt(q * q + 4.0 * q * r));
  const double posterior = prior * r / (prior + r);
  EXPECT_NEAR(filter.covariance()(0, 0), posterior, 1e-12);
  filter.predict();
  EXPECT_NEAR(filter.covariance()(0, 0), prior, 1e-12);
}

TEST(KalmanFilter, PredictGrowsCovariance) {
  KalmanFilter<2, 1> filter(Eigen::Vector2d(0, 1), KalmanOptions{0.1, 1.0, 1.0});
  Eigen::Matrix2d F;
  F << 1, 0.04, 0, 1;  // constant velocity, 25 Hz
  filter.set_transition(F);
  const Eigen::Matrix2d before = filter.covariance();
  filter.predict();
  EXPECT_GT(filter.covariance().trace(), before.trace());
  EXPECT_NEAR(filter.state()(0), 0.04, 1e-15);
}

TEST(KalmanFilter, JosephUpdateMatchesTextbookFormAndStaysSymmetric) {
  Random rng(2);
  using Filter = KalmanFilter<4, 2>;
  Filter::StateMatrix A = Filter::StateMatrix::Random();
  const Filter::StateMatrix P0 = A * A.transpose() + Filter::StateMatrix::Identity();
  Filter filter(Filter::State::Zero(), P0);
  Filter::MeasurementMatrix H;
  H << 1, 0, 0.5, 0, 0, 1, 0, -0.3;
  Filter::MeasurementCovariance R;
  R << 0.5, 0.1, 0.1, 0.7;
  filter.set_measurement_model(H);
  filter.set_measurement_noise(R);
  const Filter::Measurement z(1.0, -2.0);
  filter.update(z);
  const Eigen::Matrix<double, 4, 2> K = P0 * H.transpose() * (H * P0 * H.transpose() + R).inverse();
  const Filter::StateMatrix textbook =
      (Filter::StateMatrix::Identity() - K * H) * P0;  // (2.25) as printed
  EXPECT_LT((filter.covariance() - textbook).norm(), 1e-10);
  EXPECT_LT((filter.state() - K * z).norm(), 1e-12);
  EXPECT_LT((filter.covariance() - filter.covariance().transpose()).norm(), 1e-15);
}

TEST(KalmanFilter, RejectsNonFiniteMeasurementsWithoutTouchingTheState) {
  KalmanFilter<1, 1> filter(Eigen::Matrix<double, 1, 1>(3.0), KalmanOptions{});
  filter.predict();
  const auto before = filter.state();
  const auto covariance = filter.covariance();
  const auto result = filter.update(Eigen::Matrix<double, 1, 1>(std::nan("")));
  EXPECT_EQ(result.status, KalmanUpdateStatus::kRejectedNonFinite);
  EXPECT_EQ(filter.state(), before);
  EXPECT_EQ(filter.covariance(), covariance);
}

TEST(KalmanFilter, RejectsSingularResidualCovariance) {
  KalmanFilter<1, 1> filter(Eigen::Matrix<double, 1, 1>(0.0), Eigen::Matrix<double, 1, 1>(0.0));
  filter.set_measurement_noise(Eigen::Matrix<double, 1, 1>(0.0));
  EXPECT_EQ(filter.update(Eigen::Matrix<double, 1, 1>(1.0)).status,
            KalmanUpdateStatus::kRejectedSingular);
}

TEST(KalmanFilter, NormalizedInnovationIsChiSquared) {
  // For a consistent filter the mean NIS equals the measurement dimension.
  const double q = 0.01;
  const double r = 0.25;
  KalmanFilter<1, 1> filter(Eigen::Matrix<double, 1, 1>(0.0), KalmanOptions{q, r, 1.0});
  Random rng(4);
  double truth = 0.0;
  double nis = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    truth += rng.normal(0.0, std::sqrt(q));
    filter.predict();
    nis += filter.update(Eigen::Matrix<double, 1, 1>(truth + rng.normal(0.0, std::sqrt(r))))
               .normalized_innovation_squared;
  }
  EXPECT_NEAR(nis / n, 1.0, 0.05);
}

TEST(KalmanFilterProperty, HostileMeasurementsAndModelsNeverLeaveNaN) {
  constexpr double kMax = std::numeric_limits<double>::max();
  const double hostile[] = {std::nan(""), INFINITY, -INFINITY, 1e300, -1e300, kMax, -kMax, 0.0};
  Random rng(1410);
  for (int trial = 0; trial < 50; ++trial) {
    KalmanFilter<2, 1> filter(Eigen::Vector2d::Zero(), KalmanOptions{});
    Eigen::Matrix2d F;
    F << 1, 0.01, 0, 1;
    filter.set_measurement_model(Eigen::Matrix<double, 1, 2>(1, 0));
    for (int k = 0; k < 2000; ++k) {
      const bool bad_model = rng.uniform() < 0.05;
      Eigen::Matrix2d Fk = F;
      if (bad_model) Fk(0, 1) = hostile[rng.index(8)];
      filter.set_transition(Fk);
      const auto before = filter.state();
      const bool predicted = filter.predict();
      if (!predicted) {
        EXPECT_EQ(filter.state(), before);
      }
      const double z = rng.uniform() < 0.3 ? hostile[rng.index(8)] : rng.normal(0.0, 10.0);
      const auto result = filter.update(Eigen::Matrix<double, 1, 1>(z));
      ASSERT_TRUE(filter.state().allFinite()) << trial << " " << k;
      ASSERT_TRUE(filter.covariance().allFinite()) << trial << " " << k;
      ASSERT_TRUE(result.residual.allFinite());
    }
  }
}

TEST(KalmanFilter, RejectsMeasurementsWhoseResidualOverflows) {
  constexpr double kMax = std::numeric_limits<double>::max();
  KalmanFilter<1, 1> filter(Eigen::Matrix<double, 1, 1>(-kMax), KalmanOptions{});
  const auto result = filter.update(Eigen::Matrix<double, 1, 1>(kMax));  // residual = +inf
  EXPECT_EQ(result.status, KalmanUpdateStatus::kRejectedNonFinite);
  EXPECT_EQ(filter.state()(0), -kMax);
  // A transition that overflows is not applied either.
  filter.set_transition(Eigen::Matrix<double, 1, 1>(10.0));
  EXPECT_FALSE(filter.predict());
  EXPECT_EQ(filter.state()(0), -kMax);
}

TEST(KalmanOptions, RejectsNonPositiveNoise) {
  std::string why;
  EXPECT_FALSE((KalmanOptions{.process_noise = 0.0}).is_valid(&why));
  EXPECT_NE(why.find("process_noise"), std::string::npos);
  EXPECT_THROW((KalmanFilter<1, 1>(Eigen::Matrix<double, 1, 1>(0.0),
                                   KalmanOptions{.measurement_noise = -1})),
               InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg

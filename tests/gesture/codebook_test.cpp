#include "onlinesurg/gesture/codebook.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/gesture/features.hpp"

namespace onlinesurg::gesture {
namespace {
Eigen::MatrixXd blobs(Random& rng, const Eigen::MatrixXd& truth, int per_blob, double sigma) {
  Eigen::MatrixXd data(truth.rows() * per_blob, truth.cols());
  for (Eigen::Index k = 0; k < truth.rows(); ++k) {
    for (int p = 0; p < per_blob; ++p) {
      for (Eigen::Index d = 0; d < truth.cols(); ++d) {
        data(k * per_blob + p, d) = truth(k, d) + rng.normal(0, sigma);
      }
    }
  }
  return data;
}

TEST(Codebook, QuantizeMatchesBruteForceNearestCenter) {
  Random rng(31);
  Eigen::MatrixXd centers(5, 3);
  for (int k = 0; k < 5; ++k) centers.row(k) << rng.uniform(), rng.uniform(), rng.uniform();
  const Codebook book(centers);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d v(rng.uniform(), rng.uniform(), rng.uniform());
    int best = 0;
    for (int k = 1; k < 5; ++k) {
      if ((centers.row(k).transpose() - v).norm() < (centers.row(best).transpose() - v).norm())
        best = k;
    }
    EXPECT_EQ(book.quantize(v), best);
  }
  EXPECT_THROW((void)book.quantize(Eigen::Vector2d(0, 0)), InvalidArgument);
}

TEST(Codebook, RecoversWellSeparatedClustersAndIsReproducible) {
  Random rng(37);
  Eigen::MatrixXd truth(4, 2);
  truth << 0, 0, 10, 0, 0, 10, 10, 10;
  const Eigen::MatrixXd data = blobs(rng, truth, 50, 0.5);
  const CodebookResult r = train_codebook(data, {.size = 4, .seed = 5});
  for (int k = 0; k < 4; ++k) {
    double nearest = 1e9;
    for (int c = 0; c < 4; ++c) {
      nearest = std::min(nearest, (r.codebook.centers().row(c) - truth.row(k)).norm());
    }
    EXPECT_LT(nearest, 0.3);
  }
  const CodebookResult again = train_codebook(data, {.size = 4, .seed = 5});
  EXPECT_EQ(again.codebook.centers(), r.codebook.centers());
  // Inertia as a brute-force sum over the points.
  double inertia = 0;
  for (Eigen::Index p = 0; p < data.rows(); ++p) {
    inertia +=
        (r.codebook.centers().row(r.codebook.quantize(data.row(p).transpose())) - data.row(p))
            .squaredNorm();
  }
  EXPECT_NEAR(inertia, r.summary.inertia, 1e-9 * inertia);
}

TEST(Codebook, InertiaComparableToOpenCvKmeansPlusPlus) {
  Random rng(41);
  Eigen::MatrixXd truth(8, 4);
  for (int k = 0; k < 8; ++k) {
    for (int d = 0; d < 4; ++d) truth(k, d) = rng.uniform(0, 1);
  }
  const Eigen::MatrixXd data = blobs(rng, truth, 40, 0.08);
  const CodebookResult ours = train_codebook(data, {.size = 8, .attempts = 5, .seed = 3});
  cv::Mat samples(static_cast<int>(data.rows()), 4, CV_32F);
  for (int r = 0; r < samples.rows; ++r) {
    for (int c = 0; c < 4; ++c) samples.at<float>(r, c) = static_cast<float>(data(r, c));
  }
  cv::Mat labels;
  cv::setRNGSeed(3);
  const double cv_inertia =
      cv::kmeans(samples, 8, labels,
                 cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-9), 5,
                 cv::KMEANS_PP_CENTERS);
  EXPECT_LT(ours.summary.inertia, cv_inertia * 1.05);
}

TEST(Codebook, SeedingPicksDataRowsAndHandlesDuplicates) {
  Eigen::MatrixXd data(6, 2);
  data << 1, 1, 1, 1, 1, 1, 5, 5, 5, 5, 5, 5;
  const Eigen::MatrixXd seeds = kmeans_plus_plus_seed(data, 2, 9);
  EXPECT_NE(seeds.row(0), seeds.row(1));  // D² weighting never picks a point already chosen
  const CodebookResult r = train_codebook(data, {.size = 4});
  EXPECT_EQ(r.codebook.size(), 4);
  EXPECT_NEAR(r.summary.inertia, 0.0, 1e-12);
  EXPECT_THROW((void)train_codebook(Eigen::MatrixXd(0, 2)), InvalidArgument);
  Eigen::MatrixXd bad = data;
  bad(2, 1) = std::nan("");
  EXPECT_THROW((void)train_codebook(bad), InvalidArgument);
  EXPECT_THROW((void)train_codebook(data, {.size = 0}), InvalidArgument);
  const Codebook back = Codebook::from_json(r.codebook.to_json(), "t");
  EXPECT_EQ(back.centers(), r.codebook.centers());
  EXPECT_THROW((void)Codebook::from_json(nlohmann::json::object(), "t"), InputError);
  // One row of 10^5 numbers and 2·10^5 empty rows: refused before allocating 160 GB.
  nlohmann::json huge = {{"centers", nlohmann::json::array()}};
  huge["centers"].push_back(std::vector<double>(100000, 0.5));
  for (int k = 0; k < 200000; ++k) huge["centers"].push_back(nlohmann::json::array());
  EXPECT_THROW((void)Codebook::from_json(huge, "t"), InputError);
}

}  // namespace
}  // namespace onlinesurg::gesture

#include "onlinesurg/gesture/features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/gesture/codebook.hpp"
#include "onlinesurg/gesture/trajectory.hpp"

namespace onlinesurg::gesture {
namespace {

TrajectorySample sample_at(double t, const Eigen::Vector3d& left, const Eigen::Vector3d& right) {
  TrajectorySample s;
  s.time_s = t;
  s.instrument[kLeft].position_mm = left;
  s.instrument[kRight].position_mm = right;
  return s;
}

/// Right hand on a helix with varying speed, left hand still.
Trajectory helix(int samples, double dt) {
  Trajectory t;
  for (int n = 0; n < samples; ++n) {
    const double phase = 0.02 * n + 0.0002 * n * n;  // accelerating, ≤ 0.1 rad a step
    t.samples.push_back(
        sample_at(n * dt, {-30, 0, 0}, {20 * std::cos(phase), 20 * std::sin(phase), 0.5 * n}));
  }
  return t;
}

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

TEST(TrajectoryCsv, RoundTripsAndRejectsBadFiles) {
  Trajectory t = helix(5, 0.1);
  t.samples[2].instrument[kLeft].force_n = {0.1, 0.2, 0.3};
  t.samples[2].instrument[kLeft].gripper = 1;
  const std::string text = io::format_csv(trajectory_table(t));
  const Trajectory back = parse_trajectory_csv(text, "t.csv");
  ASSERT_EQ(back.size(), t.size());
  EXPECT_EQ(back.samples[2].instrument[kLeft].force_n, t.samples[2].instrument[kLeft].force_n);
  EXPECT_EQ(back.samples[4].instrument[kRight].position_mm,
            t.samples[4].instrument[kRight].position_mm);
  const std::string row = "0,1,2,3,0,0,0,0,4,5,6,0,0,0,1\n";
  EXPECT_NO_THROW((void)parse_trajectory_csv(row, "x"));
  EXPECT_THROW((void)parse_trajectory_csv(row + "0.1,1,2,3,0,0,0,0,4,5,6,0,0\n", "x"), InputError);
  EXPECT_THROW((void)parse_trajectory_csv("1,1,2,3,0,0,0,0,4,5,6,0,0,0,1\n" + row, "x"),
               InputError);
  EXPECT_THROW((void)parse_trajectory_csv("0,nan,2,3,0,0,0,0,4,5,6,0,0,0,1\n", "x"), InputError);
  EXPECT_THROW((void)parse_trajectory_csv("t,lx\n", "x"), InputError);
  EXPECT_THROW((void)read_trajectory_csv("/nonexistent/demo.csv"), InputError);
}

TEST(Jigsaws, PositionsThatOverflowWhenScaledNameTheFile) {
  std::string text;
  for (int c = 1; c <= 76; ++c) text += (c == 39 ? std::string("1e308") : std::string("0")) + " ";
  try {
    (void)parse_jigsaws_kinematics(text + "\n", "k.txt");  // 1e308 m × 1000 = inf mm
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.txt"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos);
  }
}

TEST(Jigsaws, NonFiniteSampleNamesFileAndLine) {
  std::string text;
  for (int n = 0; n < 3; ++n) {
    for (int c = 1; c <= 76; ++c) text += (n == 1 && c == 40 ? std::string("1e308") : "0.5") + " ";
    text += "\n";
  }
  try {
    (void)parse_jigsaws_kinematics(text, "Suturing_B001.txt");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.path(), "Suturing_B001.txt");
    EXPECT_NE(std::string(e.what()).find("line 2: slave left position"), std::string::npos)
        << e.what();
  }
}

TEST(Jigsaws, ReadsSlavePositionsAndGrippers) {
  std::string text;
  for (int n = 0; n < 3; ++n) {
    for (int c = 1; c <= 76; ++c)
      text += std::to_string(c == 57 ? -0.5 : c == 76 ? 0.5 : 0.001 * c + n) + " ";
    text += "\n";
  }
  const Trajectory t = parse_jigsaws_kinematics(text, "k.txt");
  ASSERT_EQ(t.size(), 3U);
  EXPECT_NEAR(t.samples[1].time_s, 1.0 / 30.0, 1e-12);
  EXPECT_NEAR(t.samples[0].instrument[kLeft].position_mm.x(), 39.0, 1e-9);  // column 39, m -> mm
  EXPECT_NEAR(t.samples[2].instrument[kRight].position_mm.z(), 60.0 + 2000.0, 1e-9);  // column 60
  EXPECT_EQ(t.samples[0].instrument[kLeft].gripper, 1.0);  // angle -0.5 < 0: closed
  EXPECT_EQ(t.samples[0].instrument[kRight].gripper, 0.0);
  EXPECT_EQ(t.samples[0].instrument[kLeft].force_n, Eigen::Vector3d::Zero());
  EXPECT_THROW((void)parse_jigsaws_kinematics("1 2 3\n", "k.txt"), InputError);
  const auto seg = parse_jigsaws_transcription("1 50 G1 \n51 120 G12\n", "t.txt");
  ASSERT_EQ(seg.size(), 2U);
  EXPECT_EQ(seg[1].gesture, "G12");
  EXPECT_EQ(seg[1].end_frame, 120);
  EXPECT_THROW((void)parse_jigsaws_transcription("10 5 G1\n", "t.txt"), InputError);
  EXPECT_THROW((void)parse_jigsaws_transcription("1 5 X\n", "t.txt"), InputError);
}

}  // namespace
}  // namespace onlinesurg::gesture

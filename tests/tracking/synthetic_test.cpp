#include "onlinesurg/tracking/synthetic.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/tracking/evaluation.hpp"

namespace onlinesurg::tracking {
namespace {

TEST(SyntheticSequence, DeterministicPalFramesWithBiasInRange) {
  SyntheticOptions options;
  options.frames = 60;
  const SyntheticSequence a(options), b(options);
  const cv::Mat fa = a.render(17), fb = b.render(17);
  ASSERT_EQ(fa.type(), CV_8UC3);
  EXPECT_EQ(fa.cols, 720);
  EXPECT_EQ(fa.rows, 576);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
  for (int i = 0; i < a.size(); ++i) {
    const ShaftState p = state_from_prediction(a.prediction(i));
    const double bias = (p.end() - a.truth(i).state.end()).norm();
    // 10-40 px bias plus noise and the small axis deflection.
    EXPECT_GT(bias, 6.0) << i;
    EXPECT_LT(bias, 46.0) << i;
    EXPECT_EQ(a.prediction(i).time_s, b.prediction(i).time_s);
  }
  options.seed = 8;
  EXPECT_GT(cv::norm(fa, SyntheticSequence(options).render(17), cv::NORM_L1), 0.0);
}

TEST(SyntheticSequence, HasOcclusionAndExitIntervals) {
  SyntheticOptions options;
  options.frames = 100;
  const SyntheticSequence seq(options);
  const auto gaps = seq.invisible_intervals();
  ASSERT_EQ(gaps.size(), 2u);
  for (const auto& [first, last] : gaps) EXPECT_GT(last, first);
  int occluded = 0;
  for (int i = 0; i < seq.size(); ++i) occluded += seq.truth(i).occluded;
  EXPECT_GT(occluded, 0);
  EXPECT_THROW((void)seq.truth(100), InvalidArgument);
  options.frames = 0;
  EXPECT_THROW(SyntheticSequence{options}, InvalidArgument);
  EXPECT_THROW((void)parse_shaft_color("pink"), InvalidArgument);
}

TEST(SyntheticSequence, GroundTruthMatchesRenderedShaft) {
  // The shaft pixels at the true distal end are the shaft colour; beyond the jaws is tissue.
  SyntheticOptions options;
  options.frames = 1;
  options.color = ShaftColor::kBlue;
  options.image_noise = 0.0;
  options.occlusion = false;
  const SyntheticSequence seq(options);
  const cv::Mat f = seq.render(0);
  const ShaftState& s = seq.truth(0).state;
  const Eigen::Vector2d inside = s.end() + 15.0 * s.axis();
  const cv::Vec3b c = f.at<cv::Vec3b>(static_cast<int>(inside.y()), static_cast<int>(inside.x()));
  EXPECT_GT(c[0], c[2]);  // blue shaft, not red tissue
  const Eigen::Vector2d outside = s.end() + 2.5 * s.hx * s.side() + 15.0 * s.axis();
  const cv::Vec3b t = f.at<cv::Vec3b>(static_cast<int>(outside.y()), static_cast<int>(outside.x()));
  EXPECT_GT(t[2], t[0]);
}

TEST(Evaluation, SequenceFolderRoundTrip) {
  SyntheticOptions options;
  options.frames = 3;
  const SyntheticSequence seq(options);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "onlinesurg_tracking_roundtrip";
  std::filesystem::remove_all(dir);
  write_sequence(dir, seq);
  EXPECT_TRUE(std::filesystem::exists(dir / "frames" / "000002.png"));
  const auto kin = read_kinematics_csv(dir / "kinematics.csv");
  ASSERT_EQ(kin.size(), 3u);
  EXPECT_NEAR((kin[1].k3 - seq.prediction(1).k3).norm(), 0.0, 1e-9);
  EXPECT_NEAR((kin[2].position_mm - seq.prediction(2).position_mm).norm(), 0.0, 1e-9);
  const auto truth = read_endovis_csv(dir / "ground_truth.csv");
  ASSERT_EQ(truth.size(), 3u);
  EXPECT_NEAR((truth[0].shaft_end - seq.truth(0).state.end()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(truth[0].rotation, seq.truth(0).state.theta, 1e-12);
  std::filesystem::remove_all(dir);
}

TEST(Evaluation, EndoVisReaderRejectsMalformedFiles) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "onlinesurg_tracking_endovis";
  std::filesystem::create_directories(dir);
  {
    std::FILE* f = std::fopen((dir / "good.csv").c_str(), "w");
    std::fputs("x,y,rot,hx,hy,clasper\n100,200,0.5,110,210,0.2\nnan,nan,nan,nan,nan,nan\n", f);
    std::fclose(f);
    f = std::fopen((dir / "bad.csv").c_str(), "w");
    std::fputs("100,200,0.5,110,210\n", f);
    std::fclose(f);
  }
  const auto frames = read_endovis_csv(dir / "good.csv");
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_TRUE(frames[0].visible());
  EXPECT_FALSE(frames[1].visible());
  EXPECT_DOUBLE_EQ(frames[0].head.y(), 210.0);
  EXPECT_THROW((void)read_endovis_csv(dir / "bad.csv"), InputError);
  EXPECT_THROW((void)read_endovis_csv(dir / "missing.csv"), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Evaluation, ErrorStatsOfKnownSet) {
  const ErrorStats s = error_stats({1, 2, 3, 4, std::nan(""), 100});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.mean, 22.0);
  EXPECT_DOUBLE_EQ(s.median, 3.0);
  EXPECT_DOUBLE_EQ(s.max, 100.0);
  EXPECT_NEAR(s.p95, 4.0 + 0.8 * 96.0, 1e-12);
  EXPECT_EQ(error_stats({}).count, 0);
}

}  // namespace
}  // namespace onlinesurg::tracking

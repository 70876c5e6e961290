#include "onlinesurg/tracking/synthetic.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "onlinesurg/core/error.hpp"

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

}  // namespace
}  // namespace onlinesurg::tracking

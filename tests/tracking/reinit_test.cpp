#include "onlinesurg/tracking/reinit.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "test_scenes.hpp"

namespace onlinesurg::tracking {
namespace {

TEST(CorrectionOctree, RecallMatchesBruteForceOverCells) {
  OctreeOptions options;
  options.recall_radius_mm = 25.0;
  CorrectionOctree tree(options);
  Random rng(9);
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d p(rng.uniform(-60, 60), rng.uniform(-60, 60), rng.uniform(60, 160));
    ASSERT_TRUE(tree.insert(p, Eigen::Vector3d(p.x() * 0.1, p.y() * 0.1, 0.01)));
  }
  const std::vector<OctreeRecall> leaves = tree.leaves();
  EXPECT_EQ(static_cast<int>(leaves.size()), tree.leaf_count());
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d query(rng.uniform(-80, 80), rng.uniform(-80, 80), rng.uniform(40, 180));
    double best = std::numeric_limits<double>::infinity();
    const OctreeRecall* nearest = nullptr;
    for (const auto& leaf : leaves) {
      const double d = (leaf.position_mm - query).norm();
      if (d < best) {
        best = d;
        nearest = &leaf;
      }
    }
    const auto recall = tree.recall(query);
    if (best > options.recall_radius_mm) {
      EXPECT_FALSE(recall.has_value());
      continue;
    }
    ASSERT_TRUE(recall.has_value());
    EXPECT_NEAR(recall->distance_mm, best, 1e-9);
    EXPECT_NEAR((recall->correction - nearest->correction).norm(), 0.0, 1e-12);
  }
}

TEST(CorrectionOctree, AveragesWithinACell) {
  CorrectionOctree tree;
  ASSERT_TRUE(tree.insert({10.0, 10.0, 100.0}, {2.0, 4.0, 0.1}));
  ASSERT_TRUE(tree.insert({10.2, 10.1, 100.1}, {4.0, 8.0, 0.3}));
  EXPECT_EQ(tree.leaf_count(), 1);
  const auto r = tree.recall({10.1, 10.0, 100.0});
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->samples, 2);
  EXPECT_NEAR(r->correction.x(), 3.0, 1e-12);
  EXPECT_NEAR(r->correction.y(), 6.0, 1e-12);
  EXPECT_NEAR(r->correction.z(), 0.2, 1e-12);
  EXPECT_FALSE(tree.insert({1e6, 0, 0}, {1, 1, 1}));
  EXPECT_FALSE(tree.insert({std::nan(""), 0, 0}, {1, 1, 1}));
  EXPECT_FALSE(tree.recall({std::nan(""), 0, 0}).has_value());
  tree.clear();
  EXPECT_FALSE(tree.recall({10.1, 10.0, 100.0}).has_value());
  OctreeOptions bad;
  bad.depth = 0;
  EXPECT_THROW(CorrectionOctree{bad}, InvalidArgument);
}

class GlobalSearchColors : public ::testing::TestWithParam<ShaftColor> {};

TEST_P(GlobalSearchColors, FindsShaftNearTruthFromBiasedPrediction) {
  const test::Scene scene = test::make_scene(GetParam(), 3, 0.08);
  ShaftState prediction = scene.truth;
  prediction.tx += 35.0;
  prediction.ty -= 20.0;
  prediction.theta += 0.08;
  const GlobalSearchResult r = global_search(scene.image, prediction);
  ASSERT_TRUE(r.found) << to_string(GetParam());
  EXPECT_LT((r.state.end() - scene.truth.end()).norm(), 12.0) << to_string(GetParam());
  EXPECT_LT(std::abs(wrap_angle(r.state.theta - scene.truth.theta)), 0.06);
}

INSTANTIATE_TEST_SUITE_P(ShaftColors, GlobalSearchColors, test::all_shaft_colors(),
                         test::shaft_color_name);

/// The scene seen through haze: every pixel blended with light grey, I' = (1 − α)·I + α·haze (the
/// screen-space smoke of sim::LaparoscopeSequence), which lowers the tissue's saturation below
/// the fixed bound of 70 while the grey shaft stays far less saturated than the tissue.
TEST(GlobalSearch, FindsShaftThroughHazeByTheFramesOwnSaturation) {
  const test::Scene scene = test::make_scene(ShaftColor::kDarkGrey, 3, 0.08);
  cv::Mat hazy;
  cv::addWeighted(scene.image, 0.3, cv::Mat(scene.image.size(), CV_8UC3, cv::Scalar(158, 163, 168)),
                  0.7, 0.0, hazy);
  cv::Mat hsv;
  cv::cvtColor(hazy, hsv, cv::COLOR_BGR2HSV);
  std::vector<cv::Mat> channels;
  cv::split(hsv, channels);
  ASSERT_LT(cv::mean(channels[1])[0], 70.0);  // the tissue fails the fixed bound
  ShaftState prediction = scene.truth;
  prediction.tx += 35.0;
  prediction.ty -= 20.0;
  GlobalSearchOptions fixed;
  fixed.relative_saturation = 0.0;
  EXPECT_FALSE(global_search(hazy, prediction, fixed).found);  // one frame-filling blob
  const GlobalSearchResult r = global_search(hazy, prediction);
  ASSERT_TRUE(r.found);
  EXPECT_LT((r.state.end() - scene.truth.end()).norm(), 12.0);
  EXPECT_LT(std::abs(wrap_angle(r.state.theta - scene.truth.theta)), 0.06);
  // Without haze the relative bound changes nothing for the tissue of the flat scenes.
  const GlobalSearchResult clear = global_search(scene.image, prediction);
  const GlobalSearchResult clear_fixed = global_search(scene.image, prediction, fixed);
  ASSERT_TRUE(clear.found && clear_fixed.found);
  EXPECT_LT((clear.state.end() - clear_fixed.state.end()).norm(), 2.0);
  GlobalSearchOptions bad;
  bad.relative_saturation = 1.5;
  EXPECT_FALSE(bad.is_valid(nullptr));
}

TEST(GlobalSearch, NothingInPlainTissue) {
  const cv::Mat tissue = make_tissue_texture(720, 576, 0, 4);
  ShaftState s;
  s.tx = 300;
  s.ty = 300;
  s.hx = 18;
  EXPECT_FALSE(global_search(tissue, s).found);
  EXPECT_FALSE(global_search(cv::Mat(), s).found);
}

}  // namespace
}  // namespace onlinesurg::tracking

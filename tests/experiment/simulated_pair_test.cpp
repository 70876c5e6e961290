#include "onlinesurg/experiment/simulated_pair.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/pattern_io.hpp"

namespace onlinesurg::experiment {
namespace {

const pattern::Pattern& default_pattern() {
  static const pattern::Pattern p =
      pattern::read_pattern(std::string(ONLINESURG_DATA_DIR) + "/pattern/pattern_125_7_8.png");
  return p;
}

// The demo's pair (tissue at 8 mm) with one census + BP run with GCPs, rendered cheaply.
const SimulatedPairResult& tissue_result() {
  static const SimulatedPairResult r = [] {
    SimulatedPairOptions o;
    o.samples_per_pixel = 1;
    o.threads = 2;
    o.runs = {depth_chain_runs()[0]};
    return evaluate_simulated_pair(default_pattern(), o);
  }();
  return r;
}

// The score is (3.36)/(3.37) over the pixels where a match exists: recomputed here by hand from
// the truth and the right camera's visibility, independently of sim::stereo_evaluation_mask.
TEST(SimulatedPair, ScoresOnlyPixelsWithAMatchInTheRightImage) {
  const SimulatedPairResult& r = tissue_result();
  ASSERT_EQ(r.runs.size(), 1U);
  const cv::Mat& d = r.runs[0].result.disparity;
  int evaluated = 0;
  int bad = 0;
  int valid = 0;
  double sum_sq = 0.0;
  int finite_truth = 0;
  for (int v = 0; v < r.pair.truth.rows; ++v) {
    for (int u = 0; u < r.pair.truth.cols; ++u) {
      const float t = r.pair.truth.at<float>(v, u);
      if (!std::isfinite(t)) continue;
      ++finite_truth;
      // Seen by the right camera and its match on the rectified right grid (column u − d ≥ 0).
      const bool matchable = r.pair.visible_right.at<std::uint8_t>(v, u) != 0 && u - t >= 0.0F;
      EXPECT_EQ(r.pair.mask.at<std::uint8_t>(v, u) != 0, matchable) << u << "," << v;
      if (!matchable) continue;
      ++evaluated;
      const float e = d.at<float>(v, u);
      if (!std::isfinite(e) || std::abs(e - t) > 1.0F) ++bad;
      if (std::isfinite(e)) {
        sum_sq += (e - t) * (e - t);
        ++valid;
      }
    }
  }
  EXPECT_EQ(r.runs[0].metrics.evaluated, evaluated);
  EXPECT_NEAR(r.runs[0].metrics.bad_percent, 100.0 * bad / evaluated, 1e-9);
  EXPECT_NEAR(r.runs[0].metrics.rms, std::sqrt(sum_sq / valid), 1e-6);
  // The mask matters on this scene: some points with a known truth have no match.
  EXPECT_LT(evaluated, finite_truth);
  EXPECT_GT(evaluated, 40000);
  // The depth chain of the reference task reconstructs the tissue.
  EXPECT_LT(r.runs[0].metrics.bad_percent, 5.0);
  EXPECT_GT(r.pair.gcps.gcps.size(), 1000U);
  EXPECT_LT(r.pair.gcp_median_error_px, 0.6);
}

// Both exclusions happen on the tissue: points the right camera does not see, and points it sees
// whose match falls left of the rectified right image (the distorted lens sees wider).
TEST(SimulatedPair, MaskExcludesOccludedPointsAndMatchesOutsideTheImage) {
  const SimulatedPairResult& r = tissue_result();
  int unseen = 0;
  int left_of_image = 0;
  for (int v = 0; v < r.pair.truth.rows; ++v) {
    for (int u = 0; u < r.pair.truth.cols; ++u) {
      const float t = r.pair.truth.at<float>(v, u);
      if (!std::isfinite(t)) continue;
      if (r.pair.visible_right.at<std::uint8_t>(v, u) == 0)
        ++unseen;
      else if (u - t < 0.0F)
        ++left_of_image;
    }
  }
  EXPECT_GT(unseen, 0);
  EXPECT_GT(left_of_image, 0);
}

TEST(SimulatedPair, Fig320RunsAreTheSettingsOfTheFigure) {
  const std::vector<MatcherRun> runs = fig_3_20_runs();
  ASSERT_EQ(runs.size(), 6U);
  const int iterations[] = {4, 8, 4, 8, 8, 8};
  const bool gcps[] = {false, false, true, true, false, true};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].options.bp.iterations, iterations[i]) << runs[i].name;
    EXPECT_EQ(runs[i].with_gcps, gcps[i]) << runs[i].name;
    EXPECT_EQ(runs[i].options.bp.levels, 1) << runs[i].name;
    EXPECT_FALSE(runs[i].options.refinement.left_right_check) << runs[i].name;
    EXPECT_EQ(runs[i].options.cost.type,
              i < 4 ? stereo::CostType::kAbsoluteDifference : stereo::CostType::kCensus);
    EXPECT_TRUE(runs[i].options.is_valid(nullptr)) << runs[i].name;
  }
  const std::vector<MatcherRun> opt = optimizer_comparison_runs(5);
  ASSERT_EQ(opt.size(), 4U);
  EXPECT_EQ(opt[0].name, "bp");
  EXPECT_EQ(opt[3].name, "gc_gcp");
  EXPECT_EQ(opt[1].options.optimizer, stereo::OptimizerType::kAlphaExpansion);
  EXPECT_EQ(opt[1].options.expansion.max_cycles, 5);
}

TEST(SimulatedPair, JsonHasTheRunsAndTheGcps) {
  const nlohmann::json j = to_json(tissue_result());
  EXPECT_EQ(j["runs"].size(), 1U);
  EXPECT_EQ(j["runs"][0]["name"], "census_bp_gcp");
  EXPECT_EQ(j["runs"][0]["evaluated_pixels"], tissue_result().runs[0].metrics.evaluated);
  EXPECT_EQ(j["gcps"]["count"], tissue_result().pair.gcps.gcps.size());
}

TEST(SimulatedPair, RefusesInvalidOptions) {
  SimulatedPairOptions o;
  EXPECT_TRUE(o.is_valid(nullptr));
  o.noise_sigma = 2.0;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("noise_sigma"), std::string::npos);
  EXPECT_THROW((void)evaluate_simulated_pair(default_pattern(), o), InvalidArgument);
  o = {};
  o.samples_per_pixel = 3;  // not a square
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.scene.distance_mm = -1.0;
  EXPECT_FALSE(o.is_valid(nullptr));
  o = {};
  o.runs = {{"bad", {}, true}};
  o.runs[0].options.cost.num_disparities = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("bad"), std::string::npos);
}

}  // namespace
}  // namespace onlinesurg::experiment

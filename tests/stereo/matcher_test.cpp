#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/io/image.hpp"
#include "onlinesurg/stereo.hpp"
#include "onlinesurg/testing/middlebury.hpp"
#include "test_util.hpp"

namespace onlinesurg::stereo {
namespace {

/// Share of interior pixels (away from the left border and the image edges) within tol of truth.
template <typename Truth>
double share_within(const cv::Mat& d, Truth truth, double tol, int border) {
  int ok = 0, n = 0;
  for (int y = 4; y < d.rows - 4; ++y)
    for (int x = border; x < d.cols - 4; ++x, ++n)
      ok += std::abs(d.at<float>(y, x) - truth(x, y)) <= tol;
  return static_cast<double>(ok) / n;
}

TEST(Pipeline, FrontoParallelPlaneExact) {
  const cv::Mat l = test::texture(80, 40, 11);
  const cv::Mat r = test::warp_right(l, [](int, int) { return 6.0; });
  for (auto opt : {OptimizerType::kBeliefPropagation, OptimizerType::kAlphaExpansion}) {
    StereoOptions o;
    o.cost.num_disparities = 16;
    o.optimizer = opt;
    const StereoResult res = compute_disparity({l, r, {}}, o);
    EXPECT_EQ(res.status, StereoStatus::kOk);
    EXPECT_EQ(res.invalid_pixels, 0);  // gaps filled
    // Sub-pixel fit (default): census costs either side of the true label are not exactly
    // symmetric, so the fit moves a few pixels by a little; integer labels are exact.
    EXPECT_GE(share_within(
                  res.disparity, [](int, int) { return 6.0; }, 0.1, 16),
              0.999)
        << to_string(opt);
    o.refinement.subpixel.fit = SubpixelFit::kNone;
    EXPECT_GE(
        share_within(
            compute_disparity({l, r, {}}, o).disparity, [](int, int) { return 6.0; }, 0.01, 16),
        0.999)
        << to_string(opt);
  }
}

TEST(Pipeline, SlantedPlaneWithinHalfPixel) {
  // Right pixel x_r sees left x_r + 3 + 0.08 x_r, so the left pixel x has disparity
  // x - (x - 3) / 1.08. Labels are integers: the best possible error is <= 0.5 px.
  const cv::Mat l = test::texture(100, 40, 12);
  const cv::Mat r = test::warp_right(l, [](int x, int) { return 3.0 + 0.08 * x; });
  auto truth = [](int x, int) { return x - (x - 3.0) / 1.08; };
  for (auto opt : {OptimizerType::kBeliefPropagation, OptimizerType::kAlphaExpansion}) {
    StereoOptions o;
    o.cost.num_disparities = 14;
    o.optimizer = opt;
    const StereoResult res = compute_disparity({l, r, {}}, o);
    EXPECT_GE(share_within(res.disparity, truth, 0.5 + 1e-3, 16), 0.95) << to_string(opt);
  }
}

TEST(Pipeline, SmoothnessBeatsWinnerTakesAllOnNoisyAd) {
  cv::Mat l = test::texture(80, 40, 13);
  cv::Mat r = test::warp_right(l, [](int, int) { return 5.0; });
  cv::Mat noise(l.size(), CV_8S);
  cv::randn(noise, 0, 12);
  cv::add(l, noise, l, cv::noArray(), CV_8U);
  StereoOptions o;
  o.cost.type = CostType::kAbsoluteDifference;
  o.cost.num_disparities = 12;
  o.refinement.left_right_check = false;
  o.refinement.speckle_max_size = 0;
  o.smoothness.lambda = 10;
  o.smoothness.truncation = 40;
  o.smoothness.edge_threshold = 0;
  auto good = [&](OptimizerType t) {
    o.optimizer = t;
    return share_within(
        compute_disparity({l, r, {}}, o).disparity, [](int, int) { return 5.0; }, 0.5, 14);
  };
  const double wta = good(OptimizerType::kWinnerTakesAll),
               bp = good(OptimizerType::kBeliefPropagation);
  EXPECT_GT(bp, wta + 0.2);
  EXPECT_GT(bp, 0.95);
}

TEST(Gcp, PriorFixesTexturelessRegion) {
  // The right half is textureless: only the GCPs tell its disparity (8 px, while smoothness alone
  // carries the textured half's 3 px into it).
  cv::Mat l = test::texture(90, 30, 14);
  l.colRange(45, 90).setTo(128);
  const cv::Mat r = test::warp_right(l, [](int, int) { return 3.0; });
  std::vector<GroundControlPoint> g;
  for (int y = 2; y < 28; y += 2)
    for (int x = 50; x < 88; x += 2) g.push_back({double(x), double(y), 8.0, 1.0});
  StereoOptions o;
  o.cost.num_disparities = 16;
  o.refinement.left_right_check = false;
  o.refinement.fill_gaps = false;
  o.refinement.speckle_max_size = 0;
  o.refinement.subpixel.fit = SubpixelFit::kNone;  // the labels, as the prior set them
  auto region = [](const cv::Mat& d) {
    int ok = 0;
    for (int y = 0; y < 30; ++y)
      for (int x = 50; x < 88; ++x) ok += std::abs(d.at<float>(y, x) - 8.0f) < 0.5f;
    return ok / (30.0 * 38);
  };
  const double without = region(compute_disparity({l, r, {}}, o).disparity);
  const double with = region(compute_disparity({l, r, g}, o).disparity);
  EXPECT_GT(with, 0.95);
  EXPECT_LT(without, 0.2);
}

TEST(Pipeline, UndistortPairIdentityWithoutDistortionAndChecksSize) {
  const cv::Mat l = test::texture(40, 30, 2), r = test::texture(40, 30, 3);
  const camera::PinholeCamera cam(40, 30, {.fx = 50, .fy = 50, .cx = 19.5, .cy = 14.5});
  camera::StereoRig rig{cam, cam};
  const StereoInput out = undistort_pair(rig, {l, r, {}});
  EXPECT_EQ(cv::norm(out.left, l, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(out.right, r, cv::NORM_INF), 0.0);
  // Barrel distortion: the undistorted image samples further out, so it differs away from the
  // centre.
  rig.left = camera::PinholeCamera(40, 30, cam.intrinsics(), {.k1 = -0.3});
  EXPECT_GT(cv::norm(undistort_pair(rig, {l, r, {}}).left, l, cv::NORM_INF), 0.0);
  EXPECT_THROW((void)undistort_pair(rig, {test::texture(41, 30, 2), r, {}}), InvalidArgument);
}

TEST(Pipeline, RejectsBadInput) {
  const cv::Mat l = test::texture(40, 20, 1);
  StereoOptions o;
  o.cost.num_disparities = 8;
  EXPECT_THROW((void)compute_disparity({l, cv::Mat(), {}}, o), InvalidArgument);
  EXPECT_THROW((void)compute_disparity({l, test::texture(40, 21, 1), {}}, o), InvalidArgument);
  o.cost.num_disparities = 40;
  EXPECT_THROW((void)compute_disparity({l, l, {}}, o), InvalidArgument);
  o.cost.num_disparities = 8;
  o.refinement.lr_tolerance = -1;
  EXPECT_THROW((void)compute_disparity({l, l, {}}, o), InvalidArgument);
  EXPECT_THROW((void)parse_optimizer_type("sgm"), InvalidArgument);
}

// Middlebury evaluation with one setting for both scenes (the defaults, not tuned per scene).
// Bad pixels > 1 px over all pixels with known GT, invalid counted as bad. Skips without data.
struct Scene {
  testing::MiddleburyScene scene;
  double max_bad_bp;  // regression bounds: what this implementation reached when written, + margin
  double max_bad_gc;
  double max_bad_bp_subpixel;  // the same with the default sub-pixel fit
  double max_bad_gc_subpixel;
};

class Middlebury : public ::testing::TestWithParam<Scene> {};

TEST_P(Middlebury, BadPixelsBelowBound) {
  const Scene s = GetParam();
  const auto pair = testing::load_middlebury(s.scene);
  if (!pair) GTEST_SKIP() << "no Middlebury data in " << testing::middlebury_dir(s.scene);
  const StereoInput in{pair->left, pair->right, {}};
  const cv::Mat& gt = pair->ground_truth;
#if defined(__SANITIZE_ADDRESS__)
  // Under the sanitizers (≈10x slower) only BP; expansion runs in the release suite and the bench.
  const std::vector<OptimizerType> optimizers{OptimizerType::kBeliefPropagation};
#else
  // Expansion on the smaller scene only (venus' expansion is measured by bench_stereo_middlebury).
  std::vector<OptimizerType> optimizers{OptimizerType::kBeliefPropagation};
  if (std::string(s.scene.name) == "tsukuba") optimizers.push_back(OptimizerType::kAlphaExpansion);
#endif
  for (auto opt : optimizers) {
    for (const SubpixelFit fit : {SubpixelFit::kNone, SubpixelFit::kEquiangular}) {
      StereoOptions o;
      o.cost.num_disparities = s.scene.labels;
      o.optimizer = opt;
      o.refinement.subpixel.fit = fit;
      const StereoResult r = compute_disparity(in, o);
      const DisparityMetrics m = evaluate_disparity(r.disparity, gt, 1.0);
      const std::string key =
          std::string(s.scene.name) + "_" + to_string(opt) + "_" + to_string(fit);
      RecordProperty(key + "_bad_percent", std::to_string(m.bad_percent));
      RecordProperty(key + "_bad_half_px_percent", std::to_string(m.bad_half_px_percent));
      std::printf(
          "[ stereo   ] %s %s %s: bad>1px %.2f%%, bad>0.5px %.2f%%, rms %.2f px, energy %.0f, "
          "%.2f s\n",
          s.scene.name, to_string(opt).c_str(), to_string(fit).c_str(), m.bad_percent,
          m.bad_half_px_percent, m.rms, r.energy, r.seconds);
      // Sub-pixel (the default) has its own bounds: tsukuba's ground truth is integer and ~30 % of
      // the labels are off by exactly 1 (not bad at > 1 px); the fit moves some of those past 1 px.
      // Bounds: measured 2026-12-18 with the census truncation 16, smoothness 12 / 48 and the
      // 11×11 sub-pixel window (tsukuba bp 4.20 / 5.84 %, gc 3.23 / 5.12 %; venus bp 0.84 /
      // 0.96 %) + margin; they were 5.5 / 8.0, 3.5 / 6.5 and 2.0 before those defaults (bp 4.70 /
      // 7.57 %, venus 1.25 / 1.32 %).
      const bool bp = opt == OptimizerType::kBeliefPropagation;
      const double bound = fit == SubpixelFit::kNone
                               ? (bp ? s.max_bad_bp : s.max_bad_gc)
                               : (bp ? s.max_bad_bp_subpixel : s.max_bad_gc_subpixel);
      EXPECT_LE(m.bad_percent, bound) << key;
      EXPECT_GT(m.evaluated, 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, Middlebury,
                         ::testing::Values(Scene{testing::kTsukuba, 4.8, 3.5, 6.3, 5.6},
                                           Scene{testing::kVenus, 1.2, 1.4, 1.3, 1.5}),
                         [](const auto& param_info) {
                           return std::string(param_info.param.scene.name);
                         });

TEST(Pipeline, CostVolumeOverTheMemoryBudgetIsRefusedBeforeBuilding) {
  const cv::Mat l = test::texture(40, 30, 2), r = test::texture(40, 30, 3);
  StereoOptions o;
  o.cost.num_disparities = 16;
  o.max_cost_volume = 40 * 30 * 16 - 1;
  try {
    (void)compute_disparity({l, r, {}}, o);
    ADD_FAILURE() << "a volume over the budget was built";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("max_cost_volume"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)build_problem({l, r, {}}, o), InvalidArgument);
  o.max_cost_volume = 40 * 30 * 16;
  EXPECT_NO_THROW((void)compute_disparity({l, r, {}}, o));
  // 12000 x 12000 px at 64 labels: refused from the size alone.
  EXPECT_THROW(check_cost_volume_budget(12000, 12000, StereoOptions{}), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::stereo

/// The coarse-to-fine label-pruned BP path (pruned_bp.hpp) against the full path: labels and
/// energy on problems whose truth the window covers, sub-pixel and energy against the full cost
/// volume, thread-count invariance, accuracy on a slanted plane and on Middlebury (2x upsampled,
/// skipped without the shared data), and when the pipeline takes it.
#include "onlinesurg/stereo/pruned_bp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/metrics.hpp"
#include "onlinesurg/stereo/workspace.hpp"
#include "onlinesurg/testing/middlebury.hpp"
#include "test_util.hpp"

namespace onlinesurg::stereo {
namespace {

struct Scene {
  cv::Mat left, right;
  double base, slope;  ///< d(x_r) = base + slope x_r / w at the right pixel x_r
  /// Truth at left pixel x: d = base + slope (x - d) / w.
  [[nodiscard]] double truth(int x) const {
    return (base + slope * x / left.cols) / (1.0 + slope / left.cols);
  }
};

Scene slanted(int w, int h, unsigned seed, double base, double slope) {
  Scene s{test::texture(w, h, seed), {}, base, slope};
  s.right = test::warp_right(s.left, [&](int x, int) { return base + slope * x / w; });
  return s;
}

StereoOptions options_for(int labels, LabelPruningMode mode, int threads = 1) {
  StereoOptions o;
  o.cost.num_disparities = labels;
  o.pruning.mode = mode;
  o.threads = threads;
  return o;
}

bool bit_equal(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

/// Share of pixels (x >= skip, right match inside the image) whose label is within 1 of truth.
double close_share(const Scene& s, const std::vector<int>& labels, int skip) {
  int close = 0, counted = 0;
  for (int y = 0; y < s.left.rows; ++y) {
    for (int x = skip; x < s.left.cols; ++x) {
      close += std::abs(labels[static_cast<size_t>(y) * s.left.cols + x] - s.truth(x)) <= 1.0;
      ++counted;
    }
  }
  return static_cast<double>(close) / counted;
}

TEST(PrunedBp, EqualsTheFullPathWhereTheWindowCoversTheTruth) {
  // Disparity 12..20 of 48 labels: every window (16 labels around twice the coarse label) holds
  // the truth. Tolerance: labels equal on >= 97 % of the pixels with a match (97.2 % seen at the
  // default 4 fine iterations, 98.7 % at 8), and
  // the energy (3.49) of the full problem at most 1 % above the full path's (below it seen):
  // the pruned BP starts its fine messages from the coarse guesses instead of from a coarser
  // level over all labels, so it may stop in another (here lower) minimum.
  const Scene s = slanted(160, 96, 3, 12.0, 8.0);
  const StereoResult full =
      compute_disparity({s.left, s.right, {}}, options_for(48, LabelPruningMode::kOff));
  const StereoResult pruned =
      compute_disparity({s.left, s.right, {}}, options_for(48, LabelPruningMode::kOn));
  int same = 0, counted = 0;
  for (int y = 0; y < 96; ++y) {
    for (int x = 48; x < 160; ++x) {
      const size_t p = static_cast<size_t>(y) * 160 + x;
      same += full.left.labels[p] == pruned.left.labels[p];
      ++counted;
    }
  }
  EXPECT_GE(same, counted * 97 / 100) << same << " of " << counted;
  EXPECT_LE(pruned.energy, full.energy * 1.01) << "full " << full.energy;
  EXPECT_GT(close_share(s, pruned.left.labels, 48), 0.95);
}

TEST(PrunedBp, SubpixelAndEnergyEqualTheFullVolumes) {
  // The pruned path's sub-pixel map and energy come from the census descriptors directly; they
  // must equal subpixel_disparity() and energy() on the full cost volume at the same labels.
  const Scene s = slanted(120, 40, 8, 6.0, 30.0);
  for (const SubpixelFit fit : {SubpixelFit::kEquiangular, SubpixelFit::kParabola}) {
    StereoOptions o = options_for(40, LabelPruningMode::kOn);
    o.refinement.subpixel.fit = fit;
    o.refinement.subpixel.window_radius = fit == SubpixelFit::kParabola ? 2 : 5;
    BpWorkspace bp;
    const auto ws = detail::make_pruned_workspace();
    OptimizerResult r;
    const cv::Mat map = detail::pruned_view(s.left, s.right, o.cost, o.smoothness, o.bp, o.pruning,
                                            o.refinement.subpixel, 1, bp, *ws, r);
    const MrfProblem full = build_problem({s.left, s.right, {}}, o);
    EXPECT_TRUE(bit_equal(map, subpixel_disparity(full.unary, r.labels, o.refinement.subpixel)));
    EXPECT_EQ(r.energy, energy(full, r.labels));
    ASSERT_EQ(r.iteration_energies.size(), static_cast<size_t>(o.pruning.fine_iterations));
    EXPECT_EQ(r.iteration_energies.back(), r.energy);
  }
}

TEST(PrunedBp, ThreadCountDoesNotChangeAnyResult) {
  for (const bool record : {true, false}) {
    const Scene s = slanted(150, 41, 5, 10.0, 40.0);
    StereoOptions o = options_for(64, LabelPruningMode::kOn);
    o.bp.record_energies = record;
    const StereoResult one = compute_disparity({s.left, s.right, {}}, o);
    for (const int t : {2, 3, 7}) {
      o.threads = t;
      StereoWorkspace ws;
      const StereoResult many = compute_disparity({s.left, s.right, {}}, o, ws);
      SCOPED_TRACE(::testing::Message() << "threads " << t << " record " << record);
      EXPECT_TRUE(bit_equal(one.disparity, many.disparity));
      EXPECT_EQ(one.left.labels, many.left.labels);
      EXPECT_EQ(one.energy, many.energy);
      EXPECT_EQ(one.left.iteration_energies, many.left.iteration_energies);
    }
  }
}

TEST(PrunedBp, SlantedPlaneAtManyLabelsAsAccurateAsTheFullPath) {
  // 128 labels, disparity 10..50 (the scale benchmark's scene, smaller): the pruned path's labels
  // within 1 px of the truth on at least as many pixels as the full path's, minus 1 point.
  const Scene s = slanted(320, 120, 9, 10.0, 40.0);
  const StereoResult full =
      compute_disparity({s.left, s.right, {}}, options_for(128, LabelPruningMode::kOff));
  const StereoResult pruned =
      compute_disparity({s.left, s.right, {}}, options_for(128, LabelPruningMode::kAuto));
  const double f = close_share(s, full.left.labels, 128),
               p = close_share(s, pruned.left.labels, 128);
  EXPECT_GE(p, f - 0.01) << "full " << f << " pruned " << p;
  EXPECT_GT(p, 0.95);
}

/// A Middlebury scene upsampled 2x (labels and ground truth doubled), so that it has the >= 32
/// labels the pruned path needs.
struct Upsampled {
  cv::Mat left, right, gt;
  int labels;
};
Upsampled upsample(const testing::MiddleburyPair& m, int labels) {
  Upsampled u;
  cv::resize(m.left, u.left, cv::Size(), 2, 2, cv::INTER_LINEAR);
  cv::resize(m.right, u.right, cv::Size(), 2, 2, cv::INTER_LINEAR);
  cv::resize(m.ground_truth * 2.0, u.gt, cv::Size(), 2, 2, cv::INTER_NEAREST);
  u.labels = 2 * labels;
  return u;
}

class PrunedMiddlebury : public ::testing::TestWithParam<testing::MiddleburyScene> {};

TEST_P(PrunedMiddlebury, BadPixelsWithinTwoPointsOfTheFullPath) {
  const testing::MiddleburyScene scene = GetParam();
  const auto pair = testing::load_middlebury(scene);
  if (!pair) GTEST_SKIP() << "no Middlebury data in " << testing::middlebury_dir(scene);
  const Upsampled u = upsample(*pair, scene.labels);
  // Bad > 2 px at twice the resolution = bad > 1 px of the original scene.
  const auto bad = [&](LabelPruningMode mode) {
    const StereoResult r = compute_disparity({u.left, u.right, {}}, options_for(u.labels, mode, 2));
    return evaluate_disparity(r.disparity, u.gt, 2.0).bad_percent;
  };
  const double full = bad(LabelPruningMode::kOff), pruned = bad(LabelPruningMode::kOn);
  RecordProperty("full_bad_percent", std::to_string(full));
  RecordProperty("pruned_bad_percent", std::to_string(pruned));
  std::printf("%s 2x: bad > 2 px full %.2f %% pruned %.2f %%\n", scene.name, full, pruned);
  EXPECT_LE(pruned, full + 2.0);
}

INSTANTIATE_TEST_SUITE_P(Scenes, PrunedMiddlebury, ::testing::ValuesIn(testing::kMiddleburyScenes),
                         [](const ::testing::TestParamInfo<testing::MiddleburyScene>& p) {
                           return std::string(p.param.name);
                         });

TEST(PrunedBp, WhenThePipelineTakesIt) {
  StereoOptions o = options_for(128, LabelPruningMode::kAuto);
  EXPECT_TRUE(uses_label_pruning(o, false));
  EXPECT_FALSE(uses_label_pruning(o, true));  // GCPs: the full path
  o.cost.num_disparities = 64;                // the NanEye's: today's path
  EXPECT_FALSE(uses_label_pruning(o, false));
  o.cost.num_disparities = 128;
  o.smoothness.model = SmoothnessModel::kTruncatedQuadratic;
  EXPECT_FALSE(uses_label_pruning(o, false));
  o.pruning.mode = LabelPruningMode::kOn;
  EXPECT_THROW((void)uses_label_pruning(o, false), InvalidArgument);
  o.smoothness.model = SmoothnessModel::kTruncatedLinear;
  o.smoothness.truncation = 100;  // beyond the 8-bit bound
  EXPECT_THROW((void)uses_label_pruning(o, false), InvalidArgument);
  o.smoothness.truncation = 48;
  o.optimizer = OptimizerType::kAlphaExpansion;
  EXPECT_THROW((void)uses_label_pruning(o, false), InvalidArgument);
  o.pruning.mode = LabelPruningMode::kOff;
  EXPECT_FALSE(uses_label_pruning(o, false));
}

TEST(PrunedBp, OptionsAreValidated) {
  LabelPruningOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.auto_min_labels = 31;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("auto_min_labels"), std::string::npos);
  o.auto_min_labels = 96;
  o.fine_iterations = 0;
  EXPECT_FALSE(o.is_valid(&why));
  StereoOptions so;
  so.pruning.fine_iterations = 0;
  EXPECT_FALSE(so.is_valid(&why));
  EXPECT_NE(why.find("pruning"), std::string::npos);
}

}  // namespace
}  // namespace onlinesurg::stereo

#include "onlinesurg/stereo/pattern_gcps.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/sim.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/metrics.hpp"

namespace onlinesurg::stereo {
namespace {

struct TissuePair {
  pattern::Pattern pattern;
  StereoInput rectified;
  cv::Mat truth;  // exact disparity on the rectified left grid
};

// The reference task's depth chain: the d = 8 pattern on the simulated tissue at 8 mm, NanEye rig.
const TissuePair& tissue_pair() {
  static const TissuePair pair = [] {
    TissuePair p;
    const pattern::GeneratorResult g = pattern::generate_pattern(
        {.width = 125, .height = 125, .word_size = 7, .min_distance = 8, .seed = 2});
    EXPECT_TRUE(g.ok());
    p.pattern = g.pattern;
    const camera::StereoRig rig = sim::naneye_stereo_rig();
    const sim::Projector projector = sim::Projector::with_camera_lens(rig.left, p.pattern.cells);
    const sim::StereoRenderer renderer(rig, {.samples_per_pixel = 4, .threads = 2, .seed = 5});
    const sim::StereoFrame frame = renderer.render(
        sim::make_scene({.kind = sim::SceneKind::kTissue, .distance_mm = 8.0}), &projector);
    p.rectified = undistort_pair(rig, {frame.left.image, frame.right.image, {}});
    p.truth = frame.disparity;
    return p;
  }();
  return pair;
}

TEST(PatternGcps, DecodedCorrespondencesMatchTheExactDisparity) {
  const TissuePair& p = tissue_pair();
  const PatternGcpResult r = gcps_from_pattern(p.rectified.left, p.rectified.right, p.pattern);
  ASSERT_GT(r.gcps.size(), 1000U);
  EXPECT_LE(r.gcps.size(), r.common_cells);
  EXPECT_LE(r.common_cells, std::min(r.left_windows, r.right_windows));
  std::vector<double> errors;
  for (const GroundControlPoint& g : r.gcps) {
    EXPECT_GT(g.confidence, 0.0);
    EXPECT_LE(g.confidence, 1.0);
    const float truth =
        p.truth.at<float>(static_cast<int>(std::lround(g.y)), static_cast<int>(std::lround(g.x)));
    if (std::isfinite(truth)) errors.push_back(std::abs(g.disparity - truth));
  }
  ASSERT_GT(errors.size(), r.gcps.size() * 9 / 10);
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  const double p95 = errors[errors.size() * 95 / 100];
  // Window centres sit on whole pixels: about half a pixel of quantisation per image.
  EXPECT_LT(median, 0.6);
  EXPECT_LT(p95, 1.2);
  EXPECT_LT(errors.back(), 3.0);  // no gross mismatch survives the row check
  std::printf("[          ] %zu GCPs, |error| median %.3f px, 95%% %.3f px, max %.3f px\n",
              r.gcps.size(), median, p95, errors.back());
}

TEST(PatternGcps, GcpsKeepStereoOnTheTruthAndAreMoreThanOnePhaseFinds) {
  const TissuePair& p = tissue_pair();
  const PatternGcpResult all = gcps_from_pattern(p.rectified.left, p.rectified.right, p.pattern);
  PatternGcpOptions one_phase;
  one_phase.all_phases = false;
  const PatternGcpResult one =
      gcps_from_pattern(p.rectified.left, p.rectified.right, p.pattern, one_phase);
  EXPECT_GT(all.gcps.size(), one.gcps.size());

  const StereoOptions options{};
  const StereoResult without = compute_disparity(p.rectified, options);
  const StereoResult with =
      compute_disparity({p.rectified.left, p.rectified.right, all.gcps}, options);
  const DisparityMetrics m0 = evaluate_disparity(without.disparity, p.truth, 1.0);
  const DisparityMetrics m1 = evaluate_disparity(with.disparity, p.truth, 1.0);
  std::printf(
      "[          ] without GCPs: bad %.2f %%, RMS %.3f px; with %zu GCPs: bad %.2f %%, "
      "RMS %.3f px, %d clusters\n",
      m0.bad_percent, m0.rms, all.gcps.size(), m1.bad_percent, m1.rms, with.gcp_clusters);
  EXPECT_GT(with.gcp_clusters, 0);
  EXPECT_LT(m1.bad_percent, 5.0);
  EXPECT_LT(m1.rms, 1.0);
}

// Planes ray-traced by the simulator (the NanEye rig, the pattern projected, no noise) come back
// within half a pixel (RMS) of the exact disparity wherever the right camera sees the point.
TEST(PatternGcps, SimulatedPlanesReconstructWithinHalfAPixel) {
  const TissuePair& p = tissue_pair();  // for its pattern
  const camera::StereoRig rig = sim::naneye_stereo_rig();
  const sim::Projector projector = sim::Projector::with_camera_lens(rig.left, p.pattern.cells);
  const sim::StereoRenderer renderer(rig, {.samples_per_pixel = 4, .threads = 2, .seed = 7});
  for (const auto kind : {sim::SceneKind::kPlane, sim::SceneKind::kTilted}) {
    const sim::StereoFrame frame = renderer.render(
        sim::make_scene({.kind = kind, .distance_mm = 10.0, .tilt_deg = 30.0}), &projector);
    const StereoInput rect = undistort_pair(rig, {frame.left.image, frame.right.image, {}});
    const PatternGcpResult g = gcps_from_pattern(rect.left, rect.right, p.pattern);
    const StereoResult r = compute_disparity({rect.left, rect.right, g.gcps}, StereoOptions{});
    int evaluated = 0;
    int within = 0;
    double sum_sq = 0.0;
    int valid = 0;
    for (int v = 8; v < frame.disparity.rows - 8; ++v) {
      for (int u = 8; u < frame.disparity.cols - 8; ++u) {
        const float truth = frame.disparity.at<float>(v, u);
        if (!std::isfinite(truth) || frame.visible_right.at<std::uint8_t>(v, u) == 0 ||
            u - truth < 8.0F)
          continue;
        ++evaluated;
        const float d = r.disparity.at<float>(v, u);
        within += (std::isfinite(d) && std::abs(d - truth) <= 0.5F) ? 1 : 0;
        if (std::isfinite(d)) {
          sum_sq += (d - truth) * (d - truth);
          ++valid;
        }
      }
    }
    ASSERT_GT(evaluated, 30000) << sim::to_string(kind);
    const double fraction = static_cast<double>(within) / evaluated;
    const double rms = std::sqrt(sum_sq / std::max(valid, 1));
    std::printf("[          ] %s: %.2f %% of %d pixels within 0.5 px, RMS %.3f px, %d valid\n",
                sim::to_string(kind), 100.0 * fraction, evaluated, rms, valid);
    // Integer labels: on a slanted plane even correct labels are off by up to 0.5 px (uniform
    // quantisation alone gives an RMS of 0.29 px), so the plane's error is judged by its RMS.
    EXPECT_LE(rms, 0.5) << sim::to_string(kind);
    EXPECT_GE(fraction, kind == sim::SceneKind::kPlane ? 0.99 : 0.85) << sim::to_string(kind);
    EXPECT_EQ(valid, evaluated) << sim::to_string(kind);
  }
}

TEST(PatternGcps, RejectsBadInput) {
  const TissuePair& p = tissue_pair();
  EXPECT_THROW((void)gcps_from_pattern(cv::Mat(), p.rectified.right, p.pattern), InvalidArgument);
  EXPECT_THROW((void)gcps_from_pattern(p.rectified.left,
                                       p.rectified.right(cv::Rect(0, 0, 100, 100)), p.pattern),
               InvalidArgument);
  PatternGcpOptions bad;
  bad.max_disparity = -1.0;
  EXPECT_THROW((void)gcps_from_pattern(p.rectified.left, p.rectified.right, p.pattern, bad),
               InvalidArgument);
  bad = {};
  bad.max_row_offset = NAN;
  EXPECT_THROW((void)gcps_from_pattern(p.rectified.left, p.rectified.right, p.pattern, bad),
               InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::stereo

/// The hybrid tracker on a short ray-traced laparoscope sequence (issue 17): frames undistorted
/// through the camera model as `track DIR` does, prediction off by the calibration error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/tracking/evaluation.hpp"
#include "onlinesurg/tracking/synthetic.hpp"
#include "onlinesurg/tracking/tracker.hpp"

namespace onlinesurg::sim {
namespace {

/// Measured on the 10 frames of each: specular 1.87 px, smoke 1.98 px mean (the 250-frame
/// variants are in bench/RESULTS.md).
struct RenderedCase {
  const char* name;
  double smoke;
};

/// The tracker's kinematic prediction of frame `t`: the sequence's predicted shaft axis, projected
/// by the ideal (undistorted) camera.
std::optional<tracking::KinematicPrediction> kinematic_prediction(
    const LaparoscopeTruth& t, const LaparoscopeSequenceOptions& o,
    const camera::PinholeCamera& ideal) {
  const tracking::ShaftAxis predicted{t.predicted_distal_end_mm, t.predicted_direction,
                                      o.instrument.shaft_radius_mm, o.instrument.model_length_mm,
                                      t.predicted_tip_mm};
  return tracking::project_axis(predicted, ideal, t.time_s);
}

class RenderedVariants : public ::testing::TestWithParam<RenderedCase> {};

TEST_P(RenderedVariants, TrackerBeatsThePredictionOnRenderedFrames) {
  LaparoscopeSequenceOptions o;  // PAL, wide-angle lens, specular highlights
  o.frames = 10;
  o.effects.smoke = GetParam().smoke;
  o.samples_per_side = 1;
  o.threads = 2;
  const LaparoscopeSequence sequence(o);
  const camera::PinholeCamera& lens = sequence.camera();
  const camera::PinholeCamera ideal(lens.width(), lens.height(), lens.intrinsics());
  const tracking::FrameSource frames = tracking::undistorted_frames(
      [&](std::size_t i) -> std::optional<cv::Mat> {
        return sequence.render(static_cast<int>(i)).image;
      },
      lens);
  tracking::InstrumentTracker tracker;
  std::vector<double> tip, prediction;
  int good = 0;
  for (int i = 0; i < sequence.size(); ++i) {
    const LaparoscopeTruth& t = sequence.truth(i);
    const auto k = kinematic_prediction(t, o, ideal);
    ASSERT_TRUE(k.has_value());
    const tracking::FrameResult r = tracker.track(*frames(static_cast<std::size_t>(i)), *k);
    good += r.good() ? 1 : 0;
    ASSERT_TRUE(t.visible);
    tip.push_back((r.tip - t.tip_ideal_px).norm());
    prediction.push_back((r.predicted_tip - t.tip_ideal_px).norm());
  }
  const tracking::ErrorStats a = tracking::error_stats(tip), b = tracking::error_stats(prediction);
  std::printf("rendered %s: tip mean %.2f p95 %.2f px, prediction mean %.2f px, %d/%d good\n",
              GetParam().name, a.mean, a.p95, b.mean, good, sequence.size());
  // The goals of issue 17 (mean ≤ 4 px, p95 ≤ 10 px, ≥ 5× better than the prediction).
  EXPECT_EQ(good, sequence.size());
  EXPECT_LT(a.mean, 4.0);
  EXPECT_LT(a.p95, 10.0);
  EXPECT_LT(a.mean, 0.2 * b.mean);
}

// Smoke: the haze desaturates the tissue (the global search must still separate the shaft).
INSTANTIATE_TEST_SUITE_P(Rendered, RenderedVariants,
                         ::testing::Values(RenderedCase{"specular", 0.0},
                                           RenderedCase{"smoke", 0.5}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

/// The figures of a crossing sequence: tracking::evaluate_sequence on the frames where the tip is
/// visible, the same tip errors over the crossing frames alone (the second instrument's mask
/// touches the tracked one's: the frames where the contour fit sees foreign edges), and the
/// recovery = frames from the end of the hidden interval until the tip error is within 10 px
/// (the p95 goal) again.
struct CrossingFigures {
  tracking::SequenceEvaluationResult result;
  tracking::ErrorStats crossing;  ///< tip error over the visible crossing frames
  int crossing_frames = 0;        ///< frames whose masks touch (visible or not)
  int hidden_first = 0, hidden_end = 0;
  int recovery = 0;
};

CrossingFigures run_crossing(const LaparoscopeSequenceOptions& o,
                             const tracking::SequenceEvaluationOptions& eval = {}) {
  const LaparoscopeSequence sequence(o);
  CrossingFigures out;
  const auto crossings = sequence.crossing_intervals();
  EXPECT_EQ(crossings.size(), 1u);
  if (crossings.size() != 1u) return out;
  const camera::PinholeCamera& lens = sequence.camera();
  const camera::PinholeCamera ideal(lens.width(), lens.height(), lens.intrinsics());
  std::vector<tracking::KinematicPrediction> kinematics;
  std::vector<tracking::EndoVisFrame> truth;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < sequence.size(); ++i) {
    const LaparoscopeTruth& t = sequence.truth(i);
    const auto k = kinematic_prediction(t, o, ideal);
    EXPECT_TRUE(k.has_value());
    if (!k) return out;
    kinematics.push_back(*k);
    truth.push_back(t.visible ? tracking::EndoVisFrame{t.shaft_end_ideal_px, t.rotation_ideal_rad,
                                                       t.tip_ideal_px, t.clasper_rad}
                              : tracking::EndoVisFrame{{nan, nan}, nan, {nan, nan}, nan});
  }
  std::vector<char> touching(static_cast<std::size_t>(sequence.size()), 0);
  const tracking::FrameSource frames = tracking::undistorted_frames(
      [&](std::size_t i) -> std::optional<cv::Mat> {
        const LaparoscopeFrame f = sequence.render(static_cast<int>(i));
        cv::Mat grown;
        cv::dilate(f.mask, grown, cv::Mat(), {-1, -1}, 3);
        touching[i] = cv::countNonZero(grown & f.second_mask) > 0 ? 1 : 0;
        return f.image;
      },
      lens);
  out.result = tracking::evaluate_sequence(frames, kinematics, truth, eval);
  const int n = sequence.size();
  auto error = [&](int i) {
    return std::hypot(out.result.series.error_x[static_cast<std::size_t>(i)],
                      out.result.series.error_y[static_cast<std::size_t>(i)]);
  };
  std::vector<double> crossing;
  for (int i = 0; i < n; ++i) {
    if (!touching[static_cast<std::size_t>(i)]) continue;
    ++out.crossing_frames;
    if (std::isfinite(error(i))) crossing.push_back(error(i));
  }
  out.crossing = tracking::error_stats(crossing);
  out.hidden_first = crossings[0].first;
  out.hidden_end = crossings[0].second;
  int recovered = out.hidden_end;
  while (recovered < n && !(error(recovered) <= 10.0)) ++recovered;
  out.recovery = recovered - out.hidden_end;
  return out;
}

void print_crossing(const char* name, const CrossingFigures& f) {
  std::printf(
      "%s: tip mean %.2f p95 %.2f px (crossing frames: %d, mean %.2f p95 %.2f max %.2f px), "
      "prediction mean %.2f px, hidden frames [%d, %d), recovered %d frames after, %d losses\n",
      name, f.result.tip_error.mean, f.result.tip_error.p95, f.crossing_frames, f.crossing.mean,
      f.crossing.p95, f.crossing.max, f.result.prediction_tip_error.mean, f.hidden_first,
      f.hidden_end, f.recovery, f.result.losses);
}

/// The goals of issue 17 (mean ≤ 4 px, p95 ≤ 10 px, ≥ 5× better than the prediction, recovery
/// within 5 frames after the occlusion), over the whole sequence and over the crossing frames.
void expect_crossing_goals(const CrossingFigures& f) {
  EXPECT_LT(f.result.tip_error.mean, 4.0);
  EXPECT_LT(f.result.tip_error.p95, 10.0);
  EXPECT_LT(f.result.tip_error.mean, 0.2 * f.result.prediction_tip_error.mean);
  EXPECT_GT(f.crossing.count, 0);
  EXPECT_LT(f.crossing.mean, 4.0);
  EXPECT_LT(f.crossing.p95, 10.0);
  EXPECT_LE(f.recovery, 5);
}

/// A second instrument crosses in front of the tracked tip (issue 17's partial occlusion by an
/// instrument): 30 PAL frames, its shaft sweeping across the tip's line of sight in 0.8 s, the
/// two shafts nearly collinear (only its jaws pass over the tip).
TEST(RenderedTracking, SecondInstrumentCrossingMeetsTheGoals) {
  LaparoscopeSequenceOptions o;
  o.frames = 30;
  o.samples_per_side = 1;
  o.threads = 2;
  o.second_instrument = SecondInstrument{};
  o.second_instrument->crossing_s = 0.8;
  o.second_instrument->offset_mm = 15.0;
  const CrossingFigures f = run_crossing(o);
  print_crossing("rendered crossing", f);
  expect_crossing_goals(f);
}

/// An X-crossing: the second shaft crosses the tracked shaft at right angles in the image and
/// reaches beyond it, sweeping along it from 20 mm up the shaft over the tip to the other side in
/// 1.2 s (40 PAL frames): for most of the sweep the contour fit's normals cross a shaft of the
/// same dark plastic. Three seeds (tissue texture, calibration error, noise).
class XCrossing : public ::testing::TestWithParam<std::uint64_t> {};

LaparoscopeSequenceOptions x_crossing_options(std::uint64_t seed) {
  LaparoscopeSequenceOptions o;
  o.frames = 40;
  o.samples_per_side = 1;
  o.threads = 2;
  o.seed = seed;
  o.second_instrument = SecondInstrument{};
  o.second_instrument->crossing_angle_deg = 90.0;
  o.second_instrument->reach_mm = 15.0;
  o.second_instrument->offset_mm = 20.0;
  o.second_instrument->crossing_s = 1.2;
  return o;
}

TEST_P(XCrossing, MeetsTheGoals) {
  const CrossingFigures f = run_crossing(x_crossing_options(GetParam()));
  print_crossing(("X-crossing seed " + std::to_string(GetParam())).c_str(), f);
  expect_crossing_goals(f);
}

INSTANTIATE_TEST_SUITE_P(RenderedTracking, XCrossing, ::testing::Values(7u, 11u, 23u));

/// The rim-arc end (ShaftEndOptions::rim_arc) leaves the flat synthetic sequences as they were:
/// their drawn shaft ends are straight, the fitted bulge is ~0 and the errors stay.
TEST(RenderedTracking, RimArcKeepsTheFlatSequenceFigures) {
  tracking::SyntheticOptions so;
  so.frames = 40;
  const tracking::SyntheticSequence seq(so);
  std::vector<tracking::KinematicPrediction> kinematics;
  std::vector<tracking::EndoVisFrame> truth;
  for (int i = 0; i < seq.size(); ++i) {
    kinematics.push_back(seq.prediction(i));
    const tracking::SyntheticTruth& t = seq.truth(i);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    truth.push_back(t.visible
                        ? tracking::EndoVisFrame{t.state.end(), t.state.theta, t.tip, t.clasper_rad}
                        : tracking::EndoVisFrame{{nan, nan}, nan, {nan, nan}, nan});
  }
  const tracking::FrameSource frames = [&](std::size_t i) -> std::optional<cv::Mat> {
    return seq.render(static_cast<int>(i));
  };
  tracking::SequenceEvaluationOptions with, without;
  without.tracker.shaft_end.rim_arc = false;
  const auto a = tracking::evaluate_sequence(frames, kinematics, truth, with);
  const auto b = tracking::evaluate_sequence(frames, kinematics, truth, without);
  std::printf("flat: tip mean %.3f px with the rim arc, %.3f px without\n", a.tip_error.mean,
              b.tip_error.mean);
  EXPECT_LT(a.tip_error.mean, b.tip_error.mean + 0.1);
  EXPECT_LT(a.tip_error.mean, 2.0);
}

}  // namespace
}  // namespace onlinesurg::sim

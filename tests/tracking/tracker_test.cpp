#include "onlinesurg/tracking/tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/tracking/evaluation.hpp"
#include "onlinesurg/tracking/synthetic.hpp"
#include "test_scenes.hpp"

namespace onlinesurg::tracking {
namespace {

TEST(SpaceTimeCorrection, AveragesLastKFrames) {
  SpaceTimeCorrection c(3);
  ShaftState predicted, tracked;
  for (int i = 1; i <= 5; ++i) {
    predicted.tx = 10.0 * i;
    tracked.tx = 10.0 * i - i;  // error i
    predicted.theta = 0.1;
    tracked.theta = 0.1 - 0.01 * i;
    c.push(predicted, tracked);
  }
  // ERRATA (3.7): (1/k) Σ over the last k = 3 frames: errors 3, 4, 5.
  EXPECT_NEAR(c.error().x(), 4.0, 1e-12);
  EXPECT_NEAR(c.error().z(), 0.04, 1e-12);
  ShaftState p;
  p.tx = 100.0;
  p.theta = 0.5;
  const ShaftState corrected = c.correct(p);  // (3.8)
  EXPECT_NEAR(corrected.tx, 96.0, 1e-12);
  EXPECT_NEAR(corrected.theta, 0.46, 1e-12);
  EXPECT_THROW(SpaceTimeCorrection{0}, InvalidArgument);
}

struct SequenceRun {
  std::vector<double> tip_error, prediction_error;
  std::vector<FrameResult> results;
  int losses = 0, recoveries = 0;
};

SequenceRun run(const SyntheticSequence& seq, InstrumentTracker& tracker) {
  SequenceRun out;
  for (int i = 0; i < seq.size(); ++i) {
    const FrameResult r = tracker.track(seq.render(i), seq.prediction(i));
    const SyntheticTruth& t = seq.truth(i);
    if (t.visible) {
      out.tip_error.push_back((r.tip - t.tip).norm());
      out.prediction_error.push_back((r.predicted_tip - t.tip).norm());
    }
    out.results.push_back(r);
  }
  out.losses = tracker.losses();
  out.recoveries = tracker.recoveries();
  return out;
}

SequenceRun run(const SyntheticSequence& seq) {
  InstrumentTracker tracker;
  return run(seq, tracker);
}

/// The first frame of [last, last + 5] (within the sequence) the run tracked well, or -1.
int recovery_frame(const SequenceRun& r, int last, int frames) {
  for (int i = last; i < std::min(frames, last + 6); ++i) {
    if (r.results[static_cast<std::size_t>(i)].good()) return i;
  }
  return -1;
}

class TrackerSequence : public ::testing::TestWithParam<ShaftColor> {};

TEST_P(TrackerSequence, TipErrorSmallAndRecoversAfterOcclusionAndExit) {
  SyntheticOptions options;
  options.frames = 100;
  options.color = GetParam();
  const SyntheticSequence seq(options);
  const SequenceRun r = run(seq);
  const ErrorStats tracked = error_stats(r.tip_error), predicted = error_stats(r.prediction_error);
  EXPECT_LE(tracked.mean, 3.0) << to_string(GetParam());
  EXPECT_GE(predicted.mean, 5.0 * tracked.mean) << to_string(GetParam());
  EXPECT_GE(predicted.mean, 10.0);  // the bias is really there
  // Every invisible interval is a loss, and tracking resumes within 5 frames of reappearing.
  const auto gaps = seq.invisible_intervals();
  ASSERT_GE(gaps.size(), 2u);
  for (const auto& [first, last] : gaps) {
    EXPECT_FALSE(r.results[static_cast<std::size_t>(first)].good()) << "frame " << first;
    if (last >= seq.size()) continue;
    const int recovered = recovery_frame(r, last, seq.size());
    EXPECT_GE(recovered, 0) << "no recovery after frame " << last;
    EXPECT_LE(recovered - last, 5);
  }
  EXPECT_GE(r.recoveries, static_cast<int>(gaps.size()) - 1);
  EXPECT_GE(r.losses, static_cast<int>(gaps.size()));
}

INSTANTIATE_TEST_SUITE_P(ShaftColors, TrackerSequence,
                         ::testing::Values(ShaftColor::kDarkGrey, ShaftColor::kMetallic),
                         [](const ::testing::TestParamInfo<ShaftColor>& param_info) {
                           std::string name = to_string(param_info.param);
                           std::erase(name, '-');
                           return name;
                         });

// End to end with the joint-space model: the joint readings come from the robots, the prediction
// is the forward kinematics (3.3)-(3.5) of a description whose base-to-base transform is off by
// 0.4° and 2 mm; kinematics + CCD + Kalman end much closer to the true tip than the prediction,
// and the octree of corrections has learnt the calibration offset where the instrument was.
TEST(TrackerJointSpace, EndsMuchCloserToTrueTipThanKinematicsAndOctreeLearnsOffset) {
  SyntheticOptions options;
  options.frames = 100;
  options.joint_space = true;
  const SyntheticSequence seq(options);
  InstrumentTracker tracker;
  const SequenceRun r = run(seq, tracker);
  const ErrorStats tracked = error_stats(r.tip_error), predicted = error_stats(r.prediction_error);
  std::printf(
      "[ joint space ] tip error mean %.2f px (median %.2f, p95 %.2f); prediction only "
      "%.2f px; %.1fx; %d losses, %d recoveries\n",
      tracked.mean, tracked.median, tracked.p95, predicted.mean, predicted.mean / tracked.mean,
      r.losses, r.recoveries);
  EXPECT_GE(predicted.mean, 10.0);  // the calibration error is really there
  EXPECT_LE(tracked.mean, 3.0);
  EXPECT_GE(predicted.mean, 5.0 * tracked.mean);
  // Recovery after the occlusion and the exit within 5 frames, as in the image-space model.
  for (const auto& [first, last] : seq.invisible_intervals()) {
    if (last >= seq.size()) continue;
    const int recovered = recovery_frame(r, last, seq.size());
    EXPECT_GE(recovered, 0) << "no recovery after frame " << last;
  }
  // The octree of the run recalls, at a frame's predicted position, the true kinematic error
  // s̃ − s_true (what the correction of that frame has to remove).
  int checked = 0;
  double worst = 0.0;
  for (int i = 0; i < seq.size(); i += 5) {
    if (!seq.truth(i).visible) continue;
    const auto recall = tracker.octree().recall(seq.prediction(i).position_mm);
    ASSERT_TRUE(recall) << i;
    const ShaftState s_tilde = state_from_prediction(seq.prediction(i));
    const Eigen::Vector2d true_error = s_tilde.end() - seq.truth(i).state.end();
    worst = std::max(worst, (recall->correction.head<2>() - true_error).norm());
    ++checked;
  }
  EXPECT_GE(checked, 12);
  EXPECT_LT(worst, 6.0);  // vs. 10-40 px of calibration error
}

TEST(InstrumentTracker, BadInputIsReportedAndTrackingResumes) {
  const SyntheticSequence seq(test::always_visible(12));
  InstrumentTracker tracker;
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(tracker.track(seq.render(i), seq.prediction(i)).good()) << i;
  // Missing frame, zero-size, wrong type.
  EXPECT_EQ(tracker.track(cv::Mat(), seq.prediction(4)).status, TrackStatus::kInvalidInput);
  EXPECT_EQ(tracker.track(cv::Mat(0, 0, CV_8UC3), seq.prediction(5)).status,
            TrackStatus::kInvalidInput);
  EXPECT_EQ(tracker.track(cv::Mat(576, 720, CV_32FC3, cv::Scalar(0)), seq.prediction(5)).status,
            TrackStatus::kInvalidInput);
  // NaN kinematics, time out of order (frame 3 again after 5).
  KinematicPrediction nan = seq.prediction(6);
  nan.k1.x() = std::nan("");
  EXPECT_EQ(tracker.track(seq.render(6), nan).status, TrackStatus::kInvalidInput);
  EXPECT_TRUE(tracker.track(seq.render(6), seq.prediction(6)).good());
  const FrameResult old = tracker.track(seq.render(3), seq.prediction(3));
  EXPECT_EQ(old.status, TrackStatus::kInvalidInput);
  EXPECT_STREQ(old.reason, "prediction time not increasing");
  // Degenerate prediction (all points equal).
  KinematicPrediction flat = seq.prediction(7);
  flat.k2 = flat.k1;
  flat.k3 = flat.k1;
  EXPECT_EQ(tracker.track(seq.render(7), flat).status, TrackStatus::kInvalidInput);
  // It re-initialises on the next good frame.
  const FrameResult next = tracker.track(seq.render(8), seq.prediction(8));
  EXPECT_EQ(next.status, TrackStatus::kRecovered);
  EXPECT_LT((next.tip - seq.truth(8).tip).norm(), 3.0);
  EXPECT_GE(tracker.losses(), 2);
}

TEST(InstrumentTracker, PredictionFarOutsideIsOutOfView) {
  SyntheticOptions options;
  options.frames = 3;
  const SyntheticSequence seq(options);
  InstrumentTracker tracker;
  KinematicPrediction p = seq.prediction(0);
  const Eigen::Vector2d shift(-2000, 0);
  p.k1 += shift;
  p.k2 += shift;
  p.k3 += shift;
  EXPECT_EQ(tracker.track(seq.render(0), p).status, TrackStatus::kOutOfView);
  TrackerOptions bad;
  bad.coherence_threshold = 0.0;
  EXPECT_THROW(InstrumentTracker{bad}, InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::tracking

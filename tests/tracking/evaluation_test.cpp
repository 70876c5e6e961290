#include "onlinesurg/tracking/evaluation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/tracking/synthetic.hpp"

namespace onlinesurg::tracking {
namespace {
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

// A short synthetic sequence with an occlusion (frames without ground truth).
const SyntheticSequence& short_sequence() {
  static const SyntheticSequence seq = [] {
    SyntheticOptions o;
    o.frames = 30;
    o.seed = 11;
    return SyntheticSequence(o);
  }();
  return seq;
}

std::vector<KinematicPrediction> predictions(const SyntheticSequence& seq) {
  std::vector<KinematicPrediction> k;
  for (int i = 0; i < seq.size(); ++i) k.push_back(seq.prediction(i));
  return k;
}

// The EndoVis truth of the sequence as write_sequence stores it (NaN where invisible).
std::vector<EndoVisFrame> endovis_truth(const SyntheticSequence& seq) {
  std::vector<EndoVisFrame> truth;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < seq.size(); ++i) {
    const SyntheticTruth& t = seq.truth(i);
    EndoVisFrame f;
    f.shaft_end = t.visible ? t.state.end() : Eigen::Vector2d(nan, nan);
    f.head = t.visible ? t.tip : Eigen::Vector2d(nan, nan);
    truth.push_back(f);
  }
  return truth;
}

FrameSource rendered(const SyntheticSequence& seq) {
  return
      [&seq](std::size_t i) -> std::optional<cv::Mat> { return seq.render(static_cast<int>(i)); };
}

// The errors are recomputed here from the ground truth and an independent run of the tracker.
TEST(EvaluateSequence, ErrorsAreDistancesToTheGroundTruth) {
  const SyntheticSequence& seq = short_sequence();
  std::size_t seen = 0;
  const SequenceEvaluationResult r =
      evaluate_sequence(rendered(seq), predictions(seq), endovis_truth(seq), {},
                        [&](std::size_t i, const cv::Mat& frame, const FrameResult&) {
                          EXPECT_EQ(i, seen++);
                          EXPECT_FALSE(frame.empty());
                        });
  ASSERT_EQ(r.frames.size(), 30U);
  EXPECT_EQ(seen, 30U);
  EXPECT_EQ(r.missing_frames, 0);
  EXPECT_TRUE(r.ground_truth);
  InstrumentTracker tracker;
  std::vector<double> tip, end, pred;
  int invisible = 0;
  for (int i = 0; i < seq.size(); ++i) {
    const FrameResult f = tracker.track(seq.render(i), seq.prediction(i));
    EXPECT_EQ(f.tip, r.frames[static_cast<std::size_t>(i)].tip) << i;
    const SyntheticTruth& t = seq.truth(i);
    if (!t.visible) {
      ++invisible;
      EXPECT_TRUE(std::isnan(r.series.error_x[static_cast<std::size_t>(i)]));
      continue;
    }
    tip.push_back((f.tip - t.tip).norm());
    pred.push_back((f.predicted_tip - t.tip).norm());
    end.push_back((f.state.end() - t.state.end()).norm());
    EXPECT_DOUBLE_EQ(r.series.error_x[static_cast<std::size_t>(i)], f.tip.x() - t.tip.x());
    EXPECT_DOUBLE_EQ(r.series.prediction_error_y[static_cast<std::size_t>(i)],
                     f.predicted_tip.y() - t.tip.y());
  }
  const auto same = [](const ErrorStats& a, const ErrorStats& b) {
    EXPECT_EQ(a.count, b.count);
    EXPECT_DOUBLE_EQ(a.mean, b.mean);
    EXPECT_DOUBLE_EQ(a.median, b.median);
    EXPECT_DOUBLE_EQ(a.p95, b.p95);
    EXPECT_DOUBLE_EQ(a.max, b.max);
  };
  same(r.tip_error, error_stats(tip));
  same(r.shaft_end_error, error_stats(end));
  same(r.prediction_tip_error, error_stats(pred));
  EXPECT_EQ(r.tip_error.count + invisible, 30);
  EXPECT_EQ(r.losses, tracker.losses());
  EXPECT_EQ(r.recoveries, tracker.recoveries());
  // The kinematic bias of the synthetic robot is far larger than the tracked error.
  EXPECT_LT(r.tip_error.mean, 5.0);
  EXPECT_GT(r.prediction_tip_error.mean, 10.0);
}

TEST(EvaluateSequence, JsonAndTableDescribeEveryFrame) {
  const SyntheticSequence& seq = short_sequence();
  const SequenceEvaluationResult r =
      evaluate_sequence(rendered(seq), predictions(seq), endovis_truth(seq));
  const nlohmann::json j = to_json(r);
  EXPECT_EQ(j["frames"], 30);
  EXPECT_EQ(j["tip_error"]["frames"], r.tip_error.count);
  EXPECT_DOUBLE_EQ(j["tip_error"]["mean_px"].get<double>(), r.tip_error.mean);
  EXPECT_DOUBLE_EQ(j["frames_per_second"].get<double>(), r.frames_per_second());
  const io::CsvTable t = tracked_table(r);
  ASSERT_EQ(t.rows.size(), 30U);
  ASSERT_EQ(t.header.size(), t.rows[0].size());
  EXPECT_DOUBLE_EQ(t.rows[7][7], r.frames[7].tip.x());  // tip_x
}

// Without ground truth there are no error statistics; frames the source lacks are counted.
TEST(EvaluateSequence, MissingFramesAndNoTruth) {
  const SyntheticSequence& seq = short_sequence();
  const FrameSource every_third_missing = [&seq](std::size_t i) -> std::optional<cv::Mat> {
    if (i % 3 == 0) return std::nullopt;
    return seq.render(static_cast<int>(i));
  };
  const SequenceEvaluationResult r = evaluate_sequence(every_third_missing, predictions(seq), {});
  EXPECT_EQ(r.missing_frames, 10);
  EXPECT_FALSE(r.ground_truth);
  EXPECT_EQ(r.tip_error.count, 0);
  EXPECT_FALSE(to_json(r).contains("tip_error"));
  EXPECT_THROW((void)evaluate_sequence(every_third_missing, {}, {}), InvalidArgument);
}

TEST(EvaluateSequence, FolderFramesReadsWhatWriteSequenceWrote) {
  SyntheticOptions o;
  o.frames = 4;
  const SyntheticSequence seq(o);
  const auto dir = std::filesystem::temp_directory_path() / "onlinesurg_evaluation_test";
  std::filesystem::remove_all(dir);
  write_sequence(dir, seq);
  std::filesystem::remove(dir / "frames" / sequence_frame_name(2));
  const FrameSource frames = folder_frames(dir);
  ASSERT_TRUE(frames(0).has_value());
  EXPECT_EQ(frames(0)->type(), CV_8UC3);
  EXPECT_FALSE(frames(2).has_value());
  const SequenceEvaluationResult r =
      evaluate_sequence(frames, read_kinematics_csv(dir / "kinematics.csv"),
                        read_endovis_csv(dir / "ground_truth.csv"));
  EXPECT_EQ(r.missing_frames, 1);
  EXPECT_EQ(sequence_frame_name(12), "000012.png");
  std::filesystem::remove_all(dir);
}

/// Pooling the statistics of parts of a set of errors gives the mean and max of the whole set
/// (each frame once: parts of 3 and 1 frames weigh 3:1, not 1:1).
TEST(PoolErrorStats, PartsPoolToTheWholeSet) {
  const std::vector<double> all = {1.0, 2.0, 6.0, 0.5, 3.25, 9.0, 0.125, 4.0};
  const ErrorStats whole = error_stats(all);
  const std::vector<ErrorStats> parts = {
      error_stats({all.begin(), all.begin() + 3}), error_stats({all.begin() + 3, all.begin() + 4}),
      error_stats({}), error_stats({all.begin() + 4, all.end()})};
  const PooledErrorStats p = pool_error_stats(parts);
  EXPECT_EQ(p.count, 8);
  EXPECT_NEAR(p.mean, 25.875 / 8.0, 1e-12);  // hand sum of `all`
  EXPECT_NEAR(p.mean, whole.mean, 1e-12);
  EXPECT_DOUBLE_EQ(p.max, 9.0);
  const PooledErrorStats none = pool_error_stats({error_stats({})});
  EXPECT_EQ(none.count, 0);
  EXPECT_EQ(none.mean, 0.0);
  EXPECT_THROW((void)pool_error_stats({ErrorStats{.count = -1}}), InvalidArgument);
  EXPECT_THROW((void)pool_error_stats({ErrorStats{.count = 2, .mean = std::nan("")}}),
               InvalidArgument);
  EXPECT_EQ(to_json(p).dump(), R"({"frames":8,"max_px":9.0,"mean_px":3.234375})");
}

/// The rows (top, bottom) of the outermost yellow pixels in one column; -1 when none.
std::pair<int, int> yellow_extent(const cv::Mat& image, int col) {
  int top = -1, bottom = -1;
  for (int r = 0; r < image.rows; ++r) {
    const cv::Vec3b p = image.at<cv::Vec3b>(r, col);
    if (p[2] > 60 && p[1] > 50 && p[0] < 20) {  // yellow (0, 230, 255), anti-aliased
      if (top < 0) top = r;
      bottom = r;
    }
  }
  return {top, bottom};
}

TEST(DrawOverlay, ShaftEdgesFollowTheTaper) {
  const cv::Mat black(300, 400, CV_8UC3, cv::Scalar::all(0));
  FrameResult r;
  r.status = TrackStatus::kTracking;
  r.state = ShaftState{100.0, 150.0, 10.0, 200.0, 0.0, 0.003};  // axis along +x
  r.predicted.tx = std::numeric_limits<double>::quiet_NaN();    // not drawn
  r.tip = {40.0, 40.0};
  const cv::Mat out = draw_overlay(black, r);
  // Half width u px up the axis: 10·(1 + 0.003·u); the outermost pixel of a 2 px anti-aliased
  // line lies 1-2 px outside the edge.
  double measured[3];
  int k = 0;
  for (const int u : {20, 80, 140}) {
    const auto [top, bottom] = yellow_extent(out, 100 + u);
    const double half = 10.0 * (1.0 + 0.003 * u);
    ASSERT_GE(top, 0) << "u = " << u;
    measured[k++] = 0.5 * (bottom - top);
    EXPECT_GT(measured[k - 1] - half, 0.5) << "u = " << u;
    EXPECT_LT(measured[k - 1] - half, 2.5) << "u = " << u;
    EXPECT_NEAR(0.5 * (top + bottom), 150.0, 1.0) << "u = " << u;
  }
  // The width grows by 0.003·10 px per px along the axis: 3.6 px from u = 20 to 140 (parallel
  // edges: 0).
  EXPECT_NEAR(measured[2] - measured[0], 3.6, 1.0);
}

}  // namespace
}  // namespace onlinesurg::tracking

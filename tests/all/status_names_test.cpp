// Every status enum of the library against the result vocabulary of CONTRIBUTING.md: to_string is
// the enumerator's name without `k` in snake_case, distinct within its enum, and the shared
// meanings are spelled once (kOk "ok", kConverged "converged", kMaxIterations "max_iterations",
// kTimeLimit "time_limit", kFailed "failed"). The expected names are written out here, not derived
// from to_string, so a renamed enumerator or a second spelling fails this test.
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "onlinesurg/control/cut_path_image.hpp"
#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/gaze_simulation.hpp"
#include "onlinesurg/control/handeye.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/control/servo_simulation.hpp"
#include "onlinesurg/core/kalman.hpp"
#include "onlinesurg/gesture/hmm.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/mrf.hpp"
#include "onlinesurg/tracking/ccd.hpp"
#include "onlinesurg/tracking/tracker.hpp"

namespace onlinesurg {
namespace {

template <typename Status>
using Names = std::vector<std::pair<Status, std::string>>;

/// The names are snake_case, distinct, and what the vocabulary says.
template <typename Status>
void expect_vocabulary(const Names<Status>& expected) {
  const std::regex snake("[a-z][a-z0-9]*(_[a-z0-9]+)*");
  std::set<std::string> seen;
  for (const auto& [status, name] : expected) {
    const std::string got = to_string(status);
    EXPECT_EQ(got, name);
    EXPECT_TRUE(std::regex_match(got, snake)) << got;
    EXPECT_TRUE(seen.insert(got).second) << "two enumerators print as " << got;
  }
}

TEST(StatusNames, Core) {
  expect_vocabulary<KalmanUpdateStatus>(
      {{KalmanUpdateStatus::kOk, "ok"},
       {KalmanUpdateStatus::kRejectedNonFinite, "rejected_non_finite"},
       {KalmanUpdateStatus::kRejectedSingular, "rejected_singular"}});
}

TEST(StatusNames, Pattern) {
  using pattern::GeneratorStatus;
  expect_vocabulary<GeneratorStatus>({{GeneratorStatus::kOk, "ok"},
                                      {GeneratorStatus::kBacktrackLimit, "backtrack_limit"},
                                      {GeneratorStatus::kTimeLimit, "time_limit"},
                                      {GeneratorStatus::kNoCode, "no_code"}});
}

TEST(StatusNames, Stereo) {
  expect_vocabulary<stereo::StereoStatus>(
      {{stereo::StereoStatus::kOk, "ok"},
       {stereo::StereoStatus::kNoValidPixels, "no_valid_pixels"}});
  expect_vocabulary<stereo::OptimizerStatus>(
      {{stereo::OptimizerStatus::kConverged, "converged"},
       {stereo::OptimizerStatus::kMaxIterations, "max_iterations"}});
}

TEST(StatusNames, Tracking) {
  using tracking::CcdStatus;
  using tracking::TrackStatus;
  expect_vocabulary<CcdStatus>({{CcdStatus::kConverged, "converged"},
                                {CcdStatus::kMaxIterations, "max_iterations"},
                                {CcdStatus::kTooFewSamples, "too_few_samples"},
                                {CcdStatus::kDiverged, "diverged"}});
  expect_vocabulary<TrackStatus>({{TrackStatus::kTracking, "tracking"},
                                  {TrackStatus::kRecovered, "recovered"},
                                  {TrackStatus::kLost, "lost"},
                                  {TrackStatus::kOutOfView, "out_of_view"},
                                  {TrackStatus::kInvalidInput, "invalid_input"}});
}

TEST(StatusNames, Gesture) {
  using gesture::BaumWelchStatus;
  using gesture::RecognitionStatus;
  expect_vocabulary<BaumWelchStatus>({{BaumWelchStatus::kConverged, "converged"},
                                      {BaumWelchStatus::kMaxIterations, "max_iterations"},
                                      {BaumWelchStatus::kNoUsableData, "no_usable_data"}});
  expect_vocabulary<RecognitionStatus>({{RecognitionStatus::kRecognized, "recognized"},
                                        {RecognitionStatus::kRejected, "rejected"},
                                        {RecognitionStatus::kTooShort, "too_short"}});
}

TEST(StatusNames, Control) {
  using namespace control;
  expect_vocabulary<ServoStatus>({{ServoStatus::kOk, "ok"},
                                  {ServoStatus::kConverged, "converged"},
                                  {ServoStatus::kInvalidInput, "invalid_input"},
                                  {ServoStatus::kZeroDepth, "zero_depth"},
                                  {ServoStatus::kBadDepth, "bad_depth"},
                                  {ServoStatus::kSingular, "singular"}});
  expect_vocabulary<ServoSimulationStatus>(
      {{ServoSimulationStatus::kConverged, "converged"},
       {ServoSimulationStatus::kMaxIterations, "max_iterations"}});
  expect_vocabulary<GazeSimulationStatus>(
      {{GazeSimulationStatus::kConverged, "converged"},
       {GazeSimulationStatus::kMaxIterations, "max_iterations"}});
  expect_vocabulary<CutStatus>({{CutStatus::kOk, "ok"},
                                {CutStatus::kTimeLimit, "time_limit"},
                                {CutStatus::kLeftStructure, "left_structure"}});
  expect_vocabulary<HandEyeStatus>(
      {{HandEyeStatus::kOk, "ok"}, {HandEyeStatus::kFailed, "failed"}});
  expect_vocabulary<CutPathStatus>(
      {{CutPathStatus::kOk, "ok"}, {CutPathStatus::kNoStructure, "no_structure"}});
}

}  // namespace
}  // namespace onlinesurg

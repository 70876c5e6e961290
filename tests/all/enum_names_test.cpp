// Every to_string of the library's enums (program's events: tests/program/state_machine_test.cpp)
// (one enum_name table each, onlinesurg/core/enum_names.hpp), enumerator by enumerator: a table out
// of step with its enum fails here. Status enums also follow the result vocabulary of
// CONTRIBUTING.md: the enumerator's name without `k` in snake_case, the shared meanings spelled
// once (kOk "ok", kConverged "converged", kMaxIterations "max_iterations", kTimeLimit "time_limit",
// kFailed "failed"). The expected names are written out here, not derived from to_string, so a
// renamed enumerator or a second spelling fails this test.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "onlinesurg/camera/distortion.hpp"
#include "onlinesurg/control/cut_path_image.hpp"
#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/gaze_simulation.hpp"
#include "onlinesurg/control/handeye.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/control/servo_simulation.hpp"
#include "onlinesurg/control/structure_extraction.hpp"
#include "onlinesurg/core/kalman.hpp"
#include "onlinesurg/gesture/hmm.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/pattern/codeword_index.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/cost.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/mrf.hpp"
#include "onlinesurg/stereo/pruned_bp.hpp"
#include "onlinesurg/stereo/refinement.hpp"
#include "onlinesurg/tracking/ccd.hpp"
#include "onlinesurg/tracking/synthetic.hpp"
#include "onlinesurg/tracking/tracker.hpp"

namespace onlinesurg {
namespace {

/// [a-z][a-z0-9]*(_[a-z0-9]+)*, checked by hand (GCC 12 warns inside <regex> at -O1).
bool is_snake_case(const std::string& s) {
  if (s.empty() || !(s.front() >= 'a' && s.front() <= 'z') || s.back() == '_') return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const bool word = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (!word && !(c == '_' && s[i - 1] != '_')) return false;
  }
  return true;
}

template <typename Enum>
using Names = std::vector<std::pair<Enum, std::string>>;

/// to_string gives the expected names, all distinct, and "unknown" past the last enumerator.
template <typename Enum>
void expect_names(const Names<Enum>& expected, bool snake_case = false) {
  std::set<std::string> seen;
  for (const auto& [value, name] : expected) {
    const std::string got(to_string(value));
    EXPECT_EQ(got, name);
    if (snake_case) {
      EXPECT_TRUE(is_snake_case(got)) << got;
    }
    EXPECT_TRUE(seen.insert(got).second) << "two enumerators print as " << got;
  }
  EXPECT_EQ(std::string(to_string(static_cast<Enum>(expected.size()))), "unknown");
}

/// A status enum: the names are also snake_case (the result vocabulary).
template <typename Status>
void expect_vocabulary(const Names<Status>& expected) {
  expect_names(expected, true);
}

TEST(EnumNames, SnakeCaseCheckRefusesOtherSpellings) {
  EXPECT_TRUE(is_snake_case("max_iterations"));
  EXPECT_TRUE(is_snake_case("avx2"));
  for (const char* bad : {"", "out-of-view", "Ok", "_ok", "ok_", "no__code", "2d", "time limit"})
    EXPECT_FALSE(is_snake_case(bad)) << bad;
}

TEST(EnumNames, Core) {
  expect_vocabulary<KalmanUpdateStatus>(
      {{KalmanUpdateStatus::kOk, "ok"},
       {KalmanUpdateStatus::kRejectedNonFinite, "rejected_non_finite"},
       {KalmanUpdateStatus::kRejectedSingular, "rejected_singular"}});
}

TEST(EnumNames, Camera) {
  using camera::UndistortStatus;
  expect_vocabulary<UndistortStatus>({{UndistortStatus::kConverged, "converged"},
                                      {UndistortStatus::kMaxIterations, "max_iterations"},
                                      {UndistortStatus::kFailed, "failed"}});
}

TEST(EnumNames, Pattern) {
  using pattern::GeneratorStatus;
  expect_vocabulary<GeneratorStatus>({{GeneratorStatus::kOk, "ok"},
                                      {GeneratorStatus::kBacktrackLimit, "backtrack_limit"},
                                      {GeneratorStatus::kTimeLimit, "time_limit"},
                                      {GeneratorStatus::kNoCode, "no_code"}});
}

TEST(EnumNames, Stereo) {
  expect_vocabulary<stereo::StereoStatus>(
      {{stereo::StereoStatus::kOk, "ok"},
       {stereo::StereoStatus::kNoValidPixels, "no_valid_pixels"}});
  expect_vocabulary<stereo::OptimizerStatus>(
      {{stereo::OptimizerStatus::kConverged, "converged"},
       {stereo::OptimizerStatus::kMaxIterations, "max_iterations"}});
}

TEST(EnumNames, Tracking) {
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

TEST(EnumNames, Gesture) {
  using gesture::BaumWelchStatus;
  using gesture::RecognitionStatus;
  expect_vocabulary<BaumWelchStatus>({{BaumWelchStatus::kConverged, "converged"},
                                      {BaumWelchStatus::kMaxIterations, "max_iterations"},
                                      {BaumWelchStatus::kNoUsableData, "no_usable_data"}});
  expect_vocabulary<RecognitionStatus>({{RecognitionStatus::kRecognized, "recognized"},
                                        {RecognitionStatus::kRejected, "rejected"},
                                        {RecognitionStatus::kTooShort, "too_short"}});
}

TEST(EnumNames, Control) {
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
  expect_vocabulary<StructureStatus>({{StructureStatus::kOk, "ok"},
                                      {StructureStatus::kNoStructure, "no_structure"},
                                      {StructureStatus::kFailed, "failed"}});
}

TEST(EnumNames, Options) {
  using namespace stereo;
  expect_names<BpKernel>({{BpKernel::kAuto, "auto"},
                          {BpKernel::kReference, "reference"},
                          {BpKernel::kSse2, "sse2"},
                          {BpKernel::kAvx2, "avx2"},
                          {BpKernel::kAvx512, "avx512"}});
  expect_names<CostType>({{CostType::kCensus, "census"},
                          {CostType::kAbsoluteDifference, "ad"},
                          {CostType::kSumAbsoluteDifferences, "sad"}});
  expect_names<OptimizerType>({{OptimizerType::kBeliefPropagation, "bp"},
                               {OptimizerType::kAlphaExpansion, "gc"},
                               {OptimizerType::kWinnerTakesAll, "wta"}});
  expect_names<SubpixelFit>({{SubpixelFit::kNone, "none"},
                             {SubpixelFit::kParabola, "parabola"},
                             {SubpixelFit::kEquiangular, "equiangular"}});
  using tracking::InitSource;
  using tracking::ShaftColor;
  expect_names<ShaftColor>({{ShaftColor::kDarkGrey, "dark-grey"},
                            {ShaftColor::kBlack, "black"},
                            {ShaftColor::kBlue, "blue"},
                            {ShaftColor::kMetallic, "metallic"},
                            {ShaftColor::kGreen, "green"}});
  expect_names<InitSource>({{InitSource::kPrediction, "prediction"},
                            {InitSource::kOctree, "octree"},
                            {InitSource::kGlobalSearch, "global-search"}});
  using pattern::IndexKind;
  expect_names<IndexKind>({{IndexKind::kTrie, "trie"},
                           {IndexKind::kBruteForce, "brute-force"},
                           {IndexKind::kMultiIndexHash, "multi-index-hash"}});
  using stereo::LabelPruningMode;
  expect_names<LabelPruningMode>({{LabelPruningMode::kAuto, "auto"},
                                  {LabelPruningMode::kOff, "off"},
                                  {LabelPruningMode::kOn, "on"}});
  using sim::SceneKind;
  expect_names<SceneKind>({{SceneKind::kPlane, "plane"},
                           {SceneKind::kTilted, "tilted"},
                           {SceneKind::kSphere, "sphere"},
                           {SceneKind::kTissue, "tissue"},
                           {SceneKind::kTooth, "tooth"}});
  using gesture::GestureKind;
  expect_names<GestureKind>({{GestureKind::kKnotTying, "knot_tying"},
                             {GestureKind::kSuture, "suture"},
                             {GestureKind::kRetract, "retract"},
                             {GestureKind::kMeasureDistance, "measure_distance"},
                             {GestureKind::kNull, "null"}});
  using control::HandEyeMethod;
  expect_names<HandEyeMethod>({{HandEyeMethod::kCeres, "ceres"},
                               {HandEyeMethod::kTsai, "tsai"},
                               {HandEyeMethod::kPark, "park"},
                               {HandEyeMethod::kHoraud, "horaud"},
                               {HandEyeMethod::kAndreff, "andreff"},
                               {HandEyeMethod::kDaniilidis, "daniilidis"}});
}

}  // namespace
}  // namespace onlinesurg

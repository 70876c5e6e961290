#include "onlinesurg/sim/decoding_experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/pattern/phase_decoding.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/rig.hpp"

namespace onlinesurg::sim {
namespace {

const pattern::Pattern& pattern_d8() {
  static const pattern::Pattern p = [] {
    const pattern::GeneratorResult g = pattern::generate_pattern(
        {.width = 125, .height = 125, .word_size = 7, .min_distance = 8, .seed = 3});
    EXPECT_TRUE(g.ok());
    return g.pattern;
  }();
  return p;
}

// The NanEye rig and projector without lens distortion, the plane at 1 cm, no noise.
StereoFrame undistorted_plane_frame() {
  const camera::StereoRig naneye = naneye_stereo_rig();
  const camera::PinholeCamera left(250, 250, naneye.left.intrinsics());
  const camera::PinholeCamera right(250, 250, naneye.right.intrinsics());
  const camera::StereoRig rig{left, right, naneye.T_right_left};
  const Projector projector = Projector::with_camera_lens(rig.left, pattern_d8().cells);
  const StereoRenderer renderer(rig, {.samples_per_pixel = 4, .threads = 2});
  return renderer.render(make_scene({.kind = SceneKind::kPlane, .distance_mm = 10.0}), &projector);
}

TEST(DecodingExperiment, TableThreeThreeIsTranscribedConsistently) {
  const auto& table = decoding_table_3_3();
  ASSERT_EQ(table.size(), 24U);
  for (const DecodingReference& r : table) {
    // ERRATA: the percentages are of the 15,625 cells of the 125×125 pattern.
    EXPECT_NEAR(100.0 * static_cast<double>(r.decoded) / 15625.0, r.percent, 0.006)
        << r.condition.min_distance << " " << r.decoded;
    ASSERT_TRUE(find_reference(r.condition).has_value());
    EXPECT_EQ(find_reference(r.condition)->decoded, r.decoded);
  }
  EXPECT_FALSE(find_reference({.min_distance = 5}).has_value());
  EXPECT_EQ(DecodingExperimentOptions::default_conditions().size(), 24U);
}

TEST(DecodingExperiment, GroundTruthCellMapAgreesWithDecodedPatternOnUndistortedPlane) {
  const StereoFrame frame = undistorted_plane_frame();
  const pattern::PatternDecoder decoder(pattern_d8(), {.alpha = 0.5});
  const pattern::DecodeResult decoded = pattern::decode_all_phases(decoder, frame.left.image);
  const DecodingScore s = score_decoding(decoded, frame.left, 125, 125, 0.5);
  EXPECT_GE(s.agreement(), 0.99);
  EXPECT_GT(s.visible_cells, 14000U);
  EXPECT_LE(s.cells_correct, s.visible_cells);
  EXPECT_GT(s.percent_correct(), 60.0);
  // Without distortion the imaged cell borders keep one phase over the whole plane: here the
  // projector offset puts them half a cell (≈ 1 px) off the decoder's 2×2 blocks, so decoding at
  // a single phase finds (almost) nothing: the reason decode_all_phases exists.
  int aligned = 0;
  int blocks = 0;
  for (int v = 40; v < 210; v += 2) {
    for (int u = 40; u < 210; u += 2) {
      const int cell = frame.left.cells.at<int>(v, u);
      ++blocks;
      aligned += (cell == frame.left.cells.at<int>(v, u + 1) &&
                  cell == frame.left.cells.at<int>(v + 1, u) &&
                  cell == frame.left.cells.at<int>(v + 1, u + 1))
                     ? 1
                     : 0;
    }
  }
  EXPECT_LT(aligned, blocks / 5);
  EXPECT_LT(decoder.decode(frame.left.image).windows_decoded, s.windows_decoded / 10);
}

TEST(DecodingExperiment, ScoreCountsWrongDecodingsAsWrong) {
  const StereoFrame frame = undistorted_plane_frame();
  const pattern::PatternDecoder decoder(pattern_d8(), {.alpha = 0.5});
  pattern::DecodeResult decoded = pattern::decode_all_phases(decoder, frame.left.image);
  const DecodingScore right = score_decoding(decoded, frame.left, 125, 125, 0.5);
  ASSERT_GT(right.windows_correct, 1000U);
  // Claim the cell two to the right for every window: none may count as correct.
  for (auto& w : decoded.windows) w.cell.x += 2;
  const DecodingScore wrong = score_decoding(decoded, frame.left, 125, 125, 0.5);
  EXPECT_EQ(wrong.windows_decoded, right.windows_decoded);
  EXPECT_LT(wrong.agreement(), 0.01);
  EXPECT_GT(wrong.cells_wrong, 1000U);
  EXPECT_THROW((void)score_decoding(decoded, frame.left, 125, 125, 0.0), InvalidArgument);
  EXPECT_THROW((void)score_decoding(decoded, frame.left, 0, 125, 0.5), InvalidArgument);
}

TEST(DecodingExperiment, HammingDistanceHelpsAndRotationHurtsLikeTableThreeThree) {
  DecodingExperimentOptions options;
  options.threads = 2;
  options.conditions = {
      {.min_distance = 1}, {.min_distance = 8}, {.min_distance = 8, .projector_rotation_deg = 3.0}};
  const DecodingExperimentResult r = run_decoding_experiment(options);
  ASSERT_EQ(r.rows.size(), 3U);
  ASSERT_EQ(r.patterns.size(), 2U);
  for (const DecodingRow& row : r.rows) {
    EXPECT_GE(row.score.agreement(), 0.99);
    ASSERT_TRUE(row.reference.has_value());
  }
  const std::size_t d1 = r.rows[0].score.cells_correct;
  const std::size_t d8 = r.rows[1].score.cells_correct;
  const std::size_t d8_rotated = r.rows[2].score.cells_correct;
  EXPECT_GT(d8, d1);
  EXPECT_LT(d8_rotated, d8);
  // The distorted NanEye lens, as in the dissertation: at least its 41 % for d = 8.
  EXPECT_GE(d8, r.rows[1].reference->decoded);
  EXPECT_EQ(r.rows[1].correction_radius, 3);
  EXPECT_EQ(r.rows[0].correction_radius, 0);
}

TEST(DecodingExperiment, RejectsImpossibleOptions) {
  DecodingExperimentOptions options;
  options.conditions = {{.min_distance = 8, .brightness_level = 3}};
  EXPECT_THROW((void)run_decoding_experiment(options), InvalidArgument);
  options.conditions = {{.min_distance = 50}};
  EXPECT_THROW((void)run_decoding_experiment(options), InvalidArgument);
  options.conditions = {{.noise_sigma = NAN}};
  EXPECT_THROW((void)run_decoding_experiment(options), InvalidArgument);
  options = {};
  options.distance_mm = -1.0;
  EXPECT_THROW((void)run_decoding_experiment(options), InvalidArgument);
}

// Rows built by hand: one of Table 3.3's conditions above its count, one below, one not in it.
TEST(DecodingExperiment, ReferenceCountsJsonAndTable) {
  DecodingExperimentResult r;
  const DecodingReference ref = decoding_table_3_3()[16];  // d = 8, no noise: 6412 cells
  DecodingRow above;
  above.condition = ref.condition;
  above.reference = ref;
  above.score.pattern_cells = 15625;
  above.score.cells_correct = ref.decoded;
  DecodingRow below = above;
  below.score.cells_correct = ref.decoded - 1;
  DecodingRow unlisted;
  unlisted.condition.min_distance = 2;
  r.rows = {above, below, unlisted};
  EXPECT_EQ(r.rows_with_reference(), 2U);
  EXPECT_EQ(r.rows_at_or_above_reference(), 1U);
  const nlohmann::json j = to_json(above);
  EXPECT_EQ(j["cells_correct"], ref.decoded);
  EXPECT_EQ(j["reference"]["decoded"], ref.decoded);
  EXPECT_DOUBLE_EQ(j["percent_correct"].get<double>(), 100.0 * ref.decoded / 15625.0);
  EXPECT_FALSE(to_json(unlisted).contains("reference"));
  const io::CsvTable t = decoding_table(r);
  ASSERT_EQ(t.rows.size(), 3U);
  ASSERT_EQ(t.header.size(), 12U);
  EXPECT_DOUBLE_EQ(t.rows[1][4], static_cast<double>(ref.decoded - 1));  // cells_correct
  EXPECT_DOUBLE_EQ(t.rows[0][9], static_cast<double>(ref.decoded));      // reference_decoded
  EXPECT_TRUE(std::isnan(t.rows[2][9]));
  EXPECT_TRUE(std::isnan(t.rows[2][10]));
}

}  // namespace
}  // namespace onlinesurg::sim

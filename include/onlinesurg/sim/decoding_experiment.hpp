#pragma once
/// The decoding experiment of Sec. 3.3.7 (Table 3.3): the planar test scene at 1 cm is rendered
/// with patterns of Hamming distance 1, 4 and 8, with and without sensor noise, at projector
/// brightness level 1 and 2 and with the projector rotated by 0° and 3° about its axis; the left
/// image is decoded and every decoded window is scored against the simulator's exact pattern-cell
/// map.
///
/// Usage:
///   const sim::DecodingExperimentResult r = sim::run_decoding_experiment({});
///   for (const auto& row : r.rows) std::printf("%zu\n", row.score.cells_correct);

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/io/csv.hpp"
#include "onlinesurg/io/json.hpp"
#include "onlinesurg/pattern/decoder.hpp"
#include "onlinesurg/sim/renderer.hpp"

namespace onlinesurg::sim {

/// One setting of Table 3.3.
struct DecodingCondition {
  int min_distance = 8;                 ///< d_H of the pattern
  double noise_sigma = 0.0;             ///< sensor noise σ on [0, 1] intensities
  int brightness_level = 1;             ///< projector level 1 (sufficient) or 2 (strongly reduced)
  double projector_rotation_deg = 0.0;  ///< rotation of the projector about its axis
};

/// A row of the dissertation's Table 3.3: decoded pattern cells of 125×125 = 15,625 (ERRATA).
struct DecodingReference {
  DecodingCondition condition;
  std::size_t decoded = 0;
  double percent = 0.0;
};

/// The 24 rows of Table 3.3 as printed.
[[nodiscard]] const std::vector<DecodingReference>& decoding_table_3_3();
/// The reference row of a condition, if Table 3.3 has one.
[[nodiscard]] std::optional<DecodingReference> find_reference(const DecodingCondition& condition);

/// A decoding scored against the ground truth of the same view.
struct DecodingScore {
  std::size_t pattern_cells = 0;    ///< cells of the pattern (15,625 for 125×125)
  std::size_t visible_cells = 0;    ///< distinct cells the ground truth shows in the view
  std::size_t windows_decoded = 0;  ///< windows the decoder kept (after its coherence check)
  /// decoded windows whose cell lights one of the camera pixels the window centre covers (the
  /// ground-truth cell map is exact, so this is the count of correct decodings)
  std::size_t windows_correct = 0;
  std::size_t cells_correct = 0;  ///< distinct pattern cells decoded correctly ("decoded" of 3.3)
  std::size_t cells_wrong = 0;    ///< distinct cells claimed by wrong decodings
  [[nodiscard]] double percent_correct() const;  ///< 100 · cells_correct / pattern_cells
  /// windows_correct / windows_decoded (1 when nothing was decoded)
  [[nodiscard]] double agreement() const;
};

/// Scores `decoded` (of the image of `view`, decoded at `alpha`) against `view.cells`. A decoded
/// window is correct when its pattern cell is the ground-truth cell of at least one camera pixel
/// of its footprint, the 1/α × 1/α pixels around DecodedWindow::image_px that its decoding pixel
/// averaged. Throws InvalidArgument for a bad size or α.
[[nodiscard]] DecodingScore score_decoding(const pattern::DecodeResult& decoded,
                                           const ViewImages& view, int pattern_cols,
                                           int pattern_rows, double alpha);

struct DecodingExperimentOptions {
  double distance_mm = 10.0;       ///< default 10 mm (1 cm); the planar scene's distance, > 0
  int pattern_size = 125;          ///< default 125 cells per side (α = 0.5 at 250 px); [8, 1024]
  int word_size = 7;               ///< default 7 (n); [2, 8]
  std::uint64_t pattern_seed = 1;  ///< default 1; seed of the pattern generator
  std::uint64_t seed = 1;          ///< default 1; seed of jitter and sensor noise
  int samples_per_pixel = 4;       ///< default 4 (2×2 stratified)
  int threads = 0;                 ///< default 0 = all cores
  /// default: the 24 conditions of Table 3.3 in its order
  std::vector<DecodingCondition> conditions = default_conditions();
  /// default α = 0.5, t = ⌊(d−1)/2⌋ of each pattern
  pattern::DecoderOptions decoder{};
  /// default true; decode at every sampling phase (pattern::decode_all_phases), false: one phase
  bool all_phases = true;
  bool keep_images = false;  ///< default false; keep each row's left image and decoded cell map
  [[nodiscard]] static std::vector<DecodingCondition> default_conditions();
  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct DecodingRow {
  DecodingCondition condition;
  DecodingScore score;
  std::optional<DecodingReference> reference;  ///< Table 3.3's row, if it has this condition
  std::size_t windows_matched = 0;  ///< windows within radius t before the coherence check
  int correction_radius = 0;
  /// mean radiance of pixels lit by a bright cell minus that of pixels of a dark cell (the step
  /// the decoder must see), measured on the left view
  double signal_step = 0.0;
  double render_seconds = 0.0;
  double decode_seconds = 0.0;
  cv::Mat image;          ///< left sensor image (keep_images only)
  cv::Mat decoded_cells;  ///< CV_32SC2 decoded cell per camera pixel, −1 = none (keep_images)
  cv::Mat truth_coords;   ///< CV_32FC2 ground-truth pattern coordinates (keep_images)
};

/// Statistics of a generated pattern.
struct DecodingPatternInfo {
  int min_distance = 0;
  std::uint64_t seed = 0;
  double generate_seconds = 0.0;
};

struct DecodingExperimentResult {
  std::vector<DecodingRow> rows;  ///< one per condition, in order
  std::vector<DecodingPatternInfo> patterns;
  double seconds = 0.0;
  /// Rows whose condition Table 3.3 has.
  [[nodiscard]] std::size_t rows_with_reference() const;
  /// Rows that decoded at least as many cells correctly as Table 3.3 reports.
  [[nodiscard]] std::size_t rows_at_or_above_reference() const;
};

/// Runs the experiment: one pattern per distinct d (generated with `pattern_seed`), one rendering
/// and one decoding per condition. Throws InvalidArgument for invalid options or a pattern the
/// generator cannot make. `progress` gets (conditions done, conditions, "decoding").
[[nodiscard]] DecodingExperimentResult run_decoding_experiment(
    const DecodingExperimentOptions& options, const ProgressCallback& progress = {});

/// {min_distance, noise_sigma, brightness_level, projector_rotation_deg, cells_correct,
/// percent_correct, cells_wrong, windows_decoded, windows_correct, agreement, visible_cells,
/// correction_radius, signal_step, render_seconds, decode_seconds} and, when Table 3.3 has the
/// condition, reference {decoded, percent}.
[[nodiscard]] nlohmann::json to_json(const DecodingRow& row);
/// The experiment as a table, one line per row: min_distance, noise_sigma, brightness_level,
/// rotation_deg, cells_correct, percent_correct, cells_wrong, windows_decoded, agreement,
/// reference_decoded, reference_percent (NaN without a reference), visible_cells.
[[nodiscard]] io::CsvTable decoding_table(const DecodingExperimentResult& result);

}  // namespace onlinesurg::sim

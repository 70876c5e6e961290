#include "onlinesurg/sim/decoding_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <unordered_set>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/pattern/generator.hpp"
#include "onlinesurg/pattern/phase_decoding.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/projector.hpp"
#include "onlinesurg/sim/rig.hpp"

namespace onlinesurg::sim {
namespace {

bool same_condition(const DecodingCondition& a, const DecodingCondition& b) {
  return a.min_distance == b.min_distance && std::abs(a.noise_sigma - b.noise_sigma) < 1e-9 &&
         a.brightness_level == b.brightness_level &&
         std::abs(a.projector_rotation_deg - b.projector_rotation_deg) < 1e-9;
}

/// The lit-minus-dark radiance step of a rendered view (what the decoder has to see above noise).
double signal_step(const ViewImages& view, const cv::Mat& pattern_cells) {
  double lit = 0.0;
  double dark = 0.0;
  std::size_t n_lit = 0;
  std::size_t n_dark = 0;
  for (int v = 0; v < view.cells.rows; ++v) {
    for (int u = 0; u < view.cells.cols; ++u) {
      const int cell = view.cells.at<int>(v, u);
      if (cell < 0) continue;
      const bool on =
          pattern_cells.at<std::uint8_t>(cell / pattern_cells.cols, cell % pattern_cells.cols) != 0;
      (on ? lit : dark) += view.radiance.at<float>(v, u);
      ++(on ? n_lit : n_dark);
    }
  }
  if (n_lit == 0 || n_dark == 0) return 0.0;
  return lit / static_cast<double>(n_lit) - dark / static_cast<double>(n_dark);
}

}  // namespace

const std::vector<DecodingReference>& decoding_table_3_3() {
  // Sec. 3.3.7, Table 3.3, in the printed order: d_H, σ, level, rotation, decoded, %.
  static const std::vector<DecodingReference> table = [] {
    struct Row {
      int d;
      double noise;
      int level;
      double rotation;
      std::size_t decoded;
      double percent;
    };
    const Row rows[] = {
        {1, 0.0, 1, 0.0, 739, 4.73},   {1, 0.15, 1, 0.0, 618, 3.96},
        {1, 0.0, 2, 0.0, 722, 4.62},   {1, 0.15, 2, 0.0, 712, 4.56},
        {1, 0.0, 1, 3.0, 340, 2.18},   {1, 0.15, 1, 3.0, 291, 1.86},
        {1, 0.0, 2, 3.0, 334, 2.14},   {1, 0.15, 2, 3.0, 131, 0.84},
        {4, 0.0, 1, 0.0, 2722, 17.42}, {4, 0.15, 1, 0.0, 2399, 15.35},
        {4, 0.0, 2, 0.0, 2693, 17.23}, {4, 0.15, 2, 0.0, 1859, 11.90},
        {4, 0.0, 1, 3.0, 2016, 12.90}, {4, 0.15, 1, 3.0, 1875, 12.00},
        {4, 0.0, 2, 3.0, 1935, 12.38}, {4, 0.15, 2, 3.0, 1292, 8.27},
        {8, 0.0, 1, 0.0, 6412, 41.04}, {8, 0.15, 1, 0.0, 5971, 38.22},
        {8, 0.0, 2, 0.0, 6453, 41.30}, {8, 0.15, 2, 0.0, 5051, 32.33},
        {8, 0.0, 1, 3.0, 5724, 36.63}, {8, 0.15, 1, 3.0, 5415, 34.66},
        {8, 0.0, 2, 3.0, 5792, 37.07}, {8, 0.15, 2, 3.0, 4423, 28.31},
    };
    std::vector<DecodingReference> out;
    for (const Row& r : rows) {
      out.push_back({{r.d, r.noise, r.level, r.rotation}, r.decoded, r.percent});
    }
    return out;
  }();
  return table;
}

std::optional<DecodingReference> find_reference(const DecodingCondition& condition) {
  for (const DecodingReference& r : decoding_table_3_3()) {
    if (same_condition(r.condition, condition)) return r;
  }
  return std::nullopt;
}

double DecodingScore::percent_correct() const {
  return pattern_cells > 0
             ? 100.0 * static_cast<double>(cells_correct) / static_cast<double>(pattern_cells)
             : 0.0;
}

double DecodingScore::agreement() const {
  return windows_decoded > 0
             ? static_cast<double>(windows_correct) / static_cast<double>(windows_decoded)
             : 1.0;
}

DecodingScore score_decoding(const pattern::DecodeResult& decoded, const ViewImages& view,
                             int pattern_cols, int pattern_rows, double alpha) {
  check_argument(pattern_cols > 0 && pattern_rows > 0, "score_decoding: pattern size ",
                 pattern_cols, "x", pattern_rows, " is not positive");
  check_argument(alpha > 0.0 && alpha <= 1.0, "score_decoding: alpha must be in (0, 1], got ",
                 alpha);
  check_argument(view.cells.type() == CV_32SC1 && !view.cells.empty(),
                 "score_decoding: the ground-truth cell map must be CV_32SC1");
  DecodingScore s;
  s.pattern_cells = static_cast<std::size_t>(pattern_cols) * static_cast<std::size_t>(pattern_rows);
  s.windows_decoded = decoded.windows.size();
  std::unordered_set<int> visible;
  for (int v = 0; v < view.cells.rows; ++v) {
    const int* truth = view.cells.ptr<int>(v);
    for (int u = 0; u < view.cells.cols; ++u) {
      if (truth[u] >= 0) visible.insert(truth[u]);
    }
  }
  s.visible_cells = visible.size();

  // The footprint of a decoding pixel centred at x: camera pixels u with |u − x| < 1/(2α).
  const double half = 0.5 / alpha;
  const auto first = [half](float x) {
    return static_cast<int>(std::floor(x - half + 0.5 + 1e-6));
  };
  const auto last = [half](float x) { return static_cast<int>(std::ceil(x + half - 0.5 - 1e-6)); };
  std::unordered_set<int> right_cells;
  std::unordered_set<int> wrong_cells;
  for (const pattern::DecodedWindow& w : decoded.windows) {
    const int index = w.cell.y * pattern_cols + w.cell.x;
    bool correct = false;
    for (int v = std::max(0, first(w.image_px.y));
         v <= std::min(view.cells.rows - 1, last(w.image_px.y)) && !correct; ++v) {
      const int* truth = view.cells.ptr<int>(v);
      for (int u = std::max(0, first(w.image_px.x));
           u <= std::min(view.cells.cols - 1, last(w.image_px.x)); ++u) {
        if (truth[u] == index) correct = true;
      }
    }
    if (correct) {
      ++s.windows_correct;
      right_cells.insert(index);
    } else {
      wrong_cells.insert(index);
    }
  }
  for (int c : right_cells) wrong_cells.erase(c);
  s.cells_correct = right_cells.size();
  s.cells_wrong = wrong_cells.size();
  return s;
}

std::vector<DecodingCondition> DecodingExperimentOptions::default_conditions() {
  std::vector<DecodingCondition> out;
  for (const DecodingReference& r : decoding_table_3_3()) out.push_back(r.condition);
  return out;
}

bool DecodingExperimentOptions::is_valid(std::string* why) const {
  std::ostringstream m;
  if (!(distance_mm > 0.0 && std::isfinite(distance_mm))) m << "distance_mm must be > 0; ";
  if (pattern_size < 8 || pattern_size > 1024) m << "pattern_size must be in [8, 1024]; ";
  if (word_size < 2 || word_size > 8) m << "word_size must be in [2, 8]; ";
  if (samples_per_pixel < 1) m << "samples_per_pixel must be >= 1; ";
  if (conditions.empty()) m << "conditions must not be empty; ";
  for (const DecodingCondition& c : conditions) {
    if (c.min_distance < 1 || c.min_distance > word_size * word_size)
      m << "min_distance " << c.min_distance << " must be in [1, n^2]; ";
    if (!(c.noise_sigma >= 0.0 && c.noise_sigma <= 1.0))
      m << "noise_sigma " << c.noise_sigma << " must be in [0, 1]; ";
    if (c.brightness_level != 1 && c.brightness_level != 2)
      m << "brightness_level must be 1 or 2; ";
    if (!std::isfinite(c.projector_rotation_deg)) m << "projector_rotation_deg must be finite; ";
  }
  std::string decoder_why;
  if (!decoder.is_valid(&decoder_why)) m << "decoder: " << decoder_why << "; ";
  const std::string text = m.str();
  if (why != nullptr) *why = text;
  return text.empty();
}

DecodingExperimentResult run_decoding_experiment(const DecodingExperimentOptions& options,
                                                 const ProgressCallback& progress) {
  std::string why;
  check_argument(options.is_valid(&why), "run_decoding_experiment: ", why);
  const Stopwatch clock;
  DecodingExperimentResult result;

  // One pattern per Hamming distance.
  std::map<int, pattern::Pattern> patterns;
  for (const DecodingCondition& c : options.conditions) {
    if (patterns.count(c.min_distance) != 0) continue;
    const pattern::GeneratorResult g = pattern::generate_pattern({.width = options.pattern_size,
                                                                  .height = options.pattern_size,
                                                                  .word_size = options.word_size,
                                                                  .min_distance = c.min_distance,
                                                                  .seed = options.pattern_seed});
    check_argument(g.ok(), "run_decoding_experiment: no ", options.pattern_size, "x",
                   options.pattern_size, " pattern with d = ", c.min_distance, ": ", g.message);
    patterns.emplace(c.min_distance, g.pattern);
    result.patterns.push_back({c.min_distance, options.pattern_seed, g.seconds});
  }

  const camera::StereoRig rig = naneye_stereo_rig();
  const Scene scene = make_scene({.kind = SceneKind::kPlane, .distance_mm = options.distance_mm});
  RenderOptions render{.samples_per_pixel = options.samples_per_pixel,
                       .threads = options.threads,
                       .seed = options.seed};
  const std::size_t total = options.conditions.size();
  report_progress(progress, 0, total, "decoding");
  for (std::size_t i = 0; i < total; ++i) {
    const DecodingCondition& c = options.conditions[i];
    const pattern::Pattern& p = patterns.at(c.min_distance);
    ProjectorPlacement placement;
    placement.intensity = ProjectorPlacement::level_intensity(c.brightness_level);
    placement.rotation_deg = c.projector_rotation_deg;
    const Projector projector = Projector::with_camera_lens(rig.left, p.cells, placement);
    render.sensor.noise_sigma = c.noise_sigma;
    const StereoRenderer renderer(rig, render);
    const StereoFrame frame = renderer.render(scene, &projector);
    const pattern::PatternDecoder decoder(p, options.decoder);
    const pattern::DecodeResult decoded =
        options.all_phases ? pattern::decode_all_phases(decoder, frame.left.image)
                           : decoder.decode(frame.left.image);

    DecodingRow row;
    row.condition = c;
    row.score =
        score_decoding(decoded, frame.left, p.cells.cols, p.cells.rows, options.decoder.alpha);
    row.reference = find_reference(c);
    row.windows_matched = decoded.windows_matched;
    row.correction_radius = decoded.correction_radius;
    row.signal_step = signal_step(frame.left, p.cells);
    row.render_seconds = frame.summary.seconds;
    row.decode_seconds = decoded.seconds;
    if (options.keep_images) {
      row.image = frame.left.image;
      row.decoded_cells = decoded.cells;
      row.truth_coords = frame.left.pattern_coords;
    }
    result.rows.push_back(row);
    report_progress(progress, i + 1, total, "decoding");
  }
  result.seconds = clock.seconds();
  return result;
}

std::size_t DecodingExperimentResult::rows_with_reference() const {
  return static_cast<std::size_t>(
      std::count_if(rows.begin(), rows.end(), [](const DecodingRow& r) { return r.reference; }));
}

std::size_t DecodingExperimentResult::rows_at_or_above_reference() const {
  return static_cast<std::size_t>(std::count_if(rows.begin(), rows.end(), [](const DecodingRow& r) {
    return r.reference && r.score.cells_correct >= r.reference->decoded;
  }));
}

nlohmann::json to_json(const DecodingRow& row) {
  const DecodingCondition& c = row.condition;
  const DecodingScore& s = row.score;
  nlohmann::json j = {{"min_distance", c.min_distance},
                      {"noise_sigma", c.noise_sigma},
                      {"brightness_level", c.brightness_level},
                      {"projector_rotation_deg", c.projector_rotation_deg},
                      {"cells_correct", s.cells_correct},
                      {"percent_correct", s.percent_correct()},
                      {"cells_wrong", s.cells_wrong},
                      {"windows_decoded", s.windows_decoded},
                      {"windows_correct", s.windows_correct},
                      {"agreement", s.agreement()},
                      {"visible_cells", s.visible_cells},
                      {"correction_radius", row.correction_radius},
                      {"signal_step", row.signal_step},
                      {"render_seconds", row.render_seconds},
                      {"decode_seconds", row.decode_seconds}};
  if (row.reference)
    j["reference"] = {{"decoded", row.reference->decoded}, {"percent", row.reference->percent}};
  return j;
}

io::CsvTable decoding_table(const DecodingExperimentResult& result) {
  io::CsvTable table;
  table.header = {"min_distance",  "noise_sigma",       "brightness_level",  "rotation_deg",
                  "cells_correct", "percent_correct",   "cells_wrong",       "windows_decoded",
                  "agreement",     "reference_decoded", "reference_percent", "visible_cells"};
  const auto count = [](std::size_t n) { return static_cast<double>(n); };
  for (const DecodingRow& row : result.rows) {
    const DecodingCondition& c = row.condition;
    const DecodingScore& s = row.score;
    table.rows.push_back({static_cast<double>(c.min_distance), c.noise_sigma,
                          static_cast<double>(c.brightness_level), c.projector_rotation_deg,
                          count(s.cells_correct), s.percent_correct(), count(s.cells_wrong),
                          count(s.windows_decoded), s.agreement(),
                          row.reference ? count(row.reference->decoded) : NAN,
                          row.reference ? row.reference->percent : NAN, count(s.visible_cells)});
  }
  return table;
}

}  // namespace onlinesurg::sim

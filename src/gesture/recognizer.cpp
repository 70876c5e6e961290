#include "onlinesurg/gesture/recognizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include "onlinesurg/core/enum_names.hpp"
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/io/file.hpp"
#include "onlinesurg/io/json.hpp"

namespace onlinesurg::gesture {
namespace {

/// Model versions this build reads: 1 (no null model) and 2; a model without "version" is 1.
constexpr int kModelVersion = 2;

/// Left-right model initialised by cutting each sequence into N equal parts (segmental k-means
/// start): state i emits the symbols of part i, +1 smoothing; the self-loop matches the mean
/// part length.
DiscreteHmm initial_left_right(const std::vector<Sequence>& sequences, int states, int symbols,
                               int max_jump) {
  const DiscreteHmm topology = DiscreteHmm::left_right(states, symbols, max_jump);
  Eigen::MatrixXd counts = Eigen::MatrixXd::Ones(states, symbols);
  double mean_length = 0;
  for (const Sequence& s : sequences) {
    mean_length += static_cast<double>(s.size());
    for (std::size_t t = 0; t < s.size(); ++t) {
      const int state = std::min(states - 1, static_cast<int>(static_cast<double>(t) * states /
                                                              static_cast<double>(s.size())));
      counts(state, s[t]) += 1;
    }
  }
  mean_length /= static_cast<double>(sequences.size());
  for (int i = 0; i < states; ++i) counts.row(i) /= counts.row(i).sum();
  Eigen::MatrixXd a = topology.transition();
  const double stay = std::clamp(1.0 - states / std::max(1.0, mean_length), 0.1, 0.95);
  for (int i = 0; i < states; ++i) {
    const int successors = static_cast<int>((a.row(i).array() > 0).count()) - 1;
    if (successors == 0) continue;
    for (int j = i; j < states; ++j) {
      if (a(i, j) > 0) a(i, j) = j == i ? stay : (1.0 - stay) / successors;
    }
  }
  return {topology.initial(), a, counts};
}

/// Ergodic model for the null class: emissions from the global histogram, perturbed per state
/// (deterministic) so the states can specialise.
DiscreteHmm initial_ergodic(const std::vector<Sequence>& sequences, int states, int symbols,
                            std::uint64_t seed) {
  Random rng(seed);
  Eigen::VectorXd histogram = Eigen::VectorXd::Ones(symbols);
  for (const Sequence& s : sequences) {
    for (const int o : s) histogram[o] += 1;
  }
  Eigen::MatrixXd b(states, symbols);
  for (int i = 0; i < states; ++i) {
    for (int k = 0; k < symbols; ++k) b(i, k) = histogram[k] * rng.uniform(0.5, 1.5);
    b.row(i) /= b.row(i).sum();
  }
  Eigen::MatrixXd a =
      Eigen::MatrixXd::Constant(states, states, states > 1 ? 0.2 / (states - 1) : 1.0);
  if (states > 1) a.diagonal().setConstant(0.8);
  return {Eigen::VectorXd::Constant(states, 1.0 / states), a, b};
}

nlohmann::json options_json(const RecognizerOptions& o) {
  return {{"spacing_mm", o.features.spacing_mm},
          {"order_by_activity", o.features.order_by_activity},
          {"min_step_mm", o.features.min_step_mm},
          {"min_time_step_s", o.features.min_time_step_s},
          {"codebook_size", o.codebook.size},
          {"states", o.states},
          {"max_jump", o.max_jump},
          {"garbage_states", o.garbage_states},
          {"threshold_sigma", o.threshold_sigma},
          {"null_false_command_rate", o.null_false_command_rate},
          {"calibration_folds", o.calibration_folds},
          {"min_symbols", o.min_symbols}};
}

}  // namespace

const char* to_string(RecognitionStatus status) {
  return enum_name(status, {"recognized", "rejected", "too_short"});
}

bool RecognizerOptions::is_valid(std::string* why) const {
  if (!features.is_valid(why) || !codebook.is_valid(why) || !training.is_valid(why)) return false;
  if (states < 1 || states > 64)
    return invalid(why, detail::concat("states must be in [1, 64], got ", states));
  if (max_jump < 0 || max_jump >= std::max(1, states)) {
    return invalid(why, detail::concat("max_jump must be in [0, states), got ", max_jump));
  }
  if (garbage_states < 1 || garbage_states > 64) {
    return invalid(why, detail::concat("garbage_states must be in [1, 64], got ", garbage_states));
  }
  if (!(threshold_sigma >= 0) || !std::isfinite(threshold_sigma)) {
    return invalid(why, detail::concat("threshold_sigma must be >= 0, got ", threshold_sigma));
  }
  if (!(null_false_command_rate > 0 && null_false_command_rate < 1)) {
    return invalid(why, detail::concat("null_false_command_rate must be in (0, 1), got ",
                                       null_false_command_rate));
  }
  if (calibration_folds != 0 && (calibration_folds < 2 || calibration_folds > 50)) {
    return invalid(
        why, detail::concat("calibration_folds must be 0 or in [2, 50], got ", calibration_folds));
  }
  if (min_symbols < 1 || min_symbols > 100000)
    return invalid(why, detail::concat("min_symbols must be in [1, 100000], got ", min_symbols));
  return true;
}

RecognizerTrainingResult GestureRecognizer::train(const std::vector<LabeledTrajectory>& demos,
                                                  const RecognizerOptions& options,
                                                  const ProgressCallback& progress) {
  check_options(options, "RecognizerOptions");
  Stopwatch watch;
  RecognizerTrainingResult result = train_models(demos, options, progress);
  if (!result.recognizer.garbage_ || options.calibration_folds == 0) {
    result.summary.seconds = watch.seconds();
    return result;
  }
  // Calibration of τ: stratified folds (the k-th demonstration of a label goes to fold k mod K).
  const int folds = options.calibration_folds;
  std::map<std::string, int> seen;
  std::vector<int> fold_of(demos.size());
  for (std::size_t d = 0; d < demos.size(); ++d) fold_of[d] = seen[demos[d].label]++ % folds;
  RejectionCalibration& cal = result.summary.calibration;
  cal.folds = folds;
  std::vector<double> gesture_scores;  // Λ of held-out gestures recognised right at τ = 0
  for (int k = 0; k < folds; ++k) {
    std::vector<LabeledTrajectory> train_part;
    std::vector<std::size_t> held_out;
    bool has_null = false;
    bool has_gesture = false;
    for (std::size_t d = 0; d < demos.size(); ++d) {
      if (fold_of[d] == k) {
        held_out.push_back(d);
      } else {
        train_part.push_back(demos[d]);
        (demos[d].label == kNullLabel ? has_null : has_gesture) = true;
      }
    }
    if (has_gesture && has_null) {
      const GestureRecognizer model = train_models(train_part, options, {}).recognizer;
      for (const std::size_t d : held_out) {
        const RecognitionResult rec = model.recognize(demos[d].trajectory);
        if (demos[d].label == kNullLabel) {
          if (rec.log_likelihood_ratio) cal.null_scores.push_back(*rec.log_likelihood_ratio);
        } else {
          ++cal.heldout_gestures;
          if (rec.recognized() && rec.gesture == demos[d].label)
            gesture_scores.push_back(*rec.log_likelihood_ratio);
        }
      }
    }
    report_progress(progress, static_cast<std::size_t>(k) + 1, static_cast<std::size_t>(folds),
                    "calibration");
  }
  std::sort(cal.null_scores.begin(), cal.null_scores.end());
  const std::size_t n = cal.null_scores.size();
  if (n > 0) {
    const double alpha = options.null_false_command_rate;
    const auto rank =
        static_cast<std::size_t>(std::ceil(static_cast<double>(n + 1) * (1 - alpha) - 1e-9));
    cal.conformal_bound_holds = rank <= n;
    cal.rank = std::clamp<std::size_t>(rank, 1, n);
    cal.threshold = std::max(0.0, cal.null_scores[cal.rank - 1]);
    for (const double v : cal.null_scores) cal.heldout_nulls_accepted += v >= cal.threshold;
    for (const double v : gesture_scores) cal.heldout_gestures_accepted += v >= cal.threshold;
  }
  result.recognizer.ratio_threshold_ = cal.threshold;
  result.summary.seconds = watch.seconds();
  return result;
}

namespace {

/// The demonstrations training uses with their feature vectors: null demonstrations too short
/// for features can never become a command and are skipped.
struct TrainableDemos {
  std::vector<LabeledTrajectory> demos;
  std::vector<Eigen::MatrixXd> features;
  std::vector<std::size_t> index;  // position in the caller's list, for messages
  std::size_t skipped_null = 0;
};

TrainableDemos select_trainable(const std::vector<LabeledTrajectory>& all_demos,
                                const RecognizerOptions& options) {
  TrainableDemos out;
  for (std::size_t d = 0; d < all_demos.size(); ++d) {
    Eigen::MatrixXd f = extract_features(all_demos[d].trajectory, options.features);
    if (all_demos[d].label == kNullLabel && f.rows() < options.min_symbols) {
      ++out.skipped_null;
      continue;
    }
    out.demos.push_back(all_demos[d]);
    out.features.push_back(std::move(f));
    out.index.push_back(d);
  }
  return out;
}

/// The gesture labels in first-seen order (null excluded); throws InvalidArgument for a
/// demonstration without a label or with too few feature vectors, or without any gesture.
std::vector<std::string> gesture_names(const TrainableDemos& t, const RecognizerOptions& options,
                                       const ProgressCallback& progress) {
  std::vector<std::string> names;
  for (std::size_t d = 0; d < t.demos.size(); ++d) {
    const LabeledTrajectory& demo = t.demos[d];
    check_argument(!demo.label.empty(), "train: demonstration ", t.index[d], " has no label");
    check_argument(t.features[d].rows() >= options.min_symbols, "train: demonstration ", t.index[d],
                   " ('", demo.label, "') gives ", t.features[d].rows(),
                   " feature vectors, fewer than ", options.min_symbols, " (does it move at least ",
                   options.min_symbols + 1, " x ", options.features.spacing_mm, " mm?)");
    if (demo.label != kNullLabel &&
        std::find(names.begin(), names.end(), demo.label) == names.end()) {
      names.push_back(demo.label);
    }
    report_progress(progress, d + 1, t.demos.size(), "features");
  }
  check_argument(!names.empty(), "train: no gesture demonstrations (only '", kNullLabel,
                 "' or none)");
  return names;
}

/// All feature vectors, one per row, in demonstration order (the codebook's training set).
Eigen::MatrixXd stack_rows(const std::vector<Eigen::MatrixXd>& features) {
  Eigen::Index rows = 0;
  for (const auto& f : features) rows += f.rows();
  Eigen::MatrixXd all(rows, kFeatureCount);
  rows = 0;
  for (const auto& f : features) {
    all.middleRows(rows, f.rows()) = f;
    rows += f.rows();
  }
  return all;
}

/// Rejection threshold from the spread of the training demonstrations' per-symbol
/// log-likelihood: the lowest, or `sigmas` standard deviations below the mean if lower.
double rejection_threshold(const DiscreteHmm& model, const std::vector<Sequence>& data,
                           double sigmas) {
  double mean = 0;
  double sq = 0;
  double lowest = std::numeric_limits<double>::infinity();
  for (const Sequence& s : data) {
    const double v = model.log_likelihood(s) / static_cast<double>(s.size());
    mean += v;
    sq += v * v;
    lowest = std::min(lowest, v);
  }
  mean /= static_cast<double>(data.size());
  const double sd = std::sqrt(std::max(0.0, sq / static_cast<double>(data.size()) - mean * mean));
  return std::min(lowest, mean - sigmas * sd);
}

}  // namespace

RecognizerTrainingResult GestureRecognizer::train_models(
    const std::vector<LabeledTrajectory>& all_demos, const RecognizerOptions& options,
    const ProgressCallback& progress) {
  Stopwatch watch;
  TrainableDemos trainable = select_trainable(all_demos, options);
  const std::vector<LabeledTrajectory>& demos = trainable.demos;
  std::vector<Eigen::MatrixXd>& features = trainable.features;
  // Features of every demonstration, grouped by label in first-seen order (null last).
  const std::vector<std::string> names = gesture_names(trainable, options, progress);
  RecognizerTrainingResult result;
  result.summary.skipped_null_demonstrations = trainable.skipped_null;
  GestureRecognizer& r = result.recognizer;
  r.options_ = options;
  r.normalizer_ = FeatureNormalizer::fit(features);
  for (auto& f : features) f = r.normalizer_.apply(f);
  CodebookResult book = train_codebook(stack_rows(features), options.codebook);
  r.codebook_ = book.codebook;
  result.summary.codebook = book.summary;
  result.summary.demonstrations = demos.size();
  std::map<std::string, std::vector<Sequence>> by_label;
  for (std::size_t d = 0; d < demos.size(); ++d) {
    by_label[demos[d].label].push_back(r.codebook_.quantize_rows(features[d]));
  }
  const int m = r.codebook_.size();
  std::size_t done = 0;
  for (const std::string& name : names) {
    const std::vector<Sequence>& data = by_label[name];
    BaumWelchResult bw = baum_welch(initial_left_right(data, options.states, m, options.max_jump),
                                    data, options.training);
    const double threshold = rejection_threshold(bw.model, data, options.threshold_sigma);
    r.gestures_.push_back({name, bw.model, threshold});
    result.summary.gestures.push_back(bw.summary);
    report_progress(progress, ++done, names.size(), "baum-welch");
  }
  if (const auto it = by_label.find(kNullLabel); it != by_label.end()) {
    BaumWelchResult bw =
        baum_welch(initial_ergodic(it->second, options.garbage_states, m, options.codebook.seed),
                   it->second, options.training);
    r.garbage_ = bw.model;
    result.summary.garbage = bw.summary;
  }
  result.summary.seconds = watch.seconds();
  return result;
}

Sequence GestureRecognizer::symbols(const Trajectory& trajectory) const {
  const Eigen::MatrixXd f = extract_features(trajectory, options_.features);
  if (f.rows() == 0) return {};
  return codebook_.quantize_rows(normalizer_.apply(f));
}

RecognitionResult GestureRecognizer::recognize(const Trajectory& trajectory) const {
  check_argument(!gestures_.empty(), "recognize: the recogniser has no gesture models");
  check_argument(!trajectory.empty(), "recognize: empty trajectory");
  RecognitionResult result;
  for (std::size_t i = 0; i < 2; ++i) {
    result.start_position_mm[i] = trajectory.samples.front().instrument[i].position_mm;
    result.end_position_mm[i] = trajectory.samples.back().instrument[i].position_mm;
  }
  result.start_time_s = trajectory.samples.front().time_s;
  result.end_time_s = trajectory.samples.back().time_s;
  const Sequence o = symbols(trajectory);
  result.symbols = static_cast<int>(o.size());
  if (result.symbols < options_.min_symbols) {
    result.status = RecognitionStatus::kTooShort;
    return result;
  }
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < gestures_.size(); ++g) {
    const double ll = gestures_[g].hmm.log_likelihood(o);
    result.log_likelihoods.push_back(ll);
    if (ll > best || result.gesture_index < 0) {
      best = ll;
      result.gesture_index = static_cast<int>(g);
    }
  }
  const GestureModel& winner = gestures_[static_cast<std::size_t>(result.gesture_index)];
  result.gesture = winner.name;
  const double t = static_cast<double>(o.size());
  result.per_symbol = best / t;
  result.threshold = winner.threshold_per_symbol;
  bool accept = std::isfinite(best) && result.per_symbol >= winner.threshold_per_symbol;
  if (garbage_) {
    result.garbage_log_likelihood = garbage_->log_likelihood(o);
    result.log_likelihood_ratio = best - *result.garbage_log_likelihood;
    result.ratio_threshold = ratio_threshold_;
    // Written so that NaN (both models find O impossible) rejects.
    if (!(*result.log_likelihood_ratio >= ratio_threshold_)) accept = false;
  }
  result.status = accept ? RecognitionStatus::kRecognized : RecognitionStatus::kRejected;
  return result;
}

nlohmann::json GestureRecognizer::to_json() const {
  nlohmann::json gestures = nlohmann::json::array();
  for (const GestureModel& g : gestures_) {
    gestures.push_back({{"name", g.name},
                        {"threshold_per_symbol", g.threshold_per_symbol},
                        {"hmm", g.hmm.to_json()}});
  }
  return {{"format", "onlinesurg-gesture-recognizer"},
          {"version", kModelVersion},
          {"ratio_threshold", ratio_threshold_},
          {"options", options_json(options_)},
          {"normalizer", normalizer_.to_json()},
          {"codebook", codebook_.to_json()},
          {"gestures", gestures},
          {"garbage", garbage_ ? garbage_->to_json() : nlohmann::json(nullptr)}};
}

namespace {

/// The "options" object of a model file; integer fields refuse fractions and out-of-range values
/// (`min_symbols: 2e9` wrapped before), every field keeps its default when absent.
void read_options(const nlohmann::json& o, const std::string& source, RecognizerOptions* out) {
  const std::string where = source + ": options";
  FeatureOptions& f = out->features;
  f.spacing_mm = io::json_get_or(o, "spacing_mm", f.spacing_mm, where);
  f.order_by_activity = io::json_get_or(o, "order_by_activity", f.order_by_activity, where);
  f.min_step_mm = io::json_get_or(o, "min_step_mm", f.min_step_mm, where);
  f.min_time_step_s = io::json_get_or(o, "min_time_step_s", f.min_time_step_s, where);
  out->codebook.size = io::json_get_or(o, "codebook_size", out->codebook.size, where);
  out->states = io::json_get_or(o, "states", out->states, where);
  out->max_jump = io::json_get_or(o, "max_jump", out->max_jump, where);
  out->garbage_states = io::json_get_or(o, "garbage_states", out->garbage_states, where);
  out->threshold_sigma = io::json_get_or(o, "threshold_sigma", out->threshold_sigma, where);
  out->null_false_command_rate =
      io::json_get_or(o, "null_false_command_rate", out->null_false_command_rate, where);
  out->calibration_folds = io::json_get_or(o, "calibration_folds", out->calibration_folds, where);
  out->min_symbols = io::json_get_or(o, "min_symbols", out->min_symbols, where);
}

/// A normaliser must map some feature (max > min; a constant feature maps to 0) and no range may
/// be inverted.
void check_normalizer(const FeatureNormalizer& n, const std::string& source) {
  bool informative = false;
  for (int k = 0; k < kFeatureCount; ++k) {
    if (n.maximum()[k] < n.minimum()[k]) {
      throw InputError(
          source, detail::concat("normalizer feature ", k, " (", kFeatureNames[k], "): maximum ",
                                 n.maximum()[k], " < minimum ", n.minimum()[k]));
    }
    informative = informative || n.maximum()[k] > n.minimum()[k];
  }
  if (!informative) {
    throw InputError(source,
                     "normalizer: maximum equals minimum for every feature (every feature maps "
                     "to 0, the model cannot tell gestures apart)");
  }
}

}  // namespace

GestureRecognizer GestureRecognizer::from_json(const nlohmann::json& json,
                                               const std::string& source) {
  if (!json.is_object() || !json.contains("format") || !json["format"].is_string() ||
      json["format"].get_ref<const std::string&>() != "onlinesurg-gesture-recognizer") {
    throw InputError(source,
                     "not a gesture recogniser model (format 'onlinesurg-gesture-recognizer')");
  }
  GestureRecognizer r;
  const int version = io::json_get<int>(json, "version", source);
  if (version < 1 || version > 2) {
    throw InputError(source, detail::concat("unsupported model version ", version,
                                            " (this build reads versions 1 and 2)"));
  }
  read_options(
      json.contains("options") ? io::json_at(json, "options", source) : nlohmann::json::object(),
      source, &r.options_);
  std::string why;
  if (!r.options_.is_valid(&why)) throw InputError(source, "options: " + why);
  if (!json.contains("normalizer") || !json.contains("codebook")) {
    throw InputError(source, "missing 'normalizer' or 'codebook'");
  }
  r.normalizer_ = FeatureNormalizer::from_json(json["normalizer"], source);
  check_normalizer(r.normalizer_, source);
  r.codebook_ = Codebook::from_json(json["codebook"], source);
  if (r.codebook_.dimension() != kFeatureCount) {
    throw InputError(source, detail::concat("codebook dimension must be ", kFeatureCount));
  }
  if (!json.contains("gestures") || !json["gestures"].is_array() || json["gestures"].empty()) {
    throw InputError(source, "'gestures' must be a non-empty array");
  }
  for (const auto& g : json["gestures"]) {
    if (!g.is_object() || !g.contains("name") || !g["name"].is_string() || !g.contains("hmm") ||
        !g.contains("threshold_per_symbol") || !g["threshold_per_symbol"].is_number()) {
      throw InputError(source, "each gesture needs 'name', 'threshold_per_symbol' and 'hmm'");
    }
    GestureModel model{g["name"].get<std::string>(), DiscreteHmm::from_json(g["hmm"], source),
                       g["threshold_per_symbol"].get<double>()};
    if (model.hmm.symbols() != r.codebook_.size()) {
      throw InputError(
          source, "gesture '" + model.name + "' has a different symbol count than the codebook");
    }
    r.gestures_.push_back(std::move(model));
  }
  if (json.contains("garbage") && !json["garbage"].is_null()) {
    if (!json.contains("ratio_threshold") || !json["ratio_threshold"].is_number() ||
        !std::isfinite(json["ratio_threshold"].get<double>())) {
      throw InputError(source,
                       "a model with a null model needs a finite 'ratio_threshold' (version 2; "
                       "retrain a version 1 model with 'onlinesurg gesture train')");
    }
    r.ratio_threshold_ = json["ratio_threshold"].get<double>();
    r.garbage_ = DiscreteHmm::from_json(json["garbage"], source);
    if (r.garbage_->symbols() != r.codebook_.size()) {
      throw InputError(source, "garbage model has a different symbol count than the codebook");
    }
  }
  return r;
}

double ConfusionMatrix::gesture_accuracy() const {
  const auto g = static_cast<Eigen::Index>(labels.size());
  const double total = counts.topRows(g).sum();
  return total > 0 ? counts.topLeftCorner(g, g).diagonal().sum() / total : 0.0;
}

double ConfusionMatrix::null_false_command_rate() const {
  const auto g = static_cast<Eigen::Index>(labels.size());
  const double total = counts.row(g).sum();
  return total > 0 ? counts.row(g).head(g).sum() / total : 0.0;
}

ConfusionMatrix evaluate(const GestureRecognizer& recognizer,
                         const std::vector<LabeledTrajectory>& demos,
                         const ProgressCallback& progress) {
  ConfusionMatrix m;
  for (const auto& g : recognizer.gestures()) m.labels.push_back(g.name);
  const auto g = static_cast<Eigen::Index>(m.labels.size());
  m.counts = Eigen::MatrixXi::Zero(g + 1, g + 1);
  for (std::size_t d = 0; d < demos.size(); ++d) {
    Eigen::Index row = g;
    if (demos[d].label != kNullLabel) {
      const auto it = std::find(m.labels.begin(), m.labels.end(), demos[d].label);
      check_argument(it != m.labels.end(), "evaluate: demonstration ", d,
                     " has the unknown label '", demos[d].label, "'");
      row = it - m.labels.begin();
    }
    const RecognitionResult r = recognizer.recognize(demos[d].trajectory);
    const Eigen::Index col = r.recognized() ? r.gesture_index : g;
    ++m.counts(row, col);
    report_progress(progress, d + 1, demos.size(), "evaluate");
  }
  return m;
}

}  // namespace onlinesurg::gesture

namespace onlinesurg::gesture {

std::vector<LabeledTrajectory> read_labeled_directory(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir.string(), "not a folder of demonstrations");
  std::vector<fs::path> labels;
  for (const auto& entry : io::list_folder(dir)) {
    if (entry.is_directory(ec)) labels.push_back(entry.path());
  }
  std::sort(labels.begin(), labels.end());
  std::vector<LabeledTrajectory> demos;
  for (const fs::path& label : labels) {
    std::vector<fs::path> files;
    for (const auto& entry : io::list_folder(label)) {
      if (entry.is_regular_file(ec) && entry.path().extension() == ".csv")
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files)
      demos.push_back({label.filename().string(), read_trajectory_csv(file)});
  }
  if (demos.empty()) {
    throw InputError(dir.string(), "no demonstrations (expected <label>/*.csv sub-folders)");
  }
  return demos;
}

std::vector<LabeledTrajectory> jigsaws_labeled_segments(
    const Trajectory& trial, const std::vector<JigsawsSegment>& segments) {
  std::vector<LabeledTrajectory> out;
  for (const JigsawsSegment& s : segments) {
    check_argument(s.start_frame >= 1 && s.end_frame >= s.start_frame &&
                       static_cast<std::size_t>(s.end_frame) <= trial.size(),
                   "jigsaws_labeled_segments: segment ", s.start_frame, "..", s.end_frame, " (",
                   s.gesture, ") outside the trial's ", trial.size(), " frames");
    out.push_back({s.gesture, slice(trial, static_cast<std::size_t>(s.start_frame - 1),
                                    static_cast<std::size_t>(s.end_frame - 1))});
  }
  return out;
}

}  // namespace onlinesurg::gesture

#include "onlinesurg/gesture/gaussian_gestures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

/// Fewest frames a left-right path through all states needs.
int min_frames(const GaussianGestureOptions& o) {
  return o.max_jump == 0 ? 1 : (o.states - 1) / o.max_jump + 1;
}

}  // namespace

bool GaussianGestureOptions::is_valid(std::string* why) const {
  if (states < 1 || states > 64) return invalid(why, "states in [1, 64]");
  if (components < 1 || components > 16) return invalid(why, "components in [1, 16]");
  if (max_jump < 0 || max_jump >= std::max(states, 2))
    return invalid(why, "max_jump in [0, states)");
  return training.is_valid(why);
}

bool SpottingNetworkOptions::is_valid(std::string* why) const {
  if (null_states < 1 || null_states > 64) return invalid(why, "null_states in [1, 64]");
  if (null_components < 1 || null_components > 16)
    return invalid(why, "null_components in [1, 16]");
  if (!(command_entry > 0 && command_entry < 1)) return invalid(why, "command_entry in (0, 1)");
  return true;
}

int GaussianGestureSet::index_of(const std::string& label) const {
  const auto it = std::find(labels.begin(), labels.end(), label);
  return it == labels.end() ? -1 : static_cast<int>(it - labels.begin());
}

GaussianGestureSet train_gaussian_gestures(const std::vector<LabeledObservations>& data,
                                           const GaussianGestureOptions& options,
                                           const std::vector<std::string>& order) {
  check_options(options, "GaussianGestureOptions");
  std::map<std::string, std::vector<ObservationMatrix>> by_label;
  for (const LabeledObservations& d : data) {
    if (d.features.rows() >= min_frames(options)) by_label[d.label].push_back(d.features);
  }
  check_argument(!by_label.empty(), "train_gaussian_gestures: no sequence of at least ",
                 min_frames(options), " frames");
  std::vector<std::string> labels;
  if (order.empty()) {
    for (const auto& [label, seqs] : by_label) labels.push_back(label);
  } else {
    for (const std::string& l : order) {
      if (by_label.count(l) > 0) labels.push_back(l);
    }
  }
  GaussianGestureSet set;
  for (const std::string& label : labels) {
    const std::vector<ObservationMatrix>& seqs = by_label[label];
    // Sequences shorter than the state count cannot seed every state: seed from the longer ones.
    std::vector<ObservationMatrix> seed;
    for (const auto& s : seqs) {
      if (s.rows() >= options.states) seed.push_back(s);
    }
    if (seed.empty()) seed = seqs;
    const int states = std::min<int>(options.states, static_cast<int>(seed.front().rows()));
    const GaussianHmm start = GaussianHmm::left_right_from_data(
        seed, states, options.components, std::min(options.max_jump, std::max(states - 1, 0)),
        options.training.variance_floor);
    GaussianBaumWelchResult r = gaussian_baum_welch(start, seqs, options.training);
    double last = 0;
    for (const auto& s : seqs) {
      const ViterbiResult v = r.model.viterbi(s);
      last += static_cast<double>(std::count(v.path.begin(), v.path.end(), r.model.states() - 1));
    }
    set.labels.push_back(label);
    set.mean_last_state_frames.push_back(std::max(1.0, last / static_cast<double>(seqs.size())));
    set.training_sequences.push_back(seqs.size());
    set.summaries.push_back(r.summary);
    set.models.push_back(std::move(r.model));
  }
  return set;
}

int classify(const GaussianGestureSet& set, const ObservationMatrix& features) {
  int best = -1;
  double best_ll = kNegInf;
  for (std::size_t g = 0; g < set.models.size(); ++g) {
    const double ll = set.models[g].log_likelihood(features);
    if (ll > best_ll) {
      best_ll = ll;
      best = static_cast<int>(g);
    }
  }
  return best;
}

GestureNetwork recognition_network(const GaussianGestureSet& set,
                                   const std::vector<std::vector<std::string>>& transcriptions,
                                   double smoothing) {
  check_argument(smoothing > 0, "recognition_network: smoothing must be > 0");
  const auto g = static_cast<Eigen::Index>(set.models.size());
  Eigen::MatrixXd counts = Eigen::MatrixXd::Constant(g, g, smoothing);
  Eigen::VectorXd start = Eigen::VectorXd::Constant(g, smoothing);
  for (const auto& seq : transcriptions) {
    int previous = -1;
    for (const std::string& label : seq) {
      const int k = set.index_of(label);
      if (k < 0) continue;
      if (previous < 0) {
        start[k] += 1;
      } else {
        counts(previous, k) += 1;
      }
      previous = k;
    }
  }
  std::vector<NetworkModel> models;
  for (Eigen::Index k = 0; k < g; ++k) {
    counts.row(k) /= counts.row(k).sum();
    models.push_back(left_right_network_model(
        set.labels[static_cast<std::size_t>(k)], set.models[static_cast<std::size_t>(k)],
        set.mean_last_state_frames[static_cast<std::size_t>(k)]));
  }
  start /= start.sum();
  return {models, counts.array().log().matrix(), start.array().log().matrix()};
}

GestureNetwork spotting_network(const GaussianGestureSet& commands,
                                const std::vector<ObservationMatrix>& manipulation,
                                const GaussianGestureOptions& model_options,
                                const SpottingNetworkOptions& options) {
  check_options(options, "SpottingNetworkOptions");
  check_options(model_options, "GaussianGestureOptions");
  check_argument(!commands.models.empty(), "spotting_network: no command models");
  const GaussianHmm start =
      GaussianHmm::ergodic_from_data(manipulation, options.null_states, options.null_components,
                                     0.9, model_options.training.variance_floor);
  const GaussianHmm null_model =
      gaussian_baum_welch(start, manipulation, model_options.training).model;
  std::vector<NetworkModel> models;
  models.push_back(ergodic_network_model("null", null_model, options.command_entry));
  for (std::size_t k = 0; k < commands.models.size(); ++k) {
    models.push_back(left_right_network_model(commands.labels[k], commands.models[k],
                                              commands.mean_last_state_frames[k]));
  }
  const auto m = static_cast<Eigen::Index>(models.size());
  Eigen::MatrixXd grammar = Eigen::MatrixXd::Constant(m, m, kNegInf);
  for (Eigen::Index b = 1; b < m; ++b) {
    grammar(0, b) = -std::log(static_cast<double>(m - 1));
    grammar(b, 0) = 0;
  }
  Eigen::VectorXd log_start = Eigen::VectorXd::Constant(m, kNegInf);
  log_start[0] = 0;
  return {models, grammar, log_start};
}

}  // namespace onlinesurg::gesture

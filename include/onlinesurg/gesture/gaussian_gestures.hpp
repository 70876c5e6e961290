#pragma once
/// One continuous-emission left-right HMM per gesture (gaussian_hmm.hpp), trained by Baum-Welch
/// on feature sequences (kinematics.hpp), classification by maximum likelihood, and the gesture
/// networks built from them: a bigram grammar over the gestures for recognition of an unsegmented
/// stream, and gestures + null model for spotting commands in ordinary manipulation.
///
/// Thread safety: a trained GaussianGestureSet is immutable; const members are reentrant.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "onlinesurg/gesture/gaussian_hmm.hpp"
#include "onlinesurg/gesture/network.hpp"

namespace onlinesurg::gesture {

struct LabeledObservations {
  std::string label;
  ObservationMatrix features;  ///< T×D
};

struct GaussianGestureOptions {
  int states = 5;      ///< default 5 per gesture; [1, 64]
  int components = 2;  ///< default 2 mixture components per state; [1, 16]
  int max_jump = 1;    ///< default 1 (left-right, no skips); [0, states)
  GaussianBaumWelchOptions training{
      .max_iterations = 15, .tolerance = 1e-4, .variance_floor = 1e-2};  ///< 15 steps, σ² ≥ 0.01
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Gesture models trained on labelled sequences.
struct GaussianGestureSet {
  std::vector<std::string> labels;  ///< sorted as given by `order` (or by name)
  std::vector<GaussianHmm> models;
  std::vector<double> mean_last_state_frames;  ///< Viterbi occupancy of each last state
  std::vector<std::size_t> training_sequences;
  std::vector<BaumWelchSummary> summaries;
  /// Index of the label, -1 when absent.
  [[nodiscard]] int index_of(const std::string& label) const;
};

/// Trains one model per label among `data` (sequences with fewer frames than min frames of the
/// topology are skipped). `order`, when given, fixes the label order (labels without data are
/// left out). Throws InvalidArgument on invalid options or no usable sequence.
[[nodiscard]] GaussianGestureSet train_gaussian_gestures(
    const std::vector<LabeledObservations>& data, const GaussianGestureOptions& options = {},
    const std::vector<std::string>& order = {});

/// Maximum-likelihood label index; -1 when the sequence is impossible under every model.
[[nodiscard]] int classify(const GaussianGestureSet& set, const ObservationMatrix& features);

/// Network of all gestures for an unsegmented stream: G(a, b) and start probabilities from label
/// bigram counts of the training transcriptions (each a label sequence), add-`smoothing`.
[[nodiscard]] GestureNetwork recognition_network(
    const GaussianGestureSet& set, const std::vector<std::vector<std::string>>& transcriptions,
    double smoothing = 1.0);

struct SpottingNetworkOptions {
  /// Default 12 states of the ergodic null model; [1, 64]. With 6 the null model covered the
  /// six synthetic manipulation gestures too coarsely (synthetic study, seed 500: 88 % detected,
  /// 10 false commands per hour); 12 and 20 both gave 100 % and none.
  int null_states = 12;
  int null_components = 2;  ///< default 2; [1, 16]
  /// Default 0.02; chance per frame of leaving the null model for some command, (0, 1).
  double command_entry = 0.02;
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Trains the null model on manipulation sequences and joins it with the commands:
/// null → any command (1/G each), command → null. Throws InvalidArgument on invalid options.
[[nodiscard]] GestureNetwork spotting_network(const GaussianGestureSet& commands,
                                              const std::vector<ObservationMatrix>& manipulation,
                                              const GaussianGestureOptions& model_options = {},
                                              const SpottingNetworkOptions& options = {});

}  // namespace onlinesurg::gesture

#pragma once
/// A gesture network: gesture HMMs (and a null model of ordinary manipulation) joined by a
/// grammar of model-to-model transitions, decoded by token passing (Young, Russell & Thornton
/// 1989) — the one-pass Viterbi search over the compound model. Offline it gives the best
/// segmentation and labelling of a whole stream; online (GestureSpotter) it reports a command
/// once the best partial path has held the command's end for `confirm_s`, and drops it when that
/// takes longer than the delay bound `max_delay_s`.
///
/// Model m leaves after state j with probability e_mj (`log_exit`); its transitions inside are
/// a_ij (1 − e_mi), so every row of the compound model sums to 1. Entering model b after model a
/// costs ln G(a, b) (`log_grammar`) plus ln π_b(j).
///
/// Thread safety: a GestureNetwork is immutable; a NetworkDecoder or GestureSpotter is used by one
/// thread at a time.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/gesture/gaussian_hmm.hpp"
#include "onlinesurg/gesture/kinematics.hpp"

namespace onlinesurg::gesture {

struct NetworkModel {
  std::string name;
  GaussianHmm hmm;
  Eigen::VectorXd log_exit;  ///< per state: ln e_j (−inf: the model is never left from there)
  bool command = true;       ///< false for the null (manipulation) model
};

/// A left-right gesture model left from its last state after `mean_last_state_frames` on average
/// (geometric duration: e = 1 / frames, and the last state's self-loop becomes 1 − e).
[[nodiscard]] NetworkModel left_right_network_model(const std::string& name, const GaussianHmm& hmm,
                                                    double mean_last_state_frames,
                                                    bool command = true);
/// A null model left from every state with probability `leave_probability` per frame.
[[nodiscard]] NetworkModel ergodic_network_model(const std::string& name, const GaussianHmm& hmm,
                                                 double leave_probability);

/// One decoded segment: model index and its frames [start, end] (0-based, inclusive).
struct NetworkSegment {
  int model = -1;
  int start = 0;
  int end = 0;
};

class GestureNetwork {
 public:
  /// Throws InvalidArgument when a size disagrees (M models, M×M grammar, M start values, one
  /// exit value per state), dimensions differ, or no model can be left while M > 1.
  GestureNetwork(std::vector<NetworkModel> models, Eigen::MatrixXd log_grammar,
                 Eigen::VectorXd log_start);

  [[nodiscard]] int models() const { return static_cast<int>(models_.size()); }
  [[nodiscard]] const NetworkModel& model(int m) const {
    return models_[static_cast<std::size_t>(m)];
  }
  [[nodiscard]] int dimension() const { return models_[0].hmm.dimension(); }
  [[nodiscard]] int flat_states() const { return static_cast<int>(flat_model_.size()); }
  [[nodiscard]] const Eigen::MatrixXd& log_grammar() const { return log_grammar_; }
  [[nodiscard]] const Eigen::VectorXd& log_start() const { return log_start_; }

  /// Best segmentation of a whole sequence (T×D), segments in time order covering all frames.
  [[nodiscard]] std::vector<NetworkSegment> decode(const ObservationMatrix& observations) const;

 private:
  friend class NetworkDecoder;
  std::vector<NetworkModel> models_;
  Eigen::MatrixXd log_grammar_;
  Eigen::VectorXd log_start_;
  std::vector<int> flat_model_;              ///< model of each flat state
  std::vector<int> first_state_;             ///< flat index of each model's state 0
  std::vector<Eigen::MatrixXd> log_within_;  ///< ln a_ij (1 − e_i) per model
};

/// Token passing over a network, one frame at a time. After construction it allocates nothing
/// per step, unless `keep_history` (offline decoding), which appends one link per model exit used.
class NetworkDecoder {
 public:
  struct Token {
    double score = 0;
    int start = 0;        ///< first frame of the current model
    int last_model = -1;  ///< the segment completed before it (-1: none)
    int last_start = 0;
    int last_end = -1;
    int link = -1;  ///< history link of the completed segment (keep_history only)
  };
  struct Link {
    NetworkSegment segment;
    int previous = -1;
  };

  explicit NetworkDecoder(const GestureNetwork& network, bool keep_history = false);
  void reset();
  /// Advances by one frame (D values). Throws InvalidArgument for a wrong size.
  void step(const RowRef& observation);
  /// Frames consumed so far.
  [[nodiscard]] int frames() const { return frame_; }
  /// Flat state and token of the best partial path (frames() ≥ 1).
  [[nodiscard]] int best_state() const { return best_; }
  [[nodiscard]] const Token& best() const { return tokens_[static_cast<std::size_t>(best_)]; }
  [[nodiscard]] const std::vector<Link>& history() const { return links_; }
  /// The best path's segments so far (keep_history only; the last segment ends at frames()−1).
  [[nodiscard]] std::vector<NetworkSegment> best_segments() const;

 private:
  /// Best exit of every model after the previous frame, then the best source of every entry.
  void prepare_entries();

  const GestureNetwork* network_;
  bool keep_history_;
  int frame_ = 0;
  int best_ = 0;
  std::vector<Token> tokens_;
  std::vector<Token> previous_;
  std::vector<double> exit_score_;
  std::vector<int> exit_state_;
  std::vector<int> exit_link_;  ///< link made for model a's exit this frame (-1: not yet)
  std::vector<double> entry_score_;
  std::vector<int> entry_source_;
  Eigen::VectorXd observation_;
  std::vector<Link> links_;
};

struct SpotterOptions {
  double frame_s = 0.1;      ///< default 0.1 s; duration of one feature frame, > 0
  double confirm_s = 0.2;    ///< default 0.2 s; hold of the command's end on the best path, ≥ 0
  double max_delay_s = 0.5;  ///< default 0.5 s; delay bound; ≥ confirm_s
  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct SpottedCommand {
  int model = -1;
  std::string gesture;
  int start_frame = 0;     ///< feature frames, 0-based
  int end_frame = 0;       ///< inclusive
  int detected_frame = 0;  ///< the frame after which it was reported
  double delay_s = 0;      ///< (detected_frame − end_frame) · frame_s
};

/// Online command spotting over a network with a null model (see the file comment).
/// Allocates nothing per frame after construction.
class GestureSpotter {
 public:
  explicit GestureSpotter(GestureNetwork network, const SpotterOptions& options = {});
  GestureSpotter(const GestureSpotter&) = delete;  ///< the decoder points into network_
  GestureSpotter& operator=(const GestureSpotter&) = delete;
  void reset();
  /// Consumes one feature frame; returns a command when one is reported after it.
  [[nodiscard]] std::optional<SpottedCommand> push(const RowRef& features);
  /// Runs a whole sequence from a reset state.
  [[nodiscard]] std::vector<SpottedCommand> run(const ObservationMatrix& features);
  [[nodiscard]] const GestureNetwork& network() const { return network_; }
  [[nodiscard]] const SpotterOptions& options() const { return options_; }

 private:
  GestureNetwork network_;
  SpotterOptions options_;
  NetworkDecoder decoder_;
  int confirm_frames_ = 0;
  int max_delay_frames_ = 0;
  int reported_end_ = -1;
};

/// A command of the ground truth, in input frames (e.g. 30 Hz lines), 0-based inclusive.
struct TrueCommand {
  std::string gesture;
  int start = 0;
  int end = 0;
};

struct SpottingScoreOptions {
  int decimation = 3;        ///< default 3; input frames per feature frame, ≥ 1
  double rate_hz = 30.0;     ///< default 30; input frame rate, > 0
  double max_delay_s = 0.5;  ///< default 0.5 s; a detection later than this after the end misses
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// Detection rate, delay and false alarms of spotted commands against the truth.
struct SpottingScore {
  std::size_t commands = 0;      ///< true commands
  std::size_t detected = 0;      ///< matched by a report of the same gesture within the bound
  std::size_t false_alarms = 0;  ///< reports that match no true command
  double manipulation_s = 0;     ///< stream time outside the true commands
  double mean_delay_s = 0;       ///< over detected commands: report time − command end
  double max_delay_s = 0;
  [[nodiscard]] double detection_rate() const;
  [[nodiscard]] double false_alarms_per_hour() const;
};

/// Matches reports (feature frames) to true commands (input frames): a report matches the first
/// unmatched command of its gesture whose frames overlap the report's, when the report comes at
/// most max_delay_s after the command's end; the report time is the end of its feature frame.
[[nodiscard]] SpottingScore score_spotting(const std::vector<SpottedCommand>& reports,
                                           const std::vector<TrueCommand>& truth, int stream_frames,
                                           const SpottingScoreOptions& options = {});

}  // namespace onlinesurg::gesture

#include "onlinesurg/gesture/network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

}  // namespace

NetworkModel left_right_network_model(const std::string& name, const GaussianHmm& hmm,
                                      double mean_last_state_frames, bool command) {
  check_argument(mean_last_state_frames >= 1, "left_right_network_model: mean frames ",
                 mean_last_state_frames, " < 1");
  NetworkModel m{name, hmm, Eigen::VectorXd::Constant(hmm.states(), kNegInf), command};
  m.log_exit[hmm.states() - 1] = std::log(1.0 / mean_last_state_frames);
  return m;
}

NetworkModel ergodic_network_model(const std::string& name, const GaussianHmm& hmm,
                                   double leave_probability) {
  check_argument(leave_probability > 0 && leave_probability < 1,
                 "ergodic_network_model: leave probability must lie in (0, 1)");
  return {name, hmm, Eigen::VectorXd::Constant(hmm.states(), std::log(leave_probability)), false};
}

GestureNetwork::GestureNetwork(std::vector<NetworkModel> models, Eigen::MatrixXd log_grammar,
                               Eigen::VectorXd log_start)
    : models_(std::move(models)),
      log_grammar_(std::move(log_grammar)),
      log_start_(std::move(log_start)) {
  const auto m = static_cast<Eigen::Index>(models_.size());
  check_argument(m >= 1, "GestureNetwork: no models");
  check_argument(log_grammar_.rows() == m && log_grammar_.cols() == m && log_start_.size() == m,
                 "GestureNetwork: grammar must be ", m, "x", m, " and start ", m);
  for (std::size_t k = 0; k < models_.size(); ++k) {
    const NetworkModel& nm = models_[k];
    check_argument(nm.hmm.dimension() == models_[0].hmm.dimension(), "GestureNetwork: model ",
                   nm.name, " has dimension ", nm.hmm.dimension());
    check_argument(nm.log_exit.size() == nm.hmm.states(), "GestureNetwork: model ", nm.name,
                   " needs one exit value per state");
    first_state_.push_back(static_cast<int>(flat_model_.size()));
    Eigen::MatrixXd within = nm.hmm.log_transition();
    for (int i = 0; i < nm.hmm.states(); ++i) {
      const double e = std::exp(nm.log_exit[i]);
      check_argument(e >= 0 && e <= 1, "GestureNetwork: exit probability of ", nm.name, " > 1");
      within.row(i).array() += e < 1 ? std::log1p(-e) : kNegInf;
      flat_model_.push_back(static_cast<int>(k));
    }
    log_within_.push_back(within);
  }
}

NetworkDecoder::NetworkDecoder(const GestureNetwork& network, bool keep_history)
    : network_(&network), keep_history_(keep_history) {
  const auto n = static_cast<std::size_t>(network.flat_states());
  const auto m = static_cast<std::size_t>(network.models());
  tokens_.resize(n);
  previous_.resize(n);
  exit_score_.resize(m);
  exit_state_.resize(m);
  exit_link_.resize(m);
  entry_score_.resize(m);
  entry_source_.resize(m);
  observation_.resize(network.dimension());
}

void NetworkDecoder::reset() {
  frame_ = 0;
  best_ = 0;
  links_.clear();
}

void NetworkDecoder::prepare_entries() {
  const GestureNetwork& net = *network_;
  const int models = net.models();
  // Best exit of every model after the previous frame, then the best source of every entry.
  for (int a = 0; a < models; ++a) {
    const NetworkModel& nm = net.model(a);
    const int f0 = net.first_state_[static_cast<std::size_t>(a)];
    double best = kNegInf;
    int arg = -1;
    for (int j = 0; j < nm.hmm.states(); ++j) {
      const double s = previous_[static_cast<std::size_t>(f0 + j)].score + nm.log_exit[j];
      if (s > best) {
        best = s;
        arg = f0 + j;
      }
    }
    exit_score_[static_cast<std::size_t>(a)] = best;
    exit_state_[static_cast<std::size_t>(a)] = arg;
    exit_link_[static_cast<std::size_t>(a)] = -1;
  }
  for (int b = 0; b < models; ++b) {
    double best = kNegInf;
    int arg = -1;
    for (int a = 0; a < models; ++a) {
      const double s = exit_score_[static_cast<std::size_t>(a)] + net.log_grammar_(a, b);
      if (s > best) {
        best = s;
        arg = a;
      }
    }
    entry_score_[static_cast<std::size_t>(b)] = best;
    entry_source_[static_cast<std::size_t>(b)] = arg;
  }
}

void NetworkDecoder::step(const RowRef& observation) {
  const GestureNetwork& net = *network_;
  check_argument(observation.size() == net.dimension(), "NetworkDecoder: observation has ",
                 observation.size(), " values, expected ", net.dimension());
  observation_ = observation.transpose();
  std::swap(tokens_, previous_);
  const int models = net.models();
  if (frame_ > 0) prepare_entries();
  double best_score = kNegInf;
  best_ = 0;
  for (int b = 0; b < models; ++b) {
    const NetworkModel& nm = net.model(b);
    const int f0 = net.first_state_[static_cast<std::size_t>(b)];
    const Eigen::MatrixXd& within = net.log_within_[static_cast<std::size_t>(b)];
    const Eigen::VectorXd& log_pi = nm.hmm.initial();
    for (int j = 0; j < nm.hmm.states(); ++j) {
      Token& tok = tokens_[static_cast<std::size_t>(f0 + j)];
      const double lp = log_pi[j] > 0 ? std::log(log_pi[j]) : kNegInf;
      if (frame_ == 0) {
        tok = Token{net.log_start_[b] + lp, 0, -1, 0, -1, -1};
      } else {
        double best = kNegInf;
        int arg = -1;
        for (int i = 0; i < nm.hmm.states(); ++i) {
          const double s = previous_[static_cast<std::size_t>(f0 + i)].score + within(i, j);
          if (s > best) {
            best = s;
            arg = f0 + i;
          }
        }
        const double entry = entry_score_[static_cast<std::size_t>(b)] + lp;
        if (entry > best && entry_source_[static_cast<std::size_t>(b)] >= 0) {
          const int a = entry_source_[static_cast<std::size_t>(b)];
          const Token& src =
              previous_[static_cast<std::size_t>(exit_state_[static_cast<std::size_t>(a)])];
          int link = -1;
          if (keep_history_) {
            int& made = exit_link_[static_cast<std::size_t>(a)];
            if (made < 0) {
              links_.push_back({{a, src.start, frame_ - 1}, src.link});
              made = static_cast<int>(links_.size()) - 1;
            }
            link = made;
          }
          tok = Token{entry, frame_, a, src.start, frame_ - 1, link};
        } else if (arg >= 0) {
          tok = previous_[static_cast<std::size_t>(arg)];
          tok.score = best;
        } else {
          tok.score = kNegInf;
        }
      }
      if (std::isfinite(tok.score)) tok.score += nm.hmm.log_emission(j, observation_);
      if (tok.score > best_score) {
        best_score = tok.score;
        best_ = f0 + j;
      }
    }
  }
  ++frame_;
}

std::vector<NetworkSegment> NetworkDecoder::best_segments() const {
  std::vector<NetworkSegment> out;
  if (frame_ == 0) return out;
  const Token& tok = best();
  out.push_back({network_->flat_model_[static_cast<std::size_t>(best_)], tok.start, frame_ - 1});
  for (int l = tok.link; l >= 0; l = links_[static_cast<std::size_t>(l)].previous) {
    out.push_back(links_[static_cast<std::size_t>(l)].segment);
  }
  std::reverse(out.begin(), out.end());
  return out;
}

std::vector<NetworkSegment> GestureNetwork::decode(const ObservationMatrix& observations) const {
  check_argument(observations.rows() >= 1, "GestureNetwork::decode: no frames");
  NetworkDecoder decoder(*this, true);
  for (Eigen::Index t = 0; t < observations.rows(); ++t) decoder.step(observations.row(t));
  return decoder.best_segments();
}

bool SpotterOptions::is_valid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(frame_s > 0) || !std::isfinite(frame_s)) return fail("frame_s > 0");
  if (!(confirm_s >= 0)) return fail("confirm_s >= 0");
  if (!(max_delay_s >= confirm_s) || !std::isfinite(max_delay_s)) {
    return fail("max_delay_s >= confirm_s");
  }
  return true;
}

GestureSpotter::GestureSpotter(GestureNetwork network, const SpotterOptions& options)
    : network_(std::move(network)), options_(options), decoder_(network_, false) {
  check_options(options, "SpotterOptions");
  confirm_frames_ = static_cast<int>(std::ceil(options.confirm_s / options.frame_s - 1e-9));
  max_delay_frames_ = static_cast<int>(std::floor(options.max_delay_s / options.frame_s + 1e-9));
}

void GestureSpotter::reset() {
  decoder_.reset();
  reported_end_ = -1;
}

std::optional<SpottedCommand> GestureSpotter::push(const RowRef& features) {
  decoder_.step(features);
  const NetworkDecoder::Token& tok = decoder_.best();
  if (tok.last_model < 0 || !network_.model(tok.last_model).command) return std::nullopt;
  if (tok.last_start <= reported_end_) return std::nullopt;  // reported, or overlaps a report
  const int now = decoder_.frames() - 1;
  const int lag = now - tok.last_end;
  if (lag < confirm_frames_ || lag > max_delay_frames_) return std::nullopt;
  reported_end_ = tok.last_end;
  return SpottedCommand{
      tok.last_model,        network_.model(tok.last_model).name, tok.last_start, tok.last_end, now,
      lag * options_.frame_s};
}

std::vector<SpottedCommand> GestureSpotter::run(const ObservationMatrix& features) {
  reset();
  std::vector<SpottedCommand> out;
  for (Eigen::Index t = 0; t < features.rows(); ++t) {
    if (auto c = push(features.row(t))) out.push_back(*c);
  }
  return out;
}

bool SpottingScoreOptions::is_valid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (decimation < 1) return fail("decimation >= 1");
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) return fail("rate_hz > 0");
  if (!(max_delay_s >= 0)) return fail("max_delay_s >= 0");
  return true;
}

double SpottingScore::detection_rate() const {
  return commands > 0 ? static_cast<double>(detected) / static_cast<double>(commands) : 1.0;
}

double SpottingScore::false_alarms_per_hour() const {
  return manipulation_s > 0 ? static_cast<double>(false_alarms) * 3600.0 / manipulation_s : 0.0;
}

SpottingScore score_spotting(const std::vector<SpottedCommand>& reports,
                             const std::vector<TrueCommand>& truth, int stream_frames,
                             const SpottingScoreOptions& options) {
  check_options(options, "SpottingScoreOptions");
  SpottingScore s;
  s.commands = truth.size();
  double command_frames = 0;
  for (const TrueCommand& c : truth) command_frames += c.end - c.start + 1;
  s.manipulation_s = (stream_frames - command_frames) / options.rate_hz;
  std::vector<bool> matched(truth.size(), false);
  double delay_sum = 0;
  for (const SpottedCommand& r : reports) {
    const int first = r.start_frame * options.decimation;
    const int last = (r.end_frame + 1) * options.decimation - 1;
    const double when = (r.detected_frame + 1) * options.decimation / options.rate_hz;
    bool found = false;
    for (std::size_t k = 0; k < truth.size() && !found; ++k) {
      const TrueCommand& c = truth[k];
      const double delay = when - (c.end + 1) / options.rate_hz;
      if (matched[k] || c.gesture != r.gesture || last < c.start || first > c.end ||
          delay > options.max_delay_s + 1e-9) {
        continue;
      }
      matched[k] = found = true;
      ++s.detected;
      delay_sum += delay;
      s.max_delay_s = std::max(s.max_delay_s, delay);
    }
    if (!found) ++s.false_alarms;
  }
  s.mean_delay_s = s.detected > 0 ? delay_sum / static_cast<double>(s.detected) : 0;
  return s;
}

}  // namespace onlinesurg::gesture

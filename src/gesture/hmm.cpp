#include "onlinesurg/gesture/hmm.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kRowSumTolerance = 1e-6;
constexpr double kNegInf = -std::numeric_limits<double>::infinity();

double safe_log(double p) { return p > 0 ? std::log(p) : kNegInf; }

void check_distribution(const Eigen::Ref<const Eigen::VectorXd>& row, const std::string& name) {
  double sum = 0;
  for (Eigen::Index k = 0; k < row.size(); ++k) {
    const double p = row[k];
    if (!std::isfinite(p)) throw InvalidArgument(detail::concat(name, "[", k, "] is not finite"));
    if (p < 0) throw InvalidArgument(detail::concat(name, "[", k, "] = ", p, " is negative"));
    sum += p;
  }
  if (std::abs(sum - 1.0) > kRowSumTolerance) {
    throw InvalidArgument(detail::concat(name, " sums to ", sum, ", not 1"));
  }
}

}  // namespace

DiscreteHmm::DiscreteHmm()
    : DiscreteHmm(Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Ones(1, 1),
                  Eigen::MatrixXd::Ones(1, 1)) {}

DiscreteHmm::DiscreteHmm(Eigen::VectorXd initial, Eigen::MatrixXd transition,
                         Eigen::MatrixXd emission)
    : initial_(std::move(initial)),
      transition_(std::move(transition)),
      emission_(std::move(emission)) {
  const Eigen::Index n = initial_.size();
  check_argument(n >= 1, "HMM: need at least one state, got ", n);
  check_argument(transition_.rows() == n && transition_.cols() == n, "HMM: transition must be ", n,
                 "x", n, ", got ", transition_.rows(), "x", transition_.cols());
  check_argument(emission_.rows() == n && emission_.cols() >= 1, "HMM: emission must be ", n,
                 "xM with M >= 1, got ", emission_.rows(), "x", emission_.cols());
  check_distribution(initial_, "initial");
  for (Eigen::Index i = 0; i < n; ++i) {
    check_distribution(transition_.row(i).transpose(), detail::concat("transition row ", i));
    check_distribution(emission_.row(i).transpose(), detail::concat("emission row ", i));
  }
  build_caches();
}

void DiscreteHmm::build_caches() {
  const int n = states();
  const int m = symbols();
  arcs_.clear();
  arcs_begin_.assign(static_cast<std::size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j) {
    arcs_begin_[static_cast<std::size_t>(j)] = static_cast<int>(arcs_.size());
    for (int i = 0; i < n; ++i) {
      const double p = transition_(i, j);
      if (p > 0) arcs_.push_back({i, j, p, std::log(p)});
    }
  }
  arcs_begin_[static_cast<std::size_t>(n)] = static_cast<int>(arcs_.size());
  emission_by_symbol_.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(m));
  log_emission_by_symbol_.resize(emission_by_symbol_.size());
  for (int k = 0; k < m; ++k) {
    for (int j = 0; j < n; ++j) {
      const std::size_t at =
          static_cast<std::size_t>(k) * static_cast<std::size_t>(n) + static_cast<std::size_t>(j);
      emission_by_symbol_[at] = emission_(j, k);
      log_emission_by_symbol_[at] = safe_log(emission_(j, k));
    }
  }
  log_initial_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) log_initial_[static_cast<std::size_t>(i)] = safe_log(initial_[i]);
}

DiscreteHmm DiscreteHmm::left_right(int states, int symbols, int max_jump) {
  check_argument(states >= 1, "left_right: states must be >= 1, got ", states);
  check_argument(symbols >= 1, "left_right: symbols must be >= 1, got ", symbols);
  check_argument(max_jump >= 0, "left_right: max_jump must be >= 0, got ", max_jump);
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(states);
  pi[0] = 1.0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(states, states);
  for (int i = 0; i < states; ++i) {
    const int last = std::min(states - 1, i + max_jump);
    for (int j = i; j <= last; ++j) a(i, j) = 1.0 / (last - i + 1);
  }
  Eigen::MatrixXd b = Eigen::MatrixXd::Constant(states, symbols, 1.0 / symbols);
  return {pi, a, b};
}

void DiscreteHmm::check_sequence(std::span<const int> sequence) const {
  check_argument(!sequence.empty(), "HMM: empty observation sequence");
  const int m = symbols();
  for (std::size_t t = 0; t < sequence.size(); ++t) {
    if (sequence[t] < 0 || sequence[t] >= m) {
      throw InvalidArgument(detail::concat("HMM: symbol ", sequence[t], " at position ", t,
                                           " is out of range 0..", m - 1));
    }
  }
}

ForwardResult DiscreteHmm::forward(std::span<const int> sequence) const {
  check_sequence(sequence);
  const int n = states();
  const auto length = static_cast<Eigen::Index>(sequence.size());
  ForwardResult result;
  // Row-major storage, one row per time step; converted to the Eigen matrix at the end.
  std::vector<double> alpha(static_cast<std::size_t>(length) * static_cast<std::size_t>(n), 0.0);
  result.scale = Eigen::VectorXd::Zero(length);
  double log_likelihood = 0;
  for (Eigen::Index t = 0; t < length; ++t) {
    double* row = alpha.data() + t * n;
    const double* emit = emission_by_symbol_.data() +
                         static_cast<std::size_t>(sequence[static_cast<std::size_t>(t)]) * n;
    if (t == 0) {
      for (int j = 0; j < n; ++j) row[j] = initial_[j] * emit[j];
    } else {
      const double* prev = row - n;
      for (int j = 0; j < n; ++j) {
        double sum = 0;
        for (int a = arcs_begin_[static_cast<std::size_t>(j)];
             a < arcs_begin_[static_cast<std::size_t>(j) + 1]; ++a) {
          sum += prev[arcs_[static_cast<std::size_t>(a)].from] *
                 arcs_[static_cast<std::size_t>(a)].probability;
        }
        row[j] = sum * emit[j];
      }
    }
    double c = 0;
    for (int j = 0; j < n; ++j) c += row[j];
    result.scale[t] = c;
    if (!(c > 0)) {
      log_likelihood = kNegInf;
      break;
    }
    const double inv = 1.0 / c;
    for (int j = 0; j < n; ++j) row[j] *= inv;
    log_likelihood += std::log(c);
  }
  result.alpha = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      alpha.data(), length, n);
  result.log_likelihood = log_likelihood;
  return result;
}

double DiscreteHmm::log_likelihood(std::span<const int> sequence) const {
  check_sequence(sequence);
  const int n = states();
  std::vector<double> buffer(2 * static_cast<std::size_t>(n));
  double* prev = buffer.data();
  double* cur = buffer.data() + n;
  double log_likelihood = 0;
  const Arc* arcs = arcs_.data();
  const int* begin = arcs_begin_.data();
  for (std::size_t t = 0; t < sequence.size(); ++t) {
    const double* emit = emission_by_symbol_.data() + static_cast<std::size_t>(sequence[t]) * n;
    double c = 0;
    if (t == 0) {
      for (int j = 0; j < n; ++j) {
        cur[j] = initial_[j] * emit[j];
        c += cur[j];
      }
    } else {
      for (int j = 0; j < n; ++j) {
        double sum = 0;
        for (int a = begin[j]; a < begin[j + 1]; ++a)
          sum += prev[arcs[a].from] * arcs[a].probability;
        cur[j] = sum * emit[j];
        c += cur[j];
      }
    }
    if (!(c > 0)) return kNegInf;
    const double inv = 1.0 / c;
    for (int j = 0; j < n; ++j) cur[j] *= inv;
    log_likelihood += std::log(c);
    std::swap(prev, cur);
  }
  return log_likelihood;
}

Eigen::MatrixXd DiscreteHmm::backward(std::span<const int> sequence,
                                      const Eigen::VectorXd& scale) const {
  check_sequence(sequence);
  const int n = states();
  const auto length = static_cast<Eigen::Index>(sequence.size());
  check_argument(scale.size() == length, "HMM backward: ", length, " scale factors needed, got ",
                 scale.size());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> beta(length, n);
  beta.row(length - 1).setOnes();
  std::vector<double> weighted(static_cast<std::size_t>(n));
  for (Eigen::Index t = length - 2; t >= 0; --t) {
    const double* emit = emission_by_symbol_.data() +
                         static_cast<std::size_t>(sequence[static_cast<std::size_t>(t + 1)]) * n;
    const double c = scale[t + 1];
    const double inv = c > 0 ? 1.0 / c : 0.0;
    for (int j = 0; j < n; ++j)
      weighted[static_cast<std::size_t>(j)] = emit[j] * beta(t + 1, j) * inv;
    beta.row(t).setZero();
    for (const Arc& arc : arcs_)
      beta(t, arc.from) += arc.probability * weighted[static_cast<std::size_t>(arc.to)];
  }
  return beta;
}

ViterbiResult DiscreteHmm::viterbi(std::span<const int> sequence) const {
  check_sequence(sequence);
  const int n = states();
  const std::size_t length = sequence.size();
  std::vector<double> delta(2 * static_cast<std::size_t>(n));
  double* prev = delta.data();
  double* cur = delta.data() + n;
  std::vector<int> psi(length * static_cast<std::size_t>(n), 0);
  const Arc* arcs = arcs_.data();
  const int* begin = arcs_begin_.data();
  for (std::size_t t = 0; t < length; ++t) {
    const double* log_emit =
        log_emission_by_symbol_.data() + static_cast<std::size_t>(sequence[t]) * n;
    int* back = psi.data() + t * static_cast<std::size_t>(n);
    if (t == 0) {
      for (int j = 0; j < n; ++j) cur[j] = log_initial_[static_cast<std::size_t>(j)] + log_emit[j];
    } else {
      for (int j = 0; j < n; ++j) {
        double best = kNegInf;
        int arg = 0;
        for (int a = begin[j]; a < begin[j + 1]; ++a) {
          const double v = prev[arcs[a].from] + arcs[a].log_probability;
          if (v > best) {
            best = v;
            arg = arcs[a].from;
          }
        }
        cur[j] = best + log_emit[j];
        back[j] = arg;
      }
    }
    std::swap(prev, cur);
  }
  ViterbiResult result;
  int state = 0;
  double best = kNegInf;
  for (int j = 0; j < n; ++j) {
    if (prev[j] > best) {
      best = prev[j];
      state = j;
    }
  }
  result.log_probability = best;
  if (best == kNegInf) return result;
  result.path.resize(length);
  for (std::size_t t = length; t-- > 0;) {
    result.path[t] = state;
    state = psi[t * static_cast<std::size_t>(n) + static_cast<std::size_t>(state)];
  }
  return result;
}

nlohmann::json DiscreteHmm::to_json() const {
  nlohmann::json a = nlohmann::json::array();
  nlohmann::json b = nlohmann::json::array();
  nlohmann::json pi = nlohmann::json::array();
  for (int i = 0; i < states(); ++i) {
    pi.push_back(initial_[i]);
    nlohmann::json row_a = nlohmann::json::array();
    for (int j = 0; j < states(); ++j) row_a.push_back(transition_(i, j));
    a.push_back(row_a);
    nlohmann::json row_b = nlohmann::json::array();
    for (int k = 0; k < symbols(); ++k) row_b.push_back(emission_(i, k));
    b.push_back(row_b);
  }
  return {{"states", states()},
          {"symbols", symbols()},
          {"initial", pi},
          {"transition", a},
          {"emission", b}};
}

namespace {

Eigen::MatrixXd read_matrix(const nlohmann::json& json, const char* key, int rows, int cols,
                            const std::string& source) {
  const auto it = json.find(key);
  if (it == json.end()) throw InputError(source, detail::concat("missing field '", key, "'"));
  if (!it->is_array() || static_cast<int>(it->size()) != rows) {
    throw InputError(source, detail::concat("'", key, "' must be an array of ", rows, " rows"));
  }
  // Every row's length is checked before allocating rows × cols (1000 empty rows claiming 10^6
  // symbols would otherwise allocate 8 GB).
  for (int i = 0; i < rows; ++i) {
    const auto& row = (*it)[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<int>(row.size()) != cols) {
      throw InputError(source,
                       detail::concat("'", key, "' row ", i, " must hold ", cols, " numbers"));
    }
  }
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    const auto& row = (*it)[static_cast<std::size_t>(i)];
    for (int j = 0; j < cols; ++j) {
      const auto& v = row[static_cast<std::size_t>(j)];
      if (!v.is_number()) {
        throw InputError(source, detail::concat("'", key, "'[", i, "][", j, "] is not a number"));
      }
      m(i, j) = v.get<double>();
    }
  }
  return m;
}

}  // namespace

DiscreteHmm DiscreteHmm::from_json(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) throw InputError(source, "an HMM must be a JSON object");
  auto get_int = [&](const char* key) {
    const auto it = json.find(key);
    if (it == json.end()) throw InputError(source, detail::concat("missing field '", key, "'"));
    if (!it->is_number_integer() || it->get<long long>() < 1 || it->get<long long>() > 1000000) {
      throw InputError(source, detail::concat("'", key, "' must be a positive integer"));
    }
    return it->get<int>();
  };
  const int n = get_int("states");
  const int m = get_int("symbols");
  const auto it = json.find("initial");
  if (it == json.end()) throw InputError(source, "missing field 'initial'");
  if (!it->is_array() || static_cast<int>(it->size()) != n) {
    throw InputError(source, detail::concat("'initial' must be an array of ", n, " numbers"));
  }
  Eigen::VectorXd pi(n);
  for (int i = 0; i < n; ++i) {
    const auto& v = (*it)[static_cast<std::size_t>(i)];
    if (!v.is_number())
      throw InputError(source, detail::concat("'initial'[", i, "] is not a number"));
    pi[i] = v.get<double>();
  }
  Eigen::MatrixXd a = read_matrix(json, "transition", n, n, source);
  Eigen::MatrixXd b = read_matrix(json, "emission", n, m, source);
  try {
    return {pi, a, b};
  } catch (const InputError&) {
    throw;
  } catch (const InvalidArgument& e) {
    throw InputError(source, e.what());
  }
}

bool BaumWelchOptions::is_valid(std::string* why) const {
  if (max_iterations < 1 || max_iterations > 100000) {
    return invalid(why,
                   detail::concat("max_iterations must be in [1, 100000], got ", max_iterations));
  }
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) {
    return invalid(why, detail::concat("tolerance must be finite and >= 0, got ", tolerance));
  }
  if (!(probability_floor >= 0 && probability_floor <= 0.01)) {
    return invalid(
        why, detail::concat("probability_floor must be in [0, 0.01], got ", probability_floor));
  }
  return true;
}

namespace {

/// Normalises `row` over the entries allowed by `mask`, then raises allowed entries to `floor`
/// (renormalising once more). Leaves the row unchanged when it has no mass.
void normalize_with_floor(Eigen::Ref<Eigen::VectorXd> row,
                          const Eigen::Ref<const Eigen::VectorXd>& fallback,
                          const Eigen::Ref<const Eigen::VectorXd>& mask_source, double floor) {
  double sum = 0;
  for (Eigen::Index k = 0; k < row.size(); ++k) {
    if (!(mask_source[k] > 0)) row[k] = 0;
    sum += row[k];
  }
  if (!(sum > 0)) {
    row = fallback;  // no expected visits: keep the previous distribution
    return;
  }
  row /= sum;
  if (floor <= 0) return;
  for (int pass = 0; pass < 2; ++pass) {
    double total = 0;
    for (Eigen::Index k = 0; k < row.size(); ++k) {
      if (mask_source[k] > 0 && row[k] < floor) row[k] = floor;
      total += row[k];
    }
    row /= total;
  }
}

struct Accumulators {
  Eigen::VectorXd initial;
  Eigen::MatrixXd transition;
  Eigen::MatrixXd emission;
  double log_likelihood = 0;
  std::size_t usable = 0;
};

/// E-step over all sequences with the scaled forward/backward variables.
Accumulators expectation(const DiscreteHmm& model, const std::vector<Sequence>& sequences) {
  const int n = model.states();
  Accumulators acc;
  acc.initial = Eigen::VectorXd::Zero(n);
  acc.transition = Eigen::MatrixXd::Zero(n, n);
  acc.emission = Eigen::MatrixXd::Zero(n, model.symbols());
  const Eigen::MatrixXd& b = model.emission();
  for (const Sequence& sequence : sequences) {
    const ForwardResult f = model.forward(sequence);
    if (!std::isfinite(f.log_likelihood)) continue;
    const Eigen::MatrixXd beta = model.backward(sequence, f.scale);
    ++acc.usable;
    acc.log_likelihood += f.log_likelihood;
    const auto length = static_cast<Eigen::Index>(sequence.size());
    for (Eigen::Index t = 0; t < length; ++t) {
      const int symbol = sequence[static_cast<std::size_t>(t)];
      for (int i = 0; i < n; ++i) {
        const double gamma = f.alpha(t, i) * beta(t, i);
        acc.emission(i, symbol) += gamma;
        if (t == 0) acc.initial[i] += gamma;
      }
      if (t + 1 < length) {
        const int next = sequence[static_cast<std::size_t>(t + 1)];
        const double inv = 1.0 / f.scale[t + 1];
        for (const DiscreteHmm::Arc& arc : model.arcs()) {
          acc.transition(arc.from, arc.to) +=
              f.alpha(t, arc.from) * arc.probability * b(arc.to, next) * beta(t + 1, arc.to) * inv;
        }
      }
    }
  }
  return acc;
}

}  // namespace

BaumWelchResult baum_welch(const DiscreteHmm& initial, const std::vector<Sequence>& sequences,
                           const BaumWelchOptions& options, const ProgressCallback& progress) {
  check_options(options, "BaumWelchOptions");
  check_argument(!sequences.empty(), "baum_welch: no training sequences");
  for (const Sequence& s : sequences) initial.check_sequence(s);
  Stopwatch watch;
  BaumWelchResult result{initial, {}};
  BaumWelchSummary& summary = result.summary;
  const int n = initial.states();
  Accumulators acc = expectation(initial, sequences);
  summary.skipped_sequences = sequences.size() - acc.usable;
  if (acc.usable == 0) {
    summary.status = BaumWelchStatus::kNoUsableData;
    summary.message = "every training sequence is impossible under the initial model";
    summary.seconds = watch.seconds();
    return result;
  }
  summary.initial_log_likelihood = acc.log_likelihood;
  summary.history.push_back(acc.log_likelihood);
  summary.status = BaumWelchStatus::kMaxIterations;
  DiscreteHmm current = initial;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    Eigen::VectorXd pi = current.initial();
    Eigen::MatrixXd a = current.transition();
    Eigen::MatrixXd b = current.emission();
    if (options.update_initial) {
      Eigen::VectorXd row = acc.initial;
      normalize_with_floor(row, current.initial(), initial.initial(), options.probability_floor);
      pi = row;
    }
    for (int i = 0; i < n; ++i) {
      if (options.update_transition) {
        Eigen::VectorXd row = acc.transition.row(i).transpose();
        normalize_with_floor(row, current.transition().row(i).transpose(),
                             initial.transition().row(i).transpose(), options.probability_floor);
        a.row(i) = row.transpose();
      }
      if (options.update_emission) {
        Eigen::VectorXd row = acc.emission.row(i).transpose();
        normalize_with_floor(row, current.emission().row(i).transpose(),
                             initial.emission().row(i).transpose(), options.probability_floor);
        b.row(i) = row.transpose();
      }
    }
    // Remove rounding drift so the constructor's row-sum check holds exactly.
    pi /= pi.sum();
    for (int i = 0; i < n; ++i) {
      a.row(i) /= a.row(i).sum();
      b.row(i) /= b.row(i).sum();
    }
    DiscreteHmm next(pi, a, b);
    Accumulators next_acc = expectation(next, sequences);
    const double previous = acc.log_likelihood;
    // A sequence that becomes impossible (only with floor 0) would silently shrink the sum; stop.
    if (next_acc.usable < acc.usable) {
      summary.message = "a sequence became impossible under the re-estimated model; stopped";
      break;
    }
    current = std::move(next);
    acc = std::move(next_acc);
    summary.iterations = iteration + 1;
    summary.history.push_back(acc.log_likelihood);
    report_progress(progress, static_cast<std::size_t>(iteration + 1),
                    static_cast<std::size_t>(options.max_iterations), "baum-welch");
    if (acc.log_likelihood - previous < options.tolerance * (1.0 + std::abs(acc.log_likelihood))) {
      summary.status = BaumWelchStatus::kConverged;
      break;
    }
  }
  summary.final_log_likelihood = acc.log_likelihood;
  if (summary.message.empty()) {
    summary.message =
        summary.status == BaumWelchStatus::kConverged ? "converged" : "iteration limit reached";
  }
  summary.seconds = watch.seconds();
  result.model = std::move(current);
  return result;
}

std::vector<Sequence> parse_sequences(const std::string& text, const std::string& source) {
  std::vector<Sequence> sequences;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    Sequence sequence;
    std::size_t pos = 0;
    while (pos < line.size()) {
      while (pos < line.size() &&
             (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r' || line[pos] == ',')) {
        ++pos;
      }
      if (pos >= line.size()) break;
      std::size_t end = pos;
      while (end < line.size() && line[end] != ' ' && line[end] != '\t' && line[end] != '\r' &&
             line[end] != ',') {
        ++end;
      }
      int value = 0;
      const auto [ptr, ec] = std::from_chars(line.data() + pos, line.data() + end, value);
      if (ec != std::errc() || ptr != line.data() + end) {
        throw InputError(source,
                         detail::concat("line ", line_number, " column ", pos + 1, ": '",
                                        line.substr(pos, end - pos), "' is not an integer symbol"));
      }
      sequence.push_back(value);
      pos = end;
    }
    if (!sequence.empty()) sequences.push_back(std::move(sequence));
  }
  if (sequences.empty()) throw InputError(source, "no sequences (one sequence a line expected)");
  return sequences;
}

}  // namespace onlinesurg::gesture

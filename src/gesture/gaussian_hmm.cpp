#include "onlinesurg/gesture/gaussian_hmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::gesture {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();
constexpr double kRowSumTolerance = 1e-6;

double safe_log(double p) { return p > 0 ? std::log(p) : kNegInf; }

void check_row(const Eigen::Ref<const Eigen::VectorXd>& row, const std::string& name) {
  double sum = 0;
  for (Eigen::Index k = 0; k < row.size(); ++k) {
    check_argument(std::isfinite(row[k]) && row[k] >= 0, "GaussianHmm: ", name, "[", k,
                   "] = ", row[k], " is not a probability");
    sum += row[k];
  }
  check_argument(std::abs(sum - 1.0) <= kRowSumTolerance, "GaussianHmm: ", name, " sums to ", sum,
                 ", not 1");
}

void check_sequences(const std::vector<ObservationMatrix>& sequences, Eigen::Index dims,
                     const char* what) {
  check_argument(!sequences.empty(), what, ": no sequences");
  for (std::size_t s = 0; s < sequences.size(); ++s) {
    check_argument(sequences[s].rows() >= 1 && sequences[s].cols() == dims, what, ": sequence ", s,
                   " is ", sequences[s].rows(), "x", sequences[s].cols(), ", expected Tx", dims);
    check_argument(sequences[s].allFinite(), what, ": sequence ", s, " holds a non-finite value");
  }
}

/// Mean and floored variance of rows.
void moments(const Eigen::MatrixXd& rows, double floor, Eigen::RowVectorXd* mean,
             Eigen::RowVectorXd* var) {
  *mean = rows.colwise().mean();
  *var = (rows.rowwise() - *mean).array().square().colwise().mean().matrix();
  *var = var->cwiseMax(floor);
}

/// K components around one group's moments: mean ± spread·σ with alternating signs per dimension.
DiagonalMixture mixture_from_rows(const Eigen::MatrixXd& rows, int components, double floor,
                                  double spread) {
  Eigen::RowVectorXd mean;
  Eigen::RowVectorXd var;
  moments(rows, floor, &mean, &var);
  DiagonalMixture m;
  const auto k = static_cast<Eigen::Index>(components);
  m.weights = Eigen::VectorXd::Constant(k, 1.0 / static_cast<double>(k));
  m.means = mean.replicate(k, 1);
  m.variances = var.replicate(k, 1);
  if (k > 1) {
    const Eigen::RowVectorXd sigma = var.cwiseSqrt();
    for (Eigen::Index c = 0; c < k; ++c) {
      const double offset =
          spread * (2.0 * static_cast<double>(c) / static_cast<double>(k - 1) - 1);
      for (Eigen::Index d = 0; d < mean.size(); ++d) {
        m.means(c, d) += (d % 2 == 0 ? offset : -offset) * sigma[d];
      }
    }
  }
  return m;
}

Eigen::MatrixXd stack_rows(const std::vector<Eigen::MatrixXd>& parts, Eigen::Index dims) {
  Eigen::Index n = 0;
  for (const auto& p : parts) n += p.rows();
  Eigen::MatrixXd out(n, dims);
  Eigen::Index r = 0;
  for (const auto& p : parts) {
    out.middleRows(r, p.rows()) = p;
    r += p.rows();
  }
  return out;
}

}  // namespace

double log_sum_exp(const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (v.size() == 0) return kNegInf;
  const double m = v.maxCoeff();
  if (!std::isfinite(m)) return m;
  return m + std::log((v.array() - m).exp().sum());
}

GaussianHmm::GaussianHmm()
    : GaussianHmm(Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Ones(1, 1),
                  {DiagonalMixture{Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Zero(1, 1),
                                   Eigen::MatrixXd::Ones(1, 1)}}) {}

GaussianHmm::GaussianHmm(Eigen::VectorXd initial, Eigen::MatrixXd transition,
                         std::vector<DiagonalMixture> emissions)
    : initial_(std::move(initial)),
      transition_(std::move(transition)),
      emissions_(std::move(emissions)) {
  const Eigen::Index n = initial_.size();
  check_argument(n >= 1, "GaussianHmm: need at least one state");
  check_argument(transition_.rows() == n && transition_.cols() == n,
                 "GaussianHmm: transition must be ", n, "x", n);
  check_argument(static_cast<Eigen::Index>(emissions_.size()) == n, "GaussianHmm: ", n,
                 " states but ", emissions_.size(), " emissions");
  check_row(initial_, "initial");
  const Eigen::Index dims = emissions_[0].means.cols();
  check_argument(dims >= 1, "GaussianHmm: emission dimension must be >= 1");
  for (Eigen::Index i = 0; i < n; ++i) {
    check_row(transition_.row(i).transpose(), detail::concat("transition row ", i));
    const DiagonalMixture& m = emissions_[static_cast<std::size_t>(i)];
    const Eigen::Index k = m.weights.size();
    check_argument(k >= 1 && m.means.rows() == k && m.variances.rows() == k &&
                       m.means.cols() == dims && m.variances.cols() == dims,
                   "GaussianHmm: emission ", i, " must hold K weights and KxD means/variances");
    check_row(m.weights, detail::concat("weights of state ", i));
    check_argument(
        m.means.allFinite() && m.variances.allFinite() && (m.variances.array() > 0).all(),
        "GaussianHmm: emission ", i, " has a non-finite mean or a variance <= 0");
  }
  build_caches();
}

void GaussianHmm::build_caches() {
  log_initial_ = initial_.unaryExpr([](double p) { return safe_log(p); });
  log_transition_ = transition_.unaryExpr([](double p) { return safe_log(p); });
  log_norm_.clear();
  inv_variances_.clear();
  for (const DiagonalMixture& m : emissions_) {
    Eigen::VectorXd norm(m.weights.size());
    for (Eigen::Index k = 0; k < m.weights.size(); ++k) {
      norm[k] = safe_log(m.weights[k]) -
                0.5 * (m.variances.row(k).array() * (2 * std::numbers::pi)).log().sum();
    }
    log_norm_.push_back(norm);
    inv_variances_.push_back(m.variances.cwiseInverse());
  }
}

double GaussianHmm::log_emission(int state, const Eigen::Ref<const Eigen::VectorXd>& o) const {
  const auto s = static_cast<std::size_t>(state);
  const DiagonalMixture& m = emissions_[s];
  const Eigen::Index k = m.weights.size();
  if (k == 1) {
    return log_norm_[s][0] - 0.5 * ((o.transpose() - m.means.row(0)).array().square() *
                                    inv_variances_[s].row(0).array())
                                       .sum();
  }
  double best = kNegInf;
  double terms[16];
  Eigen::VectorXd many;
  double* t = terms;
  if (k > 16) {
    many.resize(k);
    t = many.data();
  }
  for (Eigen::Index c = 0; c < k; ++c) {
    t[c] = log_norm_[s][c] - 0.5 * ((o.transpose() - m.means.row(c)).array().square() *
                                    inv_variances_[s].row(c).array())
                                       .sum();
    best = std::max(best, t[c]);
  }
  if (!std::isfinite(best)) return best;
  double sum = 0;
  for (Eigen::Index c = 0; c < k; ++c) sum += std::exp(t[c] - best);
  return best + std::log(sum);
}

Eigen::MatrixXd GaussianHmm::log_emissions(const ObservationMatrix& observations) const {
  check_argument(observations.rows() >= 1 && observations.cols() == dimension(),
                 "GaussianHmm: observations are ", observations.rows(), "x", observations.cols(),
                 ", expected Tx", dimension());
  Eigen::MatrixXd out(observations.rows(), states());
  for (Eigen::Index t = 0; t < observations.rows(); ++t) {
    const Eigen::VectorXd o = observations.row(t).transpose();
    for (int j = 0; j < states(); ++j) out(t, j) = log_emission(j, o);
  }
  return out;
}

GaussianHmm::Forward GaussianHmm::forward(const ObservationMatrix& observations) const {
  return forward_from_emissions(log_emissions(observations));
}

Eigen::MatrixXd GaussianHmm::log_backward(const ObservationMatrix& observations) const {
  return log_backward_from_emissions(log_emissions(observations));
}

GaussianHmm::Forward GaussianHmm::forward_from_emissions(const Eigen::MatrixXd& log_b) const {
  const Eigen::Index t_len = log_b.rows();
  const int n = states();
  check_argument(t_len >= 1 && log_b.cols() == n, "GaussianHmm: emissions must be Tx", n);
  Forward f;
  f.log_alpha.resize(t_len, n);
  f.log_alpha.row(0) = (log_initial_ + log_b.row(0).transpose()).transpose();
  for (Eigen::Index t = 1; t < t_len; ++t) {
    for (int j = 0; j < n; ++j) {
      // Log-sum-exp over the allowed predecessors only (left-right models have few).
      double top = kNegInf;
      for (int i = 0; i < n; ++i)
        top = std::max(top, f.log_alpha(t - 1, i) + log_transition_(i, j));
      double sum = 0;
      if (std::isfinite(top)) {
        for (int i = 0; i < n; ++i) {
          const double v = f.log_alpha(t - 1, i) + log_transition_(i, j);
          if (v > kNegInf) sum += std::exp(v - top);
        }
      }
      f.log_alpha(t, j) = std::isfinite(top) ? top + std::log(sum) + log_b(t, j) : kNegInf;
    }
  }
  f.log_likelihood = log_sum_exp(f.log_alpha.row(t_len - 1).transpose());
  return f;
}

Eigen::MatrixXd GaussianHmm::log_backward_from_emissions(const Eigen::MatrixXd& log_b) const {
  const Eigen::Index t_len = log_b.rows();
  const int n = states();
  check_argument(t_len >= 1 && log_b.cols() == n, "GaussianHmm: emissions must be Tx", n);
  Eigen::MatrixXd beta(t_len, n);
  beta.row(t_len - 1).setZero();
  for (Eigen::Index t = t_len - 2; t >= 0; --t) {
    for (int i = 0; i < n; ++i) {
      double top = kNegInf;
      for (int j = 0; j < n; ++j) {
        top = std::max(top, log_transition_(i, j) + log_b(t + 1, j) + beta(t + 1, j));
      }
      double sum = 0;
      if (std::isfinite(top)) {
        for (int j = 0; j < n; ++j) {
          const double v = log_transition_(i, j) + log_b(t + 1, j) + beta(t + 1, j);
          if (v > kNegInf) sum += std::exp(v - top);
        }
      }
      beta(t, i) = std::isfinite(top) ? top + std::log(sum) : kNegInf;
    }
  }
  return beta;
}

double GaussianHmm::log_likelihood(const ObservationMatrix& observations) const {
  return forward(observations).log_likelihood;
}

ViterbiResult GaussianHmm::viterbi(const ObservationMatrix& observations) const {
  const Eigen::MatrixXd log_b = log_emissions(observations);
  const Eigen::Index t_len = log_b.rows();
  const int n = states();
  Eigen::MatrixXd delta(t_len, n);
  Eigen::MatrixXi back(t_len, n);
  delta.row(0) = (log_initial_ + log_b.row(0).transpose()).transpose();
  for (Eigen::Index t = 1; t < t_len; ++t) {
    for (int j = 0; j < n; ++j) {
      Eigen::Index arg = 0;
      const double best = (delta.row(t - 1).transpose() + log_transition_.col(j)).maxCoeff(&arg);
      delta(t, j) = best + log_b(t, j);
      back(t, j) = static_cast<int>(arg);
    }
  }
  ViterbiResult r;
  Eigen::Index last = 0;
  r.log_probability = delta.row(t_len - 1).maxCoeff(&last);
  if (!std::isfinite(r.log_probability)) return r;
  r.path.assign(static_cast<std::size_t>(t_len), 0);
  r.path.back() = static_cast<int>(last);
  for (Eigen::Index t = t_len - 1; t > 0; --t) {
    r.path[static_cast<std::size_t>(t - 1)] = back(t, r.path[static_cast<std::size_t>(t)]);
  }
  return r;
}

GaussianHmm GaussianHmm::left_right_from_data(const std::vector<ObservationMatrix>& sequences,
                                              int states, int components, int max_jump,
                                              double variance_floor, double spread) {
  check_argument(states >= 1 && components >= 1 && max_jump >= 0,
                 "left_right_from_data: states and components must be >= 1, max_jump >= 0");
  check_argument(!sequences.empty(), "left_right_from_data: no sequences");
  const Eigen::Index dims = sequences[0].cols();
  check_sequences(sequences, dims, "left_right_from_data");
  std::vector<std::vector<Eigen::MatrixXd>> parts(static_cast<std::size_t>(states));
  for (const auto& s : sequences) {
    check_argument(s.rows() >= states, "left_right_from_data: a sequence of ", s.rows(),
                   " frames is shorter than ", states, " states");
    for (int j = 0; j < states; ++j) {
      const Eigen::Index a = s.rows() * j / states;
      const Eigen::Index b = s.rows() * (j + 1) / states;
      parts[static_cast<std::size_t>(j)].push_back(s.middleRows(a, b - a));
    }
  }
  Eigen::VectorXd pi = Eigen::VectorXd::Zero(states);
  pi[0] = 1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(states, states);
  std::vector<DiagonalMixture> emissions;
  for (int i = 0; i < states; ++i) {
    const int last = std::min(states - 1, i + max_jump);
    for (int j = i; j <= last; ++j) a(i, j) = 1.0 / (last - i + 1);
    emissions.push_back(mixture_from_rows(stack_rows(parts[static_cast<std::size_t>(i)], dims),
                                          components, variance_floor, spread));
  }
  return {pi, a, emissions};
}

GaussianHmm GaussianHmm::ergodic_from_data(const std::vector<ObservationMatrix>& sequences,
                                           int states, int components, double stay,
                                           double variance_floor, double spread) {
  check_argument(states >= 1 && components >= 1 && stay > 0 && stay <= 1,
                 "ergodic_from_data: states, components >= 1 and stay in (0, 1]");
  check_argument(!sequences.empty(), "ergodic_from_data: no sequences");
  const Eigen::Index dims = sequences[0].cols();
  check_sequences(sequences, dims, "ergodic_from_data");
  const Eigen::MatrixXd all = stack_rows(sequences, dims);
  check_argument(all.rows() >= states, "ergodic_from_data: fewer frames than states");
  // Order the frames along the direction of largest variance (power iteration) and cut in groups.
  const Eigen::MatrixXd centred = all.rowwise() - all.colwise().mean();
  Eigen::VectorXd dir = Eigen::VectorXd::Ones(dims).normalized();
  for (int it = 0; it < 30; ++it) {
    const Eigen::VectorXd next = centred.transpose() * (centred * dir);
    if (next.norm() <= 0) break;
    dir = next.normalized();
  }
  const Eigen::VectorXd score = centred * dir;
  std::vector<Eigen::Index> order(static_cast<std::size_t>(all.rows()));
  for (std::size_t r = 0; r < order.size(); ++r) order[r] = static_cast<Eigen::Index>(r);
  std::sort(order.begin(), order.end(), [&](auto x, auto y) { return score[x] < score[y]; });
  std::vector<DiagonalMixture> emissions;
  for (int j = 0; j < states; ++j) {
    const Eigen::Index a = all.rows() * j / states;
    const Eigen::Index b = all.rows() * (j + 1) / states;
    Eigen::MatrixXd rows(b - a, dims);
    for (Eigen::Index r = a; r < b; ++r)
      rows.row(r - a) = all.row(order[static_cast<std::size_t>(r)]);
    emissions.push_back(mixture_from_rows(rows, components, variance_floor, spread));
  }
  const double move = states > 1 ? (1 - stay) / (states - 1) : 0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(states, states, move);
  a.diagonal().setConstant(states > 1 ? stay : 1.0);
  return {Eigen::VectorXd::Constant(states, 1.0 / states), a, emissions};
}

bool GaussianBaumWelchOptions::is_valid(std::string* why) const {
  auto fail = [why](const char* m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (max_iterations < 1 || max_iterations > 100000) return fail("max_iterations in [1, 100000]");
  if (!(tolerance >= 0)) return fail("tolerance >= 0");
  if (!(variance_floor > 0) || !std::isfinite(variance_floor)) return fail("variance_floor > 0");
  if (!(weight_floor >= 0 && weight_floor <= 0.1)) return fail("weight_floor in [0, 0.1]");
  return true;
}

namespace {

/// Sufficient statistics of one Baum-Welch step.
struct Accumulator {
  Eigen::VectorXd initial;
  Eigen::MatrixXd transition;
  std::vector<Eigen::VectorXd> occupancy;  ///< per state: K
  std::vector<Eigen::MatrixXd> sum;        ///< per state: K×D
  std::vector<Eigen::MatrixXd> sum_sq;     ///< per state: K×D
  double log_likelihood = 0;
  std::size_t used = 0;

  explicit Accumulator(const GaussianHmm& m) {
    const int n = m.states();
    initial = Eigen::VectorXd::Zero(n);
    transition = Eigen::MatrixXd::Zero(n, n);
    for (const DiagonalMixture& e : m.emissions()) {
      occupancy.push_back(Eigen::VectorXd::Zero(e.weights.size()));
      sum.push_back(Eigen::MatrixXd::Zero(e.means.rows(), e.means.cols()));
      sum_sq.push_back(Eigen::MatrixXd::Zero(e.means.rows(), e.means.cols()));
    }
  }
};

/// ln c_k N(o; μ_k, σ²_k) of component k of one mixture.
double component_log(const DiagonalMixture& m, Eigen::Index k, const Eigen::RowVectorXd& o) {
  return safe_log(m.weights[k]) -
         0.5 * ((m.variances.row(k).array() * (2 * std::numbers::pi)).log().sum() +
                ((o - m.means.row(k)).array().square() / m.variances.row(k).array()).sum());
}

void accumulate(const GaussianHmm& m, const ObservationMatrix& o, Accumulator* acc) {
  const Eigen::MatrixXd log_b = m.log_emissions(o);
  const GaussianHmm::Forward f = m.forward_from_emissions(log_b);
  if (!std::isfinite(f.log_likelihood)) return;
  const Eigen::MatrixXd log_beta = m.log_backward_from_emissions(log_b);
  const double ll = f.log_likelihood;
  const int n = m.states();
  const Eigen::Index t_len = o.rows();
  acc->log_likelihood += ll;
  ++acc->used;
  Eigen::RowVectorXd x(o.cols());
  Eigen::RowVectorXd x2(o.cols());
  for (Eigen::Index t = 0; t < t_len; ++t) {
    x = o.row(t);
    x2 = x.array().square().matrix();
    for (int j = 0; j < n; ++j) {
      const double gamma = std::exp(f.log_alpha(t, j) + log_beta(t, j) - ll);
      if (t == 0) acc->initial[j] += gamma;
      if (t + 1 < t_len) {
        for (int k = 0; k < n; ++k) {
          const double la = m.log_transition()(j, k);
          if (!std::isfinite(la)) continue;
          acc->transition(j, k) +=
              std::exp(f.log_alpha(t, j) + la + log_b(t + 1, k) + log_beta(t + 1, k) - ll);
        }
      }
      if (gamma <= 1e-300 || !std::isfinite(log_b(t, j))) continue;
      const auto s = static_cast<std::size_t>(j);
      const DiagonalMixture& e = m.emissions()[s];
      for (Eigen::Index c = 0; c < e.weights.size(); ++c) {
        const double r =
            e.weights.size() == 1 ? gamma : gamma * std::exp(component_log(e, c, x) - log_b(t, j));
        acc->occupancy[s][c] += r;
        acc->sum[s].row(c) += r * x;
        acc->sum_sq[s].row(c) += r * x2;
      }
    }
  }
}

DiagonalMixture reestimate_mixture(const DiagonalMixture& old, const Accumulator& acc,
                                   std::size_t s, const GaussianBaumWelchOptions& options) {
  DiagonalMixture m = old;
  const double total = acc.occupancy[s].sum();
  if (!(total > 0)) return m;
  for (Eigen::Index c = 0; c < m.weights.size(); ++c) {
    const double occ = acc.occupancy[s][c];
    m.weights[c] = std::max(occ / total, options.weight_floor);
    if (occ <= 1e-12) continue;
    m.means.row(c) = acc.sum[s].row(c) / occ;
    m.variances.row(c) = (acc.sum_sq[s].row(c) / occ - m.means.row(c).array().square().matrix())
                             .cwiseMax(options.variance_floor);
  }
  m.weights /= m.weights.sum();
  return m;
}

GaussianHmm reestimate(const GaussianHmm& m, const Accumulator& acc,
                       const GaussianBaumWelchOptions& options) {
  Eigen::VectorXd pi = m.initial();
  if (options.update_initial && acc.initial.sum() > 0) pi = acc.initial / acc.initial.sum();
  Eigen::MatrixXd a = m.transition();
  if (options.update_transition) {
    for (int i = 0; i < m.states(); ++i) {
      const double row = acc.transition.row(i).sum();
      if (row > 0) a.row(i) = acc.transition.row(i) / row;
    }
  }
  std::vector<DiagonalMixture> e = m.emissions();
  if (options.update_emission) {
    for (std::size_t s = 0; s < e.size(); ++s) e[s] = reestimate_mixture(e[s], acc, s, options);
  }
  return {pi, a, e};
}

}  // namespace

GaussianBaumWelchResult gaussian_baum_welch(const GaussianHmm& initial,
                                            const std::vector<ObservationMatrix>& sequences,
                                            const GaussianBaumWelchOptions& options,
                                            const ProgressCallback& progress) {
  check_options(options, "GaussianBaumWelchOptions");
  check_sequences(sequences, initial.dimension(), "gaussian_baum_welch");
  Stopwatch watch;
  GaussianBaumWelchResult result{initial, {}};
  BaumWelchSummary& sum = result.summary;
  double previous = kNegInf;
  for (int it = 0;; ++it) {
    Accumulator acc(result.model);
    for (const ObservationMatrix& o : sequences) accumulate(result.model, o, &acc);
    if (it == 0) {
      sum.skipped_sequences = sequences.size() - acc.used;
      sum.initial_log_likelihood = acc.log_likelihood;
      if (acc.used == 0) {
        sum.status = BaumWelchStatus::kNoUsableData;
        sum.message = "every sequence is impossible under the initial model";
        break;
      }
    }
    sum.history.push_back(acc.log_likelihood);
    sum.final_log_likelihood = acc.log_likelihood;
    if (it > 0 && acc.log_likelihood - previous < options.tolerance * (1 + std::abs(previous))) {
      sum.status = BaumWelchStatus::kConverged;
      sum.message = detail::concat("converged after ", sum.iterations, " steps");
      break;
    }
    if (it == options.max_iterations) {
      sum.status = BaumWelchStatus::kMaxIterations;
      sum.message = detail::concat("stopped after ", sum.iterations, " steps");
      break;
    }
    previous = acc.log_likelihood;
    result.model = reestimate(result.model, acc, options);
    ++sum.iterations;
    report_progress(progress, static_cast<std::size_t>(it + 1),
                    static_cast<std::size_t>(options.max_iterations), "baum-welch");
  }
  sum.seconds = watch.seconds();
  return result;
}

}  // namespace onlinesurg::gesture

#include "onlinesurg/gesture/codebook.hpp"

#include <cmath>
#include <limits>

#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/random.hpp"

namespace onlinesurg::gesture {

bool CodebookOptions::is_valid(std::string* why) const {
  if (size < 1 || size > 65536)
    return invalid(why, detail::concat("size must be in [1, 65536], got ", size));
  if (max_iterations < 1 || max_iterations > 100000) {
    return invalid(why,
                   detail::concat("max_iterations must be in [1, 100000], got ", max_iterations));
  }
  if (attempts < 1) return invalid(why, detail::concat("attempts must be >= 1, got ", attempts));
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) {
    return invalid(why, detail::concat("tolerance must be >= 0, got ", tolerance));
  }
  return true;
}

Codebook::Codebook(Eigen::MatrixXd centers) : centers_(std::move(centers)) {
  check_argument(centers_.rows() >= 1 && centers_.cols() >= 1, "Codebook: empty centers (",
                 centers_.rows(), "x", centers_.cols(), ")");
  check_argument(centers_.allFinite(), "Codebook: non-finite center");
}

int Codebook::quantize(const Eigen::Ref<const Eigen::VectorXd>& vector) const {
  check_argument(vector.size() == centers_.cols(), "Codebook: vector of dimension ", vector.size(),
                 ", codebook has ", centers_.cols());
  int best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < centers_.rows(); ++k) {
    const double d = (centers_.row(k).transpose() - vector).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  return best;
}

Sequence Codebook::quantize_rows(const Eigen::MatrixXd& rows) const {
  Sequence s(static_cast<std::size_t>(rows.rows()));
  for (Eigen::Index r = 0; r < rows.rows(); ++r)
    s[static_cast<std::size_t>(r)] = quantize(rows.row(r).transpose());
  return s;
}

nlohmann::json Codebook::to_json() const {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index k = 0; k < centers_.rows(); ++k) {
    rows.push_back(std::vector<double>(centers_.cols()));
    for (Eigen::Index d = 0; d < centers_.cols(); ++d)
      rows.back()[static_cast<std::size_t>(d)] = centers_(k, d);
  }
  return {{"size", size()}, {"dimension", dimension()}, {"centers", rows}};
}

Codebook Codebook::from_json(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object() || !json.contains("centers") || !json["centers"].is_array() ||
      json["centers"].empty()) {
    throw InputError(source, "codebook needs a non-empty 'centers' array");
  }
  const auto& rows = json["centers"];
  const std::size_t dim = rows[0].is_array() ? rows[0].size() : 0;
  if (dim == 0) throw InputError(source, "codebook 'centers' rows must be non-empty arrays");
  // Every row is checked before allocating rows × dim (a long first row and many empty rows
  // would otherwise allocate far more than the file holds).
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (!rows[k].is_array() || rows[k].size() != dim) {
      throw InputError(source, detail::concat("codebook row ", k, " must hold ", dim, " numbers"));
    }
  }
  Eigen::MatrixXd c(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(dim));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (std::size_t d = 0; d < dim; ++d) {
      if (!rows[k][d].is_number() || !std::isfinite(rows[k][d].get<double>())) {
        throw InputError(source,
                         detail::concat("codebook [", k, "][", d, "] is not a finite number"));
      }
      c(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d)) = rows[k][d].get<double>();
    }
  }
  return Codebook(c);
}

namespace {

void check_data(const Eigen::MatrixXd& data) {
  check_argument(data.rows() >= 1 && data.cols() >= 1, "codebook: empty data (", data.rows(), "x",
                 data.cols(), ")");
  check_argument(data.allFinite(), "codebook: non-finite data value");
}

}  // namespace

Eigen::MatrixXd kmeans_plus_plus_seed(const Eigen::MatrixXd& data, int size, std::uint64_t seed) {
  check_data(data);
  check_argument(size >= 1, "kmeans++: size must be >= 1, got ", size);
  Random rng(seed);
  const Eigen::Index n = data.rows();
  Eigen::MatrixXd centers(size, data.cols());
  centers.row(0) = data.row(static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(n))));
  Eigen::VectorXd d2(n);
  for (Eigen::Index r = 0; r < n; ++r) d2[r] = (data.row(r) - centers.row(0)).squaredNorm();
  for (int k = 1; k < size; ++k) {
    const double total = d2.sum();
    Eigen::Index pick = 0;
    if (total > 0) {
      double u = rng.uniform() * total;  // D² weighting
      pick = n - 1;
      for (Eigen::Index r = 0; r < n; ++r) {
        u -= d2[r];
        if (u < 0 && d2[r] > 0) {
          pick = r;
          break;
        }
      }
      while (d2[pick] <= 0 && pick > 0) --pick;
    } else {
      pick = static_cast<Eigen::Index>(rng.index(static_cast<std::uint64_t>(n)));
    }
    centers.row(k) = data.row(pick);
    for (Eigen::Index r = 0; r < n; ++r)
      d2[r] = std::min(d2[r], (data.row(r) - centers.row(k)).squaredNorm());
  }
  return centers;
}

CodebookResult train_codebook(const Eigen::MatrixXd& data, const CodebookOptions& options) {
  check_options(options, "CodebookOptions");
  check_data(data);
  const Eigen::Index n = data.rows();
  const int k_count = options.size;
  CodebookResult best;
  best.summary.inertia = std::numeric_limits<double>::infinity();
  Random seeds(options.seed);
  std::vector<int> label(static_cast<std::size_t>(n), 0);
  for (int attempt = 0; attempt < options.attempts; ++attempt) {
    Eigen::MatrixXd centers = kmeans_plus_plus_seed(data, k_count, seeds.bits());
    double inertia = std::numeric_limits<double>::infinity();
    CodebookSummary summary;
    summary.attempt = attempt;
    for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
      // Assignment step.
      double total = 0;
      Eigen::VectorXd distance(n);
      for (Eigen::Index r = 0; r < n; ++r) {
        int arg = 0;
        double bd = std::numeric_limits<double>::infinity();
        for (int k = 0; k < k_count; ++k) {
          const double d = (data.row(r) - centers.row(k)).squaredNorm();
          if (d < bd) {
            bd = d;
            arg = k;
          }
        }
        label[static_cast<std::size_t>(r)] = arg;
        distance[r] = bd;
        total += bd;
      }
      summary.iterations = iteration + 1;
      const bool converged = inertia - total <= options.tolerance * std::max(1e-300, total);
      inertia = total;
      if (converged && iteration > 0) break;
      // Update step; an empty cluster moves to the point farthest from its codeword.
      Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k_count, data.cols());
      std::vector<Eigen::Index> count(static_cast<std::size_t>(k_count), 0);
      for (Eigen::Index r = 0; r < n; ++r) {
        sum.row(label[static_cast<std::size_t>(r)]) += data.row(r);
        ++count[static_cast<std::size_t>(label[static_cast<std::size_t>(r)])];
      }
      for (int k = 0; k < k_count; ++k) {
        if (count[static_cast<std::size_t>(k)] > 0) {
          centers.row(k) = sum.row(k) / static_cast<double>(count[static_cast<std::size_t>(k)]);
        } else {
          Eigen::Index far = 0;
          distance.maxCoeff(&far);
          if (distance[far] > 0) {
            centers.row(k) = data.row(far);
            distance[far] = 0;
            ++summary.reseeded;
          }
        }
      }
    }
    summary.inertia = inertia;
    if (inertia < best.summary.inertia) {
      best.codebook = Codebook(centers);
      best.summary = summary;
    }
  }
  return best;
}

}  // namespace onlinesurg::gesture

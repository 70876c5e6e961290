#pragma once
/// Vector quantisation of feature vectors into the discrete symbols of the HMMs (Sec. 4.2.1):
/// k-means with k-means++ seeding (Arthur & Vassilvitskii 2007), seeded and reproducible.
///
/// Thread safety: a Codebook is immutable after construction; quantize() is reentrant.

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "onlinesurg/gesture/hmm.hpp"

namespace onlinesurg::gesture {

struct CodebookOptions {
  int size = 32;             ///< default 32; number of codewords M, [1, 65536]
  int max_iterations = 100;  ///< default 100; Lloyd iterations per attempt, [1, 100000]
  int attempts = 3;          ///< default 3; independent seedings, the lowest inertia wins, ≥ 1
  double tolerance = 1e-9;   ///< default 1e-9; stop when the inertia gains less (relative), ≥ 0
  std::uint64_t seed = 1;    ///< default 1; same seed, same data -> same codebook
  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// A set of codewords (rows of `centers`); a vector's symbol is the index of its nearest codeword.
class Codebook {
 public:
  Codebook() = default;
  /// Throws InvalidArgument for an empty or non-finite matrix.
  explicit Codebook(Eigen::MatrixXd centers);

  [[nodiscard]] int size() const { return static_cast<int>(centers_.rows()); }
  [[nodiscard]] int dimension() const { return static_cast<int>(centers_.cols()); }
  [[nodiscard]] const Eigen::MatrixXd& centers() const { return centers_; }

  /// Nearest codeword (squared Euclidean distance, lowest index on ties).
  [[nodiscard]] int quantize(const Eigen::Ref<const Eigen::VectorXd>& vector) const;
  /// One symbol per row.
  [[nodiscard]] Sequence quantize_rows(const Eigen::MatrixXd& rows) const;

  [[nodiscard]] nlohmann::json to_json() const;
  [[nodiscard]] static Codebook from_json(const nlohmann::json& json, const std::string& source);

 private:
  Eigen::MatrixXd centers_;
};

struct CodebookSummary {
  double inertia = 0;  ///< Σ squared distance of the points to their codeword
  int iterations = 0;  ///< Lloyd iterations of the winning attempt
  int attempt = 0;     ///< index of the winning attempt
  int reseeded = 0;    ///< empty clusters moved to the farthest point
};

struct CodebookResult {
  Codebook codebook;
  CodebookSummary summary;
};

/// k-means++ seeding followed by Lloyd iterations over the rows of `data`. When there are fewer
/// distinct rows than codewords, the codebook still has `size` rows (duplicates never win ties).
/// Throws InvalidArgument on invalid options or an empty / non-finite data matrix.
[[nodiscard]] CodebookResult train_codebook(const Eigen::MatrixXd& data,
                                            const CodebookOptions& options = {});

/// The k-means++ seeding alone (for tests and reuse): `size` rows of `data`.
[[nodiscard]] Eigen::MatrixXd kmeans_plus_plus_seed(const Eigen::MatrixXd& data, int size,
                                                    std::uint64_t seed);

}  // namespace onlinesurg::gesture

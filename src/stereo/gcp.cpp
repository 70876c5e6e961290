#include "onlinesurg/stereo/gcp.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <nanoflann.hpp>
#include <numeric>
#include <optional>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {

bool GcpOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(lambda >= 0 && std::isfinite(lambda)))
    return fail(onlinesurg::detail::concat("lambda must be >= 0, got ", lambda));
  if (neighbours < 1 || neighbours > 64)
    return fail(onlinesurg::detail::concat("neighbours must be in [1, 64], got ", neighbours));
  if (!(gamma >= 0 && gamma < 1))
    return fail(onlinesurg::detail::concat("gamma must be in [0, 1), got ", gamma));
  if (!(cluster_radius >= 1e-3 && cluster_radius <= 1e6))
    return fail(
        onlinesurg::detail::concat("cluster_radius must be in [1e-3, 1e6], got ", cluster_radius));
  if (min_cluster_size < 1)
    return fail(
        onlinesurg::detail::concat("min_cluster_size must be >= 1, got ", min_cluster_size));
  if (!(ellipse_sigmas > 0))
    return fail(onlinesurg::detail::concat("ellipse_sigmas must be > 0, got ", ellipse_sigmas));
  return true;
}

namespace {

/// nanoflann adaptor over the GCPs `ids` (all GCPs when `ids` is null).
struct Cloud {
  const std::vector<GroundControlPoint>* points;
  const std::vector<size_t>* ids = nullptr;
  [[nodiscard]] size_t kdtree_get_point_count() const {
    return ids != nullptr ? ids->size() : points->size();
  }
  [[nodiscard]] double kdtree_get_pt(size_t i, size_t dim) const {
    const GroundControlPoint& p = (*points)[ids != nullptr ? (*ids)[i] : i];
    return dim == 0 ? p.x : p.y;
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud,
                                                 2, size_t>;

size_t find(std::vector<size_t>& parent, size_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

/// Squared distance as nanoflann's L2_Simple_Adaptor computes it (same rounding).
double distance2(const GroundControlPoint& a, const GroundControlPoint& b) {
  const double dx = a.x - b.x, dy = a.y - b.y;
  return dx * dx + dy * dy;
}

/// GCPs of one grid cell (side r/2: any two of them are closer than r, so they are connected).
struct Cell {
  std::int64_t cx = 0, cy = 0;
  std::vector<size_t> ids;
  std::unique_ptr<Cloud> cloud;  // for the k-d tree of a large cell
  std::unique_ptr<Tree> tree;
};

/// Cells above this size answer "any GCP within r?" by a k-d tree instead of brute force.
constexpr size_t kCellTreeSize = 64;

/// Whether some GCP of `a` is closer than r (r2 = r²) to some GCP of `b`: brute force over small
/// cells, else the larger cell's k-d tree queried with each GCP of the smaller (near-linear).
bool cells_touch(const std::vector<GroundControlPoint>& gcps, Cell& a, Cell& b, double r2) {
  Cell& big = a.ids.size() >= b.ids.size() ? a : b;
  const Cell& small = &big == &a ? b : a;
  if (big.ids.size() <= kCellTreeSize) {
    for (size_t i : small.ids)
      for (size_t j : big.ids)
        if (distance2(gcps[i], gcps[j]) < r2) return true;
    return false;
  }
  if (!big.tree) {
    big.cloud = std::make_unique<Cloud>(Cloud{&gcps, &big.ids});
    big.tree = std::make_unique<Tree>(2, *big.cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    big.tree->buildIndex();
  }
  size_t nearest = 0;
  double d2 = 0;
  for (size_t i : small.ids) {
    const double q[2] = {gcps[i].x, gcps[i].y};
    if (big.tree->knnSearch(q, 1, &nearest, &d2) == 1 && d2 < r2) return true;
  }
  return false;
}

/// Clusters of (3.59): connected components of "closer than cluster_radius", each a list of GCP
/// indices in ascending order, clusters ordered by their first GCP. Grid of side r/2: a cell's
/// GCPs are one component; cells up to 3 apart (one more than needed, against rounding at cell
/// borders) are joined when any pair of their GCPs is closer than r. O(n log n), also when many
/// GCPs coincide (a radius search per GCP was quadratic there).
std::vector<std::vector<size_t>> cluster_gcps(const std::vector<GroundControlPoint>& gcps,
                                              double radius) {
  const size_t n = gcps.size();
  const double side = radius / 2;
  std::vector<std::pair<std::pair<std::int64_t, std::int64_t>, size_t>> keyed(n);
  for (size_t i = 0; i < n; ++i)
    keyed[i] = {{static_cast<std::int64_t>(std::floor(gcps[i].x / side)),
                 static_cast<std::int64_t>(std::floor(gcps[i].y / side))},
                i};
  std::sort(keyed.begin(), keyed.end());
  std::vector<Cell> cells;
  for (const auto& [key, i] : keyed) {
    if (cells.empty() || cells.back().cx != key.first || cells.back().cy != key.second)
      cells.push_back(Cell{key.first, key.second, {}, nullptr, nullptr});
    cells.back().ids.push_back(i);
  }
  std::vector<size_t> parent(n);
  std::iota(parent.begin(), parent.end(), size_t{0});
  for (const Cell& c : cells)
    for (size_t i : c.ids) parent[find(parent, i)] = find(parent, c.ids.front());
  const auto first_at_or_after = [&](std::int64_t cx, std::int64_t cy) {
    return std::lower_bound(cells.begin(), cells.end(), std::pair{cx, cy},
                            [](const Cell& c, const std::pair<std::int64_t, std::int64_t>& k) {
                              return std::pair{c.cx, c.cy} < k;
                            });
  };
  const double r2 = radius * radius;
  for (Cell& a : cells) {
    // Cells are sorted by (cx, cy): those of one column dx within dy ∈ [-3, 3] are contiguous.
    for (std::int64_t dx = 0; dx <= 3; ++dx) {
      for (auto b = first_at_or_after(a.cx + dx, a.cy + (dx == 0 ? 1 : -3));
           b != cells.end() && b->cx == a.cx + dx && b->cy <= a.cy + 3; ++b) {
        const size_t ra = find(parent, a.ids.front()), rb = find(parent, b->ids.front());
        if (ra != rb && cells_touch(gcps, a, *b, r2)) parent[ra] = rb;
      }
    }
  }
  std::vector<std::vector<size_t>> by_root(n);
  for (size_t i = 0; i < n; ++i) by_root[find(parent, i)].push_back(i);
  std::vector<std::vector<size_t>> clusters;
  for (auto& m : by_root)
    if (!m.empty()) clusters.push_back(std::move(m));
  std::sort(clusters.begin(), clusters.end(),
            [](const auto& x, const auto& y) { return x.front() < y.front(); });
  return clusters;
}

struct Gaussian {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d info = Eigen::Matrix2d::Zero();  // Σ⁻¹
};

/// One Gaussian per cluster of at least min_cluster_size GCPs (3.59, ERRATA: inverse covariance).
std::vector<Gaussian> cluster_gaussians(const std::vector<GroundControlPoint>& gcps,
                                        const GcpOptions& options) {
  std::vector<Gaussian> gaussians;
  for (const auto& m : cluster_gcps(gcps, options.cluster_radius)) {
    if (static_cast<int>(m.size()) < options.min_cluster_size) continue;
    Gaussian g;
    for (size_t i : m) g.mean += Eigen::Vector2d(gcps[i].x, gcps[i].y);
    g.mean /= static_cast<double>(m.size());
    g.cov = Eigen::Matrix2d::Identity() * 0.25;  // half-pixel regularisation
    for (size_t i : m) {
      const Eigen::Vector2d e = Eigen::Vector2d(gcps[i].x, gcps[i].y) - g.mean;
      g.cov += e * e.transpose() / static_cast<double>(m.size());
    }
    g.info = g.cov.inverse();
    gaussians.push_back(g);
  }
  return gaussians;
}

/// Mahalanobis distance beyond the ellipse past which a Gaussian adds exactly 0 to c:
/// exp(-0.5 · 40²) = exp(-800) underflows to 0 in double.
constexpr double kVanishingSigmas = 40.0;
constexpr int kBucketSide = 16;  ///< px, side of the buckets of GaussianGrid

/// For each 16×16-px bucket, the Gaussians (ascending) that can add anything to c inside it, so
/// a pixel visits only those instead of every cluster (which was O(pixels × clusters)).
struct GaussianGrid {
  int columns = 0;
  std::vector<size_t> offsets;  // bucket b: ids[offsets[b] .. offsets[b + 1])
  std::vector<std::uint32_t> ids;

  GaussianGrid(const std::vector<Gaussian>& gaussians, int width, int height, double sigmas) {
    columns = (width + kBucketSide - 1) / kBucketSide;
    const int rows = (height + kBucketSide - 1) / kBucketSide;
    // Bucket range of each Gaussian: the box of its ellipse at sigmas + 40 (|e_x| <= R sqrt(Σxx)).
    std::vector<cv::Rect> boxes;
    const double reach = sigmas + kVanishingSigmas;
    for (const Gaussian& g : gaussians) {
      const double hx = reach * std::sqrt(g.cov(0, 0)) + 1, hy = reach * std::sqrt(g.cov(1, 1)) + 1;
      const auto bucket = [](double v, int limit) {
        return static_cast<int>(std::clamp(std::floor(v / kBucketSide), 0.0, limit - 1.0));
      };
      const bool outside = g.mean.x() + hx < 0 || g.mean.x() - hx > width - 1 ||
                           g.mean.y() + hy < 0 || g.mean.y() - hy > height - 1;
      const int x0 = bucket(g.mean.x() - hx, columns), x1 = bucket(g.mean.x() + hx, columns);
      const int y0 = bucket(g.mean.y() - hy, rows), y1 = bucket(g.mean.y() + hy, rows);
      boxes.push_back(outside ? cv::Rect() : cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1));
    }
    offsets.assign(static_cast<size_t>(columns) * static_cast<size_t>(rows) + 1, 0);
    const auto each_bucket = [&](const cv::Rect& box, auto&& visit) {
      for (int by = box.y; by < box.y + box.height; ++by)
        for (int bx = box.x; bx < box.x + box.width; ++bx)
          visit(static_cast<size_t>(by) * static_cast<size_t>(columns) + static_cast<size_t>(bx));
    };
    for (const cv::Rect& box : boxes) each_bucket(box, [&](size_t b) { ++offsets[b + 1]; });
    for (size_t b = 1; b < offsets.size(); ++b) offsets[b] += offsets[b - 1];
    ids.resize(offsets.back());
    std::vector<size_t> fill(offsets.begin(), offsets.end() - 1);
    for (size_t g = 0; g < boxes.size(); ++g)
      each_bucket(boxes[g], [&](size_t b) { ids[fill[b]++] = static_cast<std::uint32_t>(g); });
  }
};

/// (3.59): inside a cluster ellipse c = 1; outside, the Gaussian restarted at the ellipse.
double cluster_confidence(const std::vector<Gaussian>& gaussians, const GaussianGrid& grid, int x,
                          int y, double sigmas) {
  const size_t b = static_cast<size_t>(y / kBucketSide) * static_cast<size_t>(grid.columns) +
                   static_cast<size_t>(x / kBucketSide);
  double c = 0;
  const Eigen::Vector2d p(x, y);
  for (size_t k = grid.offsets[b]; k < grid.offsets[b + 1]; ++k) {
    const Gaussian& g = gaussians[grid.ids[k]];
    const Eigen::Vector2d e = p - g.mean;
    const double r = std::sqrt(e.dot(g.info * e));
    const double beyond = std::max(0.0, r - sigmas);
    c += std::exp(-0.5 * beyond * beyond);
    if (c >= 1.0) break;
  }
  return std::min(c, 1.0);
}

void check_gcps(const std::vector<GroundControlPoint>& gcps, int width, int height) {
  check_argument(width > 0 && height > 0, "GCP grid must be non-empty, got ", width, "x", height);
  for (size_t i = 0; i < gcps.size(); ++i) {
    const auto& g = gcps[i];
    check_argument(std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(g.disparity) &&
                       g.x >= 0 && g.y >= 0 && g.x <= width - 1 && g.y <= height - 1,
                   "GCP ", i, " (", g.x, ", ", g.y, ", d=", g.disparity,
                   ") is outside the image or not finite");
    check_argument(g.confidence > 0 && g.confidence <= 1, "GCP ", i,
                   " confidence must be in (0, 1], got ", g.confidence);
  }
}

/// GCPs bucketed in square cells of side `side` px (CSR), for the k nearest GCPs of every pixel
/// tile by tile: a tile (one cell's pixels) gathers once the GCPs that can be among the k nearest
/// of any of its pixels, and each pixel then picks its k from those few. Exact: the k-th nearest
/// distance of a pixel p is at most d_k(c) + h, where d_k(c) bounds the k-th distance from the
/// tile centre c (the k-th of the GCPs gathered so far) and h is the tile's half-diagonal, and
/// every GCP within that of the tile is a candidate.
struct Candidate {
  double from_centre;  ///< distance to the tile centre
  uint32_t id;
  double x, y;
};

class TileNeighbours {
 public:
  TileNeighbours(const std::vector<GroundControlPoint>& gcps, int width, int height, size_t k)
      : gcps_(gcps), k_(k) {
    // Tiles about half the GCP spacing for k = 4: smaller tiles have fewer candidates per pixel,
    // larger ones fewer candidate lists (measured on the 4-px pattern grid: side 2 is fastest).
    const double spacing =
        0.45 * std::sqrt(double(width) * height * double(k) / (4.0 * gcps.size()));
    side_ = static_cast<int>(std::clamp(std::lround(spacing), 2L, 64L));
    cols_ = (width + side_ - 1) / side_;
    rows_ = (height + side_ - 1) / side_;
    offsets_.assign(static_cast<size_t>(cols_) * static_cast<size_t>(rows_) + 1, 0);
    for (const GroundControlPoint& g : gcps) ++offsets_[cell_of(g) + 1];
    for (size_t c = 1; c < offsets_.size(); ++c) offsets_[c] += offsets_[c - 1];
    ids_.resize(gcps.size());
    std::vector<uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
    for (size_t i = 0; i < gcps.size(); ++i) ids_[fill[cell_of(gcps[i])]++] = uint32_t(i);
  }
  [[nodiscard]] int side() const { return side_; }
  /// The centre of tile (tx, ty), from which Candidate::from_centre is measured.
  [[nodiscard]] std::pair<double, double> centre(int tx, int ty) const {
    return {tx * side_ + (side_ - 1) / 2.0, ty * side_ + (side_ - 1) / 2.0};
  }

  /// The candidates of the tile of cell (tx, ty), or false when a k-d tree should answer its
  /// pixels instead (GCPs too sparse around it or too dense in it: both only in odd layouts).
  bool candidates(int tx, int ty, std::vector<Candidate>& out) {
    const double x0 = tx * side_, y0 = ty * side_;
    const std::pair<double, double> c = centre(tx, ty);
    const double cx = c.first, cy = c.second;  // (not a structured binding: lambdas capture them)
    const double h = (side_ - 1) * std::sqrt(0.5);
    // The smallest square of cells around the tile holding k GCPs: the k-th of their distances
    // from c bounds d_k(c).
    int ring = 0;
    while (count_in_square(tx, ty, ring) < k_)
      if (++ring > kMaxGatherRing) return false;
    near_.clear();
    each_in_square(tx, ty, ring, [&](uint32_t i) {
      const double dx = gcps_[i].x - cx, dy = gcps_[i].y - cy;
      near_.push_back(dx * dx + dy * dy);
    });
    std::nth_element(near_.begin(), near_.begin() + static_cast<long>(k_ - 1), near_.end());
    const double reach = (std::sqrt(near_[k_ - 1]) + h) * (1 + 1e-9) + 1e-9;
    const int last_ring = static_cast<int>(reach / side_) + 1;
    if (last_ring > 2 * kMaxGatherRing ||
        count_in_square(tx, ty, last_ring) > 4 * (kMaxCandidates + k_))
      return false;
    const double x1 = x0 + side_ - 1, y1 = y0 + side_ - 1;
    out.clear();
    each_in_square(tx, ty, last_ring, [&](uint32_t i) {
      const double dx = std::max({x0 - gcps_[i].x, 0.0, gcps_[i].x - x1});
      const double dy = std::max({y0 - gcps_[i].y, 0.0, gcps_[i].y - y1});
      if (dx * dx + dy * dy > reach * reach) return;
      const double ex = gcps_[i].x - cx, ey = gcps_[i].y - cy;
      out.push_back({std::sqrt(ex * ex + ey * ey), i, gcps_[i].x, gcps_[i].y});
    });
    std::sort(out.begin(), out.end(),
              [](const Candidate& a, const Candidate& b) { return a.from_centre < b.from_centre; });
    if (out.size() > kMaxCandidates + k_) return false;
    return true;
  }

 private:
  static constexpr int kMaxGatherRing = 12;
  static constexpr size_t kMaxCandidates = 192;

  [[nodiscard]] size_t cell_of(const GroundControlPoint& g) const {
    const int cx = std::min(static_cast<int>(g.x / side_), cols_ - 1);
    const int cy = std::min(static_cast<int>(g.y / side_), rows_ - 1);
    return static_cast<size_t>(cy) * static_cast<size_t>(cols_) + static_cast<size_t>(cx);
  }
  /// The ids_ range of the cells (x0..x1, y) of one row: contiguous, cells are row-major.
  [[nodiscard]] std::pair<uint32_t, uint32_t> row_range(int tx, int y, int ring) const {
    const size_t row = static_cast<size_t>(y) * static_cast<size_t>(cols_);
    const int x0 = std::max(0, tx - ring), x1 = std::min(cols_ - 1, tx + ring);
    return {offsets_[row + static_cast<size_t>(x0)], offsets_[row + static_cast<size_t>(x1) + 1]};
  }
  /// GCPs in the cells at Chebyshev distance <= ring from (tx, ty).
  [[nodiscard]] size_t count_in_square(int tx, int ty, int ring) const {
    size_t n = 0;
    for (int y = std::max(0, ty - ring); y <= std::min(rows_ - 1, ty + ring); ++y) {
      const auto [b, e] = row_range(tx, y, ring);
      n += e - b;
    }
    return n;
  }
  template <typename Visit>
  void each_in_square(int tx, int ty, int ring, Visit&& visit) const {
    for (int y = std::max(0, ty - ring); y <= std::min(rows_ - 1, ty + ring); ++y) {
      const auto [b, e] = row_range(tx, y, ring);
      for (uint32_t k = b; k < e; ++k) visit(ids_[k]);
    }
  }

  const std::vector<GroundControlPoint>& gcps_;
  size_t k_;
  int side_ = 2, cols_ = 0, rows_ = 0;
  std::vector<uint32_t> offsets_, ids_;
  std::vector<double> near_;
};

/// The k nearest of `candidates` (sorted by distance to the tile centre c) to p = (x, y) by
/// (squared distance, index), ascending, as the k-d tree returns them (its order among exactly
/// equal distances may differ). Stops at the first candidate q with |qc| - |pc| above the k-th
/// distance (with a margin for rounding): by the triangle inequality, it and all after it are
/// farther.
size_t nearest_of(const std::vector<Candidate>& candidates, double cx, double cy, int x, int y,
                  size_t k, size_t* idx, double* dist2) {
  const double pc = std::hypot(x - cx, y - cy) * (1 + 1e-9) + 1e-9;
  double limit = std::numeric_limits<double>::infinity();
  size_t found = 0;
  for (const Candidate& q : candidates) {
    if (q.from_centre > limit) break;
    const double dx = x - q.x, dy = y - q.y;
    const double d = dx * dx + dy * dy;
    const size_t i = q.id;
    if (found == k && !(d < dist2[k - 1] || (d == dist2[k - 1] && i < idx[k - 1]))) continue;
    size_t j = found < k ? found++ : k - 1;
    for (; j > 0 && (d < dist2[j - 1] || (d == dist2[j - 1] && i < idx[j - 1])); --j) {
      dist2[j] = dist2[j - 1];
      idx[j] = idx[j - 1];
    }
    dist2[j] = d;
    idx[j] = i;
    if (found == k) limit = std::sqrt(dist2[k - 1]) * (1 + 1e-9) + 1e-9 + pc;
  }
  return found;
}

/// The dense prior, the k nearest GCPs of each pixel from TileNeighbours (`tiles`) or from a k-d
/// tree query per pixel (the implementation before, kept as the reference).
GcpPrior propagate(const std::vector<GroundControlPoint>& gcps, int width, int height,
                   const GcpOptions& options, bool tiles) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("GcpOptions: " + why);
  check_gcps(gcps, width, height);
  GcpPrior prior;
  prior.disparity =
      cv::Mat(height, width, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  prior.confidence = cv::Mat(height, width, CV_32FC1, cv::Scalar(0.0f));
  if (gcps.empty()) return prior;

  Cloud cloud{&gcps};
  std::optional<Tree> tree;  // built when first needed
  const std::vector<Gaussian> gaussians = cluster_gaussians(gcps, options);
  prior.clusters = static_cast<int>(gaussians.size());
  const GaussianGrid grid(gaussians, width, height, options.ellipse_sigmas);

  const size_t k = std::min<size_t>(static_cast<size_t>(options.neighbours), gcps.size());
  std::vector<size_t> idx(k);
  std::vector<double> dist2(k);
  auto pixel = [&](int x, int y, size_t found) {
    double num = 0, den = 0, conf = 0;
    for (size_t i = 0; i < found; ++i) {
      const double wq = 1.0 / (1.0 + dist2[i] * dist2[i]);  // (3.58): 1 / (1 + (‖p-q‖²)²)
      num += wq * gcps[idx[i]].disparity;
      den += wq;
      conf += wq * gcps[idx[i]].confidence;
    }
    prior.disparity.at<float>(y, x) = static_cast<float>(num / den);  // (3.57)
    const double c = cluster_confidence(gaussians, grid, x, y, options.ellipse_sigmas);
    prior.confidence.at<float>(y, x) = static_cast<float>(c * (conf / den));
  };
  auto by_tree = [&](int x, int y) {
    if (!tree) {
      tree.emplace(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
      tree->buildIndex();
    }
    const double q[2] = {static_cast<double>(x), static_cast<double>(y)};
    pixel(x, y, tree->knnSearch(q, k, idx.data(), dist2.data()));
  };
  if (!tiles) {
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) by_tree(x, y);
    return prior;
  }
  TileNeighbours neighbours(gcps, width, height, k);
  const int s = neighbours.side();
  std::vector<Candidate> candidates;
  for (int ty = 0; ty * s < height; ++ty) {
    for (int tx = 0; tx * s < width; ++tx) {
      const bool ok = neighbours.candidates(tx, ty, candidates);
      const auto [cx, cy] = neighbours.centre(tx, ty);
      for (int y = ty * s; y < std::min(height, (ty + 1) * s); ++y)
        for (int x = tx * s; x < std::min(width, (tx + 1) * s); ++x)
          if (ok)
            pixel(x, y, nearest_of(candidates, cx, cy, x, y, k, idx.data(), dist2.data()));
          else
            by_tree(x, y);
    }
  }
  return prior;
}

}  // namespace

GcpPrior propagate_gcps(const std::vector<GroundControlPoint>& gcps, int width, int height,
                        const GcpOptions& options) {
  return propagate(gcps, width, height, options, true);
}

GcpPrior detail::propagate_gcps_reference(const std::vector<GroundControlPoint>& gcps, int width,
                                          int height, const GcpOptions& options) {
  return propagate(gcps, width, height, options, false);
}

double gcp_energy(double d, double prior, double confidence, double gamma, int labels) {
  if (confidence > gamma && std::isfinite(prior)) {
    const double e = d - prior;
    return std::log1p(confidence * confidence * e * e);  // (3.62), ERRATA
  }
  // (3.61) low-confidence branch: Φ_s(d_min, d_max, 1) / |L|, constant over labels.
  const double range = labels - 1.0;
  return std::log1p(range * range) / labels;
}

namespace {

/// round(λ ψ_gcp) of (3.62) without a logarithm per entry: for x = c² (d - d̃)² >= 0,
/// lround(λ log1p(x)) >= k  ⇔  x >= expm1((k - ½) / λ), so the rounded energy is the number of
/// thresholds T_k = expm1((k - ½) / λ) at or below x (equal to the direct lround except where
/// λ log1p(x) lies within rounding of a half integer: then at most 1 cost unit apart). Values
/// above kMaxUnaryCost need no threshold: the sum is clamped there anyway.
struct RoundedStudentT {
  std::vector<double> thresholds;

  RoundedStudentT(double lambda, double max_x) {
    if (!(lambda > 0)) return;
    for (int k = 1; k <= kMaxUnaryCost + 1; ++k) {
      const double t = std::expm1((k - 0.5) / lambda);
      thresholds.push_back(t);
      if (t > max_x) break;
    }
  }
  /// Adds the rounded energies to the labels [from, to) walked in order of growing |d - d̃|
  /// (step ±1), clamping each sum to [0, kMaxUnaryCost].
  void add_walk(int16_t* cost, int from, int to, int step, double prior, double c2) const {
    size_t k = 0;
    for (int d = from; d != to; d += step) {
      const double e = d - prior;
      const double x = c2 * e * e;
      while (k < thresholds.size() && x >= thresholds[k]) ++k;
      cost[d] = static_cast<int16_t>(std::min<long>(cost[d] + static_cast<long>(k), kMaxUnaryCost));
    }
  }
};

/// The largest x = c² (d - d̃)² of the applied (c > γ) pixels over labels [0, L), with margin.
double largest_argument(const GcpPrior& prior, int labels, double gamma) {
  double largest = 0;
  for (int y = 0; y < prior.disparity.rows; ++y) {
    const float* gd = prior.disparity.ptr<float>(y);
    const float* gc = prior.confidence.ptr<float>(y);
    for (int x = 0; x < prior.disparity.cols; ++x) {
      if (!(gc[x] > gamma && std::isfinite(gd[x]))) continue;
      const double e = std::max(std::abs(double{gd[x]}), std::abs(labels - 1.0 - gd[x]));
      largest = std::max(largest, double{gc[x]} * gc[x] * e * e);
    }
  }
  return largest * 1.0001 + 1;
}

}  // namespace

void add_gcp_energy(CostVolume& volume, const GcpPrior& prior, const GcpOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("GcpOptions: " + why);
  check_argument(prior.disparity.type() == CV_32FC1 && prior.confidence.type() == CV_32FC1 &&
                     prior.disparity.cols == volume.width &&
                     prior.disparity.rows == volume.height &&
                     prior.confidence.size() == prior.disparity.size(),
                 "GCP prior must be CV_32FC1 maps of the volume's size");
  const int L = volume.labels;
  // (3.61) low-confidence branch: one constant for every label.
  const long flat = std::lround(options.lambda * gcp_energy(0, 0, 0, 1, L));
  const int flat_cost = static_cast<int>(std::min<long>(flat, kMaxUnaryCost));  // same clamp
  const RoundedStudentT rounded(options.lambda, largest_argument(prior, L, options.gamma));
  for (int y = 0; y < volume.height; ++y) {
    const float* gd = prior.disparity.ptr<float>(y);
    const float* gc = prior.confidence.ptr<float>(y);
    for (int x = 0; x < volume.width; ++x) {
      const double g = gd[x], c = gc[x];
      int16_t* cost = &volume.at(x, y, 0);
      if (!(c > options.gamma && std::isfinite(g))) {
        // int, not long: the compiler vectorises this loop (the common branch without clusters).
        for (int d = 0; d < L; ++d)
          cost[d] = static_cast<int16_t>(std::clamp(cost[d] + flat_cost, 0, kMaxUnaryCost));
        continue;
      }
      // Labels at and above d̃ upwards, those below it downwards: |d - d̃| grows along each walk.
      const int split = static_cast<int>(std::clamp(std::ceil(g), 0.0, static_cast<double>(L)));
      rounded.add_walk(cost, split, L, 1, g, c * c);
      rounded.add_walk(cost, split - 1, -1, -1, g, c * c);
    }
  }
}

namespace detail {
void add_gcp_energy_reference(CostVolume& volume, const GcpPrior& prior,
                              const GcpOptions& options) {
  const int L = volume.labels;
  for (int y = 0; y < volume.height; ++y) {
    for (int x = 0; x < volume.width; ++x) {
      const double g = prior.disparity.at<float>(y, x), c = prior.confidence.at<float>(y, x);
      int16_t* cost = &volume.at(x, y, 0);
      for (int d = 0; d < L; ++d) {
        const long v =
            cost[d] + std::lround(options.lambda * gcp_energy(d, g, c, options.gamma, L));
        cost[d] = static_cast<int16_t>(std::clamp<long>(v, 0, kMaxUnaryCost));
      }
    }
  }
}
}  // namespace detail

}  // namespace onlinesurg::stereo

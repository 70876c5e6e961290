#include "onlinesurg/stereo/gcp.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <numeric>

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
  if (!(cluster_radius > 0))
    return fail(onlinesurg::detail::concat("cluster_radius must be > 0, got ", cluster_radius));
  if (min_cluster_size < 1)
    return fail(
        onlinesurg::detail::concat("min_cluster_size must be >= 1, got ", min_cluster_size));
  if (!(ellipse_sigmas > 0))
    return fail(onlinesurg::detail::concat("ellipse_sigmas must be > 0, got ", ellipse_sigmas));
  return true;
}

namespace {

struct Cloud {
  const std::vector<GroundControlPoint>* points;
  [[nodiscard]] size_t kdtree_get_point_count() const { return points->size(); }
  [[nodiscard]] double kdtree_get_pt(size_t i, size_t dim) const {
    return dim == 0 ? (*points)[i].x : (*points)[i].y;
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud,
                                                 2, size_t>;

int find(std::vector<int>& parent, int i) {
  while (parent[static_cast<size_t>(i)] != i) {
    parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
    i = parent[static_cast<size_t>(i)];
  }
  return i;
}

}  // namespace

GcpPrior propagate_gcps(const std::vector<GroundControlPoint>& gcps, int width, int height,
                        const GcpOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("GcpOptions: " + why);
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
  GcpPrior prior;
  prior.disparity =
      cv::Mat(height, width, CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  prior.confidence = cv::Mat(height, width, CV_32FC1, cv::Scalar(0.0f));
  if (gcps.empty()) return prior;

  Cloud cloud{&gcps};
  Tree tree(2, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();

  // Clusters: GCPs within cluster_radius are connected (union-find over radius queries).
  const size_t n = gcps.size();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::pair<size_t, double>> hits;
  for (size_t i = 0; i < n; ++i) {
    const double q[2] = {gcps[i].x, gcps[i].y};
    tree.radiusSearch(q, options.cluster_radius * options.cluster_radius, hits,
                      nanoflann::SearchParams(32, 0, false));
    for (const auto& [j, d2] : hits)
      parent[static_cast<size_t>(find(parent, static_cast<int>(i)))] =
          find(parent, static_cast<int>(j));
  }
  struct Gaussian {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d info = Eigen::Matrix2d::Zero();  // Σ⁻¹
  };
  std::vector<std::vector<size_t>> members(n);
  for (size_t i = 0; i < n; ++i)
    members[static_cast<size_t>(find(parent, static_cast<int>(i)))].push_back(i);
  std::vector<Gaussian> gaussians;
  for (const auto& m : members) {
    if (static_cast<int>(m.size()) < options.min_cluster_size) continue;
    Gaussian g;
    for (size_t i : m) g.mean += Eigen::Vector2d(gcps[i].x, gcps[i].y);
    g.mean /= static_cast<double>(m.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 0.25;  // half-pixel regularisation
    for (size_t i : m) {
      const Eigen::Vector2d e = Eigen::Vector2d(gcps[i].x, gcps[i].y) - g.mean;
      cov += e * e.transpose() / static_cast<double>(m.size());
    }
    g.info = cov.inverse();
    gaussians.push_back(g);
  }
  prior.clusters = static_cast<int>(gaussians.size());

  const size_t k = std::min<size_t>(static_cast<size_t>(options.neighbours), n);
  std::vector<size_t> idx(k);
  std::vector<double> dist2(k);
  for (int y = 0; y < height; ++y) {
    float* gd = prior.disparity.ptr<float>(y);
    float* gc = prior.confidence.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      const double q[2] = {static_cast<double>(x), static_cast<double>(y)};
      const size_t found = tree.knnSearch(q, k, idx.data(), dist2.data());
      double num = 0, den = 0, conf = 0;
      for (size_t i = 0; i < found; ++i) {
        const double wq = 1.0 / (1.0 + dist2[i] * dist2[i]);  // (3.58): 1 / (1 + (‖p-q‖²)²)
        num += wq * gcps[idx[i]].disparity;
        den += wq;
        conf += wq * gcps[idx[i]].confidence;
      }
      gd[x] = static_cast<float>(num / den);  // (3.57)
      // (3.59): inside a cluster ellipse c = 1; outside, the Gaussian restarted at the ellipse.
      double c = 0;
      const Eigen::Vector2d p(x, y);
      for (const auto& g : gaussians) {
        const Eigen::Vector2d e = p - g.mean;
        const double r = std::sqrt(e.dot(g.info * e));
        const double beyond = std::max(0.0, r - options.ellipse_sigmas);
        c += std::exp(-0.5 * beyond * beyond);
        if (c >= 1.0) break;
      }
      gc[x] = static_cast<float>(std::min(c, 1.0) * (conf / den));
    }
  }
  return prior;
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

void add_gcp_energy(CostVolume& volume, const GcpPrior& prior, const GcpOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InvalidArgument("GcpOptions: " + why);
  check_argument(prior.disparity.type() == CV_32FC1 && prior.confidence.type() == CV_32FC1 &&
                     prior.disparity.cols == volume.width &&
                     prior.disparity.rows == volume.height &&
                     prior.confidence.size() == prior.disparity.size(),
                 "GCP prior must be CV_32FC1 maps of the volume's size");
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

}  // namespace onlinesurg::stereo

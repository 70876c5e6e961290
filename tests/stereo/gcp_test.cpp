#include "onlinesurg/stereo/gcp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <numeric>
#include <random>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::stereo {
namespace {

/// Brute-force (3.57)-(3.59): O(n²) clustering, every GCP per pixel, every Gaussian per pixel.
GcpPrior brute_force_prior(const std::vector<GroundControlPoint>& g, int w, int h,
                           const GcpOptions& o) {
  const size_t n = g.size();
  std::vector<size_t> label(n);
  std::iota(label.begin(), label.end(), size_t{0});
  const double r2 = o.cluster_radius * o.cluster_radius;
  for (bool changed = true; changed;) {  // label propagation until stable
    changed = false;
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) {
        const double dx = g[i].x - g[j].x, dy = g[i].y - g[j].y;
        if (dx * dx + dy * dy < r2 && label[j] < label[i]) {
          label[i] = label[j];
          changed = true;
        }
      }
    }
  }
  std::vector<Eigen::Vector2d> means;
  std::vector<Eigen::Matrix2d> infos;
  for (size_t c = 0; c < n; ++c) {
    std::vector<size_t> m;
    for (size_t i = 0; i < n; ++i)
      if (label[i] == c) m.push_back(i);
    if (m.empty() || static_cast<int>(m.size()) < o.min_cluster_size) continue;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (size_t i : m) mean += Eigen::Vector2d(g[i].x, g[i].y);
    mean /= static_cast<double>(m.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Identity() * 0.25;
    for (size_t i : m) {
      const Eigen::Vector2d e = Eigen::Vector2d(g[i].x, g[i].y) - mean;
      cov += e * e.transpose() / static_cast<double>(m.size());
    }
    means.push_back(mean);
    infos.push_back(cov.inverse());
  }
  GcpPrior p;
  p.clusters = static_cast<int>(means.size());
  p.disparity = cv::Mat(h, w, CV_32FC1);
  p.confidence = cv::Mat(h, w, CV_32FC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::vector<std::pair<double, size_t>> d(n);
      for (size_t i = 0; i < n; ++i) {
        const double dx = g[i].x - x, dy = g[i].y - y;
        d[i] = {dx * dx + dy * dy, i};
      }
      const size_t k = std::min<size_t>(static_cast<size_t>(o.neighbours), n);
      std::partial_sort(d.begin(), d.begin() + static_cast<long>(k), d.end());
      double num = 0, den = 0, conf = 0;
      for (size_t i = 0; i < k; ++i) {
        const double wq = 1.0 / (1.0 + d[i].first * d[i].first);
        num += wq * g[d[i].second].disparity;
        den += wq;
        conf += wq * g[d[i].second].confidence;
      }
      double c = 0;
      for (size_t q = 0; q < means.size(); ++q) {
        const Eigen::Vector2d e = Eigen::Vector2d(x, y) - means[q];
        const double beyond = std::max(0.0, std::sqrt(e.dot(infos[q] * e)) - o.ellipse_sigmas);
        c += std::exp(-0.5 * beyond * beyond);
      }
      p.disparity.at<float>(y, x) = static_cast<float>(num / den);
      p.confidence.at<float>(y, x) = static_cast<float>(std::min(c, 1.0) * conf / den);
    }
  }
  return p;
}

/// Clumps of GCPs around random centres (chains, pairs, singles) plus scattered ones.
std::vector<GroundControlPoint> clumped_gcps(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(0, w - 1), uy(0, h - 1), ud(0, 15), uc(0.2, 1);
  std::normal_distribution<double> spread(0, 2.0);
  std::vector<GroundControlPoint> g;
  for (int c = 0; c < 25; ++c) {
    const double cx = ux(rng), cy = uy(rng);
    const int size = 1 + c % 9;
    for (int i = 0; i < size;) {  // redrawn when outside (clamping would make exact ties)
      const double x = cx + spread(rng), y = cy + spread(rng);
      if (x < 0 || y < 0 || x > w - 1 || y > h - 1) continue;
      g.push_back({x, y, ud(rng), uc(rng)});
      ++i;
    }
  }
  for (int i = 0; i < 40; ++i) g.push_back({ux(rng), uy(rng), ud(rng), uc(rng)});
  return g;
}

TEST(GcpPrior, MatchesBruteForceOnClumpedGcps) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const std::vector<GroundControlPoint> g = clumped_gcps(70, 45, seed);
    for (const double radius : {1.0, 3.0, 7.0}) {
      GcpOptions o;
      o.cluster_radius = radius;
      const GcpPrior fast = propagate_gcps(g, 70, 45, o);
      const GcpPrior slow = brute_force_prior(g, 70, 45, o);
      ASSERT_EQ(fast.clusters, slow.clusters) << "seed " << seed << " radius " << radius;
      EXPECT_LT(cv::norm(fast.disparity, slow.disparity, cv::NORM_INF), 1e-4);
      EXPECT_LT(cv::norm(fast.confidence, slow.confidence, cv::NORM_INF), 1e-5);
    }
  }
}

/// GCPs as the pattern decoder gives them: one per cell of a jittered `step`-px grid.
std::vector<GroundControlPoint> grid_gcps(int w, int h, double step, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> j(-jitter, jitter), ud(0, 15), uc(0.2, 1);
  std::vector<GroundControlPoint> g;
  for (double y = 1 + jitter; y < h - 1 - jitter; y += step)
    for (double x = 1 + jitter; x < w - 1 - jitter; x += step)
      g.push_back({x + j(rng), y + j(rng), ud(rng), uc(rng)});
  return g;
}

TEST(GcpPrior, TiledNeighboursEqualTheKdTreeReference) {
  const int w = 97, h = 61;  // not a multiple of any tile side
  const std::vector<std::vector<GroundControlPoint>> layouts = {
      grid_gcps(w, h, 4, 0.5, 1),
      grid_gcps(w, h, 9, 2.0, 2),
      clumped_gcps(w, h, 3),
      {{3.5, 4.25, 7, 1}, {90, 50, 2, 0.5}, {40.5, 20, 11, 1}},  // fewer GCPs than k
      {{0, 0, 3, 1}, {96, 60, 9, 1}, {96, 0, 1, 1}, {0, 60, 5, 1}, {48, 30, 8, 1}}};
  for (size_t l = 0; l < layouts.size(); ++l) {
    for (const int k : {1, 4, 9}) {
      GcpOptions o;
      o.neighbours = k;
      const GcpPrior tiled = propagate_gcps(layouts[l], w, h, o);
      const GcpPrior reference = detail::propagate_gcps_reference(layouts[l], w, h, o);
      EXPECT_EQ(tiled.clusters, reference.clusters);
      // Same neighbours, same summation order: equal up to the float rounding of the output.
      EXPECT_LE(cv::norm(tiled.disparity, reference.disparity, cv::NORM_INF), 1e-5)
          << "layout " << l << " k " << k;
      EXPECT_LE(cv::norm(tiled.confidence, reference.confidence, cv::NORM_INF), 1e-6)
          << "layout " << l << " k " << k;
    }
  }
}

TEST(GcpPrior, TiledNeighboursBreakDistanceTiesByIndexAsBruteForce) {
  // GCPs on integer positions 3 px apart: most pixels have equidistant GCPs at the k-th place,
  // where the k-d tree's choice is its traversal order; the tiled search takes the lower index.
  std::vector<GroundControlPoint> g = grid_gcps(40, 31, 3, 0, 5);
  for (const int k : {2, 4, 5}) {
    GcpOptions o;
    o.neighbours = k;
    const GcpPrior tiled = propagate_gcps(g, 40, 31, o);
    const GcpPrior slow = brute_force_prior(g, 40, 31, o);
    EXPECT_LT(cv::norm(tiled.disparity, slow.disparity, cv::NORM_INF), 1e-4) << "k " << k;
    EXPECT_LT(cv::norm(tiled.confidence, slow.confidence, cv::NORM_INF), 1e-5) << "k " << k;
  }
}

/// CPU seconds of propagate_gcps (not wall time: the machine may be busy with other jobs).
double seconds_to_propagate(const std::vector<GroundControlPoint>& g, int w, int h) {
  const std::clock_t start = std::clock();
  const GcpPrior p = propagate_gcps(g, w, h, {});
  EXPECT_GT(p.clusters, 0);
  return static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
}

TEST(GcpPrior, CoincidentGcpsClusterInNearLinearTime) {
  // 500k GCPs (the 6.5 MB CSV) on 30 sub-pixel spots: a radius search per GCP visited
  // ~17k neighbours each (8·10⁹ steps, minutes); the grid clustering is near-linear.
  std::vector<GroundControlPoint> g;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(0, 0.5);
  for (int i = 0; i < 500'000; ++i) {
    const int spot = i % 30;
    g.push_back({10.0 + 7 * spot + jitter(rng), 100 + jitter(rng), 5.0, 1.0});
  }
  EXPECT_LT(seconds_to_propagate(g, 250, 250), 20.0);
}

TEST(GcpPrior, ManyClustersCostPerPixelIndependentOfTheirCount) {
  // 10,000 clusters of 3 GCPs 5 px apart on 500×500 px: every pixel visited every cluster's
  // Gaussian (2.5·10⁹ evaluations); now only those within reach of its 16-px bucket.
  std::vector<GroundControlPoint> g;
  for (int y = 2; y < 500; y += 5)
    for (int x = 2; x < 500; x += 5)
      for (int i = 0; i < 3; ++i) g.push_back({x + 0.3 * i, double(y), 4.0, 1.0});
  EXPECT_LT(seconds_to_propagate(g, 500, 500), 20.0);
}

TEST(GcpPrior, RejectsClusterRadiusOutsideItsRange) {
  std::string why;
  EXPECT_FALSE((GcpOptions{.cluster_radius = 1e-300}).is_valid(&why));
  EXPECT_NE(why.find("cluster_radius"), std::string::npos);
  EXPECT_FALSE((GcpOptions{.cluster_radius = 1e300}).is_valid(&why));
  EXPECT_TRUE((GcpOptions{.cluster_radius = 3.0}).is_valid(&why));
}

TEST(Gcp, PropagationAndConfidence) {
  std::vector<GroundControlPoint> g;
  for (int y = 10; y < 16; ++y)
    for (int x = 10; x < 16; ++x) g.push_back({double(x), double(y), 7.0, 1.0});
  g.push_back({40, 5, 2.0, 1.0});  // an isolated GCP: too small a cluster for a Gaussian
  const GcpPrior p = propagate_gcps(g, 50, 30, {});
  EXPECT_EQ(p.clusters, 1);
  EXPECT_NEAR(p.disparity.at<float>(12, 12), 7.0, 1e-6);  // all k nearest are 7
  EXPECT_NEAR(p.disparity.at<float>(5, 40), 2.0, 1e-3);   // its own GCP dominates (w = 1 vs ~0)
  EXPECT_FLOAT_EQ(p.confidence.at<float>(12, 12), 1.0f);  // inside the ellipse
  EXPECT_LT(p.confidence.at<float>(28, 48), 0.05f);       // far outside
  EXPECT_GT(p.confidence.at<float>(12, 19), p.confidence.at<float>(12, 25));  // decays
  // (3.62): log(1 + c² e²); (3.61) low confidence: a constant.
  EXPECT_NEAR(gcp_energy(5, 3, 0.5, 0.1, 16), std::log(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(gcp_energy(0, 3, 0.05, 0.1, 16), gcp_energy(9, 3, 0.05, 0.1, 16));
  EXPECT_THROW((void)propagate_gcps({{60, 5, 1, 1}}, 50, 30, {}), InvalidArgument);
  EXPECT_THROW((void)propagate_gcps({{5, 5, NAN, 1}}, 50, 30, {}), InvalidArgument);
}

}  // namespace
}  // namespace onlinesurg::stereo

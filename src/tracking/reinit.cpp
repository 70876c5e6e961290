#include "onlinesurg/tracking/reinit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::tracking {

bool OctreeOptions::is_valid(std::string* why) const {
  if (!min_mm.allFinite() || !max_mm.allFinite() || !(max_mm.array() > min_mm.array()).all()) {
    return invalid(why, "max_mm must exceed min_mm in every coordinate");
  }
  if (depth < 1 || depth > 16) return invalid(why, "depth must be in [1, 16]");
  if (!(recall_radius_mm > 0.0)) return invalid(why, "recall_radius_mm must be > 0");
  if (reserved_nodes < 1 || reserved_nodes > (1 << 24))
    return invalid(why, "reserved_nodes must be in [1, 2^24]");
  return true;
}

CorrectionOctree::CorrectionOctree(const OctreeOptions& options) : options_(options) {
  check_options(options_, "OctreeOptions");
  nodes_.reserve(static_cast<std::size_t>(options_.reserved_nodes));
  clear();
}

void CorrectionOctree::clear() {
  nodes_.clear();
  Node root;
  root.child.fill(-1);
  nodes_.push_back(root);
  leaf_count_ = 0;
}

bool CorrectionOctree::insert(const Eigen::Vector3d& p, const Eigen::Vector3d& correction) {
  if (!p.allFinite() || !correction.allFinite()) return false;
  if ((p.array() < options_.min_mm.array()).any() || (p.array() > options_.max_mm.array()).any())
    return false;
  Eigen::Vector3d lo = options_.min_mm, hi = options_.max_mm;
  int node = 0;
  for (int level = 0; level < options_.depth; ++level) {
    const Eigen::Vector3d mid = 0.5 * (lo + hi);
    int octant = 0;
    for (int k = 0; k < 3; ++k) {
      if (p[k] >= mid[k]) {
        octant |= 1 << k;
        lo[k] = mid[k];
      } else {
        hi[k] = mid[k];
      }
    }
    int next = nodes_[static_cast<std::size_t>(node)].child[static_cast<std::size_t>(octant)];
    if (next < 0) {
      Node child;
      child.child.fill(-1);
      nodes_.push_back(child);
      next = static_cast<int>(nodes_.size()) - 1;
      nodes_[static_cast<std::size_t>(node)].child[static_cast<std::size_t>(octant)] = next;
      if (level + 1 == options_.depth) ++leaf_count_;
    }
    node = next;
  }
  Node& leaf = nodes_[static_cast<std::size_t>(node)];
  leaf.position_sum += p;
  leaf.correction_sum += correction;
  ++leaf.count;
  return true;
}

void CorrectionOctree::search(int node, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                              int level, const Eigen::Vector3d& q, double& best,
                              int& best_node) const {
  // Distance from the query to the node's box prunes whole subtrees.
  const Eigen::Vector3d clamped = q.cwiseMax(lo).cwiseMin(hi);
  if ((clamped - q).norm() > best) return;
  const Node& n = nodes_[static_cast<std::size_t>(node)];
  if (level == options_.depth) {
    if (n.count == 0) return;
    const double d = (n.position_sum / n.count - q).norm();
    if (d <= best) {
      best = d;
      best_node = node;
    }
    return;
  }
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  for (int octant = 0; octant < 8; ++octant) {
    const int c = n.child[static_cast<std::size_t>(octant)];
    if (c < 0) continue;
    Eigen::Vector3d clo = lo, chi = hi;
    for (int k = 0; k < 3; ++k) {
      if (octant & (1 << k)) {
        clo[k] = mid[k];
      } else {
        chi[k] = mid[k];
      }
    }
    search(c, clo, chi, level + 1, q, best, best_node);
  }
}

std::optional<OctreeRecall> CorrectionOctree::recall(const Eigen::Vector3d& q) const {
  if (!q.allFinite() || leaf_count_ == 0) return std::nullopt;
  double best = options_.recall_radius_mm;
  int best_node = -1;
  search(0, options_.min_mm, options_.max_mm, 0, q, best, best_node);
  if (best_node < 0) return std::nullopt;
  const Node& n = nodes_[static_cast<std::size_t>(best_node)];
  OctreeRecall out;
  out.correction = n.correction_sum / n.count;
  out.position_mm = n.position_sum / n.count;
  out.distance_mm = best;
  out.samples = n.count;
  return out;
}

std::vector<OctreeRecall> CorrectionOctree::leaves() const {
  // Leaves are the nodes with data (only leaves receive data).
  std::vector<OctreeRecall> out;
  for (const Node& n : nodes_) {
    if (n.count == 0) continue;
    OctreeRecall r;
    r.correction = n.correction_sum / n.count;
    r.position_mm = n.position_sum / n.count;
    r.samples = n.count;
    out.push_back(r);
  }
  return out;
}

bool GlobalSearchOptions::is_valid(std::string* why) const {
  if (downsample < 1 || downsample > 16) return invalid(why, "downsample must be in [1, 16]");
  if (red_hue_low < 0 || red_hue_high > 180 || red_hue_low >= red_hue_high)
    return invalid(why, "need 0 <= red_hue_low < red_hue_high <= 180");
  if (min_saturation < 0 || min_saturation > 255 || min_value < 0 || min_value > 255)
    return invalid(why, "min_saturation and min_value must be in [0, 255]");
  if (!(relative_saturation >= 0.0 && relative_saturation <= 1.0))
    return invalid(why, "relative_saturation must be in [0, 1]");
  if (!(min_area_px > 0.0)) return invalid(why, "min_area_px must be > 0");
  if (!(min_elongation >= 1.0)) return invalid(why, "min_elongation must be >= 1");
  return true;
}

namespace {

bool red_hue(const cv::Vec3b& hsv, const GlobalSearchOptions& options) {
  return (hsv[0] <= options.red_hue_low || hsv[0] >= options.red_hue_high) &&
         hsv[2] >= options.min_value;
}

/// The saturation a reddish pixel needs: min_saturation, or relative_saturation × the median S of
/// the red-hue pixels when that is lower (a hazy frame); min_saturation when under a quarter of
/// the frame has a red hue (no tissue to compare with).
int saturation_bound(const cv::Mat& hsv, const GlobalSearchOptions& options) {
  if (!(options.relative_saturation > 0.0)) return options.min_saturation;
  int histogram[256] = {};
  int count = 0;
  for (int y = 0; y < hsv.rows; ++y) {
    const auto* p = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      if (!red_hue(p[x], options)) continue;
      ++histogram[p[x][1]];
      ++count;
    }
  }
  if (4 * count < static_cast<int>(hsv.total())) return options.min_saturation;
  int median = 0;
  for (int seen = 0; median < 256; ++median) {
    seen += histogram[median];
    if (2 * seen >= count) break;
  }
  const int relative = static_cast<int>(std::lround(options.relative_saturation * median));
  return std::min(options.min_saturation, relative);
}

/// The downsampled frame's non-reddish pixels (255; tissue 0), opened by a 3×3 ellipse.
cv::Mat instrument_mask(const cv::Mat& image, const GlobalSearchOptions& options) {
  const int ds = options.downsample;
  cv::Mat small, hsv;
  cv::resize(image, small, cv::Size(std::max(1, image.cols / ds), std::max(1, image.rows / ds)), 0,
             0, cv::INTER_AREA);
  cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
  const int min_saturation = saturation_bound(hsv, options);
  cv::Mat instrument(small.size(), CV_8U);
  for (int y = 0; y < hsv.rows; ++y) {
    const auto* p = hsv.ptr<cv::Vec3b>(y);
    auto* m = instrument.ptr<uchar>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      const bool red = red_hue(p[x], options) && p[x][1] >= min_saturation;
      m[x] = red ? 0 : 255;
    }
  }
  cv::morphologyEx(instrument, instrument, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  return instrument;
}

/// One connected component of the mask: its label, bounding box, centroid and pixel count.
struct Blob {
  const cv::Mat& labels;
  int label;
  cv::Rect box;
  Eigen::Vector2d centre;
  int area;

  /// Calls f(x, y) for every pixel of the blob, row by row.
  template <typename F>
  void for_each_pixel(F&& f) const {
    for (int y = box.y; y < box.y + box.height; ++y) {
      const int* l = labels.ptr<int>(y);
      for (int x = box.x; x < box.x + box.width; ++x) {
        if (l[x] == label) f(x, y);
      }
    }
  }
};

/// The blob's second-moment eigen decomposition (the ellipse fitted to it).
Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> blob_ellipse(const Blob& blob) {
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  blob.for_each_pixel([&](int x, int y) {
    const Eigen::Vector2d d(x - blob.centre.x(), y - blob.centre.y());
    cov += d * d.transpose();
  });
  cov /= blob.area;
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov);
}

/// Width profile along the major axis u; the end is where the blob first reaches `shaft_width`
/// px (jaws and wrist are narrower). In downsampled pixels.
Eigen::Vector2d blob_shaft_end(const Blob& blob, const Eigen::Vector2d& u, double shaft_width) {
  const Eigen::Vector2d& c = blob.centre;
  double lo = 1e9, hi = -1e9;
  blob.for_each_pixel([&](int x, int y) {
    const double s = (Eigen::Vector2d(x, y) - c).dot(u);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  });
  const int bins = static_cast<int>(hi - lo) + 1;
  std::vector<int> width(static_cast<std::size_t>(bins), 0);
  blob.for_each_pixel([&](int x, int y) {
    const int b =
        std::clamp(static_cast<int>((Eigen::Vector2d(x, y) - c).dot(u) - lo), 0, bins - 1);
    ++width[static_cast<std::size_t>(b)];
  });
  int end_bin = 0;
  while (end_bin < bins - 1 && width[static_cast<std::size_t>(end_bin)] < shaft_width) ++end_bin;
  return c + (lo + end_bin) * u;
}

}  // namespace

GlobalSearchResult global_search(const cv::Mat& image, const ShaftState& prediction,
                                 const GlobalSearchOptions& options) {
  check_options(options, "GlobalSearchOptions");
  check_argument(image.empty() || image.type() == CV_8UC3,
                 "global_search: image must be CV_8UC3, got type ", image.type());
  GlobalSearchResult result;
  if (image.empty() || !prediction.finite()) return result;
  const cv::Mat instrument = instrument_mask(image, options);
  cv::Mat labels, stats, centroids;
  const int count =
      cv::connectedComponentsWithStats(instrument, labels, stats, centroids, 8, CV_32S);
  const Eigen::Vector2d a_pred = prediction.axis();
  const double scale = static_cast<double>(options.downsample);
  const double offset = 0.5 * (scale - 1.0);  // pixel centres of the downsampled image
  double best = std::numeric_limits<double>::infinity();
  for (int k = 1; k < count; ++k) {
    const Blob blob{
        labels, k,
        cv::Rect(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                 stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT)),
        Eigen::Vector2d(centroids.at<double>(k, 0), centroids.at<double>(k, 1)),
        stats.at<int>(k, cv::CC_STAT_AREA)};
    if (blob.area * scale * scale < options.min_area_px) continue;
    const auto eig = blob_ellipse(blob);
    const double l1 = eig.eigenvalues()[1], l2 = std::max(1e-9, eig.eigenvalues()[0]);
    if (std::sqrt(l1 / l2) < options.min_elongation) continue;
    ++result.candidates;
    Eigen::Vector2d u = eig.eigenvectors().col(1);
    if (u.dot(a_pred) < 0.0) u = -u;
    const double shaft_width = 0.8 * 2.0 * prediction.hx / scale;
    const Eigen::Vector2d end =
        blob_shaft_end(blob, u, shaft_width) * scale + Eigen::Vector2d(offset, offset);
    const double distance = (end - prediction.end()).norm();
    if (distance < best) {
      best = distance;
      result.found = true;
      result.distance_px = distance;
      result.state = prediction;
      result.state.tx = end.x();
      result.state.ty = end.y();
      result.state.theta = std::atan2(u.y(), u.x());
    }
  }
  return result;
}

}  // namespace onlinesurg::tracking

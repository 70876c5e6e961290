#pragma once
/// (Re-)initialisation, Sec. 3.2.2: an octree over Cartesian positions remembering the space-time
/// corrections of good frames, and a global visual search (HSV segmentation of the reddish
/// background, blobs, ellipse fit, the candidate nearest to the prediction).

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "onlinesurg/tracking/shaft_model.hpp"

namespace onlinesurg::tracking {

struct OctreeOptions {
  Eigen::Vector3d min_mm = {-200.0, -200.0,
                            0.0};  ///< default (−200, −200, 0) mm; workspace box corner
  Eigen::Vector3d max_mm = {200.0, 200.0, 400.0};  ///< default (200, 200, 400) mm; > min_mm
  int depth = 7;                                   ///< default 7 (cells of ~3 mm), in [1, 16]
  double recall_radius_mm = 20.0;                  ///< default 20 mm; neighbourhood searched, > 0
  /// default 4096; nodes allocated up front (≈ 0.4 MB) so that learning new cells does not
  /// allocate per frame until the tree outgrows it, ≥ 1
  int reserved_nodes = 4096;

  [[nodiscard]] bool is_valid(std::string* why) const;
};

/// What the octree remembers at a position.
struct OctreeRecall {
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();   ///< averaged ē (tx px, ty px, θ rad)
  Eigen::Vector3d position_mm = Eigen::Vector3d::Zero();  ///< mean position of the cell's entries
  double distance_mm = 0.0;                               ///< from the query
  int samples = 0;
};

/// Octree of corrections: values are averaged per leaf cell (the tree's resolution); recall finds
/// the leaf whose mean position is nearest to the query within recall_radius_mm.
/// Thread safety: const methods may run concurrently; insert() must not.
class CorrectionOctree {
 public:
  explicit CorrectionOctree(const OctreeOptions& options = {});
  /// Adds a correction at a position; false (ignored) when outside the box or not finite.
  bool insert(const Eigen::Vector3d& position_mm, const Eigen::Vector3d& correction);
  [[nodiscard]] std::optional<OctreeRecall> recall(const Eigen::Vector3d& position_mm) const;
  /// Every occupied leaf (for tests and pictures).
  [[nodiscard]] std::vector<OctreeRecall> leaves() const;
  [[nodiscard]] int leaf_count() const { return leaf_count_; }
  void clear();

 private:
  struct Node {
    std::array<int, 8> child;
    Eigen::Vector3d position_sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d correction_sum = Eigen::Vector3d::Zero();
    int count = 0;
  };
  void search(int node, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int level,
              const Eigen::Vector3d& q, double& best, int& best_node) const;
  OctreeOptions options_;
  std::vector<Node> nodes_;
  int leaf_count_ = 0;
};

struct GlobalSearchOptions {
  int downsample = 4;       ///< default 4; the search runs on a 1/downsample image, in [1, 16]
  int red_hue_low = 12;     ///< default 12; H ≤ this (OpenCV 0..180) is reddish
  int red_hue_high = 165;   ///< default 165; H ≥ this is reddish too
  int min_saturation = 70;  ///< default 70; reddish pixels need S ≥ this (or the relative one)
  /// default 0.5; reddish pixels also pass when S ≥ this fraction of the median S of the frame's
  /// red-hue pixels (the tissue, most of the view): haze or smoke blends grey into every pixel
  /// and lowers the tissue's saturation below a fixed bound, while the grey and metallic
  /// instrument stays far below the tissue. 0: only min_saturation. [0, 1]
  double relative_saturation = 0.5;
  int min_value = 35;           ///< default 35; and V ≥ this
  double min_area_px = 1500.0;  ///< default 1500 full-resolution px; smaller blobs ignored, > 0
  double min_elongation = 2.5;  ///< default 2.5; ratio of the ellipse axes, ≥ 1

  [[nodiscard]] bool is_valid(std::string* why) const;
};

struct GlobalSearchResult {
  bool found = false;
  ShaftState state;    ///< candidate: axis of the ellipse, end where the blob reaches shaft width
  int candidates = 0;  ///< blobs that passed area and elongation
  double distance_px = 0.0;  ///< of the chosen candidate's end from the prediction
};

/// Global search of the shaft in a CV_8UC3 BGR frame: segments the non-reddish pixels, fits an
/// ellipse to each large elongated blob and returns the one whose end is nearest to `prediction`
/// (hx, hy and the sign of the direction are taken from the prediction).
[[nodiscard]] GlobalSearchResult global_search(const cv::Mat& image, const ShaftState& prediction,
                                               const GlobalSearchOptions& options = {});

}  // namespace onlinesurg::tracking

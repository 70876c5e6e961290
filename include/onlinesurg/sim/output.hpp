#pragma once
/// Writing a simulated stereo frame and its ground truth into a folder (all writes atomic).
///
/// Files: left.png, right.png (sensor images); depth_left.pfm, depth_right.pfm (z in mm in each
/// camera frame, NaN where nothing is hit); disparity.pfm (rectified left grid, see Rectification)
/// with disparity.png (colour-coded) and visible_right.png; cells_left.pfm, cells_right.pfm
/// (3 channels: pattern column and row coordinates in px, cell index row·cols + col; NaN where no
/// pattern light arrives) with cells_left.png, cells_right.png (red = column, green = row, like
/// Fig. 3.19's colour coding); pattern.png; calibration_true.yaml and calibration.yaml (the rig the
/// images were rendered with, and the possibly perturbed one handed to reconstruction, OpenCV
/// stereo format); rectification.yaml (R1, R2, P1, P2, Q of the ground-truth frame).

#include <filesystem>
#include <string>
#include <vector>

#include "onlinesurg/camera/stereo_rig.hpp"
#include "onlinesurg/sim/projector.hpp"
#include "onlinesurg/sim/renderer.hpp"

namespace onlinesurg::sim {

/// A colour picture of a cell map (CV_8UC3 BGR): red ∝ pattern column, green ∝ pattern row,
/// black where unlit. `pattern_cols`/`rows` scale the colours.
[[nodiscard]] cv::Mat cell_map_picture(const cv::Mat& pattern_coords, int pattern_cols,
                                       int pattern_rows);

/// Writes the frame into `folder` (created when missing). `projector` may be null. Returns the
/// files written.
std::vector<std::filesystem::path> write_stereo_frame(const std::filesystem::path& folder,
                                                      const StereoFrame& frame,
                                                      const camera::StereoRig& true_rig,
                                                      const camera::StereoRig& handed_rig,
                                                      const Projector* projector);

}  // namespace onlinesurg::sim

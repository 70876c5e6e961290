#pragma once
/// The design grid of a stereo endoscope (Sec. 3.3.1): Table 3.1's disparities, the depth error
/// (3.32) and the overlap distance (3.33) over baselines × distances. The defaults are the grid of
/// the dissertation's Table 3.1 (f = 125 px, ERRATA), so `stereo-design` and `demo` print it
/// without restating it.
#include <string>
#include <vector>

namespace onlinesurg::camera {

struct StereoDesignOptions {
  double focal_px = 125.0;  ///< default 125 px (Table 3.1, ERRATA); > 0
  std::vector<double> baselines_mm{1.2, 1.5, 2.0, 3.0};  ///< default Table 3.1's rows; each > 0
  std::vector<double> distances_mm{2, 4, 6, 8, 10, 15};  ///< default Table 3.1's columns; each > 0
  double disparity_error_px = 1.0;  ///< default 1 px; correspondence error ε of (3.32), > 0
  double field_of_view_deg = 90.0;  ///< default 90°; for the overlap distance (3.33), (0, 180)

  [[nodiscard]] bool is_valid(std::string* why) const;
};

}  // namespace onlinesurg::camera

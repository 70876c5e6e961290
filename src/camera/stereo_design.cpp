#include "onlinesurg/camera/stereo_design.hpp"

#include <cmath>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg::camera {

bool StereoDesignOptions::is_valid(std::string* why) const {
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(focal_px))
    return invalid(why, detail::concat("focal_px must be > 0, got ", focal_px));
  for (const double b : baselines_mm)
    if (!positive(b)) return invalid(why, detail::concat("baselines_mm must be > 0, got ", b));
  for (const double z : distances_mm)
    if (!positive(z)) return invalid(why, detail::concat("distances_mm must be > 0, got ", z));
  if (!positive(disparity_error_px)) {
    return invalid(why, detail::concat("disparity_error_px must be > 0, got ", disparity_error_px));
  }
  if (!(field_of_view_deg > 0.0 && field_of_view_deg < 180.0)) {
    return invalid(why, detail::concat("field_of_view_deg must be in (0, 180) degrees, got ",
                                       field_of_view_deg));
  }
  return true;
}

}  // namespace onlinesurg::camera

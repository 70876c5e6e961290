#include "onlinesurg/experiment/lens_inversion.hpp"

#include <algorithm>
#include <vector>

#include "onlinesurg/core/timing.hpp"

namespace onlinesurg::experiment {

LensInversionResult invert_lens_over_image(const camera::PinholeCamera& camera) {
  std::vector<Eigen::Vector2d> distorted;
  distorted.reserve(static_cast<std::size_t>(camera.width()) *
                    static_cast<std::size_t>(camera.height()));
  for (int v = 0; v < camera.height(); ++v) {
    for (int u = 0; u < camera.width(); ++u) distorted.push_back(camera.pixel_to_distorted({u, v}));
  }
  std::vector<Eigen::Vector2d> normalized(distorted.size());
  LensInversionResult r;
  Stopwatch watch;
  r.summary = camera::undistort_points(camera.distortion(), distorted, normalized);
  r.seconds = watch.seconds();
  for (std::size_t i = 0; i < distorted.size(); ++i) {
    r.max_round_trip_px = std::max(
        r.max_round_trip_px,
        (camera.normalized_to_pixel(normalized[i]) - camera.ideal_pixel(distorted[i])).norm());
  }
  return r;
}

nlohmann::json to_json(const LensInversionResult& r) {
  return {{"points", r.summary.points},
          {"converged", r.summary.converged},
          {"max_round_trip_px", r.max_round_trip_px},
          {"seconds", r.seconds}};
}

}  // namespace onlinesurg::experiment

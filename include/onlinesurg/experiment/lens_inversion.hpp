#pragma once
/// The camera core's check on a calibration (Table 3.1's lens, Appendix A): the Bouguet lens model
/// inverted at the centre of every pixel of the image, with the round trip back to pixels.

#include <nlohmann/json.hpp>

#include "onlinesurg/camera/distortion.hpp"
#include "onlinesurg/camera/pinhole_camera.hpp"

namespace onlinesurg::experiment {

struct LensInversionResult {
  camera::UndistortSummary summary;  ///< of camera::undistort_points over all pixels
  /// max over pixels of |normalized_to_pixel(undistort(x_d)) − ideal_pixel(x_d)|, px: how far the
  /// inverted point lands from the pixel it came from
  double max_round_trip_px = 0.0;
  double seconds = 0.0;  ///< the inversion alone (not the round trip)
};

/// Inverts the distortion of `camera` at every pixel centre (A.1)–(A.4) and measures the round
/// trip. Thread safety: reentrant.
[[nodiscard]] LensInversionResult invert_lens_over_image(const camera::PinholeCamera& camera);

/// {points, converged, max_round_trip_px, seconds}
[[nodiscard]] nlohmann::json to_json(const LensInversionResult& result);

}  // namespace onlinesurg::experiment

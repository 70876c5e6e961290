#include "onlinesurg/experiment/lens_inversion.hpp"

#include <gtest/gtest.h>

#include "onlinesurg/sim/rig.hpp"

namespace onlinesurg::experiment {
namespace {

TEST(LensInversion, NanEyeLensInvertsAtEveryPixel) {
  const camera::PinholeCamera cam = sim::naneye_stereo_rig().left;
  const LensInversionResult r = invert_lens_over_image(cam);
  EXPECT_EQ(r.summary.points, static_cast<std::size_t>(cam.width() * cam.height()));
  EXPECT_EQ(r.summary.converged, r.summary.points);
  EXPECT_LT(r.max_round_trip_px, 1e-6);
  const nlohmann::json j = to_json(r);
  EXPECT_EQ(j["points"], r.summary.points);
  EXPECT_DOUBLE_EQ(j["max_round_trip_px"].get<double>(), r.max_round_trip_px);
}

// Without distortion the inversion is the identity: the round trip is exact.
TEST(LensInversion, NoDistortionRoundTripIsExact) {
  const camera::PinholeCamera cam(40, 30, {.fx = 50, .fy = 50, .cx = 20, .cy = 15});
  const LensInversionResult r = invert_lens_over_image(cam);
  EXPECT_EQ(r.summary.points, 1200U);
  EXPECT_EQ(r.summary.converged, 1200U);
  EXPECT_LT(r.max_round_trip_px, 1e-9);
}

}  // namespace
}  // namespace onlinesurg::experiment

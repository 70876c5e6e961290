#pragma once
// Shared synthetic scenes for the tracking tests.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <string>

#include "onlinesurg/tracking/synthetic.hpp"

namespace onlinesurg::tracking::test {

struct Scene {
  cv::Mat image;
  ShaftState truth;
  KinematicPrediction projected;
  ShaftAxis axis;
};

/// One 720×576 frame of a shaft of `color`, seen at a moderate tilt, with ground truth.
inline Scene make_scene(ShaftColor color, std::uint64_t seed = 3, double tilt = 0.25) {
  static const cv::Mat texture = make_tissue_texture(720, 576, 24, 11);
  const camera::PinholeCamera cam = synthetic_camera();
  Scene scene;
  scene.axis.distal_end_mm = {12.0, 18.0, 100.0};
  scene.axis.direction = Eigen::Vector3d(-0.62, -0.78, -tilt).normalized();
  scene.axis.radius_mm = 4.0;
  scene.axis.model_length_mm = 60.0;
  scene.axis.tip_mm = scene.axis.distal_end_mm - 10.0 * scene.axis.direction;
  scene.image = render_instrument_frame(cam, scene.axis, 0.4, color, texture, 0, 0, 3.0, seed);
  scene.projected = *project_axis(scene.axis, cam, 0.0);
  scene.truth = state_from_prediction(scene.projected);
  return scene;
}

/// The shaft colours every colour-parameterised test runs over.
inline auto all_shaft_colors() {
  return ::testing::Values(ShaftColor::kDarkGrey, ShaftColor::kBlack, ShaftColor::kBlue,
                           ShaftColor::kMetallic, ShaftColor::kGreen);
}

/// Test-name suffix of a colour ("dark-grey" → "darkgrey").
inline std::string shaft_color_name(const ::testing::TestParamInfo<ShaftColor>& param_info) {
  std::string name = to_string(param_info.param);
  std::erase(name, '-');
  return name;
}

/// The synthetic sequence of `frames` frames with the instrument always in view: no occlusion by
/// the tissue fold, no exit from the view (the tests of bad input, which need good frames around).
inline SyntheticOptions always_visible(int frames) {
  SyntheticOptions options;
  options.frames = frames;
  options.occlusion = false;
  options.exit_view = false;
  return options;
}

}  // namespace onlinesurg::tracking::test

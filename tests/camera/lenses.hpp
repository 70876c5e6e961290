#pragma once
// Lens models used across the camera tests, from mild to a wide-angle lens near its fold.
#include <string>
#include <vector>

#include "onlinesurg/camera/pinhole_camera.hpp"

namespace onlinesurg::camera::testing {

struct NamedCamera {
  std::string name;
  PinholeCamera camera;
};

inline std::vector<NamedCamera> test_cameras() {
  return {
      {"mild_vga",
       PinholeCamera(640, 480, {500, 505, 319.5, 241.0}, {-0.1, 0.01, 0.001, -0.0005, 0.0})},
      {"pincushion", PinholeCamera(320, 240, {300, 300, 160, 120}, {0.2, 0.05, 0.0, 0.0, 0.01})},
      {"tangential", PinholeCamera(320, 240, {280, 282, 158, 121}, {-0.2, 0.03, 0.01, 0.008, 0.0})},
      // The NanEye-like default of data/calibration (about 100 degrees diagonal).
      {"naneye",
       PinholeCamera(250, 250, {216, 216, 124.5, 124.5}, {-0.45, 0.18, 0.0006, -0.0004, -0.02})},
      // Strong barrel lens whose corners lie close to the fold of r(1 + k1 r²): the fixed point of
      // (A.4) contracts by ≈0.76 a step there, Newton still converges quadratically.
      {"strong_wide",
       PinholeCamera(250, 250, {256, 256, 124.5, 124.5}, {-0.3, 0.0, 0.0, 0.0, 0.0})},
  };
}

}  // namespace onlinesurg::camera::testing

// Links onlinesurg::camera from an install tree, reads the installed calibration, triangulates.
#include <cstdio>
#include <onlinesurg/camera.hpp>
#include <onlinesurg/core.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: downstream_demo STEREO.yaml\n");
    return 2;
  }
  const auto rig = onlinesurg::camera::read_stereo_rig(argv[1]);
  const Eigen::Vector3d point(0.5, -0.3, 8.0);  // mm, left camera frame
  const auto left = rig.left.project(point);
  const auto right = rig.right.project(rig.T_right_left * point);
  const auto t = onlinesurg::camera::triangulate(rig, *left, *right);
  const double error = t ? (t->point - point).norm() : 1e9;
  std::printf("onlinesurg %s: triangulation error %.3g mm\n", ONLINESURG_VERSION_STRING, error);
  return error < 1e-6 ? 0 : 1;
}

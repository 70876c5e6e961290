// Links onlinesurg::camera from an install tree, reads the installed calibration, triangulates;
// links onlinesurg::adapters: a simulated arm's measured_cp is the chain's forward kinematics.
#include <cstdio>
#include <onlinesurg/adapters.hpp>
#include <onlinesurg/camera.hpp>
#include <onlinesurg/core.hpp>
#include <onlinesurg/robot.hpp>
#ifdef DOWNSTREAM_WITH_VIDEO
#include <onlinesurg/adapters/video_stereo_camera.hpp>
#endif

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

  onlinesurg::adapters::SimulatedArm arm(onlinesurg::robot::six_axis_arm());
  const auto js = arm.measured_js();
  const auto cp = arm.measured_cp();
  const bool arm_ok =
      js.ok() && cp.ok() && cp.value.isApprox(arm.chain().forward_kinematics(js.value.position));
  std::printf("adapters: simulated %s measured_cp %s\n", arm.name().c_str(),
              arm_ok ? "matches the forward kinematics" : "WRONG");
#ifdef DOWNSTREAM_WITH_VIDEO
  std::printf("adapters_opencv: %s\n", onlinesurg::adapters::VideoStereoOptions{}.is_valid(nullptr)
                                           ? "WRONG (no sources is not valid)"
                                           : "linked");
#endif
  return error < 1e-6 && arm_ok ? 0 : 1;
}

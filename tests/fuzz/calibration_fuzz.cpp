// OpenCV YAML calibration files: a single camera and a stereo rig (camera::read_camera,
// camera::read_stereo_rig), written to a scratch file because the readers take a path.
#include "fuzz_common.hpp"
#include "onlinesurg/camera/calibration_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace onlinesurg;
  const auto path = fuzz::write_scratch("calibration.yaml", fuzz::text(data, size));
  fuzz::expect_only_input_errors([&] { (void)camera::read_camera_or_left(path); });
  fuzz::expect_only_input_errors([&] { (void)camera::read_stereo_rig(path); });
  return 0;
}

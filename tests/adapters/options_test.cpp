// Every adapters Options default is valid and one spoiled field is refused by name (the suite of
// tests/testing/options.hpp; the adapters are not in onlinesurg_all_tests, which links only the
// umbrella target). VideoStereoOptions has no valid default (its sources are required) and is
// tested in opencv/video_stereo_camera_test.cpp.
#include "onlinesurg/testing/options.hpp"

#include "onlinesurg/adapters.hpp"

namespace onlinesurg::testing {

using namespace onlinesurg::adapters;

ONLINESURG_INVALID_FIELD(SafetyOptions, "disconnect_after",
                         options.disconnect_after = options.stale_after / 2);
ONLINESURG_INVALID_FIELD(SimulatedArmOptions, "max_joint_speed", options.max_joint_speed = 0.0);
ONLINESURG_INVALID_FIELD(ReplayArmOptions, "name", options.name.clear());
ONLINESURG_INVALID_FIELD(ImageFolderOptions, "frame_rate_hz", options.frame_rate_hz = -1.0);
ONLINESURG_INVALID_FIELD(SimulatedCameraOptions, "frame_rate_hz", options.frame_rate_hz = 0.0);
ONLINESURG_INVALID_FIELD(SimulatedHapticOptions, "command_timeout",
                         options.safety.command_timeout = Duration::zero());
ONLINESURG_INVALID_FIELD(SimulatedEyeTrackerOptions, "name", options.name.clear());

using AdapterOptions =
    ::testing::Types<SafetyOptions, SimulatedArmOptions, ReplayArmOptions, ImageFolderOptions,
                     SimulatedCameraOptions, SimulatedHapticOptions, SimulatedEyeTrackerOptions>;
INSTANTIATE_TYPED_TEST_SUITE_P(Adapters, OptionsDefaults, AdapterOptions, OptionsName);

}  // namespace onlinesurg::testing

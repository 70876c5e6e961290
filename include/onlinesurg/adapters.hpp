#pragma once
/// Facade of the adapters component (optional; the core never includes it): CRTK-named device
/// interfaces with their safety contract, simulated devices on the library's models, replay
/// devices. The OpenCV camera (onlinesurg::adapters_opencv) is in
/// onlinesurg/adapters/video_stereo_camera.hpp.
#include "onlinesurg/adapters/interfaces.hpp"
#include "onlinesurg/adapters/replay.hpp"
#include "onlinesurg/adapters/safety.hpp"
#include "onlinesurg/adapters/simulated_arm.hpp"
#include "onlinesurg/adapters/simulated_devices.hpp"
#include "onlinesurg/adapters/types.hpp"

#pragma once
/// Facade of the camera component: lens model and inversion, stereo rig, calibration files.
#include "onlinesurg/camera/calibration_io.hpp"
#include "onlinesurg/camera/distortion.hpp"
#include "onlinesurg/camera/pinhole_camera.hpp"
#include "onlinesurg/camera/stereo_design.hpp"
#include "onlinesurg/camera/stereo_rig.hpp"

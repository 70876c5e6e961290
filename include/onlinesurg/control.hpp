#pragma once
/// Facade of the control component: visual servoing under the trocar constraint, guided cutting
/// with haptic virtual fixtures, the cut path from the micro-camera image, gaze control, hand-eye
/// calibration.
#include "onlinesurg/control/cut_path_image.hpp"
#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/gaze.hpp"
#include "onlinesurg/control/gaze_simulation.hpp"
#include "onlinesurg/control/handeye.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/path.hpp"
#include "onlinesurg/control/predictor.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/control/servo_simulation.hpp"
#include "onlinesurg/control/structure_extraction.hpp"
#include "onlinesurg/control/tremor_filter.hpp"

// Every control Options struct: the defaults are valid, and one field out of its documented range
// is refused with a reason naming the field (the typed test of onlinesurg/testing/options.hpp).
#include <gtest/gtest.h>

#include "onlinesurg/control/cut_path_image.hpp"
#include "onlinesurg/control/cut_simulation.hpp"
#include "onlinesurg/control/gaze.hpp"
#include "onlinesurg/control/gaze_simulation.hpp"
#include "onlinesurg/control/handeye.hpp"
#include "onlinesurg/control/haptics.hpp"
#include "onlinesurg/control/predictor.hpp"
#include "onlinesurg/control/servo.hpp"
#include "onlinesurg/control/servo_simulation.hpp"
#include "onlinesurg/control/tremor_filter.hpp"
#include "onlinesurg/testing/options.hpp"

namespace onlinesurg::testing {

using control::CutPathOptions;
using control::CutSimulationOptions;
using control::GazeFilterOptions;
using control::GazeSimulationOptions;
using control::HandEyeOptions;
using control::HapticForceOptions;
using control::HapticGuideOptions;
using control::OperatorOptions;
using control::PathFollowingOptions;
using control::PredictorOptions;
using control::PSplineOptions;
using control::ServoOptions;
using control::ServoSimulationOptions;
using control::TremorFilterOptions;

ONLINESURG_INVALID_FIELD(PSplineOptions, "segments", options.segments = 0);
ONLINESURG_INVALID_FIELD(CutPathOptions, "min_skeleton_points", options.min_skeleton_points = 3);
ONLINESURG_INVALID_FIELD(OperatorOptions, "forward_speed", options.forward_speed = 0.0);
ONLINESURG_INVALID_FIELD(CutSimulationOptions, "human: forward_speed",
                         options.human.forward_speed = 0.0);
ONLINESURG_INVALID_FIELD(GazeFilterOptions, "tau", options.tau = 0.0);
ONLINESURG_INVALID_FIELD(GazeSimulationOptions, "sample_rate_hz", options.sample_rate_hz = 0.0);
ONLINESURG_INVALID_FIELD(HandEyeOptions, "target_size", options.target_size = 0.0);
ONLINESURG_INVALID_FIELD(PathFollowingOptions, "k1", options.k1 = 0.0);
ONLINESURG_INVALID_FIELD(HapticForceOptions, "damping_speed", options.damping_speed = 0.0);
ONLINESURG_INVALID_FIELD(HapticGuideOptions, "rate_hz", options.rate_hz = 0.0);
ONLINESURG_INVALID_FIELD(PredictorOptions, "acceleration_noise", options.acceleration_noise = 0.0);
ONLINESURG_INVALID_FIELD(ServoOptions, "lambda0", options.lambda0 = 0.0);
ONLINESURG_INVALID_FIELD(ServoSimulationOptions, "iterations", options.iterations = 0);
ONLINESURG_INVALID_FIELD(TremorFilterOptions, "cutoff_hz", options.cutoff_hz = 0.0);

using ControlOptionTypes =
    ::testing::Types<PSplineOptions, CutPathOptions, OperatorOptions, CutSimulationOptions,
                     GazeFilterOptions, GazeSimulationOptions, HandEyeOptions, PathFollowingOptions,
                     HapticForceOptions, HapticGuideOptions, PredictorOptions, ServoOptions,
                     ServoSimulationOptions, TremorFilterOptions>;
INSTANTIATE_TYPED_TEST_SUITE_P(Control, OptionsDefaults, ControlOptionTypes, OptionsName);

}  // namespace onlinesurg::testing

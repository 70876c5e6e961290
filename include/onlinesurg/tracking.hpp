#pragma once
/// onlinesurg::tracking: hybrid kinematic + CCD instrument tracking, dissertation Sec. 3.2.
#include "onlinesurg/tracking/ccd.hpp"
#include "onlinesurg/tracking/coherence.hpp"
#include "onlinesurg/tracking/evaluation.hpp"
#include "onlinesurg/tracking/ground_truth.hpp"
#include "onlinesurg/tracking/kinematics.hpp"
#include "onlinesurg/tracking/reinit.hpp"
#include "onlinesurg/tracking/shaft_end.hpp"
#include "onlinesurg/tracking/shaft_model.hpp"
#include "onlinesurg/tracking/synthetic.hpp"
#include "onlinesurg/tracking/tracker.hpp"

#pragma once
/// Facade of the gesture component: discrete HMMs, trajectories, features, codebook, synthetic
/// demonstrations and the gesture-command recogniser (dissertation Sec. 4.2).
#include "onlinesurg/gesture/codebook.hpp"
#include "onlinesurg/gesture/features.hpp"
#include "onlinesurg/gesture/gaussian_gestures.hpp"
#include "onlinesurg/gesture/gaussian_hmm.hpp"
#include "onlinesurg/gesture/hmm.hpp"
#include "onlinesurg/gesture/jigsaws.hpp"
#include "onlinesurg/gesture/jigsaws_synthetic.hpp"
#include "onlinesurg/gesture/kinematics.hpp"
#include "onlinesurg/gesture/network.hpp"
#include "onlinesurg/gesture/recognizer.hpp"
#include "onlinesurg/gesture/spotting_study.hpp"
#include "onlinesurg/gesture/study.hpp"
#include "onlinesurg/gesture/synthetic.hpp"
#include "onlinesurg/gesture/trajectory.hpp"

#pragma once
/// Facade of the core component: errors, SE(3)/twists, Kalman filter, random numbers, timing,
/// parallel_for.
#include "onlinesurg/core/error.hpp"
#include "onlinesurg/core/kalman.hpp"
#include "onlinesurg/core/limits.hpp"
#include "onlinesurg/core/parallel.hpp"
#include "onlinesurg/core/random.hpp"
#include "onlinesurg/core/se3.hpp"
#include "onlinesurg/core/timing.hpp"
#include "onlinesurg/core/version.hpp"

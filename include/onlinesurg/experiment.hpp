#pragma once
/// Facade of the experiment component: the reference experiments run on simulated data and scored
/// against the simulator's exact ground truth, as library units (Options in, Result out, to_json)
/// that the CLI's `experiment` and `demo` commands only parse, call and print.
#include "onlinesurg/experiment/lens_inversion.hpp"
#include "onlinesurg/experiment/simulated_pair.hpp"

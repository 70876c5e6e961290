#pragma once
/// Facade of the stereo component: costs, MRF energy, BP and α-expansion, GCP prior, refinement,
/// metrics and the pipeline (dissertation Sec. 3.3.1, 3.3.5-3.3.7).
#include "onlinesurg/stereo/alpha_expansion.hpp"
#include "onlinesurg/stereo/belief_propagation.hpp"
#include "onlinesurg/stereo/cost.hpp"
#include "onlinesurg/stereo/gcp.hpp"
#include "onlinesurg/stereo/matcher.hpp"
#include "onlinesurg/stereo/max_flow.hpp"
#include "onlinesurg/stereo/metrics.hpp"
#include "onlinesurg/stereo/mrf.hpp"
#include "onlinesurg/stereo/pattern_gcps.hpp"
#include "onlinesurg/stereo/pruned_bp.hpp"
#include "onlinesurg/stereo/refinement.hpp"
#include "onlinesurg/stereo/workspace.hpp"

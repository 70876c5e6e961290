#pragma once
/// The simulator: a ray-traced micro stereo endoscope with a pattern projector and exact ground
/// truth (dissertation Sec. 3.3.3).
#include "onlinesurg/sim/decoding_experiment.hpp"
#include "onlinesurg/sim/ground_truth.hpp"
#include "onlinesurg/sim/laparoscope_sequence.hpp"
#include "onlinesurg/sim/mesh_io.hpp"
#include "onlinesurg/sim/output.hpp"
#include "onlinesurg/sim/procedural.hpp"
#include "onlinesurg/sim/projector.hpp"
#include "onlinesurg/sim/renderer.hpp"
#include "onlinesurg/sim/rig.hpp"
#include "onlinesurg/sim/scene.hpp"
#include "onlinesurg/sim/scene_file.hpp"

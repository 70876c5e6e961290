#pragma once
/// Internal: the 8-bit SIMD belief propagation kernels (see belief_propagation.hpp).

#include "onlinesurg/stereo/belief_propagation.hpp"

namespace onlinesurg::stereo::detail {

/// Runs coarse-to-fine BP with the given 8-bit kernel (supported by the CPU, exact on the
/// problem); fills labels and, with options.record_energies, iteration_energies.
void fast_belief_propagation(const MrfProblem& problem, const BeliefPropagationOptions& options,
                             BpKernel kernel, OptimizerResult& result);

}  // namespace onlinesurg::stereo::detail

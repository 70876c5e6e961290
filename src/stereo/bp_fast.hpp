#pragma once
/// Internal: the 8-bit SIMD belief propagation kernels (see belief_propagation.hpp).

#include <cstddef>
#include <memory>

#include "onlinesurg/stereo/belief_propagation.hpp"

namespace onlinesurg::stereo::detail {

/// Pyramid levels, message buffers and per-band scratch of the 8-bit kernels (bp_fast.cpp).
struct FastWorkspace;
using FastWorkspacePtr = std::shared_ptr<FastWorkspace>;
[[nodiscard]] FastWorkspacePtr make_fast_workspace();
/// Bytes the workspace's buffers hold (capacities).
[[nodiscard]] std::size_t fast_workspace_bytes(const FastWorkspace& ws);

/// Runs coarse-to-fine BP with the given 8-bit kernel (supported by the CPU, exact on the
/// problem) in `ws`, rows in bands on up to `threads` threads (identical results for every
/// count); fills labels and, with options.record_energies, iteration_energies.
void fast_belief_propagation(const MrfProblem& problem, const BeliefPropagationOptions& options,
                             BpKernel kernel, FastWorkspace& ws, int threads,
                             OptimizerResult& result);

}  // namespace onlinesurg::stereo::detail

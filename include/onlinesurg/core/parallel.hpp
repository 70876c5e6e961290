#pragma once
/// One parallel loop for the library and the CLI (the renderer's rows, the stereo batch's pairs):
/// std::thread only, so core keeps depending on Eigen alone.
///
/// Partition: [begin, end) is cut into consecutive chunks of `grain` indices, chunk k =
/// [begin + k·grain, min(end, begin + (k+1)·grain)), whatever the thread count; the chunks are
/// handed to the threads in increasing order as the threads become free. Results are therefore
/// identical for every thread count when body(i) writes only what belongs to index i (its own
/// row, its own slot of a vector) and draws random numbers from a stream seeded by i.
///
/// Thread safety: body is called concurrently from up to `threads` threads (the caller's thread
/// is one of them) for different indices, each index exactly once; it must not race on shared
/// state (use atomics or a mutex for counters and progress). parallel_for itself is reentrant.
/// Exceptions: a chunk stops at the first exception its body throws; the other chunks still run,
/// and the exception of the lowest failing chunk (the one a serial loop would meet first) is
/// rethrown in the caller after all threads have finished.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

#include "onlinesurg/core/error.hpp"

namespace onlinesurg {

/// The thread count of a "0 = hardware concurrency" option: `requested` when > 0, else the number
/// of hardware threads (at least 1).
[[nodiscard]] inline int resolve_thread_count(int requested) {
  if (requested > 0) return requested;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

/// Runs body(i) for every i in [begin, end) on at most `threads` threads (≤ 1: in the caller's
/// thread, in increasing order), in chunks of `grain` consecutive indices (see the file comment).
/// Throws InvalidArgument for end < begin or grain == 0.
template <typename Body>
void parallel_for(std::size_t begin, std::size_t end, int threads, const Body& body,
                  std::size_t grain = 1) {
  check_argument(begin <= end, "parallel_for: end ", end, " < begin ", begin);
  check_argument(grain >= 1, "parallel_for: grain must be >= 1");
  const std::size_t chunks = (end - begin + grain - 1) / grain;
  const std::size_t workers =
      std::min<std::size_t>(chunks, static_cast<std::size_t>(std::max(1, threads)));
  if (workers <= 1) {
    for (std::size_t i = begin; i < end; ++i) body(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::vector<std::exception_ptr> errors(chunks);
  const auto worker = [&] {
    for (std::size_t k = next.fetch_add(1); k < chunks; k = next.fetch_add(1)) {
      const std::size_t first = begin + k * grain;
      const std::size_t last = std::min(end, first + grain);
      try {
        for (std::size_t i = first; i < last; ++i) body(i);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  {
    std::vector<std::jthread> pool;
    pool.reserve(workers - 1);
    for (std::size_t t = 1; t < workers; ++t) pool.emplace_back(worker);
    worker();
  }  // joins the pool
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace onlinesurg

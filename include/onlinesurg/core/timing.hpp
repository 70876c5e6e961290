#pragma once
/// Wall-clock timing and progress reporting shared by long-running algorithms.

#include <chrono>
#include <cstddef>
#include <functional>
#include <string_view>

namespace onlinesurg {

/// Measures elapsed wall time since construction or the last restart().
class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  void restart() { start_ = Clock::now(); }
  [[nodiscard]] double seconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

/// Progress callback for long loops: `done` of `total` units of `stage` are finished. The library
/// never prints; the CLI turns these calls into a progress bar. May be empty.
using ProgressCallback =
    std::function<void(std::size_t done, std::size_t total, std::string_view stage)>;

/// Calls `progress` when it is set.
inline void report_progress(const ProgressCallback& progress, std::size_t done, std::size_t total,
                            std::string_view stage) {
  if (progress) progress(done, total, stage);
}

}  // namespace onlinesurg

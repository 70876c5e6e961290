/// Heap allocations per frame of InstrumentTracker::track() on a synthetic PAL sequence.
/// This program interposes malloc/calloc/realloc/posix_memalign/aligned_alloc/memalign (glibc's
/// __libc_* underneath) so that operator new and OpenCV's cv::fastMalloc are both counted; the
/// counter is armed only around track(). Counters: allocations per frame in steady-state tracking
/// (good frames after the first 10), the largest such count, and the average over loss /
/// re-initialisation frames.
#include <benchmark/benchmark.h>

#include <execinfo.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <opencv2/core.hpp>

#include "onlinesurg/tracking.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
}

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_count{0};
// ONLINESURG_ALLOC_TRACE=1: the call stacks of (up to 1024) counted allocations, for finding them.
bool g_trace = false;
thread_local bool t_in_trace = false;
constexpr int kTraced = 1024;
void* g_stacks[kTraced][12];
int g_depth[kTraced];
int g_frame_of[kTraced];
int g_frame = -1;
bool g_steady[4096];
std::atomic<int> g_traced{0};
inline void count() {
  if (!g_armed.load(std::memory_order_relaxed)) return;
  g_count.fetch_add(1, std::memory_order_relaxed);
  if (g_trace && !t_in_trace) {
    const int k = g_traced.fetch_add(1);
    if (k < kTraced) {
      t_in_trace = true;
      g_frame_of[k] = g_frame;
      g_depth[k] = backtrace(g_stacks[k], 12);
      t_in_trace = false;
    }
  }
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
}

namespace {
using namespace onlinesurg::tracking;

void BM_Tracking_AllocationsPerFrame(benchmark::State& state) {
  SyntheticOptions options;
  options.frames = 250;
  options.joint_space = state.range(0) == 1;
  const SyntheticSequence seq(options);
  state.SetLabel(options.joint_space ? "joint-space" : "image-space");
  // Render outside the counted window.
  std::vector<cv::Mat> frames;
  for (int i = 0; i < seq.size(); ++i) frames.push_back(seq.render(i));
  for (auto _ : state) {
    InstrumentTracker tracker;
    long steady_total = 0, steady_max = 0, lost_total = 0, before = 0;
    int steady = 0, lost = 0;
    for (int i = 0; i < seq.size(); ++i) {
      before = g_count.load();
      g_frame = i;
      g_armed = true;
      const FrameResult r = tracker.track(frames[static_cast<std::size_t>(i)], seq.prediction(i));
      g_armed = false;
      const long n = g_count.load() - before;
      benchmark::DoNotOptimize(r);
      if (r.status == TrackStatus::kTracking && i >= 10) {
        if (n > 0 && g_trace) std::fprintf(stderr, "frame %d: %ld allocations\n", i, n);
        if (i < 4096) g_steady[i] = true;
        steady_total += n;
        steady_max = std::max(steady_max, n);
        ++steady;
      } else if (!r.good()) {
        lost_total += n;
        ++lost;
      }
    }
    state.counters["steady_frames"] = steady;
    state.counters["allocs_per_steady_frame"] =
        steady > 0 ? static_cast<double>(steady_total) / steady : 0.0;
    state.counters["max_allocs_steady_frame"] = static_cast<double>(steady_max);
    state.counters["lost_frames"] = lost;
    state.counters["allocs_per_lost_frame"] =
        lost > 0 ? static_cast<double>(lost_total) / lost : 0.0;
  }
}
BENCHMARK(BM_Tracking_AllocationsPerFrame)
    ->Name("BM_Tracking_AllocationsPerFrame/720x576")
    ->DenseRange(0, 1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  g_trace = std::getenv("ONLINESURG_ALLOC_TRACE") != nullptr;
  if (g_trace) {
    void* warm[4];
    (void)backtrace(warm, 4);  // loads the unwinder before anything is counted
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (int k = 0; k < std::min(kTraced, g_traced.load()); ++k) {
    if (g_frame_of[k] < 0 || !g_steady[g_frame_of[k]]) continue;
    std::fprintf(stderr, "--- allocation %d in steady frame %d\n", k, g_frame_of[k]);
    backtrace_symbols_fd(g_stacks[k], g_depth[k], STDERR_FILENO);
  }
  return 0;
}

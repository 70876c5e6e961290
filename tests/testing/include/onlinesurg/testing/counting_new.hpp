#pragma once
/// A counting global allocator for "no allocation in the steady state" tests. Including this
/// header REPLACES the global operator new/delete of the executable, so include it from exactly one
/// source file of a test executable. While counting is on (AllocationCounter alive), every
/// operator new (plain, array, nothrow) is counted with its size and the largest request;
/// OpenCV's cv::Mat buffers (cv::fastMalloc) do not go through operator new and are not counted.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace onlinesurg::testing {

/// What an AllocationCounter saw.
struct AllocationCount {
  long allocations = 0;   ///< operator new calls
  long long bytes = 0;    ///< bytes requested
  long long largest = 0;  ///< the largest single request, bytes
};

namespace detail {
inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocations{0};
inline std::atomic<long long> g_bytes{0};
inline std::atomic<long long> g_largest{0};

inline void count_allocation(std::size_t size) {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto n = static_cast<long long>(size);
  g_bytes.fetch_add(n, std::memory_order_relaxed);
  long long prev = g_largest.load(std::memory_order_relaxed);
  while (n > prev && !g_largest.compare_exchange_weak(prev, n)) {
  }
}
}  // namespace detail

/// Counts the allocations of every thread from construction to count() (one counter at a time).
class AllocationCounter {
 public:
  AllocationCounter() {
    detail::g_allocations = 0;
    detail::g_bytes = 0;
    detail::g_largest = 0;
    detail::g_counting = true;
  }
  ~AllocationCounter() { detail::g_counting = false; }
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;

  /// Stops counting and returns what was seen.
  AllocationCount count() {
    detail::g_counting = false;
    return {detail::g_allocations.load(), detail::g_bytes.load(), detail::g_largest.load()};
  }
};

}  // namespace onlinesurg::testing

// GCC flags malloc/free inside replaced global new/delete as mismatched; they are matched here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  onlinesurg::testing::detail::count_allocation(size);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
// The nothrow forms too (std::stable_sort's temporary buffer, e.g. in Ceres), so that every
// allocation of the executable is matched with this delete.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  onlinesurg::testing::detail::count_allocation(size);
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return ::operator new(size, tag);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

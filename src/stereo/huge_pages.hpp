#pragma once
/// Internal: large stereo buffers (cost volumes, BP messages, tens to hundreds of MB) advised to
/// transparent huge pages before they are first touched. With THP in "madvise" mode (the Debian /
/// Ubuntu default) a 4 KiB page fault per 4 KiB of a fresh buffer made the system CPU time of one
/// VGA frame exceed its user time; one 2 MiB fault per 2 MiB removes that storm. Memory is still
/// reserved only once per buffer: the containers keep their capacity between calls.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <utility>
#include <vector>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace onlinesurg::stereo::detail {

/// Asks the kernel to back the 2 MiB-aligned part of [p, p + bytes) by huge pages (a hint; no
/// effect elsewhere or when THP is off).
inline void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

/// v.resize(n) where a growth first reserves untouched memory, advises it, and only then writes
/// it (std::vector would value-initialise it with 4 KiB faults). Contents are kept only up to the
/// old size when no growth is needed; callers overwrite every entry they use.
template <class T, class A>
void resize_huge(std::vector<T, A>& v, std::size_t n) {
  if (n > v.capacity()) {
    std::vector<T, A>().swap(v);  // release first: the peak holds one copy, not two
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

/// An allocator whose value-less construct leaves the element uninitialised: a buffer that is
/// written completely before it is read is not zeroed a second time after the kernel's fresh
/// zero pages (a memset of every fresh byte, ~7 % of a one-shot VGA run).
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}  // NOLINT: rebinding
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

}  // namespace onlinesurg::stereo::detail

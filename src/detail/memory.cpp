#include "detail/memory.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <thread>

// Linux 5.14; older kernels answer EINVAL and the block is simply faulted in by its writer.
#ifndef MADV_POPULATE_WRITE
#define MADV_POPULATE_WRITE 23
#endif

namespace rgnf::detail {

void advise_huge_pages(void* p, size_t bytes) {
  constexpr size_t kMinBytes = size_t{4} << 20;
  constexpr std::uintptr_t kAlign = std::uintptr_t{2} << 20;
  if (p == nullptr || bytes < kMinBytes) return;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kAlign - 1) & ~(kAlign - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kAlign - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

void prefault_in_background(void* p, size_t bytes) {
  constexpr size_t kMinBytes = size_t{64} << 20;
  constexpr std::uintptr_t kPage = 4096;
  static constexpr std::uintptr_t kStep = std::uintptr_t{2} << 20;
  if (p == nullptr || bytes < kMinBytes) return;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kPage - 1) & ~(kPage - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kPage - 1);
  // In steps, so that a failure (the block freed, an old kernel) stops the thread early.
  std::thread([begin, end] {
    for (std::uintptr_t x = begin; x < end; x += kStep) {
      if (::madvise(reinterpret_cast<void*>(x), std::min(kStep, end - x), MADV_POPULATE_WRITE) != 0) return;
    }
  }).detach();
}

}  // namespace rgnf::detail

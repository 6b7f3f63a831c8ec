#include "detail/memory.h"

#include <sys/mman.h>

#include <cstdint>

namespace rgnf::detail {

void advise_huge_pages(void* p, size_t bytes) {
  constexpr size_t kMinBytes = size_t{4} << 20;
  constexpr std::uintptr_t kAlign = std::uintptr_t{2} << 20;
  if (p == nullptr || bytes < kMinBytes) return;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kAlign - 1) & ~(kAlign - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kAlign - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

}  // namespace rgnf::detail

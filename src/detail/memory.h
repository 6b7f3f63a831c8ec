#pragma once
// Large arrays and transparent huge pages. On the machines we run on, first touching a 4 KiB page
// costs microseconds (a page fault under virtualisation): filling a 100 MB array that way takes
// longer than the arithmetic done on it. Advising the kernel to back big blocks with 2 MiB pages
// before their first touch removes most of those faults. Advice only: harmless where unsupported.

#include <cstddef>
#include <vector>

namespace rgnf::detail {

/// Advises transparent huge pages for the 2 MiB-aligned part of [p, p + bytes) if bytes is large.
void advise_huge_pages(void* p, size_t bytes);

/// Faults in the pages of [p, p + bytes) on a background thread, leaving their contents as they are
/// (MADV_POPULATE_WRITE), if bytes is large. Under this VM most of a page fault's cost is the host
/// backing fresh guest memory, so a block about to be filled front to back (a Cholesky factor) is
/// ready sooner when the other CPU faults it in ahead of the writer. Safe if the block is freed
/// meanwhile: populating an unmapped range fails harmlessly, a reused one keeps its contents.
void prefault_in_background(void* p, size_t bytes);

/// Resizes v to n elements, advising huge pages for a fresh buffer before it is first written.
template <class T>
void resize_huge(std::vector<T>& v, size_t n) {
  if (v.capacity() < n) {
    std::vector<T>().swap(v);
    v.reserve(n);
    advise_huge_pages(v.data(), n * sizeof(T));
  }
  v.resize(n);
}

}  // namespace rgnf::detail

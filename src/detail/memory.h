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

#pragma once
/// \file
/// Internal: large buffers backed by transparent huge pages. A fresh buffer is faulted in page
/// by page at its first touch, and on a virtual machine a 4 KiB fault costs microseconds: the
/// first search of a 200,000-point block faulted in ~100 MB, most of a fresh object's time
/// (docs/performance.md). Advised with madvise(MADV_HUGEPAGE), the kernel (in its default
/// `madvise` mode) faults 2 MiB at a time instead. This touches only the buffer's own memory:
/// no process-wide setting changes.

#include <cstddef>
#include <vector>

namespace sphns::detail {

/// Asks the kernel to back the 2 MiB-aligned interior of [p, p + bytes) with huge pages when it
/// is first touched. Linux only; elsewhere, for small buffers or when the call fails, nothing.
void advise_huge_pages(void* p, std::size_t bytes) noexcept;

/// v.resize(n), and when that needs more capacity (at least `capacity` elements), the new
/// buffer is advised before its first touch.
template <class T>
void resize_advised(std::vector<T>& v, std::size_t n, std::size_t capacity = 0) {
  if (n > v.capacity()) {
    std::vector<T> grown;
    grown.reserve(capacity > n ? capacity : n);
    advise_huge_pages(grown.data(), grown.capacity() * sizeof(T));
    grown.assign(v.begin(), v.end());
    v.swap(grown);
  }
  v.resize(n);
}

}  // namespace sphns::detail

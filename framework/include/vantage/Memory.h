#pragma once
// Big buffers on huge pages. Where the kernel offers transparent huge pages on request (Linux's
// `madvise` mode, Debian's default), a buffer of tens of megabytes is otherwise first touched one
// 4 KiB page fault at a time: loading a million-triangle mesh spent a third of its time in page
// faults. Advised buffers fault 2 MiB at a time. Nothing changes where the kernel has no THP.
#include <cstddef>
#include <vector>

namespace vantage {

/// Asks the kernel to back [data, data + bytes) with huge pages (the whole 2 MiB pages inside
/// it; smaller ranges are left alone). Harmless where unsupported.
void adviseHugePages(const void* data, std::size_t bytes);

/// Reserves room for n elements and advises it onto huge pages before anything touches it.
template <class T, class A>
void reserveHuge(std::vector<T, A>& v, std::size_t n) {
  const bool fresh = n > v.capacity();
  v.reserve(n);
  if (fresh) adviseHugePages(v.data(), v.capacity() * sizeof(T));
}

/// A vector of n elements on huge pages (for the big temporaries), value-initialised (which
/// leaves an Eigen vector's coefficients unset)...
template <class T>
std::vector<T> hugeVector(std::size_t n) {
  std::vector<T> v;
  reserveHuge(v, n);
  v.resize(n);
  return v;
}
/// ... or each a copy of `value`.
template <class T>
std::vector<T> hugeVector(std::size_t n, const T& value) {
  std::vector<T> v;
  reserveHuge(v, n);
  v.assign(n, value);
  return v;
}

}  // namespace vantage

#pragma once
// Work over threads, the one way every stage and backend does it: items taken on demand, the
// termination checked before each, progress from the calling thread.
#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>

#include <boost/sort/spreadsort/integer_sort.hpp>

#include "vantage/Progress.h"
#include "vantage/Termination.h"

namespace vantage {

/// The cores this process may run on (its CPU affinity: a launcher's binding, taskset, a
/// container's or Slurm's cgroup), at least 1: what `threads` 0 means.
unsigned usableCores();

/// Runs `body(k)` for k in [0, count) on `threads` threads (0: all cores), checking `stop`
/// before each item and advancing `progress` (from the calling thread only). Rethrows the
/// first exception; throws InterruptedError when stopped.
void parallelFor(std::size_t count, int threads, const Termination& stop, ProgressReporter& progress,
                 const std::function<void(std::size_t)>& body);

/// Runs a() on the calling thread and b() on a second one, at once where two cores are usable
/// (else one after the other); rethrows the first exception once both have ended.
void bothAtOnce(const std::function<void()>& a, const std::function<void()>& b);

/// Sorts [first, last) into runs of equal items and passes each run to visit(runFirst, runLast,
/// part), on two cores: the items are split by half(item) (0 or 1, the same for every item of
/// a run), and each part is sorted by sort(partFirst, partLast) and its runs visited on its own
/// thread (part 0 or 1), so visit may touch only what belongs to its run, or state of its part.
/// Runs are found with same(a, b). Within a part the runs come in sorted order; across the
/// parts their order is not defined. Few items are one part.
template <class It, class Half, class Sort, class Same, class Visit>
void sortedRuns(It first, It last, Half half, Sort sort, Same same, Visit visit) {
  auto runs = [&](It f, It l, int part) {
    sort(f, l);
    for (It i = f; i != l;) {
      It j = std::next(i);
      while (j != l && same(*i, *j)) ++j;
      visit(i, j, part);
      i = j;
    }
  };
  if (last - first < (1 << 16)) return runs(first, last, 0);
  const It mid = std::partition(first, last, [&](const auto& item) { return half(item) == 0; });
  bothAtOnce([&] { runs(first, mid, 0); }, [&] { runs(mid, last, 1); });
}

/// sortedRuns over (64-bit key, value) pairs, in runs of one key: an integer sort by the key
/// (Boost's spreadsort), the parts split by the parity of the key's bits.
template <class It, class Visit>
void keyedRuns(It first, It last, Visit visit) {
  sortedRuns(
      first, last, [](const auto& e) { return std::popcount(static_cast<std::uint64_t>(e.first)) & 1; },
      [](It f, It l) {
        boost::sort::spreadsort::integer_sort(
            f, l, [](const auto& e, unsigned offset) { return static_cast<std::uint64_t>(e.first) >> offset; },
            [](const auto& a, const auto& b) { return a.first < b.first; });
      },
      [](const auto& a, const auto& b) { return a.first == b.first; }, visit);
}

}  // namespace vantage

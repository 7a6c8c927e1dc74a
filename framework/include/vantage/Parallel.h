#pragma once
// Work over threads, the one way every stage and backend does it: items taken on demand, the
// termination checked before each, progress from the calling thread.
#include <cstddef>
#include <functional>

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

}  // namespace vantage

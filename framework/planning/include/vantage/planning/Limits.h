#pragma once
// Resource limits of a planning job: memory is estimated and checked before any work starts, so
// a job that cannot fit is refused with its estimate instead of being killed hours later; time
// bounds the run through its Termination (docs/config.md, `limits`).
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "vantage/Termination.h"

namespace vantage::planning {

struct ResourceLimits {
  double memoryBytes = 0;  ///< what the job may use; 0: no limit
  bool memoryFromConfig = false;  ///< set by the user (the refusal then names limits.memory_mb)
  double timeSeconds = 0;  ///< 0: no time limit
};

/// Memory this process may still take: MemAvailable of /proc/meminfo, or the cgroup's limit
/// when lower (containers); 0 when neither can be read.
double availableMemoryBytes();

/// Peak resident memory of this process so far (getrusage), in bytes.
double peakMemoryBytes();

/// An estimate of a job's peak memory, by part (bytes); every job starts with the program and
/// its libraries (96 MiB).
struct MemoryEstimate {
  std::vector<std::pair<std::string, double>> parts{{"program and libraries", 96.0 * (1 << 20)}};
  void add(const std::string& what, double bytes) { parts.emplace_back(what, bytes); }
  double total() const;
  nlohmann::json toJson() const;  ///< {"total_mb": .., "parts_mb": {..}}
  /// The report's `memory`: {"estimate": toJson(), "peak_mb": the process's peak so far}.
  nlohmann::json report() const;
};

/// Throws an Error (exit code 1) naming the estimate, its largest parts and the limit when the
/// estimate exceeds it.
void checkMemory(const ResourceLimits& limits, const MemoryEstimate& estimate);

/// The job's termination: the process-wide interrupt, and the time limit when one is set.
Termination jobTermination(const ResourceLimits& limits);

}  // namespace vantage::planning

#include "vantage/planning/Limits.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "vantage/Error.h"

namespace vantage::planning {

namespace {
std::string mib(double bytes) {
  std::ostringstream ss;
  ss << std::fixed << std::setprecision(bytes < 10.0 * (1 << 20) ? 1 : 0) << bytes / (1 << 20) << " MiB";
  return ss.str();
}
}  // namespace

double availableMemoryBytes() {
  double available = 0;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (meminfo >> key >> kb >> unit)
    if (key == "MemAvailable:") {
      available = kb * 1024;
      break;
    }
  // cgroup v2, then v1: a container's limit may be far below the machine's memory.
  for (const char* file : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(file);
    std::string text;
    if (!(in >> text) || text == "max") continue;
    try {
      const double limit = std::stod(text);
      double used = 0;
      std::ifstream cur(std::string(file).find("memory.max") != std::string::npos ? "/sys/fs/cgroup/memory.current"
                                                                                  : "/sys/fs/cgroup/memory/memory.usage_in_bytes");
      cur >> used;
      if (limit > 0 && limit < 1e18) available = available > 0 ? std::min(available, limit - used) : limit - used;
    } catch (const std::exception&) {
    }
    break;
  }
  return std::max(0.0, available);
}

double peakMemoryBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;  // kilobytes on Linux
}

double MemoryEstimate::total() const {
  double t = 0;
  for (const auto& [what, bytes] : parts) t += bytes;
  return t;
}

nlohmann::json MemoryEstimate::toJson() const {
  nlohmann::json p = nlohmann::json::object();
  for (const auto& [what, bytes] : parts) p[what] = std::round(bytes / (1 << 20) * 10) / 10;
  return {{"total_mb", std::round(total() / (1 << 20) * 10) / 10}, {"parts_mb", p}};
}

nlohmann::json MemoryEstimate::report() const {
  return {{"estimate", toJson()}, {"peak_mb", std::round(peakMemoryBytes() / (1 << 20) * 10) / 10}};
}

void checkMemory(const ResourceLimits& limits, const MemoryEstimate& estimate) {
  if (limits.memoryBytes <= 0 || estimate.total() <= limits.memoryBytes) return;
  auto parts = estimate.parts;
  std::sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string detail;
  for (std::size_t i = 0; i < parts.size() && i < 3; ++i) detail += (i ? ", " : "") + parts[i].first + " " + mib(parts[i].second);
  throw Error(ErrorKind::Runtime,
              "the job would need about " + mib(estimate.total()) + " of memory (" + detail + "), more than " +
                  (limits.memoryFromConfig ? "limits.memory_mb allows (" + mib(limits.memoryBytes) + ")"
                                           : "this machine has available (" + mib(limits.memoryBytes) +
                                                 "; set limits.memory_mb to override)") +
                  "; lower the resolution, the number of points or the mesh's size");
}

Termination jobTermination(const ResourceLimits& limits) {
  if (limits.timeSeconds <= 0) return Termination();
  return Termination::after(std::chrono::duration<double>(limits.timeSeconds));
}

}  // namespace vantage::planning

#include "Limits.h"

namespace vantage::app {

ResourceLimits loadLimits(const ConfigNode& root) {
  ResourceLimits l;
  ConfigNode node = root["limits"];
  if (node.defined()) {
    if (!node.isMap()) node.fail("expected a map: {memory_mb: M, time_s: T}");
    node.allowOnly({"memory_mb", "time_s"});
    if (node["memory_mb"].defined()) {
      l.memoryBytes = node["memory_mb"].asDouble(1.0, 1e9) * (1 << 20);
      l.memoryFromConfig = true;
    }
    if (node["time_s"].defined()) l.timeSeconds = node["time_s"].asDouble(1e-3, 1e9);
  }
  if (!l.memoryFromConfig) l.memoryBytes = availableMemoryBytes();
  return l;
}

}  // namespace vantage::app

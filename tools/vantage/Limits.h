#pragma once
// The `limits` section of a config ({memory_mb, time_s}), read into the planning library's
// ResourceLimits (vantage/planning/Limits.h).
#include "vantage/Config.h"
#include "vantage/planning/Limits.h"

namespace vantage::app {

using planning::availableMemoryBytes;
using planning::checkMemory;
using planning::jobTermination;
using planning::MemoryEstimate;
using planning::peakMemoryBytes;
using planning::ResourceLimits;

/// Reads the optional `limits` section; without memory_mb, the limit is what the machine has
/// available.
ResourceLimits loadLimits(const ConfigNode& root);

}  // namespace vantage::app

#pragma once
// How `vantage bench` times a plugin (Bench.cpp, BenchKinds.cpp): the section's `runs` (default
// 3) and `warmup` (default 1), and the loop that times warm-up then timed runs, saying each.
#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include "vantage/Config.h"
#include "vantage/Progress.h"

namespace vantage::app {

struct BenchTiming {
  int runs = 3, warmup = 1;
};

inline BenchTiming readBenchTiming(const ConfigNode& bench) {
  BenchTiming t;
  if (bench["runs"].defined()) t.runs = static_cast<int>(bench["runs"].asInt(1, 1000));
  if (bench["warmup"].defined()) t.warmup = static_cast<int>(bench["warmup"].asInt(0, 100));
  return t;
}

/// Runs `work` warmup + runs times, each run said through `progress` under `label`; the seconds
/// of the timed runs, sorted (the median is the middle one).
template <class F>
std::vector<double> timedRuns(const BenchTiming& t, const std::string& label, ProgressReporter& progress, F&& work) {
  std::vector<double> seconds;
  for (int r = 0; r < t.warmup + t.runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    work();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (r >= t.warmup) seconds.push_back(s);
    progress.message(label + " run " + std::to_string(r + 1) + "/" + std::to_string(t.warmup + t.runs) +
                     (r < t.warmup ? " (warm-up)" : "") + ": " + std::to_string(s) + " s");
  }
  std::sort(seconds.begin(), seconds.end());
  return seconds;
}

}  // namespace vantage::app

#pragma once
// Setups and tip orientations planned together for bent probes and articulating heads.
#include <vector>

#include <nlohmann/json.hpp>

#include "ApproachCheck.h"
#include "Job.h"
#include "vantage/Probe.h"
#include "vantage/SetCover.h"

namespace vantage::app {

/// A plan of setups and PIPs: what planBent returns, and what the inspection job fills itself
/// for a straight probe (its fields are the report's).
struct BentPlan {
  nlohmann::json candidates, setups, pips, cover, timings;
  std::vector<int> assigned;            ///< per feature: its setup (index into setups), or -1
  std::vector<Vec3> setupOf;            ///< per feature: the ram direction of its setup
  std::vector<std::size_t> unplanned;   ///< features with D2 non-empty but no usable state
  std::vector<std::size_t> unapproachable;  ///< features whose usable states all failed approach
  std::vector<std::string> warnings;
  std::size_t setupCount = 0, orientationCount = 0;
  double lowerBound = 0.0;              ///< on the number of setups
  bool optimal = false;
};

/// `candidates` of the config: {resolution: N} (default 8: the pixel centres inside some D2) or
/// {directions: [...]}. With `approach`, every chosen (setup, orientation, feature) is also
/// verified for its approach path, and failures are removed before the cover is solved again.
BentPlan planBent(const ConfigNode& root, ProbeModel& probe, const ProbeContext& context,
                  const std::vector<Feature>& features, const std::vector<FeatureAccessibility>& results,
                  SetCoverSolver& solver, ApproachCheck* approach = nullptr);

}  // namespace vantage::app

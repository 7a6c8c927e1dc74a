#pragma once
// Approach verification of PIPs for the inspection job: every point of a feature in one CMM
// state, through the configured ApproachVerifier; outcomes cached per (feature, state).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "Job.h"
#include "vantage/Approach.h"
#include "vantage/Feature.h"
#include "vantage/Probe.h"

namespace vantage::app {

class ApproachCheck {
 public:
  ApproachCheck(std::shared_ptr<ApproachVerifier> verifier, const Scene& scene, const ProbeModel& probe,
                const std::vector<Feature>& features, const std::vector<FeatureAccessibility>& results,
                const Termination& stop, std::function<void(const ApproachEvent&)> observer = {});
  /// Verifies every point of feature f in the state; the failure's reason, or nothing.
  std::optional<std::string> failure(std::size_t feature, const ProbeState& state);
  /// The report of a verified (or failed) state: status, planner, length, path of the first
  /// point, and one entry per point.
  nlohmann::json report(std::size_t feature, const ProbeState& state);
  std::size_t calls() const { return calls_; }
  double seconds() const { return seconds_; }

 private:
  using Key = std::tuple<std::size_t, double, double, double, double, double, double>;
  static Key key(std::size_t feature, const ProbeState& s);
  std::shared_ptr<ApproachVerifier> verifier_;
  const Scene& scene_;
  const ProbeModel& probe_;
  const std::vector<Feature>& features_;
  const std::vector<FeatureAccessibility>& results_;
  const Termination& stop_;
  std::function<void(const ApproachEvent&)> observer_;
  std::map<Key, nlohmann::json> done_;
  std::size_t calls_ = 0;
  double seconds_ = 0;
};

}  // namespace vantage::app

#pragma once
// Approach verification of PIPs: every point of a feature in one CMM state, through an
// ApproachVerifier; outcomes cached per (feature, state), so that the cover's feedback loop and
// the plan's report ask the verifier once.
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "vantage/Approach.h"
#include "vantage/Feature.h"
#include "vantage/Probe.h"
#include "vantage/Progress.h"
#include "vantage/planning/Inspection.h"

namespace vantage::planning {

class ApproachCheck {
 public:
  ApproachCheck(std::shared_ptr<ApproachVerifier> verifier, const Scene& scene, const ProbeModel& probe,
                const std::vector<Feature>& features, const std::vector<FeatureAccessibility>& cones,
                const Termination& stop, std::function<void(const ApproachEvent&)> observer = {});
  /// Verifies every point of feature f in the state (up to the first failing point).
  const ApproachOutcome& outcome(std::size_t feature, const ProbeState& state);
  /// Verifies the pairs not verified yet over the cluster's ranks, where it has more than one
  /// and no observer watches (an observer sees each verification as it is made, on rank 0):
  /// the outcomes `outcome` then returns are the ones it would have found, each request's
  /// result its own (docs/planning.md, "Distributed runs").
  void prefetch(const std::vector<std::pair<std::size_t, ProbeState>>& pairs, Cluster* cluster, ProgressReporter& progress);
  /// The failure's reason, or nothing when every point is verified.
  std::optional<std::string> failure(std::size_t feature, const ProbeState& state);
  std::size_t calls() const { return calls_; }
  double seconds() const { return seconds_; }
  /// The verifier, its obstacles in the scene, the calls and the time.
  ApproachTotals totals() const;

 private:
  using Key = std::tuple<std::size_t, double, double, double, double, double, double>;
  static Key key(std::size_t feature, const ProbeState& s);
  /// The requests of every point of feature f in the state, in order.
  std::vector<ApproachRequest> requests(std::size_t feature, const ProbeState& state) const;
  /// The outcome of f in the state from the results of its requests (in order, the last one
  /// the first failure if any), kept.
  const ApproachOutcome& record(std::size_t feature, const ProbeState& state, std::vector<ApproachResult> results);
  std::shared_ptr<ApproachVerifier> verifier_;
  const Scene& scene_;
  const ProbeModel& probe_;
  const std::vector<Feature>& features_;
  const std::vector<FeatureAccessibility>& cones_;
  const Termination& stop_;
  std::function<void(const ApproachEvent&)> observer_;
  std::map<Key, ApproachOutcome> done_;
  std::size_t calls_ = 0;
  double seconds_ = 0;
};

}  // namespace vantage::planning

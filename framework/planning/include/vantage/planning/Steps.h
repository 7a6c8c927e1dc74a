#pragma once
// The steps of planInspection() (vantage/planning/Inspection.h), each callable on its own: the
// cones, the blockers, the candidate setup directions and their coverage rows, the straight- and
// bent-probe cover with approach feedback, and the margins (docs/planning.md, "Steps").
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <boost/dynamic_bitset.hpp>

#include "vantage/ProbeCheck.h"
#include "vantage/planning/ApproachCheck.h"
#include "vantage/planning/Inspection.h"

namespace vantage::planning {

/// The plugins of a problem behind the guards that check what they return (vantage/Guard.h):
/// planInspection() calls them only so.
InspectionProblem guardedPlugins(const InspectionProblem& problem);

/// Step 1. The cones of every feature, appended to `out` a chunk of features at a time, so that
/// a stop (InterruptedError) keeps the features finished.
void computeCones(const InspectionProblem& problem, std::vector<FeatureAccessibility>& out, const Termination& stop,
                  ProgressReporter& progress);

/// Step 2. For each feature with an empty cone, the bodies that alone remove directions from it
/// (each body as the only obstacle). Leaves the backend's obstacles as the whole scene.
std::map<std::size_t, std::vector<Blocker>> findBlockers(const InspectionProblem& problem,
                                                         const std::vector<FeatureAccessibility>& cones,
                                                         const Termination& stop, ProgressReporter& progress);

/// Which of the columns (accessible features) a setup direction serves.
using RowTest = std::function<boost::dynamic_bitset<>(const Vec3& direction)>;

/// The exact row test of a straight probe: a direction serves a column when the probe's whole
/// geometry along it is free at every point of the feature (ProbeCheck against the scene); exact
/// cones answer for themselves. `columns` are indices into `cones`.
RowTest exactRows(const ProbeModel& probe, const ProbeCheck& check, const std::vector<FeatureAccessibility>& cones,
                  const std::vector<std::size_t>& columns);

/// `inner` with the setup rules applied: a direction serves a column only when the straight
/// probe along it keeps the rules (table, probing angle) at every point of the feature.
RowTest ruledRows(const ProbeModel& probe, const SetupRules& rules, const std::vector<Feature>& features,
                  const std::vector<FeatureAccessibility>& cones, const std::vector<std::size_t>& columns, RowTest inner);

/// Candidate setup directions with their rows.
struct CandidateSet {
  std::vector<Vec3> directions;
  SetCoverProblem problem;  ///< rows: directions; columns: the accessible features
  CandidateSummary summary;
  /// Per row and column, the row's direction's clearance in the column's cone (radians,
  /// ConeClearance) where the row serves the column; none given counts as 0.
  std::vector<std::vector<double>> clearance;
};

/// Step 3 (straight probes). Candidate directions: the listed ones, or the six axes and one
/// representative per coverage pattern of a cube map of the `gacs` at `resolution`, plus
/// directions sampled from cones no pixel centre falls in. A row is `rowOf(direction)`, not the
/// pixel's bits: the cones only propose directions. Dominated rows are dropped unless
/// `keepDominated` (approach verification may take the larger row away; the groups are then
/// also split into their connected regions within a cube face).
CandidateSet straightCandidates(const std::vector<ConePtr>& gacs, const CandidateOptions& options, int resolution,
                                bool keepDominated, const RowTest& rowOf);

/// Step 3b (straight probes). The columns no candidate row serves leave the candidates (and
/// `columns`), each named in `out` with why: no candidate direction lies in its cone (`plain`,
/// the row test without the rules), or every one that does breaks a rule. With setups other
/// than from: any, the directions offered are `problem.candidates.directions` (planInspection
/// puts the stable, axis or listed directions there).
void dropUnreachedColumns(CandidateSet& candidates, std::vector<std::size_t>& columns, const InspectionProblem& problem,
                          const SetupRules& rules, const std::vector<FeatureAccessibility>& cones, const RowTest& plain,
                          std::vector<Unmeasurable>& out);

/// Why a feature cannot be measured in a probe state (a move that hits a body), or nothing.
using PipCheck = std::function<std::optional<std::string>(std::size_t feature, const ProbeState& state)>;

/// Probing moves already computed, by (feature, up, tip direction).
using MovesCache = std::map<std::tuple<std::size_t, double, double, double, double, double, double>, std::vector<PointProbing>>;

/// The probing moves' check of every PIP (probingMoves): the first point whose moves are not
/// free. The moves it computes go into `cache`, when given (planProbing takes them from there).
PipCheck movesCheck(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& cones, const SetupRules& rules,
                    const ProbeCheck& check, MovesCache* cache = nullptr);

/// Step 4 (straight probes). The fewest setups covering the candidates' columns; with `moves`,
/// each feature's probing moves in its setup are checked the same way as with `approach`;
/// each feature's PIP is verified, a failure removes the feature from that row and the cover is
/// solved again until every PIP is verified (or a feature has no candidate left: unapproachable).
/// `columns` map the candidates' columns to features.
SetupPlan coverSetups(const InspectionProblem& problem, const std::vector<std::size_t>& columns, CandidateSet candidates,
                      ApproachCheck* approach, const Termination& stop, ProgressReporter& progress,
                      const PipCheck* moves = nullptr);

/// Step 3-4 (bent probes and articulating heads). Setups and tip orientations planned together:
/// candidate setups from the features' D2 cones, the probe's usable states per setup, a grouped
/// cover (setups first, orientations second), every PIP checked exactly and the cover solved again
/// without a failing state.
/// With `rules`, a (setup, state) serves a feature only where it keeps them; features every
/// usable state of which breaks one are named in SetupPlan::unmeasurable. With `moves`, a
/// chosen state whose probing moves hit something is refused like a failed approach.
SetupPlan planBentSetups(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& cones,
                         ApproachCheck* approach, const Termination& stop, ProgressReporter& progress,
                         const SetupRules* rules = nullptr, const PipCheck* moves = nullptr);

/// Step 5. The margins of every straight-probe PIP of `plan` (on every core, one feature at a
/// time; the probe's geometry asked for in this thread).
std::map<std::size_t, Margin> setupMargins(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& cones,
                                           const SetupPlan& plan, const ProbeCheck& check);

/// Step 7. Every PIP's probing moves (probingMoves, on every core; those in `cache` as they
/// are there); a move that is not free
/// becomes a warning naming the feature and the point.
void planProbing(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& cones, const SetupRules& rules,
                 const ProbeCheck& check, SetupPlan& plan, const MovesCache* cache = nullptr);

}  // namespace vantage::planning

#pragma once
// The measurement sequence and its cycle time (docs/planning.md, "Sequence and cycle time"):
// within each setup, the order of its points (and so of its head orientations) that makes the
// estimated time least, every move between two points by a route whose whole probe is checked
// against every body — straight between the approach points where that is free and quicker,
// else up to the clearance plane, across and down, and for a head index up to where the head
// turns clear of the scene, or by the approach verifier's planned transit where that is quicker —
// and the cycle time split into setup changes, index changes, moves and probing. Small setups
// are sequenced exactly (Held–Karp); larger ones by nearest neighbour and local search, with a
// lower bound and the gap to it.
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vantage/Probe.h"
#include "vantage/ProbeCheck.h"
#include "vantage/Scene.h"
#include "vantage/Termination.h"
#include "vantage/Types.h"
#include "vantage/planning/Setups.h"

namespace vantage::planning {

struct InspectionProblem;
struct SetupPlan;

/// How the points of a setup are ordered.
enum class SequenceMethod {
  Optimised,         ///< least estimated time: exact up to SequenceOptions::exactUpTo points, else heuristic with a bound
  NearestNeighbour,  ///< from the first point of the plan's order, always the quickest next point
  FeatureOrder       ///< the plan's order: PIPs as planned, each feature's points as sampled
};
const char* toString(SequenceMethod method);

struct SequenceOptions {
  SequenceMethod method = SequenceMethod::Optimised;
  /// Setups of at most this many points are sequenced exactly (at most 16).
  std::size_t exactUpTo = 12;
  /// Move straight between consecutive points' approach points where that is free and quicker
  /// than the clearance plane (off: always by the clearance plane).
  bool directMoves = true;
  /// Setups of at most this many points have the route between every two points worked out and
  /// checked; in a larger one only those from each point to its `neighbours` nearest (by
  /// approach point, same head orientation) are, the others are priced over the clearance plane
  /// and checked where the sequence takes them.
  std::size_t allPairsUpTo = 400;
  std::size_t neighbours = 16;
  /// With an approach verifier (InspectionProblem::approach): where the straight move between
  /// two points of one head orientation collides, the verifier's transit between their approach
  /// points (ApproachRequest::start), checked again here, is taken where it is quicker than the
  /// clearance route or that route could not be verified.
  bool plannedTransits = true;
};

enum class MoveKind {
  Descend,    ///< from the clearance plane (or where the head turned) down to a point's approach point
  Probe,      ///< the touch: approach point to contact along the normal, and the retract
  Direct,     ///< straight from one approach point to the next
  Clearance,  ///< up to the clearance plane, across and down to the next approach point
  Rise,       ///< up from an approach point to the clearance plane (or where the head turns)
  Index,      ///< the head turns to the next orientation (waypoints: the ball before and after)
  Transit     ///< from one approach point to the next along the approach verifier's planned path
};
const char* toString(MoveKind kind);

struct Move {
  MoveKind kind = MoveKind::Direct;
  std::vector<Vec3> waypoints;  ///< ball centres, from the start; the probe stops at each
  double seconds = 0.0;
  /// The PIP and point a Probe measures, a Descend goes to, an Index turns the head for.
  std::optional<std::size_t> pip, point;
  bool verified = true;   ///< every segment checked free of every body
  std::string collision;  ///< what a segment hits when not verified
  std::string planner;    ///< a Transit: the verifier's planner ("direct" or the OMPL planner's name)
};

/// One setup's sequence: the points in measuring order and every move.
struct SetupSequence {
  std::size_t setup = 0;  ///< index into SetupPlan::setups
  std::vector<std::pair<std::size_t, std::size_t>> order;  ///< (PIP, point) in measuring order
  std::vector<Move> moves;
  double seconds = 0.0;     ///< moves, index changes and probing
  double lowerBound = 0.0;  ///< no order of this setup's points takes less (under the move model)
  bool optimal = false;     ///< seconds == lowerBound: solved exactly
  std::string solver;       ///< "held-karp", "nearest-neighbour+2-opt+or-opt" (with " (16 nearest)" over neighbour lists), "nearest-neighbour", "feature-order"
  std::size_t indexChanges = 0;
  std::size_t transits = 0;  ///< moves by a planned transit
};

/// The estimated cycle time and its parts (seconds).
struct CycleTime {
  double total = 0.0;
  double setupChanges = 0.0;  ///< MachineModel::setupChangeTime per setup after the first
  double indexChanges = 0.0;  ///< MachineModel::indexTime per head index
  double moves = 0.0;         ///< positioning moves (descend, direct, clearance, rise)
  double probing = 0.0;       ///< touches and retracts
};

struct Sequence {
  SequenceMethod method = SequenceMethod::Optimised;
  std::vector<SetupSequence> setups;  ///< in the plan's setup order
  CycleTime cycle;
  double lowerBound = 0.0;  ///< of the whole cycle: the setups' bounds and the setup changes
  bool optimal = false;     ///< every setup solved exactly
  std::vector<std::string> warnings;  ///< moves that could not be verified free
};

/// Sequences every setup of the plan (its PIPs' probing moves, SetupPlan::pips[].probing) with
/// the machine's speeds (problem.machine) and the collision check of the whole probe.
Sequence sequencePlan(const InspectionProblem& problem, const SetupPlan& plan, const SetupRules& rules, const ProbeCheck& check,
                      const SequenceOptions& options, const Termination& stop = Termination());

/// An open path through n nodes: `start[i]` to begin at node i, the cost to go from i to j,
/// `end[i]` to finish at i (infinity: not allowed). What the sequencer solves per setup.
///
/// The costs are either dense, `cost[i * n + j]`, or, for a large setup, given by `costOf`
/// (with `cost` empty): then `boundOf` is at most the true cost of every pair (for the lower
/// bound) and `neighbours` lists each node's candidate successors for the local search.
struct PathProblem {
  std::size_t n = 0;
  std::vector<double> start, end, cost;
  std::function<double(std::size_t, std::size_t)> costOf, boundOf;
  /// Candidate successors of each node (empty: every node is a candidate of every other).
  std::vector<std::vector<std::size_t>> neighbours;
  double at(std::size_t i, std::size_t j) const { return cost.empty() ? costOf(i, j) : cost[i * n + j]; }
  /// At most the cost of going from i to j by any route (at() where no boundOf is given).
  double bound(std::size_t i, std::size_t j) const { return boundOf ? boundOf(i, j) : at(i, j); }
};

struct PathSolution {
  std::vector<std::size_t> order;
  double cost = 0.0, lowerBound = 0.0;
  bool optimal = false;
};

/// The cost of visiting the nodes in `order` (every node once).
double pathCost(const PathProblem& problem, const std::vector<std::size_t>& order);
/// Exact by dynamic programming over subsets (Held–Karp): n at most 16.
PathSolution solvePathExactly(const PathProblem& problem);
/// Nearest neighbour from many starts (every node of a small problem, one of a large one),
/// improved by 2-opt and Or-opt moves until none helps (or `stop`; over PathProblem::neighbours
/// where given), with pathLowerBound() as the bound.
PathSolution solvePathHeuristically(const PathProblem& problem, const Termination& stop = Termination());
/// Nearest neighbour from `first`.
std::vector<std::size_t> nearestNeighbourPath(const PathProblem& problem, std::size_t first);
/// A lower bound on every path: a minimum spanning tree of the cheaper direction of each pair
/// (a path is a spanning tree; PathProblem::bound()) plus the cheapest start and end at
/// different nodes.
double pathLowerBound(const PathProblem& problem);

}  // namespace vantage::planning

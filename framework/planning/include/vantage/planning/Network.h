#pragma once
// Station networks (docs/calibration.md, "Registration"): a tracker crew ties its stations into
// one frame through reference points that two stations both measure (SpatialAnalyzer's USMN
// bundles them so). Two stations are linked when they share at least k reference points that are
// not all on one line; a plan is one network when its link graph is connected. The fewest stations
// that see every target and form one network are found exactly by a set-cover solver that honours
// side constraints (row generation: each disconnected solution adds the cut that some station
// next to one of its parts must be chosen as well), with a proof, or by growing a cover into a
// network (shortest paths between its parts) where the solver cannot take constraints.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <boost/dynamic_bitset.hpp>

#include "vantage/Progress.h"
#include "vantage/SetCover.h"
#include "vantage/Termination.h"
#include "vantage/Types.h"
#include "vantage/Visibility.h"

namespace vantage::planning {

/// How the stations are tied into one frame, and how often each target is measured.
struct Registration {
  /// Reference points (floor nests, fixture points) stations measure to be registered; with
  /// targetsAsReferences the targets serve as well (after these, in their order).
  std::vector<MeasurementTarget> references;
  bool targetsAsReferences = false;
  /// Two stations are linked when they both see at least this many reference points, not all on
  /// one line (at least 3: a rigid transformation needs three points off a line); the stations
  /// must form one connected network. 0: no registration is asked for.
  std::size_t sharedPoints = 0;
  /// The shared points are off one line when one of them lies at least this far from the line
  /// through the two farthest apart; none: 1% of the problem's size (calibrationSize()).
  std::optional<double> minOffset;
  /// Every seen target measured from at least this many stations (a target fewer positions see is
  /// asked for as often as it can be seen, with a warning).
  std::size_t redundancy = 1;
  /// Rounds of solving with connectivity cuts before the best network found is returned unproven.
  std::size_t maxRounds = 200;
  bool required() const { return sharedPoints > 0; }
  bool active() const { return required() || redundancy > 1; }
};

/// Two stations and the reference points both see.
struct StationLink {
  std::size_t a = 0, b = 0;          ///< indices into the cover's stations, a < b
  std::vector<std::size_t> shared;   ///< indices into the references, ascending
};

/// Per target (column of the rows): min(redundancy, how many rows hold it) — how often a plan
/// can be asked to measure it; 0 for a target no row holds.
std::vector<std::size_t> targetDemands(const std::vector<boost::dynamic_bitset<>>& rows, std::size_t columns,
                                       std::size_t redundancy);

/// True when the points are not all on one line: one lies at least minOffset from the line
/// through the two farthest apart (fewer than three points never are).
bool offOneLine(const std::vector<Vec3>& points, double minOffset);

/// The reference points two rows of the reference matrix share, when they link the two
/// positions (at least `sharedPoints` of them, off one line); empty otherwise.
std::vector<std::size_t> linkOf(const boost::dynamic_bitset<>& a, const boost::dynamic_bitset<>& b,
                                const std::vector<Vec3>& referencePoints, std::size_t sharedPoints, double minOffset);

/// The link graph over a set of positions: neighbours[i] lists the (indices of the) positions
/// linked to position i. Polls `stop` (InterruptedError).
std::vector<std::vector<std::size_t>> linkGraph(const std::vector<boost::dynamic_bitset<>>& referenceRows,
                                                const std::vector<Vec3>& referencePoints, std::size_t sharedPoints,
                                                double minOffset, const Termination& stop = Termination());

/// The connected parts of the subgraph of `graph` on `nodes` (each part ascending, parts by their
/// first node).
std::vector<std::vector<std::size_t>> connectedParts(const std::vector<std::vector<std::size_t>>& graph,
                                                     const std::vector<std::size_t>& nodes);

/// What networkCover() found.
struct NetworkCover {
  std::vector<std::size_t> stations;  ///< indices into the rows, ascending
  SetCoverStatus status = SetCoverStatus::Stopped;
  double lowerBound = 0.0;
  bool connected = false;   ///< one network (or registration not asked for)
  std::size_t rounds = 0;   ///< solver calls
  std::size_t cuts = 0;     ///< connectivity cuts added
  std::size_t candidates = 0;
  std::string note;
};

/// The fewest rows (positions) such that every column (target) some row holds is held by at least
/// min(redundancy, how many rows hold it) chosen rows and, when registration is required, the
/// chosen rows form one network. Rows are first reduced to those fewer than `redundancy` others
/// dominate (in targets and, with registration, in references too), and to the connected parts of
/// the link graph that could hold a network on their own; none: status Infeasible with a note
/// naming how many targets the best part sees. `demand`, when given, replaces the per-column
/// min(redundancy, rows holding it) (the uncertainty level asks the demands of the unrestricted
/// matrix of a matrix it restricts).
NetworkCover networkCover(const std::vector<boost::dynamic_bitset<>>& targetRows,
                          const std::vector<boost::dynamic_bitset<>>& referenceRows,
                          const std::vector<Vec3>& referencePoints, const Registration& registration, double minOffset,
                          SetCoverSolver& solver, const Termination& stop = Termination(),
                          ProgressReporter& progress = NullProgress::instance(), const std::vector<std::size_t>& demand = {});

}  // namespace vantage::planning

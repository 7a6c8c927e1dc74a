#pragma once
// The calibration planner as a library (docs/planning.md): where may a laser tracker stand so
// that it sees the measurement targets past the obstacles, and which fewest stations see them all
// (the 2005 paper's problem). A typed problem in — the scene, the targets, the observation space
// and how to discretize it, the instrument, the plugins — and a typed plan out: the observation
// positions, the visibility matrix, the stations and how well the cover is proven, why each unseen
// target is unseen, the warnings, and whether the run finished. Each step of planCalibration() is
// a function of its own below. Nothing here reads YAML or writes files.
#include <cstddef>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vantage/ObservationSpace.h"
#include "vantage/Progress.h"
#include "vantage/Scene.h"
#include "vantage/SetCover.h"
#include "vantage/Termination.h"
#include "vantage/Visibility.h"
#include "vantage/planning/Inspection.h"  // PlanStatus, ProblemError
#include "vantage/planning/Limits.h"
#include "vantage/planning/Network.h"
#include "vantage/planning/Uncertainty.h"

namespace vantage::planning {

/// How the observation space becomes observation positions (docs/calibration.md).
struct Discretization {
  /// The lattice spacing; none: the paper's sampling bound D = (2*sqrt(2) - sqrt(6)) * delta_min
  /// from the smallest gap between obstacle images (smallestImageGap), or an eighth of the space's
  /// size when no image has a gap. Ignored for a space of explicit points.
  std::optional<double> spacing;
  /// From a coarse lattice (initialSpacing, else a quarter of the space's size) halving down to
  /// the spacing, each round keeping the earlier positions, stopping once every target is seen.
  bool resample = false;
  double initialSpacing = 0.0;  ///< 0: a quarter of the space's size
  /// A lattice of more positions is coarsened (in steps of 1.25) until it has at most this many;
  /// the plan then says the sampling bound is not met.
  std::size_t maxPositions = 100000;
};

/// The instrument's limits.
struct Instrument {
  double minRange = 0.0;
  double maxRange = std::numeric_limits<double>::infinity();
  /// Trimmed off both ends of every sight line (targets sit on surfaces); none: 1e-5 of the size
  /// of the scene with its targets and observation space.
  std::optional<double> clearance;
  /// The head's elevation limits, degrees above the horizontal of the direction to a target or
  /// reference point (a tracker's head turns through a limited range; the defaults pass all).
  double minElevationDeg = -90.0, maxElevationDeg = 90.0;
  /// The tracker on its tripod as a vertical cylinder of this radius from the floor up to the
  /// head's centre; a position where it would meet a body (obstacles and keep-out volumes) is
  /// removed. 0: no body. The floor: a floor space's height, else the scene's lowest point.
  double bodyRadius = 0.0;
};

/// True when the direction from the station to the point is within the instrument's elevation
/// limits.
bool withinElevation(const Instrument& instrument, const Vec3& station, const Vec3& point);

struct CalibrationProblem {
  /// Every body is an obstacle, except keep-out volumes, which keep instruments out but block no
  /// line of sight. Positions inside a closed body are removed.
  std::shared_ptr<const Scene> scene;
  std::vector<MeasurementTarget> targets;  ///< in world coordinates
  ObservationSpace space;
  Discretization discretization;
  Instrument instrument;
  /// Reference points and the rule that the stations form one network (none asked by default).
  Registration registration;
  /// The tracker's error model, and whether the worst target uncertainty is minimised.
  UncertaintyOptions uncertainty;
  std::shared_ptr<VisibilityBackend> backend;
  std::shared_ptr<SetCoverSolver> solver;
  /// The processes the visibility rows are dealt to (vantage/planning/Distribution.h), each
  /// holding this problem; none, or one process: this one computes everything.
  std::shared_ptr<Cluster> cluster;
};

/// The smallest gap of the obstacles' images in the screen space of a target (the 2005 paper's
/// delta_min), which the lattice must not step over.
struct ImageGap {
  double delta = 0.0;      ///< in length units on the near plane
  std::size_t target = 0;  ///< the target whose screen space it is in
  /// "between": two separate parts of the obstacles' image, as far apart as this; "enclosed": a
  /// hole of the image (a window through one body, or a hole that several images close around),
  /// whose fattest triangle (constrained Delaunay) has this smallest height.
  std::string kind;
  std::vector<std::string> bodies;  ///< the bodies whose images bound the gap
};

/// The spacing the positions were placed at, and why.
struct SpacingChoice {
  double spacing = 0.0;  ///< of the last round's lattice (0: explicit positions)
  double bound = 0.0;    ///< what the sampling bound asks for: given, or from delta_min (0: explicit)
  bool boundMet = true;  ///< false when max_positions made the lattice coarser than the bound
  std::string reason;    ///< where the spacing comes from, in words
  std::optional<ImageGap> gap;  ///< delta_min, when the spacing is the paper's bound
};

/// One round of sampling (one without resampling).
struct SamplingRound {
  double spacing = 0.0;  ///< 0: explicit positions
  std::size_t newPositions = 0, positions = 0, targetsSeen = 0;
};

/// The station cover: the fewest positions that see every seen target (as often as the
/// registration's redundancy asks, and forming one network when it asks for one), each target
/// measured from the first station (most targets first) that sees it.
struct StationCover {
  std::string solver;
  std::vector<std::size_t> stations;  ///< indices into the plan's positions, ascending
  std::vector<std::vector<std::size_t>> assignment;  ///< per station: the targets measured from it
  std::vector<int> stationOf;  ///< per target: the index into `stations` measuring it, or -1
  double lowerBound = 0.0;
  SetCoverStatus status = SetCoverStatus::Optimal;
  std::string note;
  std::size_t candidates = 0;  ///< non-dominated positions the solver chose among
  /// With registration: whether the stations form one network, the linked pairs of stations with
  /// the reference points they share, and the rounds of solving with the cuts they added.
  bool registration = false;
  bool connected = true;
  std::vector<StationLink> links;
  std::size_t rounds = 0, cuts = 0;
  double minOffset = 0.0;  ///< the shared points' least offset from one line, as used
  bool optimal() const { return status == SetCoverStatus::Optimal; }
};

/// Why a target no position sees is unseen.
struct UnseenTarget {
  std::size_t target = 0;
  std::string reason;
  std::size_t admissiblePositions = 0;  ///< within range and acceptance angle
  std::size_t sightLinesExamined = 0;   ///< of those, at most about 512, spread evenly
  std::map<std::string, std::size_t> blockedBy;  ///< body -> examined sight lines it blocks
};

/// How well the plan measures: every target's expanded (k = 2) uncertainty from its station and
/// in the network's frame, the worst of each, and the objective's second level.
struct UncertaintyLevel {
  std::vector<double> targets;  ///< per target, from its station; NaN where it is not measured
  std::vector<double> network;  ///< per target, registration included (Monte Carlo); empty: not simulated
  double worst = 0.0;           ///< the largest of `targets`
  int worstTarget = -1;
  double networkWorst = 0.0;    ///< the largest of `network`
  bool minimized = false;       ///< the stations were chosen for the smallest `worst` among the fewest
  bool proven = false;          ///< no plan of as few stations has a smaller `worst` (when minimized)
  std::size_t solves = 0;       ///< covers solved for the second level
  std::string note;
};

struct CalibrationPlan {
  PlanStatus status = PlanStatus::Complete;
  std::string stoppedIn;   ///< "visibility", "station cover" or "uncertainty" when interrupted
  std::string stopReason;  ///< the interruption's message
  /// The process whose failure stopped a distributed run (RankFailure), when one did.
  std::optional<int> failedRank;
  double clearance = 0.0;  ///< as used
  /// Per target: the closed body it lies inside (no line of sight leaves it), or empty.
  std::vector<std::string> insideOf;
  SpacingChoice spacing;
  std::vector<SamplingRound> rounds;
  std::vector<Vec3> positions;  ///< the observation positions, outside every closed body
  std::map<std::string, std::size_t> removedInside;  ///< body -> lattice positions inside it
  std::map<std::string, std::size_t> removedByBody;  ///< body -> positions where the tracker's body would meet it
  double floorZ = 0.0;  ///< the floor the tracker's body stands on, as used
  VisibilityMatrix matrix;        ///< rows[i][j]: target j visible from position i
  boost::dynamic_bitset<> seen;   ///< per target: seen from some position
  /// The reference points (the registration's, then the targets when they serve), and which of
  /// them each position sees (rows[i][k]: reference k from position i); empty without any.
  std::vector<MeasurementTarget> references;
  VisibilityMatrix referenceMatrix;
  StationCover cover;
  UncertaintyLevel uncertainty;
  std::vector<UnseenTarget> unseen;
  std::vector<std::string> warnings;
  struct Timings {
    double visibility = 0, cover = 0, uncertainty = 0, unseen = 0;  ///< discretization with visibility; cover; uncertainty; explanations
  } timings;
};

/// Checks, before any work, what would make the problem fail part-way or mean nothing: no scene,
/// backend or solver, no targets or duplicate names, a non-finite or zero normal, an empty or
/// non-finite observation space, a spacing or range that is not positive. Throws ProblemError,
/// whose part() is "targets", "observation_space", "instrument", "visibility" or "station_cover".
void checkCalibration(const CalibrationProblem& problem);

/// The diagonal of the box around the scene, the targets and the observation space (the
/// clearance's default is 1e-5 of it).
double calibrationSize(const CalibrationProblem& problem);

/// The job's peak memory, estimated from what it will hold at once: the meshes with the backend's
/// structures, and at most max_positions rows of the visibility matrix.
MemoryEstimate calibrationMemory(const CalibrationProblem& problem);

/// The whole plan: positions (the paper's bound or the given spacing, resampling), the visibility
/// matrix, the station cover, the unseen targets explained. A stop returns what was finished with
/// status Interrupted; errors of plugins and of the problem throw (an InputError when no position
/// is left outside the obstacles).
CalibrationPlan planCalibration(const CalibrationProblem& problem, const Termination& stop = Termination(),
                                ProgressReporter& progress = NullProgress::instance());

// The steps of planCalibration(), each callable on its own.

/// The problem the visibility backends solve (no positions yet): the obstacles (every body but the
/// keep-out volumes), the targets and the instrument's range, with the clearance resolved.
VisibilityProblem visibilityProblem(const CalibrationProblem& problem);

/// Per target: the closed obstacle it lies inside, or empty.
std::vector<std::string> targetsInside(const VisibilityProblem& problem);

/// Per target (those outside the observation space's bounding ball), the image of every body
/// wholly in front of its near plane is the union of its projected triangles (CGAL's Boolean set
/// operations, exact); the gaps are the distances between the union's separate parts and the
/// holes of the union (minus any part inside them), each hole triangulated (CGAL's constrained
/// Delaunay triangulation) and measured by the largest smallest height of its triangles, the
/// quantity the paper's sampling theorem is stated for. Notches that open to the outside are not
/// gaps of their own. Empty when no image has a gap. Throws InterruptedError when stopped.
std::optional<ImageGap> smallestImageGap(const VisibilityProblem& problem, const ObservationSpace& space,
                                         const Termination& stop = Termination());

/// The spacing of the positions: given, or the paper's bound (measuring delta_min), coarsened to
/// keep within max_positions. Explicit points: spacing 0, "explicit positions".
SpacingChoice chooseSpacing(const CalibrationProblem& problem, const VisibilityProblem& visibility,
                            const Termination& stop = Termination(), ProgressReporter& progress = NullProgress::instance());

/// The spacings of the sampling rounds down to `spacing`: one round, or (resampling) halving from
/// the initial spacing. {0} for explicit points.
std::vector<double> samplingRounds(const ObservationSpace& space, const Discretization& discretization, double spacing);

/// The candidates outside every closed body of `obstacles` (a solid index per body); counts the
/// removed ones per body; polls `stop` every 4,096 candidates and shows its progress.
std::vector<Vec3> outsideObstacles(const std::vector<Vec3>& candidates, const ObstacleSet& obstacles,
                                   std::map<std::string, std::size_t>& removed, const Termination& stop = Termination(),
                                   ProgressReporter& progress = NullProgress::instance());

/// The candidates where a vertical cylinder of `radius` from height `floorZ` up to the candidate
/// meets no triangle of `obstacles` (within the radius); counts the removed ones per body (the
/// first one met); polls `stop` every 1,024 candidates.
std::vector<Vec3> clearOfTrackerBody(const std::vector<Vec3>& candidates, const ObstacleSet& obstacles, double floorZ,
                                     double radius, std::map<std::string, std::size_t>& removed,
                                     const Termination& stop = Termination());

/// The fewest rows of the matrix that see every target some row sees (dominated rows dropped
/// first), and each target's station.
StationCover coverStations(const VisibilityMatrix& matrix, SetCoverSolver& solver, const Termination& stop = Termination(),
                           ProgressReporter& progress = NullProgress::instance());

/// The stations as the registration asks for them (networkCover() over the plan's matrices), each
/// target measured from the first station (most targets first) that sees it, the links between
/// the stations. With no network possible, the plain cover with connected = false.
StationCover coverNetworkStations(const VisibilityMatrix& matrix, const VisibilityMatrix& referenceMatrix,
                                  const std::vector<MeasurementTarget>& references, const Registration& registration,
                                  double minOffset, SetCoverSolver& solver, const Termination& stop = Termination(),
                                  ProgressReporter& progress = NullProgress::instance(),
                                  const std::vector<std::size_t>& demand = {});

/// The plan's uncertainty: each target from the station it is assigned to, and (one network, or
/// one station) in the network's frame by Monte Carlo simulation. With problem.uncertainty's
/// `minimize`, first the stations: among covers of as many stations as the plan's, those whose
/// worst target uncertainty (each target from its best chosen station) is smallest, found by
/// bisection over the thresholds a target may not exceed (a cover per threshold), and each
/// target then assigned to its best station. Proven when the first level was and every threshold
/// found too small was found so by a proof.
UncertaintyLevel planUncertainty(const CalibrationProblem& problem, CalibrationPlan& plan, double minOffset,
                                 const Termination& stop = Termination(), ProgressReporter& progress = NullProgress::instance());

/// The reference points of a problem: the registration's, then the targets where they serve.
std::vector<MeasurementTarget> referencePoints(const CalibrationProblem& problem);

/// Why each target of `problem` (with its positions) that `seen` lacks is unseen: inside a body,
/// no admissible position, or every line of sight blocked, with the bodies that block them.
std::vector<UnseenTarget> explainUnseen(const VisibilityProblem& problem, const boost::dynamic_bitset<>& seen,
                                        const std::vector<std::string>& insideOf, const Instrument& instrument = Instrument());

}  // namespace vantage::planning

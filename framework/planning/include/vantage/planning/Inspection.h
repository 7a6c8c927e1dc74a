#pragma once
// The inspection planner as a library (docs/planning.md): a typed problem in — the scene, the
// features, the plugins chosen — and a typed plan out: every feature's cones, the setups and
// their PIPs, how well the cover is proven, the warnings, and whether the run finished. Each step
// of planInspection() is a function of its own (vantage/planning/Steps.h) that tests and programs
// can call. Nothing here reads YAML or writes files: the command-line tool's config reader and
// report writer are adapters over these types.
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "vantage/Accessibility.h"
#include "vantage/Approach.h"
#include "vantage/Cone.h"
#include "vantage/Error.h"
#include "vantage/Feature.h"
#include "vantage/Probe.h"
#include "vantage/Progress.h"
#include "vantage/Scene.h"
#include "vantage/SetCover.h"
#include "vantage/Termination.h"
#include "vantage/planning/Geometry.h"
#include "vantage/planning/Limits.h"
#include "vantage/planning/Sequence.h"
#include "vantage/planning/Setups.h"

namespace vantage::planning {

class Cluster;  // vantage/planning/Distribution.h

/// A problem that cannot be planned as stated, found before any work: `part` names what to
/// change ("probe", "accessibility", "cone", "setup_cover", "candidates", "approach"), the
/// message why. The config reader turns it into a ConfigError at that section's line.
class ProblemError : public Error {
 public:
  ProblemError(std::string part, const std::string& what) : Error(ErrorKind::Config, what), part_(std::move(part)) {}
  const std::string& part() const noexcept { return part_; }

 private:
  std::string part_;
};

/// Where candidate setup directions come from.
struct CandidateOptions {
  /// Exactly these directions (normalized by the planner), when not empty.
  std::vector<Vec3> directions;
  /// Otherwise the pixel centres of a cube map of this resolution (with the six axes first);
  /// 0: the backend's grid for a straight probe (64 for exact cones), 8 for a bent probe.
  int resolution = 0;
};

/// One approach verification the planner made, for observers (the planner benchmark).
struct ApproachEvent {
  const std::string& feature;
  std::size_t point;  ///< index within the feature
  const ApproachRequest& request;
  const ApproachResult& result;
  double seconds;
};

struct InspectionProblem {
  std::shared_ptr<const Scene> scene;
  std::vector<Feature> features;
  std::shared_ptr<ProbeModel> probe;
  std::shared_ptr<AccessibilityBackend> backend;
  std::shared_ptr<ConeRepresentation> cones;
  std::shared_ptr<SetCoverSolver> solver;
  /// Optional: every PIP's approach and retract verified, failures planned around.
  std::shared_ptr<ApproachVerifier> approach;
  /// Where setup directions come from (stable poses by default); `candidates` applies to
  /// SetupSource::Any only.
  SetupOptions setups;
  /// The CMM: its table, clearance plane, approach distance, speeds, index and setup change times.
  MachineModel machine;
  /// How each setup's points are ordered into the measurement sequence.
  SequenceOptions sequence;
  CandidateOptions candidates;
  /// Name, for each inaccessible feature, the bodies that alone remove directions.
  bool findBlockers = true;
  /// Clearance and angular margin of every straight-probe PIP (docs/design.md §2, Discrete cones).
  bool margins = true;
  /// Bounds the bent planner's (setup, state) table; memoryBytes 0: unbounded.
  ResourceLimits limits;
  /// Called after every approach verification, in the planner's thread.
  std::function<void(const ApproachEvent&)> approachObserver;
  /// The processes the features' cones are dealt to (vantage/planning/Distribution.h), each
  /// holding this problem; none, or one process: this one computes everything.
  std::shared_ptr<Cluster> cluster;
};

/// A body that alone removes directions from an inaccessible feature's cone.
struct Blocker {
  std::string body;
  BodyRole role = BodyRole::Workpiece;
  double blockedSolidAngle = 0.0;  ///< sr removed by this body alone
  bool aloneLeavesAccessible = false;  ///< the feature would be accessible with only this body
};

/// The approach verification of one feature in one CMM state: every point's path, and the
/// first failing point's reason.
struct ApproachOutcome {
  bool verified = false;
  std::string status;  ///< "verified", or the first failing point's status (toString(ApproachStatus))
  std::string reason;  ///< "point i: ..." when not verified
  std::string planner, verifier;  ///< the first point's planner; the verifier plugin
  double length = 0.0;            ///< of every point's path, summed (up to the first failure)
  std::vector<ApproachResult> points;  ///< up to and including the first failing point
};

/// A probe state the verifier refused for a feature (the cover was then solved again without it).
struct ApproachRejection {
  std::size_t feature;
  Vec3 setupDirection;
  std::optional<Vec3> tipDirection;  ///< bent probes
  std::string reason;
};

/// Where the candidate directions came from and how many there were, as each planner counts.
struct CandidateSummary {
  std::string kind;  ///< "stable", "axes", "list" or "cubemap"
  std::optional<int> resolution;
  std::size_t directions = 0;  ///< listed, or the cube map's 6N^2 pixels
  std::optional<std::size_t> axes, fromCones, distinct, nonDominated;  ///< straight probes
  std::optional<std::size_t> inSomeD2, tipSamples, setupStatePairs, nonDominatedPairs;  ///< bent probes
};

/// How the cover was solved and proven.
struct CoverSummary {
  std::string solver;
  std::size_t size = 0;  ///< setups
  double cost = 0.0, lowerBound = 0.0;
  bool optimal = false;
  SetCoverStatus status = SetCoverStatus::Optimal;
  std::string note;
  /// Bent probes: orientations, the setup bound (lowerBound / charge), the tilt, the objective, the
  /// solve-verify rounds and the (setup, state) pairs the exact collision check refused.
  bool bent = false;
  std::size_t orientations = 0, rounds = 0, rejectedStates = 0;
  double setupLowerBound = 0.0;
  /// The third level: the orientations' tilts from the ram axis (A angles), degrees summed.
  double tiltDeg = 0.0;
  /// The last level: the plan's clearance, the smallest of its PIPs' clearanceDeg (degrees),
  /// maximised among the plans the levels before it allow.
  double clearanceDeg = 0.0;
  /// The objective's levels in order (straight probes: setups, clearance_deg; bent probes:
  /// setups, orientations, tilt_deg, clearance_deg), each with whether it is proven best given
  /// the levels before it.
  struct Level {
    std::string name;
    double value = 0.0;
    bool proven = false;
  };
  std::vector<Level> levels;
  std::string objective;
  struct Collision {
    std::size_t feature;
    std::string body;
  };
  std::vector<Collision> collisions;
};

struct Orientation {
  ProbeState state;
  std::vector<std::size_t> features;  ///< measured in this orientation
};

struct Setup {
  Vec3 direction;
  std::vector<std::size_t> features;  ///< measured in this setup (each feature in one setup)
  std::vector<std::size_t> covers;    ///< every feature this setup could measure
  std::vector<Orientation> orientations;  ///< bent probes
};

/// A probe inspection plan entry: a feature, its setup and the probe's state there.
struct Pip {
  std::size_t feature = 0, setup = 0;
  Vec3 setupDirection;
  ProbeState state;
  std::optional<double> tipLength;  ///< a straight probe's far end (none for a half-line)
  bool bent = false;
  std::optional<double> tipConeSolidAngle;  ///< bent probes: D1' of the feature in this setup (sr)
  std::optional<ApproachOutcome> approach;
  /// Every point's probing moves (along its normal, up to the clearance plane), in order.
  std::vector<PointProbing> probing;
  double probeAngleDeg = 0.0;  ///< the largest stylus-to-normal angle over the points
  /// The tip direction's clearance (degrees, ConeClearance): to the boundary of the feature's
  /// cone (straight probes) or of its D1, the stylus's cone (bent probes).
  std::optional<double> clearanceDeg;
};

/// An accessible feature no setup of the plan may measure under its rules, and why.
struct Unmeasurable {
  std::size_t feature;
  std::string reason;
};

/// Setups and PIPs, as either planner (straight or bent probes) makes them.
struct SetupPlan {
  CandidateSummary candidates;
  std::vector<Setup> setups;  ///< largest first
  std::vector<Pip> pips;
  CoverSummary cover;
  std::vector<int> assigned;  ///< per feature: its setup, or -1
  std::vector<std::size_t> unplanned;       ///< bent: D2 not empty, but no usable state passed the checks
  std::vector<std::size_t> unapproachable;  ///< accessible, but every usable state failed approach
  /// Accessible, but every candidate setup breaks a rule (table, probing angle) or none lies in
  /// its cone (setups from stable poses, the axes or a list): left out of the cover.
  std::vector<Unmeasurable> unmeasurable;
  SetupSource from = SetupSource::Any;
  std::vector<RestingPose> poses;  ///< from: stable, every resting pose considered
  std::vector<std::string> warnings;
  std::size_t approachRounds = 0, approachRejected = 0;
  std::vector<ApproachRejection> approachRejections;
  /// (feature, state) pairs refused because a probing move would hit a body, then planned around.
  std::size_t movesRejected = 0;
  std::vector<ApproachRejection> movesRejections;
  std::map<std::string, double> timings;  ///< the planner's own stages (bent: states, cover, verify, pips)
  /// Per feature, the ram direction of its setup (zero when unplanned).
  Vec3 setupDirection(std::size_t feature) const {
    return assigned[feature] >= 0 ? setups[static_cast<std::size_t>(assigned[feature])].direction : Vec3::Zero();
  }
};

/// How firmly a straight-probe setup serves a feature: the probe's smallest gap to the obstacles
/// along the setup direction over the feature's points, and (cube-map cones) the widest ring of
/// directions around it that is free at every point, which is marginal under one pixel.
struct Margin {
  double clearanceMm = 0.0;
  std::optional<double> angleRad;
  bool marginal = false;
};

struct ApproachTotals {
  std::size_t calls = 0;
  double seconds = 0.0;
  std::string verifier;
  std::vector<ApproachObstacle> obstacles;  ///< every body, as the verifier checks it
};

enum class PlanStatus { Complete, Interrupted };

struct InspectionPlan {
  PlanStatus status = PlanStatus::Complete;
  std::string stoppedIn;   ///< "accessibility", "blockers", "planning" or "sequence" when interrupted
  std::string stopReason;  ///< the interruption's message
  /// The process whose failure stopped a distributed run (RankFailure), when one did.
  std::optional<int> failedRank;
  /// One per feature, in the problem's order (fewer when interrupted in the accessibility stage).
  std::vector<FeatureAccessibility> cones;
  std::map<std::size_t, std::vector<Blocker>> blockers;  ///< the inaccessible features'
  SetupPlan plan;
  std::map<std::size_t, Margin> margins;  ///< straight-probe PIPs, by feature
  std::optional<ApproachTotals> approach;
  /// The measurement sequence of every setup with its moves, and the cycle time.
  Sequence sequence;
  /// Per feature, its face's plane or cylinder (none for explicit points and other surfaces).
  std::vector<std::optional<FaceGeometry>> geometry;
  /// Per setup, how the program aligns the part: by three datum planes it measures, or the operator.
  std::vector<SetupAlignment> alignments;
  struct Timings {
    double accessibility = 0, blockers = 0, cover = 0, margins = 0, sequence = 0;
  } timings;

  std::size_t accessibleCount() const;
  std::size_t marginalCount() const;
};

/// The names of the backends that can compute truncated and/or dilated cones (for messages).
using BackendFinder = std::function<std::vector<std::string>(bool truncated, bool dilated)>;

/// Checks, before any work, what would make the problem fail part-way: a missing plugin, a cone
/// representation other than the backend's, a probe needing truncated or dilated cones of a
/// backend that cannot compute them (`able`, when given, names backends that can), a bent probe
/// with a solver without group charges, a zero candidate direction. Throws ProblemError.
void checkProblem(const InspectionProblem& problem, const BackendFinder& able = {});

/// Input that is valid but almost surely not what the user meant: a feature point inside a
/// closed body, a point far outside the scene (units), an epsilon that is a real distance, a
/// probe segment reaching far beyond the scene. `units` names the config's unit for the message.
std::vector<std::string> inputWarnings(const InspectionProblem& problem, const std::string& units = "mm");

/// The job's peak memory, estimated from what it will hold at once (docs/config.md, `limits`).
MemoryEstimate inspectionMemory(const InspectionProblem& problem);

/// The grid of the backend's cones: a discrete backend's `resolution` (pixels per cube-face edge),
/// 64 for one without (exact cones, which the candidates and pictures sample at that grid).
int coneGrid(const AccessibilityBackend& backend);

/// The cube-map resolution of the candidate directions (CandidateOptions::resolution, else the
/// default of the problem's probe and backend).
int candidateResolution(const InspectionProblem& problem);

/// The whole plan: cones, blockers, setups (with approach verification), margins, the sequence
/// and its cycle time. A stop (the
/// termination, Ctrl-C) returns what was finished with status Interrupted; errors of plugins and
/// of the problem throw.
InspectionPlan planInspection(const InspectionProblem& problem, const Termination& stop = Termination(),
                              ProgressReporter& progress = NullProgress::instance());

}  // namespace vantage::planning

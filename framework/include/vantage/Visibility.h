#pragma once
// Sensor visibility for fixture calibration (the 2005 paper): which observation positions (OPs)
// see which measurement targets (MTs) past the obstacles.
//
// The contract every VisibilityBackend honours, so that backends agree bit for bit away from
// grazing lines of sight: bit (i, j) is 1 iff
//   1. visibility::admissible(problem, i, j): the range and incidence limits hold, and
//   2. the sight line visibility::sightLine(problem, i, j) — the open segment from MT j to OP i,
//      trimmed by `clearance` at both ends — meets no triangle (closed, both sides) of any
//      obstacle body.
// Range and incidence are decided here, once, not by each backend.
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <boost/dynamic_bitset.hpp>

#include "vantage/Plugin.h"
#include "vantage/Progress.h"
#include "vantage/Scene.h"
#include "vantage/Termination.h"

namespace vantage {

struct MeasurementTarget {
  std::string name;
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::Zero();  ///< unit, or zero: seen from any side
  double acceptanceDeg = 180.0;  ///< half-angle about the normal within which the target is seen
  std::string body;              ///< body it is mounted on (report only; it blocks like any other)
};

struct VisibilityProblem {
  ObstacleSet obstacles;
  std::vector<MeasurementTarget> targets;
  std::vector<Vec3> positions;  ///< observation positions (OPs)
  double minRange = 0.0;
  double maxRange = std::numeric_limits<double>::infinity();
  double clearance = 0.0;  ///< length trimmed off both ends of every sight line (targets sit on surfaces)
};

struct VisibilityMatrix {
  std::size_t targets = 0;
  std::vector<boost::dynamic_bitset<>> rows;  ///< rows[i][j]: target j visible from position i
  std::size_t segmentsTested = 0;             ///< admissible pairs whose sight line was tested
};

struct VisibilityCapabilities {
  bool exact = false;      ///< exact predicates (differences only at floating-point grazing)
  bool threadSafe = false; ///< compute() may be called from several threads at once
  bool parallel = false;   ///< uses several threads itself
  double tolerance = 0.0;  ///< relative to the scene size: sight lines closer than tolerance·size
                           ///< to an obstacle edge may be decided either way
};

class VisibilityBackend : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.VisibilityBackend/2";
  static constexpr const char* kKind = "visibility";  ///< what configs and manifests call the kind
  ~VisibilityBackend() override;
  virtual VisibilityCapabilities capabilities() const = 0;
  /// Throws InterruptedError when `stop` fires.
  virtual VisibilityMatrix compute(const VisibilityProblem& problem, const Termination& stop,
                                   ProgressReporter& progress) = 0;
};

namespace visibility {

/// Range and incidence limits for position i, target j.
bool admissible(const VisibilityProblem& problem, const Vec3& position, std::size_t target);

struct SightLine {
  Vec3 from = Vec3::Zero();  ///< on the target side
  Vec3 to = Vec3::Zero();    ///< on the position side
  bool empty = false;        ///< shorter than twice the clearance: nothing can block it
};
SightLine sightLine(const VisibilityProblem& problem, const Vec3& position, std::size_t target);

/// Checks a problem before any backend runs: finite coordinates, unit normals, sane ranges.
/// Throws InputError naming the target or position.
void validate(const VisibilityProblem& problem);

/// Size used to scale tolerances: the diagonal of obstacles, targets and positions together.
double sceneSize(const VisibilityProblem& problem);

/// Columns (one byte per position, 1 = visible) of every target, assembled into rows.
VisibilityMatrix assemble(const VisibilityProblem& problem, const std::vector<std::vector<char>>& columns);

/// Tests sight lines of one target: sets blocked[k] for lines[k]; lines are never empty.
using SightLineTest = std::function<void(std::size_t target, std::span<const SightLine> lines, std::span<char> blocked)>;

/// The driver shared by segment-testing backends: splits the work into (target, block of
/// positions) items, applies the admissibility rules and the sight-line trimming, runs `test`
/// on `threads` threads and assembles the matrix.
VisibilityMatrix computeBySightLines(const VisibilityProblem& problem, int threads, std::size_t blockSize,
                                     const Termination& stop, ProgressReporter& progress, const SightLineTest& test);

}  // namespace visibility

}  // namespace vantage

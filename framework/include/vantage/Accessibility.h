#pragma once
// Accessibility backends: the cone of directions from which a segment leaves a point without
// hitting the obstacles (docs/design.md §1-2), batched over many points.
#include <array>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "vantage/Cone.h"
#include "vantage/Feature.h"
#include "vantage/Progress.h"
#include "vantage/Scene.h"
#include "vantage/Termination.h"

namespace vantage {

/// The promise a discrete cone keeps about the true cone C (docs/design.md §2).
enum class SamplingPolicy { Center, Pessimistic, Optimistic, Exact };
const char* toString(SamplingPolicy policy);

/// The open segment {t·v : near < t < far} of radius `radius` (0: a line).
struct Segment {
  double near = 0.0;
  double far = std::numeric_limits<double>::infinity();
  double radius = 0.0;
  bool isHalfLine() const noexcept { return near == 0.0 && far == std::numeric_limits<double>::infinity(); }
};

/// What a backend promises (OMPL's PlannerSpecs idea).
struct AccessibilityCapabilities {
  bool exact = false;
  std::vector<SamplingPolicy> policies;
  bool truncated = false;  ///< honours Segment::near / far
  bool dilated = false;    ///< honours Segment::radius
  bool threadSafe = false; ///< pointCones may be called concurrently on one instance
  bool batched = false;    ///< amortises work over many points in one call
  bool faces = false;      ///< faceCones: the cone of a whole polygonal region (every point of it)
  std::string coneRepresentation;  ///< the representation its cones need, e.g. "cubemap"
  /// Pixels per cube-face edge of the cones it computes (a cube-map backend's N), which the jobs
  /// plan on (candidate directions, memory); 0 when its cones are not on a pixel grid.
  int resolution = 0;
};

struct AccessibilityQuery {
  std::span<const Vec3> points;
  Segment segment;
};

/// A polygonal region of tip-centre positions, triangulated (e.g. a face of the workpiece with
/// the probe's offset applied). Its cone is the set of directions from which every point of
/// the region's relative interior is accessible: α(X, F) = α(F′ ⊕ X), docs/design.md §2.
struct FaceRegion {
  std::string name;  ///< for messages
  std::vector<std::array<Vec3, 3>> triangles;
};

/// The tip-centre region of a face feature: its face's triangles moved by `offset` along the
/// face's normal. Returns false, with `why`, where that is not a polygonal region (a curved face
/// with an offset). Throws InputError when the feature is not a face of a body of the scene.
/// `planeNormal`, when given, gets the face's outward unit normal if it is planar, else zero.
bool tipCentreRegion(const Scene& scene, const Feature& feature, double offset, FaceRegion& region, std::string& why,
                     Vec3* planeNormal = nullptr);

struct FaceQuery {
  std::span<const FaceRegion> faces;
  Segment segment;
};

/// The checks every backend applies to a query: 0 <= near < far, radius >= 0, finite points.
/// Throws PluginError naming the backend.
void checkQuery(const std::string& backend, const AccessibilityQuery& query);

class AccessibilityBackend : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.AccessibilityBackend/3";
  static constexpr const char* kKind = "accessibility";  ///< what configs and manifests call the kind
  ~AccessibilityBackend() override;

  virtual AccessibilityCapabilities capabilities() const = 0;
  /// The policy this instance was configured with.
  virtual SamplingPolicy policy() const = 0;
  /// Builds whatever acceleration structure the backend needs. May be called again with
  /// another obstacle set (e.g. one body at a time to find blockers).
  virtual void setObstacles(const ObstacleSet& obstacles) = 0;
  /// One cone per query point, in order. Stops early (throws InterruptedError) when the
  /// termination condition fires.
  virtual std::vector<ConePtr> pointCones(const AccessibilityQuery& query, const ConeRepresentation& cones,
                                          const Termination& stop, ProgressReporter& progress) = 0;
  /// One cone per region, in order: the directions from which every point of the region is
  /// accessible (backends with capabilities().faces). The default throws PluginError.
  virtual std::vector<ConePtr> faceCones(const FaceQuery& query, const ConeRepresentation& cones,
                                         const Termination& stop, ProgressReporter& progress);
};

}  // namespace vantage

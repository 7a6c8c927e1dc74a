#pragma once
// Approach verification: a collision-free path for the probe assembly, orientation held fixed,
// from a safe position to the probing pose — or, for a transit, from a given start to a point.
#include <optional>
#include <string>
#include <vector>

#include "vantage/Probe.h"
#include "vantage/Scene.h"
#include "vantage/Termination.h"

namespace vantage {

struct ApproachRequest {
  const Scene* scene = nullptr;
  std::vector<ProbePrimitive> probe;  ///< in the probe frame
  ProbeState state;
  Vec3 point = Vec3::Zero();   ///< tip-centre at the probing pose (a transit: where it ends)
  Vec3 normal = Vec3::Zero();  ///< surface normal at the point (approach/retract direction)
  /// A transit: the tip centre to start from, the path then from there to `point` with the
  /// orientation held and no move along the normal (`retract` empty). None: an approach from the
  /// verifier's own safe start, ending with the approach move along the normal.
  std::optional<Vec3> start = std::nullopt;
};

enum class ApproachStatus { Verified, NoPath, InvalidGoal, InvalidStart, Timeout };
const char* toString(ApproachStatus status);

struct ApproachResult {
  ApproachStatus status = ApproachStatus::NoPath;
  std::vector<Vec3> path;     ///< tip-centre waypoints, safe start first, probing point last
  std::vector<Vec3> retract;  ///< the move back off the surface: probing point first
  double length = 0.0;
  std::string planner;
  std::string reason;
};

/// One body as the verifier checks it.
struct ApproachObstacle {
  std::string body;
  std::string role;
  std::string model;  ///< e.g. "solid box", "mesh BVH (1208 triangles)"
};

class ApproachVerifier : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.ApproachVerifier/3";
  static constexpr const char* kKind = "approach";  ///< what configs and manifests call the kind
  ~ApproachVerifier() override;
  virtual ApproachResult verify(const ApproachRequest& request, const Termination& stop) = 0;
  /// How each body of the scene is checked (every body is: none may be left out).
  virtual std::vector<ApproachObstacle> obstacles(const Scene& scene) = 0;
};

}  // namespace vantage

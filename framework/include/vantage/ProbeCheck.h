#pragma once
// The exact test of one probe direction at one tip centre, for judging candidate and chosen
// directions by themselves rather than by the cube-map pixel they fall in (a pixel answers for
// its centre, or for all of it under a policy; an axis often lies on a pixel corner).
#include <span>

#include "vantage/Probe.h"
#include "vantage/Solid.h"
#include "vantage/TriangleTree.h"

namespace vantage {

class ProbeCheck {
 public:
  /// `epsilonRelative` of the obstacles' bounding-box diagonal: how far off the tip centre a
  /// capsule that starts there begins, as the backends' segments start at max(near, epsilon).
  explicit ProbeCheck(const ObstacleSet& obstacles, double epsilonRelative = 1e-6);

  /// Whether the probe's geometry (ProbeModel::geometry, in the probe frame: tip centre at the
  /// origin, +z along `direction`), placed at `tip`, keeps clear of every obstacle: each capsule
  /// (a segment of a radius; radius 0: it may not cross a triangle) and each sphere but the tip
  /// ball (in contact by definition) no nearer than its radius to any triangle, and none inside
  /// a solid (docs/design.md §2, Solids). Capsules reaching beyond the obstacles are cut at
  /// their bounds.
  bool free(std::span<const ProbePrimitive> probe, const Vec3& tip, const Vec3& direction) const;

  /// The smallest gap between the probe's geometry, placed as for free(), and the obstacles:
  /// over each capsule and each sphere but the tip ball, its distance to the nearest triangle
  /// less its radius, at most `cap` (0 or below: it touches or cuts into them). What free()
  /// also checks, a capsule lying inside a solid, is not a gap: ask free() for that.
  double clearance(std::span<const ProbePrimitive> probe, const Vec3& tip, const Vec3& direction, double cap) const;

  /// The distance from the closed segment [a, b] to the nearest obstacle triangle, or `cap`.
  double segmentClearance(const Vec3& a, const Vec3& b, double cap) const;

 private:
  TriangleTree tree_;
  solid::SolidIndex solids_;
  double eps_ = 0.0;
};

/// Distance between the closed segment [a, b] and the closed triangle (p0, p1, p2).
double segmentTriangleDistance(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1, const Vec3& p2);

}  // namespace vantage

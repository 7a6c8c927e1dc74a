#pragma once
// Closed bodies are solids (docs/design.md §2, "Solids"): a probe segment that lies wholly inside
// one crosses no triangle and is blocked all the same. A half-line always leaves a solid through
// its boundary, so only segments of finite length need more than the surface test; for them the
// accessibility backends draw the surface as before and then clear, with blockInside, the
// directions whose segment lies inside a solid. Open meshes keep surface semantics (the loaders
// warn about them).
#include <cstdint>
#include <vector>

#include "vantage/CubeMap.h"
#include "vantage/Scene.h"
#include "vantage/TriangleTree.h"

namespace vantage {

/// Whether a mesh bounds a solid: every edge shared by exactly two triangles, every edge used
/// once in each direction (consistently oriented), and a positive enclosed volume (outward
/// normals). Cavities and several shells are allowed.
bool isClosedSolid(const TriangleMesh& mesh);

namespace solid {

/// The solid bodies of an obstacle set (isClosedSolid) with their triangles in a tree.
class SolidIndex {
 public:
  explicit SolidIndex(const ObstacleSet& obstacles);

  bool empty() const noexcept { return bodies_.empty(); }
  /// The solid bodies, in the obstacle set's order.
  const std::vector<const Body*>& bodies() const noexcept { return bodies_; }
  /// Whether `body` is one of them (the same object).
  bool holds(const Body* body) const noexcept;

  /// Whether q lies inside one of the solids (by more than the tolerance; points on a surface
  /// are not inside). The winding number counted along a ray (exits minus entries), in a fixed sequence of directions; a ray
  /// that meets an edge, a vertex or a facet edge-on is not counted and the next one is cast; the
  /// generalized winding number decides when every ray is ambiguous.
  bool inside(const Vec3& q) const;
  /// The distance from q to the nearest triangle of a solid, or `cap` when none is nearer.
  double clearance(const Vec3& q, double cap) const;
  /// Whether the closed segment [a, b] meets a triangle of a solid.
  bool crosses(const Vec3& a, const Vec3& b) const;

  /// What the solids' surface looks like within `radius` of p.
  enum class Around {
    Nothing,  ///< no triangle within radius: the ball is wholly inside or wholly outside
    Plane,    ///< every triangle within radius lies in one plane through p (normal: outward), up to
              ///< 1e-4 rad (the rounding of coordinates a file stores as floats)
    Other,    ///< an edge, a corner, another body or a surface not through p
  };
  Around around(const Vec3& p, double radius, Vec3& normal) const;
  /// Whether a solid's bounding box comes within `radius` of p.
  bool reaches(const Vec3& p, double radius) const;
  /// Lengths below this count as zero (1e-9 of the solids' bounding-box diagonal).
  double tolerance() const noexcept { return tol_; }

 private:
  std::vector<const Body*> bodies_;
  std::vector<Box3> boxes_;
  TriangleTree tree_;
  double tol_ = 0.0;
};

/// Clears in `free` — the cone of `point` for the segment (near, far) with surface semantics,
/// centre or pessimistic sampling, `near` as the backend used it (at least its epsilon) — the
/// directions whose segment lies inside a solid. A free segment crosses no surface, so it lies
/// wholly inside or wholly outside, and one point of it decides:
///  - no surface within `near` of the point: the point's own side decides every direction;
///  - one plane through the point within `near` (a point on a face, away from its edges): the
///    directions below the plane (pixel centres with d · n < 0) are inside;
///  - otherwise the pixels are flooded face by face: the midpoint of a seed pixel's segment is
///    tested by inside(), and a neighbouring free pixel shares its answer when its midpoint lies
///    in a ball free of surface around a labelled one, or the chord between their midpoints
///    crosses no surface.
/// Centre sampling stays exact for the pixel centres; pessimistic sampling stays ⊆ the true cone,
/// since a pixel that is free under conservative drawing holds no direction whose segment touches
/// a surface, so its segments are all inside or all outside. Optimistic cones need nothing (a
/// superset of the true cone stays one). `far` infinite: nothing to do.
void blockInside(CubeBitmap& free, const Vec3& point, double near, double far, const SolidIndex& solids);

}  // namespace solid
}  // namespace vantage

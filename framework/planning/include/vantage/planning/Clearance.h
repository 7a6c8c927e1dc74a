#pragma once
// A probe direction's clearance: its angular distance to the boundary of a cone — how far the
// setup (or the tip) may turn, by fixturing error, before the direction leaves the cone
// (docs/planning.md, "Clearance"). The planners maximise the smallest clearance of a plan as a
// level of their objective.
#include <cstdint>
#include <vector>

#include "vantage/Cone.h"
#include "vantage/CubeMap.h"

namespace vantage::planning {

/// The angular distance from a direction to the nearest direction outside a cone, measured on
/// the cone's cube map: its own pixels for a cube-map cone, for any other representation its
/// raster at `resolution` (pixel centres, DirectionCone::rasterize). Every blocked pixel counts
/// whole, so for a pessimistic cone (free pixels wholly free) the value is a lower bound of the
/// distance to the true cone's boundary. Exact to rounding: the distance to each pixel's
/// spherical quadrilateral (its edges are arcs of great circles).
class ConeClearance {
 public:
  explicit ConeClearance(const DirectionCone& cone, int resolution = 128);
  /// Radians from `direction` to the nearest blocked direction: 0 when it lies in a blocked
  /// pixel, pi when no pixel is blocked.
  double operator()(const Vec3& direction) const;
  int resolution() const noexcept { return free_.resolution(); }

 private:
  CubeBitmap free_;
  /// Blocked pixels with a free pixel beside them or on a cube face's edge (the nearest blocked
  /// direction lies on the blocked set's boundary, so only these are needed), their corners
  /// (unit, in order around the pixel), centres and angular radii.
  struct Quad {
    Vec3 corner[4];
    Vec3 centre;
    double radius;
  };
  std::vector<Quad> edge_;
};

/// Angular distance (radians) from unit `d` to the great-circle arc from unit `a` to unit `b`
/// (shorter than pi).
double arcDistance(const Vec3& d, const Vec3& a, const Vec3& b);

}  // namespace vantage::planning

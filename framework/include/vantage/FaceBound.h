#pragma once
// Sound face cones from sampled points (docs/design.md §2, Discrete cones). A face's GAC is the
// intersection of the cones of *every* point of it; the intersection over a few samples only
// bounds it from above. For a planar face whose tip-centre region every point of which lies
// within h of a sample, the probe swept from any point p of the region along a direction v that
// leaves the face (v · n > 0) lies within h of the probe swept from the nearest sample s — its
// tube of radius r inside the tube of radius r + h around s's segment — and above the plane at
// height (offset − r) over the face. So a direction free for every sample with radius r + h,
// against the obstacles cut to the half-space above that plane, and leaving the face, is free
// for every point of the face. These are the pieces of that bound.
#include <array>
#include <span>
#include <vector>

#include "vantage/CubeMap.h"
#include "vantage/Scene.h"

namespace vantage::facebound {

/// Points that cover a polygonal region: its triangles halved across their longest edge until
/// no edge is longer than `spacing`, one point at each piece's centroid. Every point of the
/// region lies within `radius` of one of them (the largest distance from a piece's centroid to
/// its corners; a triangle's farthest point from any point is a corner). When more than
/// `maxPoints` would be made, the spacing is doubled until they fit.
struct Covering {
  std::vector<Vec3> points;
  double radius = 0.0;
  double spacing = 0.0;  ///< the spacing used
};
Covering cover(std::span<const std::array<Vec3, 3>> region, double spacing, std::size_t maxPoints = 20000);

/// Every body's triangles cut to the open half-space {x : (x − origin) · normal > 0} (polygons
/// triangulated as fans), as new bodies with the same names and roles; bodies left with no
/// triangle are dropped. Their meshes are open, so they count as surfaces (no solids rule).
std::vector<Body> clipAbove(const ObstacleSet& obstacles, const Vec3& origin, const Vec3& normal);

/// The cube-map pixels wholly inside the open half-space {v : v · normal > 0} (every corner of
/// the pixel in it; the half-space is convex, so the pixel is), at resolution n.
CubeBitmap openHemisphere(const Vec3& normal, int n);

}  // namespace vantage::facebound

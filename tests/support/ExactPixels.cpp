// GCC 12 raises two false positives inside CGAL once its templates are inlined (as in the
// exact-cgal plugin, SphericalPolygon.h): silenced for this file, before any header.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "support/ExactPixels.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>

namespace vantage::test {

namespace {

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using Point = Kernel::Point_2;
using Polygon = CGAL::Polygon_2<Kernel>;
using PolygonSet = CGAL::Polygon_set_2<Kernel>;

// The cube face's axis (the direction its centre pixel looks along).
Vec3 faceAxis(int face) {
  static const std::array<Vec3, 6> axes = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  return axes[static_cast<std::size_t>(face)];
}

// The cube face's plane coordinates (a, b) of a direction x in front of it — the inverse of
// faceDirection's layout (Reference.h): +X (1, -b, -a), -X (-1, -b, a), +Y (a, 1, b),
// -Y (a, -1, -b), +Z (a, -b, 1), -Z (-a, -b, -1), each scaled by the axis component.
Point onFace(int face, const Vec3& x) {
  switch (face) {
    case 0: return {-x.z() / x.x(), -x.y() / x.x()};
    case 1: return {-x.z() / x.x(), x.y() / x.x()};
    case 2: return {x.x() / x.y(), x.z() / x.y()};
    case 3: return {-x.x() / x.y(), x.z() / x.y()};
    case 4: return {x.x() / x.z(), -x.y() / x.z()};
    default: return {x.x() / x.z(), x.y() / x.z()};
  }
}

// A triangle's part where axis . x >= level (a convex polygon). The point where an edge crosses
// the level is computed from its two ends in one order whichever triangle the edge belongs to,
// so that two triangles sharing an edge share its images exactly (no sliver between them).
std::vector<Vec3> inFront(const std::array<Vec3, 3>& t, const Vec3& axis, double level) {
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3& u = t[i];
    const Vec3& v = t[(i + 1) % 3];
    const double du = axis.dot(u) - level, dv = axis.dot(v) - level;
    if (du >= 0) out.push_back(u);
    if ((du >= 0) != (dv >= 0)) {
      const bool swap = std::lexicographical_compare(v.data(), v.data() + 3, u.data(), u.data() + 3);
      const Vec3& p = swap ? v : u;
      const Vec3& q = swap ? u : v;
      const double dp = swap ? dv : du, dq = swap ? du : dv;
      out.push_back(p + (dp / (dp - dq)) * (q - p));
    }
  }
  return out;
}

}  // namespace

std::optional<bool> pixelWhollyBlocked(const ReferenceCaster& ref, const Vec3& p, int face, int row, int col, int n, double t0,
                                       double t1) {
  const auto parts = ref.partsIn(p, pixelCorners(face, row, col, n), t0, t1);
  const bool segment = std::isfinite(t1);
  // No triangle between t0 and t1: the pixel's segments cross nothing, all inside a solid or
  // all outside (a half-line always leaves one).
  if (parts.empty()) return segment && ref.insideSolid(p + 0.5 * (t0 + t1) * pixelDirection(face, row, col, n));
  const double a0 = 2.0 * col / n - 1, a1 = 2.0 * (col + 1) / n - 1, b0 = 2.0 * row / n - 1, b1 = 2.0 * (row + 1) / n - 1;
  Polygon square;
  for (const auto& [x, y] : {std::pair{a0, b0}, std::pair{a1, b0}, std::pair{a1, b1}, std::pair{a0, b1}}) square.push_back(Point(x, y));
  const Vec3 axis = faceAxis(face);
  std::vector<Polygon> images;
  bool undecided = false;
  for (const auto& part : parts) {
    if (part.nearest <= t0 || part.farthest >= t1) {  // only its part between t0 and t1 blocks
      undecided = true;
      continue;
    }
    // Its image on the face's plane: the whole triangle's, from where it lies in front of the
    // point (what the pixel sees is at least t0 / sqrt(3) along the axis; the level cuts
    // closer), each corner projected once, in double, the rest exact.
    Polygon poly;
    for (const Vec3& x : inFront(part.triangle, axis, t0 / 4)) {
      const Point q = onFace(face, x);
      if (poly.is_empty() || (q != poly.vertex(poly.size() - 1) && q != poly.vertex(0))) poly.push_back(q);
    }
    if (poly.size() < 3) continue;
    if (!poly.is_simple()) {  // rounding folded a sliver
      undecided = true;
      continue;
    }
    if (poly.orientation() == CGAL::ZERO) continue;  // no area on the face
    if (poly.is_clockwise_oriented()) poly.reverse_orientation();
    // Wholly under one image (convex): blocked, without the Boolean operations.
    if (std::all_of(square.vertices_begin(), square.vertices_end(),
                    [&](const Point& q) { return poly.bounded_side(q) != CGAL::ON_UNBOUNDED_SIDE; }))
      return true;
    images.push_back(std::move(poly));
  }
  if (undecided) return std::nullopt;
  PolygonSet free(square);
  if (!images.empty()) {
    PolygonSet blocked;
    blocked.join(images.begin(), images.end());
    free.difference(blocked);
  }
  if (free.is_empty()) return true;
  // A half-line there crosses nothing: free. A segment may lie inside a solid: not decided here.
  if (segment) return std::nullopt;
  return false;
}

}  // namespace vantage::test

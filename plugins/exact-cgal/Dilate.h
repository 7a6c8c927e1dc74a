#pragma once
// Bounds on the cone of a dilated segment for `exact-cgal` (docs/design.md §2, "Probe volume").
// A segment p + t d, t ∈ [near, far], of radius r is blocked by a triangle T when it comes within
// r of it. The boundary of that set of directions is made of curves that are not great circles,
// so it has no exact spherical-polygon form; these functions give convex spherical polygons
// ("wedges", intersections of half-spaces of directions) whose union contains it (outer, for
// `pessimistic`) or lies inside it (inner, for `optimistic`). Everything is computed in doubles
// with margins (relative 1e-9 and more) far above their rounding, and the wedges' normals are then
// taken exactly. No CGAL here.
//
// Outer. For x ∈ T at distance s from p the directions whose tube reaches x lie within
// asin(r / max(near, s)) of the direction of x (the ball of radius r around x seen from a segment
// point at distance t ≥ near subtends asin(r / t)), and points nearer than near − r cannot be
// reached at all. So the blocked set lies in the α-neighbourhood of T's cone, α = asin(r /
// max(near, dist(p, T))), and also in the cone of T ⊕ B(r) when p lies outside it. Each wedge is
// the intersection of m half-spaces, each tangent to one of these sets (whichever is tighter in
// that direction): for a unit n, the half-space n · d ≤ 0 holds the first when n · ŵ_i ≤ −sin α at
// every vertex direction ŵ_i, the second when n · (v_i − p) ≤ −r at every vertex. A triangle whose
// cone is too wide for one wedge (p near its plane) is split in four, recursively; pieces wholly
// nearer than near − r are dropped.
//
// Inner. Far from p (every point of T ⊕ B(r) between near and far) the rays that meet the convex
// hull of points of T ⊕ B(r) are blocked: one wedge spanned by the support points of T ⊕ B(r)
// (radius shrunk by 1e-7) in m directions around a direction into T. Near a triangle whose plane
// (nearly) holds p, sectors of azimuth around p's foot: where the annulus of feet [ρ_lo, ρ_hi] of
// a sector lies in T, the directions of elevation e ∈ [e_lo, e_hi] on either side, with e_lo =
// acos(ρ_hi / near) (0 when ρ_hi ≥ near), e_hi = min(asin(r′ / near), atan(r′ / ρ_lo), acos(ρ_lo /
// far)), r′ = r − |height of p|, put a point of the segment within r′ of a foot in T (t = max(near,
// ρ_lo / cos e)); a spherical quadrilateral with meridian sides inside that band is a wedge.
#include <vector>

#include "vantage/Types.h"

namespace vantage::plugins::exact::dilation {

/// A convex spherical polygon: the directions d with n · d >= 0 for every inward normal n.
struct Wedge {
  std::vector<Vec3> inward;
};

/// What a triangle does to the cone of the dilated segment.
enum class Reach {
  Wedges,      ///< the wedges added to `out` (perhaps none)
  Everything,  ///< every direction (outer: may be blocked; inner: is blocked)
};

struct Tube {
  double near = 0, far = 0, radius = 0;
};

/// Wedges whose union holds every direction the tube's radius lets the triangle (a, b, c) block.
Reach outer(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Tube& tube, std::vector<Wedge>& out);
/// Wedges every direction of which the triangle blocks.
Reach inner(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Tube& tube, std::vector<Wedge>& out);

/// The part of cube face `face` a wedge covers, clipped in doubles: false when it certainly covers
/// none of the face; else its bounding box in face coordinates grown by `pad`, and the indices of
/// the half-spaces that may bound it there (the others hold the whole part by far more than
/// rounding, so the exact clip needs only these).
bool facePart(const Wedge& w, int face, double pad, double box[4], std::vector<int>& active);

/// The part of cube face `face` a wedge covers as a convex polygon in face coordinates, clipped in
/// doubles, each edge then moved outwards by `offset` (inwards when negative): with |offset| far
/// above rounding (1e-9), the polygon holds the exact part (lies inside it). False when nothing
/// is left, or a corner is too sharp to move safely (then the caller clips exactly).
bool facePolygon(const Wedge& w, int face, double offset, std::vector<Eigen::Vector2d>& out);

}  // namespace vantage::plugins::exact::dilation

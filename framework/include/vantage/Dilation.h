#pragma once
// Dilated probes (docs/design.md §2, "Probe volume"): a segment of radius r is blocked where it
// comes within r of an obstacle, GAC^{B(r)}(X) = GAC(X ↑ r). The cube-map backends draw the
// segment's cone as for a line and then clear, with blockNear, the pixels the radius blocks;
// blocking is a union, so the result keeps the line's promise and gains the radius's.
#include <cstdint>
#include <vector>

#include "vantage/Accessibility.h"
#include "vantage/CubeMap.h"
#include "vantage/TriangleTree.h"

namespace vantage::dilation {

/// The largest distance between the unit direction of a pixel's centre and the unit direction of
/// any point of the pixel (its corners bound it: the angle to a fixed direction is quasi-convex
/// over the face plane). The same for every face.
double pixelChord(int row, int col, int n);

/// The obstacles' triangles as blockNear takes them: their tree and, for each triangle of a
/// closed body, its plane and its twins — the triangles of the same body across its three
/// edges (vertices matched by their coordinates) — for the silhouette rule below.
class ObstacleIndex {
 public:
  /// `closed[b]`: whether body b (TriangleTree::Triangle::body) bounds a solid (isClosedSolid);
  /// a body past its end counts as open.
  /// The planes are found on `threads` threads (0: every core), the same on any number.
  ObstacleIndex(std::vector<TriangleTree::Triangle> triangles, const std::vector<bool>& closed, int threads);
  ObstacleIndex(std::vector<TriangleTree::Triangle> triangles, const std::vector<bool>& closed)
      : ObstacleIndex(std::move(triangles), closed, 0) {}

  const TriangleTree& tree() const noexcept { return tree_; }
  /// Whether the point lies beyond the plane of `t` (a triangle of tree()) by more than
  /// `radius`, and beyond the planes of its three twins on the same side by more than that: then
  /// no point of t is where a free segment comes nearest its body (Dilation.h, silhouette rule).
  /// False for a triangle of an open body, a degenerate one or one next to a degenerate one, one
  /// with an edge that not exactly two triangles share, one with a vertex whose triangles are
  /// not one fan about it, one of a shell (the twins' connected parts) whose box meets another
  /// shell's of its body (they may cross), and an object that is not one of tree()'s triangles.
  bool oneSided(const TriangleTree::Triangle& t, const Vec3& point, double radius) const;
  /// Where a free segment may come nearest its body on `t`, under the silhouette rule: kWhole
  /// when the point lies within `radius` of t's plane (or oneSided's other exceptions); else the
  /// edges (bit e: from corner e to corner e + 1) whose twin has the point beyond its plane the
  /// other way by more than `radius`, each named by the earlier triangle of the two in tree()'s
  /// order (a twin within `radius` of the point is tried whole). 0 when oneSided.
  unsigned silhouetteEdges(const TriangleTree::Triangle& t, const Vec3& point, double radius) const;
  static constexpr unsigned kWhole = 8;

  /// The outward unit normal of the one plane through `point` that holds every triangle listed,
  /// all of closed bodies and facing one way (to rounding: 1e-12 of the scene's size and of a
  /// radian); zero when there is none (or no triangle).
  Vec3 commonPlane(const std::vector<const TriangleTree::Triangle*>& triangles, const Vec3& point) const;

 private:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  /// What oneSided and silhouetteEdges read. `beyond`: the point lies beyond t's plane by more
  /// than the radius and every twin is usable; `nearTwins`: the twins with the point within the
  /// radius of their planes; `opposite`: the edges whose twin has it beyond the other way, where
  /// t is the earlier of the two; `anyOpposite`: whether any twin has, earlier or not.
  struct Sides {
    bool beyond = false, anyOpposite = false;
    unsigned opposite = 0, nearTwins = 0;
  };
  Sides sides(const TriangleTree::Triangle& t, const Vec3& point, double radius) const;
  struct Plane {
    Vec3 normal = Vec3::Zero();  ///< zero for a degenerate triangle
    double offset = 0.0;  ///< normal · x for x in the plane
  };
  TriangleTree tree_;
  std::vector<bool> closed_;
  std::vector<Plane> planes_;            ///< per triangle of tree_
  std::vector<std::uint32_t> twins_;     ///< per triangle of tree_, three: across edge p0p1, p1p2, p2p0
  std::vector<std::uint8_t> unsafe_;     ///< per triangle: a vertex of it is not one fan
};

/// Clears in `free` — a cone of `point` for the segment (near, far) as a line, `near` as the
/// backend used it, with the solids rule applied under centre and pessimistic sampling — the
/// pixels where the segment of radius `radius` comes within that radius of a triangle, under the
/// backend's policy:
///  - centre: the pixel-centre segment is nearer than the radius to a triangle;
///  - pessimistic: some direction of the pixel may be (centre distance < r + t1 · chord, with
///    t1 the segment's reach towards that triangle and chord the pixel's pixelChord), so every
///    pixel left free is wholly free;
///  - optimistic: every direction of the pixel is (centre distance + t1 · chord < r), so no free
///    direction is lost.
/// Each triangle (or edge, below) is tried only on the free pixels of its box grown by the radius
/// (a word of the bitmap at a time), and a node of the tree is skipped when those pixels are
/// blocked already. The triangles within near + 2 r of the point go first, the nearest first
/// (they block the widest bands, so the others find those pixels taken), and a pixel is decided without any distance where the
/// segment lies beyond T's plane or one of its edges' planes by more than the radius, or over
/// T's inside (its height is then the distance), or beyond a plane through the point and an
/// edge of T; only the part of the segment from T's box distance less r on can come within r.
/// Plane rule (every policy): when every triangle within near + 2 r lies in one plane through
/// the point, of closed bodies, with one outward normal n (ObstacleIndex::commonPlane), the
/// surface there is the whole disc of that radius, and those triangles block exactly the
/// directions u with n · u < r / near (below the plane: inside the solid): the pixels are
/// decided by that, in one pass, instead of triangle by triangle.
/// Silhouette rule (centre and pessimistic): a free direction u crosses no surface and lies
/// outside every solid, so where its segment comes nearest a closed body — at x on the surface,
/// from a point t u with near < t < far — the faces through x cannot all face u's way, nor all
/// the other way (the body would then lie, near x, wholly on one side of a graph over the plane
/// across u, and moving t would come nearer). A face F through x has F's plane within r of t u,
/// so F faces u's way when the point lies beyond F's plane by more than r, the other way when it
/// lies behind it by more than r. On a closed body whose surface does not cross itself, the
/// faces through a point of a triangle's inside are that triangle, through a point of an edge
/// its two triangles (its twins), through a vertex the fan about it; where the twins do not show
/// that (an edge without exactly two triangles, a vertex with two fans, shells of one body whose
/// boxes meet) the triangles there are tried whole. So x lies on a triangle whose plane has the
/// point within r of it, or on an edge between triangles that face opposite ways (a silhouette
/// edge; a vertex x has one, where its fan turns). A triangle farther than near + 2 r, lying wholly within far − r, with the point
/// beyond its plane by more than r, is therefore tried only along its silhouette edges under
/// centre sampling (ObstacleIndex::silhouetteEdges: each edge by one of its two triangles; none:
/// not tried). Under pessimistic sampling an edge bounds its pixels more tightly than its
/// triangle, which would still be sound but not the bare tree's cone: there a triangle is left
/// out only when its twins all face its way (ObstacleIndex::oneSided), else tried whole.
/// Optimistic pixels may be partly blocked, so there every triangle is tried.
/// radius <= 0: nothing to do.
void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const ObstacleIndex& obstacles);
/// The same over a bare tree: every triangle within reach is tried whole (neither rule runs),
/// the same pixels under centre and pessimistic sampling, slower.
void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const TriangleTree& tree);

}  // namespace vantage::dilation

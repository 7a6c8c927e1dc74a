// `exact-cgal`: exact accessibility cones of points and of whole faces against triangle meshes.
//
// Points. A ray from p in direction d meets the open triangle (v0, v1, v2) iff d is a positive
// combination of the vertex directions v_i − p, the intersection of three half-spaces bounded by
// great circles; the blocked set is the union of these spherical triangles and the cone its
// complement. On each cube face the half-spaces are half-planes, so every term is a convex
// polygon clipped exactly from the face square (CGAL's exact kernel, Polygon_set_2). A triangle
// whose plane contains p blocks a set of measure zero and is dropped.
//
// The silhouette method (half-lines) reaches the same set faster: the boundary of the union lies
// on the projections of the edges where the covering triangles change, so on each cube face those
// edges make a planar arrangement whose faces are wholly blocked or wholly free, each decided at
// one interior point. Across an edge shared by two consistently oriented triangles that both face
// p (or both face away) the union continues, so only the other edges are inserted. For a closed,
// consistently oriented body and a point outside it (winding number 0) every ray that meets the
// body enters it through a triangle facing p and leaves through one facing away, so either kind
// alone blocks the same set and the smaller is used; a point on the surface uses both kinds, a
// point inside sees nothing.
//
// Truncated segments (near, far): a triangle wholly nearer than `near` or wholly beyond `far` is
// dropped, exactly. A triangle that straddles one of those spheres blocks only part of its
// spherical triangle (the exact boundary has small-circle arcs): `pessimistic` counts it whole
// (the cone shrinks: result ⊆ exact), `optimistic` drops it (result ⊇ exact); `exact` refuses.
//
// Faces (docs/design.md §2, sweeps). d is blocked for a region F iff the prism S_d = {x + t·d : x ∈ F,
// t > 0} meets an obstacle triangle T. Then either a side wall of the prism meets T (some boundary
// point x of F is blocked in direction d), or T has a vertex inside the prism (the point of T ∩ S_d
// highest along d is a vertex of T, for it lies on no wall). A boundary edge f = (a, b) sweeps the
// wall; its blocked set is that of B ⊕ −f, whose boundary is made of B − a, B − b and the sweeps
// e ⊕ −f of the edges e of B on its contour along f's direction (both neighbours on one side of
// the plane through e parallel to f fail that; the interior edges of a planar region parallel to
// f are not needed either). So the blocked set of F is the union of: the blocked sets of the
// boundary vertices of F (points, above), the projections of the parallelograms e ⊕ −f, and the
// triangles q − F_j for the vertices q that can lie inside a prism: one vertex per connected
// component of a closed body (a body wholly inside), every vertex of a triangle touching F, and
// every vertex of an open mesh.
#include "SphericalPolygon.h"  // first: it silences false GCC warnings in CGAL's headers

#include "Dilate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>

#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <CGAL/Arr_landmarks_point_location.h>
#include <CGAL/Arrangement_2.h>

#include "vantage/Accessibility.h"
#include "vantage/Error.h"
#include "vantage/MeshGeometry.h"
#include "vantage/Parallel.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Solid.h"
#include "vantage/Visibility.h"

namespace vantage::plugins::exact {
namespace {

using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;

struct Tri {
  Vec3 a, b, c;
};

struct BodyTris {
  std::vector<Vec3> verts;
  std::vector<std::array<int, 3>> idx;
  std::vector<Tri> tris;
  /// Across edge k (vertex k to k+1): the neighbouring triangle when exactly two triangles share
  /// the edge and use it in opposite directions; -1 otherwise (border, non-manifold or
  /// inconsistently oriented).
  std::vector<std::array<int, 3>> neighbour;
  struct Edge {
    int a, b;        ///< vertex indices
    int t1, t2;      ///< the two consistent neighbours, or t2 = -1
  };
  std::vector<Edge> edges;          ///< each undirected edge once
  std::vector<int> componentVertex; ///< one vertex of each connected component
  bool closed = false;              ///< every edge used once in each direction
};

// Winding number of a closed body around p, times 4π: the sum of its triangles' signed solid
// angles (Van Oosterom and Strackee).
double windingSolidAngle(const BodyTris& b, const Vec3& p) {
  double sum = 0;
  for (const auto& t : b.tris) {
    const Vec3 a = t.a - p, c1 = t.b - p, c2 = t.c - p;
    const double la = a.norm(), lb = c1.norm(), lc = c2.norm();
    const double det = a.dot(c1.cross(c2));
    // A triangle whose plane (nearly) holds p adds nothing, even the one p lies on (where the
    // formula's ±2π would be a guess): p on the surface then winds 2π, neither in nor out.
    if (std::abs(det) <= 1e-12 * la * lb * lc) continue;
    sum += 2.0 * std::atan2(det, la * lb * lc + a.dot(c1) * lc + a.dot(c2) * lb + c1.dot(c2) * la);
  }
  return sum;
}

double pointTriangleDistance(const Vec3& p, const Tri& t) { return geometry::pointTriangleDistance(p, t.a, t.b, t.c); }


// The cells of a cube face (G × G over [−1, 1]²) wholly inside a polygon set: no boundary edge
// comes near them and their centre is inside (even-odd along the row). A sound filter in
// doubles: a piece whose bounding box meets only such cells adds nothing to the set.
class InsideGrid {
 public:
  static constexpr int G = 256;
  explicit InsideGrid(const PolygonSet& set) : inside_(static_cast<std::size_t>(G * G), 0) {
    std::vector<std::array<double, 4>> edges;
    std::vector<PolygonWithHoles> parts;
    set.polygons_with_holes(std::back_inserter(parts));
    auto add = [&](const Polygon& poly) {
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Point2 &a = poly.vertex(static_cast<int>(i)), &b = poly.vertex(static_cast<int>((i + 1) % poly.size()));
        edges.push_back({CGAL::to_double(a.x()), CGAL::to_double(a.y()), CGAL::to_double(b.x()), CGAL::to_double(b.y())});
      }
    };
    for (const auto& pwh : parts) {
      if (!pwh.is_unbounded()) add(pwh.outer_boundary());
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) add(*h);
    }
    std::vector<char> nearEdge(inside_.size(), 0);
    for (const auto& e : edges) {
      const int c0 = cell(std::min(e[0], e[2]) - kMargin), c1 = cell(std::max(e[0], e[2]) + kMargin);
      const int r0 = cell(std::min(e[1], e[3]) - kMargin), r1 = cell(std::max(e[1], e[3]) + kMargin);
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) nearEdge[static_cast<std::size_t>(r * G + c)] = 1;
    }
    std::vector<double> xs;
    for (int r = 0; r < G; ++r) {
      const double y = centre(r);
      xs.clear();
      for (const auto& e : edges)
        if ((e[1] > y) != (e[3] > y)) xs.push_back(e[0] + (y - e[1]) * (e[2] - e[0]) / (e[3] - e[1]));
      std::sort(xs.begin(), xs.end());
      std::size_t k = 0;
      for (int c = 0; c < G; ++c) {
        const double x = centre(c);
        while (k < xs.size() && xs[k] < x) ++k;
        const std::size_t at = static_cast<std::size_t>(r * G + c);
        inside_[at] = (k % 2 == 1) && !nearEdge[at];
      }
    }
  }

  bool covers(const Polygon& piece) const {
    double x0 = 2, x1 = -2, y0 = 2, y1 = -2;
    for (auto it = piece.vertices_begin(); it != piece.vertices_end(); ++it) {
      const double x = CGAL::to_double(it->x()), y = CGAL::to_double(it->y());
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    return coversBox(x0, x1, y0, y1);
  }
  /// Whether every cell the box [x0, x1] × [y0, y1] meets is inside.
  bool coversBox(double x0, double x1, double y0, double y1) const {
    for (int r = cell(y0 - kMargin); r <= cell(y1 + kMargin); ++r)
      for (int c = cell(x0 - kMargin); c <= cell(x1 + kMargin); ++c)
        if (!inside_[static_cast<std::size_t>(r * G + c)]) return false;
    return true;
  }

 private:
  static constexpr double kMargin = 1e-9;
  static int cell(double v) { return std::clamp(static_cast<int>(std::floor((v + 1) / 2 * G)), 0, G - 1); }
  static double centre(int i) { return -1 + (i + 0.5) * 2.0 / G; }
  std::vector<char> inside_;
};

// Where p is relative to a closed body: on its surface (exactly on some closed triangle, as a
// corner of a face is, where the winding number is anything), else by the winding number. Only
// Outside and Inside are shortcuts; OnSurface uses every triangle, which is right anywhere.
enum class Where { Outside, Inside, OnSurface };
// A point within `touch` of a triangle counts as on it (see ExactCgal::touches).
Where locate(const BodyTris& b, const Vec3& p, double touch) {
  using P = Epick::Point_3;
  const P q(p.x(), p.y(), p.z());
  for (const auto& t : b.tris) {
    if (pointTriangleDistance(p, t) <= touch) return Where::OnSurface;
    const P a(t.a.x(), t.a.y(), t.a.z()), c1(t.b.x(), t.b.y(), t.b.z()), c2(t.c.x(), t.c.y(), t.c.z());
    if (CGAL::orientation(q, a, c1, c2) != CGAL::COPLANAR) continue;
    const Epick::Triangle_3 tri(a, c1, c2);
    if (!tri.is_degenerate() && tri.has_on(q)) return Where::OnSurface;
  }
  // Off the surface the winding number is 0 or 4π; between, p lies on the surface up to rounding
  // (a sampled point of a face), where the treatment of the surface is right either way.
  const double w = std::abs(windingSolidAngle(b, p));
  return w < M_PI ? Where::Outside : w > 3 * M_PI ? Where::Inside : Where::OnSurface;
}

class ExactCgal final : public AccessibilityBackend {
 public:
  explicit ExactCgal(const ParamValues& p) {
    method_ = p.getString("method") == "union" ? Method::Union : Method::Silhouette;
    const std::string policy = p.getString("policy");
    policy_ = policy == "pessimistic" ? SamplingPolicy::Pessimistic
              : policy == "optimistic" ? SamplingPolicy::Optimistic
                                       : SamplingPolicy::Exact;
    threads_ = static_cast<int>(p.getInt("threads"));
  }

  AccessibilityCapabilities capabilities() const override {
    AccessibilityCapabilities c;
    c.exact = true;
    c.policies = {SamplingPolicy::Exact, SamplingPolicy::Pessimistic, SamplingPolicy::Optimistic};
    c.truncated = true;
    // A dilated segment's cone is bounded by curves that are not great circles: bounds only.
    c.dilated = policy_ != SamplingPolicy::Exact;
    c.threadSafe = true;  // the queries only read the obstacles
    c.batched = true;     // several points or faces per call are computed on `threads` threads
    c.faces = true;
    c.coneRepresentation = "spherical-polygon";
    return c;
  }
  SamplingPolicy policy() const override { return policy_; }

  void setObstacles(const ObstacleSet& obstacles) override {
    bodies_.clear();
    solids_ = std::make_shared<const solid::SolidIndex>(obstacles);
    double extent = 1;
    for (const Body* b : obstacles.bodies)
      for (const auto& v : b->mesh.vertices) extent = std::max(extent, v.cwiseAbs().maxCoeff());
    touch_ = kTouchRelative * extent;
    for (const Body* b : obstacles.bodies) {
      BodyTris bt;
      bt.verts = b->mesh.vertices;
      struct Use {
        int tri, k;
        bool forward;
      };
      std::map<std::pair<int, int>, std::vector<Use>> uses;
      for (std::size_t t = 0; t < b->mesh.triangles.size(); ++t) {
        const auto& tri = b->mesh.triangles[t];
        bt.idx.push_back({tri[0], tri[1], tri[2]});
        bt.tris.push_back({b->mesh.vertex(t, 0), b->mesh.vertex(t, 1), b->mesh.vertex(t, 2)});
        for (int k = 0; k < 3; ++k) {
          const int u = tri[k], v = tri[(k + 1) % 3];
          uses[{std::min(u, v), std::max(u, v)}].push_back({static_cast<int>(t), k, u < v});
        }
      }
      bt.neighbour.assign(bt.tris.size(), {-1, -1, -1});
      bt.closed = !uses.empty();
      for (const auto& [e, list] : uses) {
        const bool pair = list.size() == 2 && list[0].forward != list[1].forward;
        bt.closed = bt.closed && pair;
        if (pair) {
          bt.neighbour[static_cast<std::size_t>(list[0].tri)][static_cast<std::size_t>(list[0].k)] = list[1].tri;
          bt.neighbour[static_cast<std::size_t>(list[1].tri)][static_cast<std::size_t>(list[1].k)] = list[0].tri;
        }
        bt.edges.push_back({e.first, e.second, list[0].tri, pair ? list[1].tri : -1});
      }
      // Connected components (union-find over the vertices of each triangle).
      std::vector<int> parent(bt.verts.size());
      for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
      auto find = [&](int x) {
        while (parent[static_cast<std::size_t>(x)] != x)
          x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
        return x;
      };
      for (const auto& t : bt.idx) {
        parent[static_cast<std::size_t>(find(t[1]))] = find(t[0]);
        parent[static_cast<std::size_t>(find(t[2]))] = find(t[0]);
      }
      std::vector<char> seen(bt.verts.size(), 0);
      for (const auto& t : bt.idx) {
        const int r = find(t[0]);
        if (!seen[static_cast<std::size_t>(r)]) {
          seen[static_cast<std::size_t>(r)] = 1;
          bt.componentVertex.push_back(t[0]);
        }
      }
      bodies_.push_back(std::move(bt));
    }
  }

  std::vector<ConePtr> pointCones(const AccessibilityQuery& q, const ConeRepresentation& cones, const Termination& stop,
                                  ProgressReporter& progress) override {
    checkQuery(pluginName(), q);
    if (q.segment.radius > 0 && policy_ == SamplingPolicy::Exact)
      throw PluginError("exact-cgal: the cone of a dilated segment (radius > 0) is bounded by curves that are not great "
                        "circles, so it has no exact form; choose policy pessimistic (a subset of it) or optimistic (a superset)");
    const auto& rep = representation(cones);
    std::vector<ConePtr> out;
    out.reserve(q.points.size());
    std::vector<FaceSets> sets(q.points.size());
    progress.begin("exact cones (exact-cgal)", q.points.size());
    parallelFor(q.points.size(), threads_, stop, progress,
                            [&](std::size_t i) { sets[i] = pointCone(q.points[i], q.segment); });
    progress.end();
    for (auto& s : sets) out.push_back(rep.make(std::move(s)));
    return out;
  }

  std::vector<ConePtr> faceCones(const FaceQuery& q, const ConeRepresentation& cones, const Termination& stop,
                                 ProgressReporter& progress) override {
    checkQuery(pluginName(), AccessibilityQuery{{}, q.segment});
    if (!q.segment.isHalfLine())
      throw PluginError("exact-cgal: face cones are computed for half-line probes only (near 0, far .inf, radius 0)");
    const auto& rep = representation(cones);
    std::vector<ConePtr> out;
    out.reserve(q.faces.size());
    std::vector<FaceSets> sets(q.faces.size());
    progress.begin("exact face cones (exact-cgal)", q.faces.size());
    parallelFor(q.faces.size(), threads_, stop, progress,
                            [&](std::size_t i) { sets[i] = faceCone(q.faces[i], stop); });
    progress.end();
    for (auto& s : sets) out.push_back(rep.make(std::move(s)));
    return out;
  }

 private:
  using Vector3 = Kernel::Vector_3;
  using Traits = CGAL::Arr_segment_traits_2<Kernel>;
  using Arrangement = CGAL::Arrangement_2<Traits>;
  using Locator = CGAL::Arr_landmarks_point_location<Arrangement>;
  using Pieces = std::array<std::vector<Polygon>, 6>;
  /// A closed half-space n · d <= 0 of directions known to be blocked (see faceCone).
  struct Behind {
    Vector3 n;           ///< outward normal, exact
    Eigen::Vector3d nd;  ///< the same in doubles
  };

  const SphericalPolygonRepresentation& representation(const ConeRepresentation& cones) const {
    const auto* rep = dynamic_cast<const SphericalPolygonRepresentation*>(&cones);
    if (!rep) throw PluginError("exact-cgal: its cones are spherical-polygon cones; set cone: {plugin: spherical-polygon}");
    return *rep;
  }

  static Vector3 rel(const Vec3& v, const Vec3& p) { return Vector3(FT(v.x()) - p.x(), FT(v.y()) - p.y(), FT(v.z()) - p.z()); }

  static FaceSets freeFromPieces(Pieces& blocked) {
    FaceSets free;
    for (std::size_t k = 0; k < 6; ++k) {
      PolygonSet b;
      if (!blocked[k].empty()) b.join(blocked[k].begin(), blocked[k].end());
      free[k] = PolygonSet(faceSquare());
      free[k].difference(b);
    }
    return free;
  }

  // The cone of a point: the axis's (a half-line's, or a segment's from its triangles), less what
  // the radius blocks (Dilate.h), less the directions whose segment lies inside a solid.
  FaceSets pointCone(const Vec3& p, const Segment& seg) const {
    FaceSets free = axisCone(p, seg);
    if (seg.radius > 0 && !dilate(p, seg, free)) return FaceSets{};
    if (std::isfinite(seg.far) && policy_ != SamplingPolicy::Optimistic) clearInsideSolids(p, seg, free);
    return free;
  }

  // Removes from `free` the wedges of every triangle (outer ones under pessimistic, inner ones
  // under optimistic); false when a triangle blocks every direction. A wedge's part of a cube face
  // inside what the axis already blocks is skipped before any exact work.
  bool dilate(const Vec3& p, const Segment& seg, FaceSets& free) const {
    const dilation::Tube tube{seg.near, seg.far, seg.radius};
    std::vector<dilation::Wedge> wedges;
    for (const auto& body : bodies_)
      for (const auto& t : body.tris) {
        const auto reach = policy_ == SamplingPolicy::Pessimistic ? dilation::outer(p, t.a, t.b, t.c, tube, wedges)
                                                                  : dilation::inner(p, t.a, t.b, t.c, tube, wedges);
        if (reach == dilation::Reach::Everything) return false;
      }
    if (wedges.empty()) return true;
    for (int face = 0; face < 6; ++face) {
      const auto k = static_cast<std::size_t>(face);
      PolygonSet axisBlocked(faceSquare());
      axisBlocked.difference(free[k]);
      const InsideGrid grid(axisBlocked);
      std::vector<Polygon> pieces;
      std::vector<HalfSpace> hs;
      std::vector<int> active;
      std::vector<Eigen::Vector2d> corners;
      for (const auto& w : wedges) {
        double box[4];
        if (!dilation::facePart(w, face, 1e-9, box, active) || grid.coversBox(box[0], box[1], box[2], box[3])) continue;
        // In doubles, moved outwards (pessimistic) or inwards (optimistic) by far more than their
        // rounding: corners of one rounding each keep the exact Boolean operations cheap.
        if (dilation::facePolygon(w, face, policy_ == SamplingPolicy::Pessimistic ? kWedgeOffset : -kWedgeOffset, corners)) {
          Polygon piece;
          for (const auto& x : corners) piece.push_back(Point2(x.x(), x.y()));
          if (piece.size() >= 3 && piece.is_simple() && piece.orientation() == CGAL::COUNTERCLOCKWISE) {
            pieces.push_back(std::move(piece));
            continue;
          }
        }
        hs.clear();
        for (int h : active) {
          const Vec3& n = w.inward[static_cast<std::size_t>(h)];
          hs.push_back(HalfSpace{FT(n.x()), FT(n.y()), FT(n.z())});
        }
        Polygon piece = clipFace(face, hs.data(), static_cast<int>(hs.size()));
        if (piece.size() >= 3) pieces.push_back(std::move(piece));
      }
      if (pieces.empty()) continue;
      PolygonSet blocked;
      blocked.join(pieces.begin(), pieces.end());
      free[k].difference(blocked);
    }
    return true;
  }

  // The solids rule (docs/design.md §2) for segments of finite length: in a free region every
  // segment crosses no surface, so it lies wholly inside a solid or wholly outside, the same for
  // the whole (connected) region, and the midpoint of one of its segments decides. Under
  // `pessimistic` the free regions are free of surface too, so the rule keeps the bound.
  // A triangle whose plane holds p blocks no area (it is left out), yet the segments along that
  // plane lie on the surface, neither inside nor outside: a free region is first cut along each
  // such plane, and each side is decided apart.
  void clearInsideSolids(const Vec3& p, const Segment& seg, FaceSets& free) const {
    if (!solids_ || solids_->empty()) return;
    std::vector<HalfSpace> cuts;
    std::vector<Vec3> normals;
    for (const auto& body : bodies_) {
      if (!body.closed) continue;
      for (const auto& t : body.tris) {
        if (orientationFrom(p, t) != 0 && !touches(p, t)) continue;
        const Vector3 n = CGAL::cross_product(rel(t.b, t.a), rel(t.c, t.a));
        const Vec3 nd = Vec3(CGAL::to_double(n.x()), CGAL::to_double(n.y()), CGAL::to_double(n.z())).normalized();
        if (!nd.allFinite() || std::any_of(normals.begin(), normals.end(), [&](const Vec3& o) { return std::abs(o.dot(nd)) > 1 - 1e-12; }))
          continue;
        normals.push_back(nd);
        cuts.push_back(HalfSpace{n.x(), n.y(), n.z()});
      }
    }
    for (std::size_t k = 0; k < 6; ++k) {
      std::vector<PolygonSet> regions{free[k]};
      for (const auto& c : cuts) {
        std::vector<PolygonSet> next;
        for (const auto& region : regions)
          for (const HalfSpace& h : {c, HalfSpace{-c.x, -c.y, -c.z}}) {
            const Polygon side = clipFace(static_cast<int>(k), &h, 1);
            if (side.size() < 3) continue;
            PolygonSet part = region;
            part.intersection(side);
            if (!part.is_empty()) next.push_back(std::move(part));
          }
        regions = std::move(next);
      }
      PolygonSet kept;
      for (const auto& region : regions) {
        std::vector<PolygonWithHoles> parts;
        region.polygons_with_holes(std::back_inserter(parts));
        for (const auto& part : parts) {
          const Point2 x = interiorPoint(part);
          const Vec3 d = cubemap::faceDirection(static_cast<int>(k), CGAL::to_double(x.x()), CGAL::to_double(x.y())).normalized();
          if (!solids_->inside(p + 0.5 * (seg.near + seg.far) * d)) kept.join(part);
        }
      }
      free[k] = std::move(kept);
    }
  }

  // A point strictly inside a bounded polygon with holes: on the horizontal line between the
  // lowest vertex height and the next one (no vertex lies on it), midway between the first two
  // crossings of its edges.
  static Point2 interiorPoint(const PolygonWithHoles& part) {
    std::vector<const Polygon*> loops{&part.outer_boundary()};
    for (auto h = part.holes_begin(); h != part.holes_end(); ++h) loops.push_back(&*h);
    const FT low = part.outer_boundary().bottom_vertex()->y();
    std::optional<FT> next;
    for (const Polygon* loop : loops)
      for (auto v = loop->vertices_begin(); v != loop->vertices_end(); ++v)
        if (v->y() > low && (!next || v->y() < *next)) next = v->y();
    const FT y = next ? (low + *next) / 2 : low;
    std::vector<FT> xs;
    for (const Polygon* loop : loops)
      for (auto e = loop->edges_begin(); e != loop->edges_end(); ++e) {
        const Point2 &a = e->source(), &b = e->target();
        if ((a.y() < y) != (b.y() < y)) xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
      }
    std::sort(xs.begin(), xs.end());
    if (xs.size() < 2) return part.outer_boundary().vertex(0);  // (a region without area)
    return Point2((xs[0] + xs[1]) / 2, y);
  }

  FaceSets axisCone(const Vec3& p, const Segment& seg) const {
    if (seg.isHalfLine() && method_ == Method::Silhouette) return silhouetteCone(p);
    Pieces blocked;
    const bool truncated = !seg.isHalfLine();
    for (const auto& body : bodies_) {
      // Which triangles to use: all, or for a closed body around which p does not wind, the
      // smaller of the two kinds (facing p or facing away). Truncation needs all of them.
      std::vector<int> side(body.tris.size(), 0);
      int facing = 0, away = 0;
      const bool cull = body.closed && !truncated && locate(body, p, touch_) == Where::Outside;
      if (cull)
        for (std::size_t i = 0; i < body.tris.size(); ++i) {
          side[i] = orientationFrom(p, body.tris[i]);
          facing += side[i] < 0;
          away += side[i] > 0;
        }
      const int keep = facing <= away ? -1 : 1;
      for (std::size_t i = 0; i < body.tris.size(); ++i) {
        if (cull && side[i] != keep) continue;
        consider(p, body.tris[i], seg, truncated, blocked);
      }
    }
    return freeFromPieces(blocked);
  }

  void consider(const Vec3& p, const Tri& t, const Segment& seg, bool truncated, Pieces& blocked) const {
    if (touches(p, t)) return;
    if (truncated) {
      const double maxDist = std::max({(t.a - p).norm(), (t.b - p).norm(), (t.c - p).norm()});
      const double minDist = pointTriangleDistance(p, t);
      // Wholly nearer than near (convex: its farthest point is a vertex), or wholly beyond far.
      if (maxDist <= seg.near || minDist >= seg.far) return;
      const bool straddles = minDist < seg.near || maxDist > seg.far;
      if (straddles) {
        if (policy_ == SamplingPolicy::Optimistic) return;
        if (policy_ == SamplingPolicy::Exact)
          throw PluginError("exact-cgal: a triangle straddles the segment's near or far sphere, where the exact cone "
                            "has small-circle arcs; choose policy pessimistic or optimistic for bounds");
      }
    }
    addPiece({rel(t.a, p), rel(t.b, p), rel(t.c, p)}, blocked);
  }

  // A covering spherical triangle, with its half-spaces also in doubles for a filtered test.
  struct Cover {
    HalfSpace h[3];
    Eigen::Vector3d hd[3];
    double err[3];       ///< bound on |hd − h| (the cross product may cancel)
    unsigned faces = 0;  ///< cube faces it may reach (bit k: face k)
  };

  static unsigned reachedFaces(const Vec3* dirs, int n) {
    unsigned mask = 0;
    double scale = 0;
    for (int i = 0; i < n; ++i) scale = std::max(scale, dirs[i].norm());
    const double eps = 1e-9 * scale;
    for (int face = 0; face < 6; ++face) {
      const auto& f = cubemap::faceFrame(face);
      auto outside = [&](const Vec3& plane) {
        for (int i = 0; i < n; ++i)
          if (dirs[i].dot(plane) >= -eps) return false;
        return true;
      };
      if (outside(f.axis - f.sAxis) || outside(f.axis + f.sAxis) || outside(f.axis - f.tAxis) || outside(f.axis + f.tAxis))
        continue;
      mask |= 1u << face;
    }
    return mask;
  }

  // Is the direction through q on cube face `face` inside the closed spherical triangle?
  static bool covers(const Cover& c, int face, const Point2& q, const Eigen::Vector3d* dd) {
    const auto& f = cubemap::faceFrame(face);
    for (int k = 0; k < 3; ++k) {
      if (dd) {
        const double v = c.hd[k].dot(*dd), tol = (1e-9 * c.hd[k].norm() + c.err[k]) * dd->norm();
        if (v < -tol) return false;
        if (v > tol) continue;
      }
      const auto& h = c.h[k];
      const FT v = h.x * (f.axis.x() + q.x() * f.sAxis.x() + q.y() * f.tAxis.x()) +
                   h.y * (f.axis.y() + q.x() * f.sAxis.y() + q.y() * f.tAxis.y()) +
                   h.z * (f.axis.z() + q.x() * f.sAxis.z() + q.y() * f.tAxis.z());
      if (CGAL::sign(v) == CGAL::NEGATIVE) return false;
    }
    return true;
  }

  // The silhouette method (half-lines; see the file comment).
  // With `behind` (faces only): directions in any of those closed half-spaces count as blocked,
  // and covering triangles wholly inside one are left out. Cube faces not in `faces` (bit k:
  // face k) are not computed and come back empty.
  FaceSets silhouetteCone(const Vec3& p, const std::vector<Behind>& behind = {}, unsigned faces = 0x3f) const {
    std::vector<Cover> coverList;
    std::vector<std::pair<Vector3, Vector3>> edges;
    for (const auto& body : bodies_) {
      // Keep mode (closed body, p outside): the smaller kind covers. Otherwise every triangle
      // whose plane misses p covers, and the kinds are told apart for the edges.
      bool keepMode = false;
      if (body.closed) {
        const Where where = locate(body, p, touch_);
        if (where == Where::Inside) return FaceSets{};  // inside a closed body nothing is free
        keepMode = where == Where::Outside;
      }
      std::vector<int> side(body.tris.size());
      int facing = 0, away = 0;
      for (std::size_t i = 0; i < body.tris.size(); ++i) {
        side[i] = touches(p, body.tris[i]) ? 0 : orientationFrom(p, body.tris[i]);
        facing += side[i] < 0;
        away += side[i] > 0;
      }
      if (keepMode) {
        const int keep = facing <= away ? -1 : 1;
        for (auto& s : side) s = s == keep ? s : 0;
      }
      if (!behind.empty())
        for (std::size_t i = 0; i < body.tris.size(); ++i)
          if (side[i] != 0 && wholly({rel(body.tris[i].a, p), rel(body.tris[i].b, p), rel(body.tris[i].c, p)}, behind)) side[i] = 0;
      for (std::size_t i = 0; i < body.tris.size(); ++i) {
        if (side[i] == 0) continue;
        const Tri& t = body.tris[i];
        const Vector3 ea = rel(t.a, p), eb = rel(t.b, p), ec = rel(t.c, p);
        auto half = [s = side[i]](const Vector3& u, const Vector3& v) {
          const auto n = CGAL::cross_product(u, v);
          return s > 0 ? HalfSpace{n.x(), n.y(), n.z()} : HalfSpace{-n.x(), -n.y(), -n.z()};
        };
        Cover c{{half(ea, eb), half(eb, ec), half(ec, ea)}, {}, {}, 0};
        const Vec3 dirs[3] = {t.a - p, t.b - p, t.c - p};
        for (int k = 0; k < 3; ++k) {
          c.hd[k] = Eigen::Vector3d(CGAL::to_double(c.h[k].x), CGAL::to_double(c.h[k].y), CGAL::to_double(c.h[k].z));
          c.err[k] = 1e-12 * dirs[k].norm() * dirs[(k + 1) % 3].norm();
        }
        c.faces = reachedFaces(dirs, 3);
        coverList.push_back(std::move(c));
        const Vec3* v[3] = {&t.a, &t.b, &t.c};
        for (std::size_t k = 0; k < 3; ++k) {
          const int nb = body.neighbour[i][k];
          if (nb >= 0 && side[static_cast<std::size_t>(nb)] == side[i]) continue;  // the union continues across it
          if (nb >= 0 && side[static_cast<std::size_t>(nb)] != 0 && static_cast<std::size_t>(nb) < i) continue;  // added from nb
          edges.emplace_back(rel(*v[k], p), rel(*v[(k + 1) % 3], p));
        }
      }
    }
    FaceSets free;
    for (int face = 0; face < 6; ++face) {
      if (!(faces >> face & 1u)) continue;
      const auto& f = cubemap::faceFrame(face);
      auto dotv = [](const Vec3& c, const Vector3& x) { return c.x() * x.x() + c.y() * x.y() + c.z() * x.z(); };
      std::vector<Traits::Segment_2> segs;
      const auto& sq = faceSquare();
      for (std::size_t i = 0; i < 4; ++i) segs.emplace_back(sq.vertex(static_cast<int>(i)), sq.vertex(static_cast<int>((i + 1) % 4)));
      const Vec3 planes[4] = {f.axis - f.sAxis, f.axis + f.sAxis, f.axis - f.tAxis, f.axis + f.tAxis};
      for (const auto& [a, b] : edges) {
        // The part of the edge inside this face's pyramid: λ ∈ [lo, hi] on a + λ (b − a).
        FT lo = 0, hi = 1;
        bool empty = false;
        const Vector3 ab = b - a;
        for (const auto& c : planes) {
          const FT alpha = dotv(c, a), beta = dotv(c, ab);
          const auto sb = CGAL::sign(beta);
          if (sb == CGAL::ZERO) {
            if (CGAL::sign(alpha) == CGAL::NEGATIVE) empty = true;
          } else if (sb == CGAL::POSITIVE) {
            lo = CGAL::max(lo, -alpha / beta);
          } else {
            hi = CGAL::min(hi, -alpha / beta);
          }
          if (empty || lo >= hi) {
            empty = true;
            break;
          }
        }
        if (empty) continue;
        auto project = [&, &a = a](const FT& l) {
          const Vector3 x = a + l * ab;
          const FT w = dotv(f.axis, x);
          return Point2(dotv(f.sAxis, x) / w, dotv(f.tAxis, x) / w);
        };
        const Point2 q0 = project(lo), q1 = project(hi);
        if (q0 != q1) segs.emplace_back(q0, q1);
      }
      for (const auto& b : behind) {
        // The great circle n · d = 0: the border of the square's part in front of it.
        const HalfSpace h{b.n.x(), b.n.y(), b.n.z()};
        const Polygon front = clipFace(face, &h, 1);
        for (std::size_t i = 0; i < front.size(); ++i) {
          const Point2 &q0 = front.vertex(static_cast<int>(i)), &q1 = front.vertex(static_cast<int>((i + 1) % front.size()));
          if (q0 != q1) segs.emplace_back(q0, q1);
        }
      }
      std::vector<const Cover*> here;
      for (const auto& c : coverList)
        if (c.faces & (1u << face)) here.push_back(&c);
      Arrangement arr;
      CGAL::insert(arr, segs.begin(), segs.end());
      const Locator locator(arr);
      std::vector<PolygonWithHoles> parts;
      for (auto fit = arr.faces_begin(); fit != arr.faces_end(); ++fit) {
        if (fit->is_unbounded()) continue;
        const Point2 q = interiorPoint(arr, locator, fit);
        const auto ix = CGAL::to_interval(q.x()), iy = CGAL::to_interval(q.y());
        const bool tight = ix.second - ix.first < 1e-12 && iy.second - iy.first < 1e-12;
        const Eigen::Vector3d dd = f.axis + ix.first * f.sAxis + iy.first * f.tAxis;
        bool blocked = false;
        for (const auto& b : behind) {
          const FT v = b.n.x() * (f.axis.x() + q.x() * f.sAxis.x() + q.y() * f.tAxis.x()) +
                       b.n.y() * (f.axis.y() + q.x() * f.sAxis.y() + q.y() * f.tAxis.y()) +
                       b.n.z() * (f.axis.z() + q.x() * f.sAxis.z() + q.y() * f.tAxis.z());
          blocked = blocked || CGAL::sign(v) == CGAL::NEGATIVE;
        }
        for (const Cover* c : here)
          if (covers(*c, face, q, tight ? &dd : nullptr)) {
            blocked = true;
            break;
          }
        if (blocked) continue;
        PolygonSet region;
        std::vector<Polygon> pieces;
        if (!splitIntoSimpleLoops(loopOf(fit->outer_ccb()), pieces))
          throw PluginError("exact-cgal: an arrangement face has a self-crossing boundary (please report)");
        for (const auto& piece : pieces) region.join(piece);
        for (auto h = fit->inner_ccbs_begin(); h != fit->inner_ccbs_end(); ++h) {
          std::vector<Polygon> holes;
          if (!splitIntoSimpleLoops(loopOf(*h), holes))
            throw PluginError("exact-cgal: an arrangement face has a self-crossing hole (please report)");
          for (const auto& hole : holes) region.difference(hole);
        }
        region.polygons_with_holes(std::back_inserter(parts));
      }
      if (!parts.empty()) free[static_cast<std::size_t>(face)].join(parts.begin(), parts.end());
    }
    return free;
  }

  static std::vector<Point2> loopOf(Arrangement::Ccb_halfedge_const_circulator start) {
    std::vector<Point2> pts;
    auto c = start;
    do {
      pts.push_back(c->source()->point());
    } while (++c != start);
    return pts;
  }

  // A point strictly inside a bounded face. First near a convex corner of its outer boundary
  // (inside the corner's triangle, moved towards the corner until point location confirms the
  // face); else from the midpoint of a boundary edge, half way to the nearest edge met going
  // left (the face's side of its boundary edges).
  static Point2 interiorPoint(const Arrangement& arr, const Locator& locator, Arrangement::Face_const_handle face) {
    auto c = face->outer_ccb();
    const auto first = c;
    do {
      const Point2 a = c->source()->point(), v = c->target()->point(), w = c->next()->target()->point();
      if (CGAL::orientation(a, v, w) == CGAL::LEFT_TURN) {
        Point2 q = CGAL::centroid(a, v, w);
        for (int k = 0; k < 24; ++k) {
          const auto obj = locator.locate(q);
          const Arrangement::Face_const_handle* f = boost::get<Arrangement::Face_const_handle>(&obj);  // CGAL 5.5: a boost::variant
          if (f && *f == face) return q;
          q = CGAL::midpoint(q, v);
        }
        break;
      }
    } while (++c != first);
    return interiorPointByScan(arr, face);
  }

  static Point2 interiorPointByScan(const Arrangement& arr, Arrangement::Face_const_handle face) {
    const auto h = face->outer_ccb();
    const Point2 a = h->source()->point(), b = h->target()->point();
    const Point2 m = CGAL::midpoint(a, b);
    const Kernel::Vector_2 n(-(b.y() - a.y()), b.x() - a.x());
    bool found = false;
    FT best = 0;
    for (auto e = arr.edges_begin(); e != arr.edges_end(); ++e) {
      if (e == h || e == h->twin()) continue;
      const Point2 c = e->source()->point(), d = e->target()->point();
      const Kernel::Vector_2 cd = d - c, cm = c - m;
      const FT den = n.x() * cd.y() - n.y() * cd.x();
      std::vector<FT> ts;
      if (CGAL::sign(den) == CGAL::ZERO) {
        if (CGAL::sign(cm.x() * n.y() - cm.y() * n.x()) != CGAL::ZERO) continue;  // parallel, off the line
        ts = {(cm * n) / (n * n), ((d - m) * n) / (n * n)};
      } else {
        const FT t = (cm.x() * cd.y() - cm.y() * cd.x()) / den;
        const FT sp = (cm.x() * n.y() - cm.y() * n.x()) / den;
        if (sp < 0 || sp > 1) continue;
        ts = {t};
      }
      for (const auto& t : ts)
        if (CGAL::sign(t) == CGAL::POSITIVE && (!found || t < best)) {
          best = t;
          found = true;
        }
    }
    if (!found) throw PluginError("exact-cgal: no interior point found for an arrangement face (please report)");
    return m + (best / 2) * n;
  }


  // A triangle through p blocks no direction but those in its own plane (a set of measure zero).
  // A sampled point of a face is off the face's plane by rounding (1e-15 either way); taken
  // literally, the face's own triangle would block the whole outer half of the sphere from a
  // point just inside it. So a triangle within touch_ (1e-9 of the scene's largest coordinate,
  // at least 1e-9) of p is taken to pass through p.
  bool touches(const Vec3& p, const Tri& t) const { return pointTriangleDistance(p, t) <= touch_; }

  static int orientationFrom(const Vec3& p, const Tri& t) {
    const auto o = CGAL::orientation(Kernel::Point_3(p.x(), p.y(), p.z()), Kernel::Point_3(t.a.x(), t.a.y(), t.a.z()),
                                     Kernel::Point_3(t.b.x(), t.b.y(), t.b.z()), Kernel::Point_3(t.c.x(), t.c.y(), t.c.z()));
    return o == CGAL::POSITIVE ? 1 : o == CGAL::NEGATIVE ? -1 : 0;
  }

  // The directions of a flat convex polygon seen from the origin, given by its vertices in
  // order (exact): the intersection of the half-spaces through consecutive vertices, face by
  // face. A polygon whose plane holds the origin (or of no area) blocks a set of measure zero.
  std::vector<Behind> behindHalfSpaces(const std::vector<Tri>& region) const {
    std::map<std::array<double, 9>, bool> onClosed;  // a closed body's triangles, by their vertices in order
    for (const auto& body : bodies_) {
      if (!body.closed) continue;
      for (const auto& t : body.tris)
        for (const auto& r : {std::array{t.a, t.b, t.c}, std::array{t.b, t.c, t.a}, std::array{t.c, t.a, t.b}})
          onClosed[{r[0].x(), r[0].y(), r[0].z(), r[1].x(), r[1].y(), r[1].z(), r[2].x(), r[2].y(), r[2].z()}] = true;
    }
    std::vector<Behind> out;
    for (const auto& t : region) {
      if (!onClosed.count({t.a.x(), t.a.y(), t.a.z(), t.b.x(), t.b.y(), t.b.z(), t.c.x(), t.c.y(), t.c.z()})) continue;
      const Vector3 n = CGAL::cross_product(rel(t.b, t.a), rel(t.c, t.a));
      bool seen = false;
      for (const auto& b : out) seen = seen || (CGAL::cross_product(b.n, n) == CGAL::NULL_VECTOR && CGAL::sign(b.n * n) == CGAL::POSITIVE);
      if (!seen) out.push_back({n, Eigen::Vector3d(CGAL::to_double(n.x()), CGAL::to_double(n.y()), CGAL::to_double(n.z()))});
    }
    return out;
  }

  // Is every corner in the closed half-space n · d <= 0 of one of the normals?
  static bool wholly(const std::vector<Vector3>& g, const std::vector<Behind>& behind) {
    for (const auto& b : behind) {
      bool all = true;
      for (const auto& v : g) {
        const Eigen::Vector3d vd(CGAL::to_double(v.x()), CGAL::to_double(v.y()), CGAL::to_double(v.z()));
        const double x = b.nd.dot(vd), tol = 1e-9 * b.nd.norm() * vd.norm();
        if (x < -tol) continue;
        if (x > tol || CGAL::sign(b.n * v) == CGAL::POSITIVE) {
          all = false;
          break;
        }
      }
      if (all) return true;
    }
    return false;
  }

  static void addPiece(std::initializer_list<Vector3> corners, Pieces& blocked, const std::vector<Behind>& behind = {}) {
    const std::vector<Vector3> g(corners);
    if (!behind.empty() && wholly(g, behind)) return;
    const auto orientation = CGAL::orientation(g[0], g[1], g[2]);
    if (orientation == CGAL::COPLANAR) return;
    const int s = orientation == CGAL::POSITIVE ? 1 : -1;
    std::vector<HalfSpace> hs;
    std::vector<Vec3> dirs;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const auto n = CGAL::cross_product(g[i], g[(i + 1) % g.size()]);
      hs.push_back(s > 0 ? HalfSpace{n.x(), n.y(), n.z()} : HalfSpace{-n.x(), -n.y(), -n.z()});
      dirs.emplace_back(CGAL::to_double(g[i].x()), CGAL::to_double(g[i].y()), CGAL::to_double(g[i].z()));
    }
    const unsigned mask = reachedFaces(dirs.data(), static_cast<int>(dirs.size()));
    for (int face = 0; face < 6; ++face) {
      if (!(mask & (1u << face))) continue;
      Polygon piece = clipFace(face, hs.data(), static_cast<int>(hs.size()));
      if (piece.size() >= 3) blocked[static_cast<std::size_t>(face)].push_back(std::move(piece));
    }
  }

  // The cone of a whole region (see the file comment, "Faces").
  FaceSets faceCone(const FaceRegion& region, const Termination& stop) const {
    if (region.triangles.empty()) throw PluginError("exact-cgal: face region '" + region.name + "' has no triangles");
    // The region's vertices (by position), triangles, and boundary edges (used by one triangle).
    std::map<std::array<double, 3>, int> ids;
    std::vector<Vec3> verts;
    auto id = [&](const Vec3& v) {
      if (!v.allFinite()) throw PluginError("exact-cgal: face region '" + region.name + "' has a NaN or infinite vertex");
      const auto [it, added] = ids.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, static_cast<int>(verts.size()));
      if (added) verts.push_back(v);
      return it->second;
    };
    std::map<std::pair<int, int>, int> edgeUse;
    std::vector<Tri> tris;
    for (const auto& t : region.triangles) {
      const int a = id(t[0]), b = id(t[1]), c = id(t[2]);
      using P = Epick::Point_3;
      if (a == b || b == c || a == c ||
          CGAL::collinear(P(t[0].x(), t[0].y(), t[0].z()), P(t[1].x(), t[1].y(), t[1].z()), P(t[2].x(), t[2].y(), t[2].z())))
        continue;  // no area: nothing of the region
      tris.push_back({t[0], t[1], t[2]});
      for (auto [u, v] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) ++edgeUse[{std::min(u, v), std::max(u, v)}];
    }
    std::vector<std::pair<int, int>> boundary;
    std::vector<int> corner;
    for (const auto& [e, n] : edgeUse)
      if (n != 2) {
        boundary.push_back(e);
        corner.push_back(e.first);
        corner.push_back(e.second);
      }
    std::sort(corner.begin(), corner.end());
    corner.erase(std::unique(corner.begin(), corner.end()), corner.end());
    if (boundary.empty()) throw PluginError("exact-cgal: face region '" + region.name + "' is closed (no boundary edges)");

    // Triangles of the region that are triangles of a closed body, same orientation: from their
    // relative interior every direction into the body (n · d < 0) is blocked, so a piece lying
    // wholly in such a closed half-space adds nothing and is skipped.
    std::vector<Behind> behind = behindHalfSpaces(tris);

    // 1. The boundary vertices, as points: the cone lies in the intersection of their cones.
    // Kept as that intersection (it shrinks as vertices come); once it is empty the face's cone
    // is empty, and nothing else need be computed (a bore's wall, typically).
    FaceSets free;
    for (auto& f : free) f = PolygonSet(faceSquare());
    for (int v : corner) {
      if (stop()) throw InterruptedError("stopped while computing exact face cones");
      const Vec3& p = verts[static_cast<std::size_t>(v)];
      unsigned open = 0;  // cube faces where something is still free
      for (std::size_t k = 0; k < 6; ++k) open |= free[k].is_empty() ? 0u : 1u << k;
      const FaceSets here = method_ == Method::Silhouette ? silhouetteCone(p, behind, open) : pointCone(p, Segment{});
      bool left = false;
      for (std::size_t k = 0; k < 6; ++k) {
        if (!free[k].is_empty()) free[k].intersection(here[k]);
        left = left || !free[k].is_empty();
      }
      if (!left) return free;
    }
    Pieces pieces;
    // 2. The sweeps e ⊕ −f of the contour edges e along each boundary edge f.
    for (const auto& [ia, ib] : boundary) {
      if (stop()) throw InterruptedError("stopped while computing exact face cones");
      const Vec3 &fa = verts[static_cast<std::size_t>(ia)], &fb = verts[static_cast<std::size_t>(ib)];
      const Vec3 u = fb - fa;
      for (const auto& body : bodies_)
        for (const auto& e : body.edges) {
          if (body.closed && !onContour(body, e, u)) continue;
          const Vec3 &c = body.verts[static_cast<std::size_t>(e.a)], &d = body.verts[static_cast<std::size_t>(e.b)];
          addPiece({rel(c, fa), rel(d, fa), rel(d, fb), rel(c, fb)}, pieces, behind);
        }
    }
    // 3. The triangles q − F_j for the vertices q that can lie inside a prism.
    std::vector<Vec3> inside;
    Box3 box;
    for (const auto& v : verts) box.extend(v);
    const double pad = 1e-9 * (1.0 + box.diagonal().norm());
    for (const auto& body : bodies_) {
      if (!body.closed) {
        inside.insert(inside.end(), body.verts.begin(), body.verts.end());
        continue;
      }
      for (int v : body.componentVertex) inside.push_back(body.verts[static_cast<std::size_t>(v)]);
      for (std::size_t i = 0; i < body.tris.size(); ++i)
        if (touches(body.tris[i], tris, box, pad))
          for (int k = 0; k < 3; ++k) inside.push_back(body.verts[static_cast<std::size_t>(body.idx[i][static_cast<std::size_t>(k)])]);
    }
    for (const auto& q : inside)
      for (const auto& t : tris) addPiece({rel(q, t.a), rel(q, t.b), rel(q, t.c)}, pieces, behind);

    for (std::size_t k = 0; k < 6; ++k) {
      if (free[k].is_empty() || pieces[k].empty()) continue;
      // Most pieces lie inside what the boundary vertices already block: filtered out first.
      PolygonSet blockedByVertices(faceSquare());
      blockedByVertices.difference(free[k]);
      const InsideGrid grid(blockedByVertices);
      std::erase_if(pieces[k], [&](const Polygon& piece) { return grid.covers(piece); });
      if (pieces[k].empty()) continue;
      PolygonSet blocked;
      blocked.join(pieces[k].begin(), pieces[k].end());
      free[k].difference(blocked);
    }
    return free;
  }

  // Is e on the contour of a closed body along u: not both neighbours strictly on one side of
  // the plane through e parallel to u, and not inside a planar region parallel to u? A few
  // edges too many (doubles with a margin) only add pieces already in the blocked set.
  static bool onContour(const BodyTris& body, const BodyTris::Edge& e, const Vec3& u) {
    if (e.t2 < 0) return true;
    const Tri &t1 = body.tris[static_cast<std::size_t>(e.t1)], &t2 = body.tris[static_cast<std::size_t>(e.t2)];
    auto side = [&](const Tri& t) {
      const Vec3 n = (t.b - t.a).cross(t.c - t.a);
      const double d = n.dot(u), tol = 1e-9 * n.norm() * u.norm();
      return d > tol ? 1 : d < -tol ? -1 : 0;
    };
    const int s1 = side(t1), s2 = side(t2);
    if (s1 != 0 && s1 == s2) return false;
    if (s1 == 0 && s2 == 0) {
      // Both (nearly) parallel to u: only the border of a planar region matters.
      const Vec3* far = nullptr;
      for (const Vec3* v : {&t2.a, &t2.b, &t2.c})
        if (*v != body.verts[static_cast<std::size_t>(e.a)] && *v != body.verts[static_cast<std::size_t>(e.b)]) far = v;
      if (far && CGAL::orientation(Kernel::Point_3(t1.a.x(), t1.a.y(), t1.a.z()), Kernel::Point_3(t1.b.x(), t1.b.y(), t1.b.z()),
                                   Kernel::Point_3(t1.c.x(), t1.c.y(), t1.c.z()),
                                   Kernel::Point_3(far->x(), far->y(), far->z())) == CGAL::COPLANAR)
        return false;
    }
    return true;
  }

  // Does the closed triangle meet any of the region's triangles?
  static bool touches(const Tri& t, const std::vector<Tri>& region, const Box3& box, const double pad) {
    Box3 tb;
    tb.extend(t.a);
    tb.extend(t.b);
    tb.extend(t.c);
    if (!tb.intersects(Box3(box.min() - Vec3::Constant(pad), box.max() + Vec3::Constant(pad)))) return false;
    using P = Epick::Point_3;
    const Epick::Triangle_3 a(P(t.a.x(), t.a.y(), t.a.z()), P(t.b.x(), t.b.y(), t.b.z()), P(t.c.x(), t.c.y(), t.c.z()));
    if (a.is_degenerate()) return false;
    for (const auto& r : region) {
      const Epick::Triangle_3 b(P(r.a.x(), r.a.y(), r.a.z()), P(r.b.x(), r.b.y(), r.b.z()), P(r.c.x(), r.c.y(), r.c.z()));
      if (!b.is_degenerate() && CGAL::do_intersect(a, b)) return true;
    }
    return false;
  }

  enum class Method { Silhouette, Union };
  Method method_ = Method::Silhouette;
  SamplingPolicy policy_ = SamplingPolicy::Exact;
  int threads_ = 0;
  /// How far a wedge's polygon is moved off its rounded edges (cube-face coordinates).
  static constexpr double kWedgeOffset = 1e-9;
  std::shared_ptr<const solid::SolidIndex> solids_;
  /// A point this close to a triangle is taken to lie on it (see touches()).
  static constexpr double kTouchRelative = 1e-9;
  double touch_ = kTouchRelative;
  std::vector<BodyTris> bodies_;
};

}  // namespace

VANTAGE_PLUGINS("exact-cgal",
    factoryOf<ConeRepresentation>(
        "spherical-polygon", "1.0.0",
        "Exact direction cones: regions of the sphere bounded by great circles, kept as planar polygon "
        "sets on the six cube faces (gnomonic projection) with CGAL's exact kernel.",
        {}, [](const ParamValues&) { return new SphericalPolygonRepresentation(); }),
    factoryOf<AccessibilityBackend>(
        "exact-cgal", "1.0.0",
        "Exact accessibility cones of points against triangle meshes (CGAL exact kernel, 2D Boolean set "
        "operations on the cube faces); great-circle bounds for truncated segments.",
        {ParamSpec::choice("policy", "exact", {"exact", "pessimistic", "optimistic"},
                           "exact (half-lines, or truncated segments no triangle straddles); for "
                           "truncated segments, pessimistic (result ⊆ exact) or optimistic (⊇ exact) "
                           "great-circle bounds"),
         ParamSpec::choice("method", "silhouette", {"silhouette", "union"},
                           "half-lines: the arrangement of silhouette edges (fast), or the union of "
                           "every covering triangle (the plain definition); same exact set"),
         ParamSpec::integer("threads", 0, 0, 256,
                            "worker threads over the points or faces of one call (0: all cores)")},
        [](const ParamValues& p) { return new ExactCgal(p); }))

}  // namespace vantage::plugins::exact

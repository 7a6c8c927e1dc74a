// `exact-cgal`: the exact accessibility cone of a point against a triangle mesh. A ray from p
// in direction d meets the open triangle (v0, v1, v2) iff d is a positive combination of the
// vertex directions v_i − p, the intersection of three half-spaces bounded by great circles;
// the blocked set is the union of these spherical triangles and the cone its complement. On
// each cube face the half-spaces are half-planes, so every term is a convex polygon clipped
// exactly from the face square, and the union is CGAL's (Polygon_set_2, exact kernel).
//
// Truncated segments (near, far): a triangle wholly nearer than `near` or wholly beyond `far`
// is dropped, exactly. A triangle that straddles one of those spheres blocks only part of its
// spherical triangle (the exact boundary has small-circle arcs): `pessimistic` counts it whole
// (the cone shrinks: result ⊆ exact), `optimistic` drops it (result ⊇ exact); `exact` refuses.
// A triangle whose plane contains p blocks a set of measure zero and is dropped.
//
// Culling that keeps it exact: for a closed, consistently oriented body and a point outside it
// (winding number 0), every ray that meets the body enters it through a triangle facing p and
// leaves through one facing away, so the triangles of either kind alone block the same set
// (up to measure zero); the smaller kind is used.
#include "SphericalPolygon.h"  // first: it silences false GCC warnings in CGAL's headers

#include <algorithm>
#include <cmath>
#include <map>

#include <CGAL/Arr_segment_traits_2.h>
#include <CGAL/Arr_landmarks_point_location.h>
#include <CGAL/Arrangement_2.h>

#include "vantage/Accessibility.h"
#include "vantage/Error.h"

namespace vantage::plugins::exact {
namespace {

struct Tri {
  Vec3 a, b, c;
};

struct BodyTris {
  std::vector<Tri> tris;
  std::vector<std::array<int, 3>> neighbour;  ///< across edge k (vertex k to k+1); -1: none
  bool closed = false;                        ///< every edge used once in each direction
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

double pointTriangleDistance(const Vec3& p, const Tri& t) {
  // Closest point on a triangle (Ericson's region tests).
  const Vec3 ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - t.b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (t.a + ab * (d1 / (d1 - d3)))).norm();
  const Vec3 cp = p - t.c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (t.a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (t.b + (t.c - t.b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (t.a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

class ExactCgal final : public AccessibilityBackend {
 public:
  explicit ExactCgal(const ParamValues& p) {
    method_ = p.getString("method") == "union" ? Method::Union : Method::Silhouette;
    const std::string policy = p.getString("policy");
    policy_ = policy == "pessimistic" ? SamplingPolicy::Pessimistic
              : policy == "optimistic" ? SamplingPolicy::Optimistic
                                       : SamplingPolicy::Exact;
  }

  AccessibilityCapabilities capabilities() const override {
    AccessibilityCapabilities c;
    c.exact = true;
    c.policies = {SamplingPolicy::Exact, SamplingPolicy::Pessimistic, SamplingPolicy::Optimistic};
    c.truncated = true;
    c.dilated = false;
    c.threadSafe = false;
    c.batched = false;
    c.coneRepresentation = "spherical-polygon";
    return c;
  }
  SamplingPolicy policy() const override { return policy_; }

  void setObstacles(const ObstacleSet& obstacles) override {
    bodies_.clear();
    for (const Body* b : obstacles.bodies) {
      BodyTris bt;
      std::map<std::pair<int, int>, int> edges;
      for (std::size_t t = 0; t < b->mesh.triangles.size(); ++t) {
        bt.tris.push_back({b->mesh.vertex(t, 0), b->mesh.vertex(t, 1), b->mesh.vertex(t, 2)});
        const auto& tri = b->mesh.triangles[t];
        for (int k = 0; k < 3; ++k) ++edges[{tri[k], tri[(k + 1) % 3]}];
      }
      bt.closed = !edges.empty();
      for (const auto& [e, n] : edges) {
        const auto back = edges.find({e.second, e.first});
        if (n != 1 || back == edges.end() || back->second != 1) {
          bt.closed = false;
          break;
        }
      }
      if (bt.closed) {
        std::map<std::pair<int, int>, int> owner;
        for (std::size_t t = 0; t < b->mesh.triangles.size(); ++t)
          for (int k = 0; k < 3; ++k)
            owner[{b->mesh.triangles[t][k], b->mesh.triangles[t][(k + 1) % 3]}] = static_cast<int>(t);
        bt.neighbour.resize(bt.tris.size());
        for (std::size_t t = 0; t < b->mesh.triangles.size(); ++t)
          for (int k = 0; k < 3; ++k)
            bt.neighbour[t][static_cast<std::size_t>(k)] =
                owner.at({b->mesh.triangles[t][(k + 1) % 3], b->mesh.triangles[t][k]});
      }
      bodies_.push_back(std::move(bt));
    }
  }

  std::vector<ConePtr> pointCones(const AccessibilityQuery& q, const ConeRepresentation& cones, const Termination& stop,
                                  ProgressReporter& progress) override {
    checkQuery(pluginName(), q);
    if (q.segment.radius > 0)
      throw PluginError("exact-cgal: dilated segments (radius > 0) are not supported; use radius 0");
    const auto* rep = dynamic_cast<const SphericalPolygonRepresentation*>(&cones);
    if (!rep) throw PluginError("exact-cgal: its cones are spherical-polygon cones; set cone: {plugin: spherical-polygon}");
    std::vector<ConePtr> out;
    out.reserve(q.points.size());
    progress.begin("exact cones (exact-cgal)", q.points.size());
    for (std::size_t i = 0; i < q.points.size(); ++i) {
      if (stop()) throw InterruptedError("stopped while computing exact cones");
      out.push_back(pointCone(q.points[i], q.segment, *rep));
      progress.advance(i + 1);
    }
    progress.end();
    return out;
  }

 private:
  ConePtr pointCone(const Vec3& p, const Segment& seg, const SphericalPolygonRepresentation& rep) const {
    if (seg.isHalfLine() && method_ == Method::Silhouette)
      if (ConePtr cone = silhouetteCone(p, rep)) return cone;
    std::array<std::vector<Polygon>, 6> blocked;
    const bool truncated = !seg.isHalfLine();
    for (const auto& body : bodies_) {
      // Which triangles to use: all, or for a closed body around which p does not wind, the
      // smaller of the two kinds (facing p or facing away). Truncation needs all of them.
      std::vector<int> side(body.tris.size(), 0);
      int facing = 0, away = 0;
      const bool cull = body.closed && !truncated && std::abs(windingSolidAngle(body, p)) < M_PI;  // 0 outside, 4π inside, 2π on the surface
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
    FaceSets free;
    for (std::size_t k = 0; k < 6; ++k) {
      PolygonSet b;
      if (!blocked[k].empty()) b.join(blocked[k].begin(), blocked[k].end());
      free[k] = PolygonSet(faceSquare());
      free[k].difference(b);
    }
    return rep.make(std::move(free));
  }

  void consider(const Vec3& p, const Tri& t, const Segment& seg, bool truncated,
                std::array<std::vector<Polygon>, 6>& blocked) const {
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
    addTriangle(p, t, blocked);
  }

  using Vector3 = Kernel::Vector_3;
  using Traits = CGAL::Arr_segment_traits_2<Kernel>;
  using Arrangement = CGAL::Arrangement_2<Traits>;
  using Locator = CGAL::Arr_landmarks_point_location<Arrangement>;

  static Vector3 rel(const Vec3& v, const Vec3& p) { return Vector3(FT(v.x()) - p.x(), FT(v.y()) - p.y(), FT(v.z()) - p.z()); }

  // The silhouette method (half-lines, closed bodies): the blocked set's boundary lies on the
  // projections of the edges between the triangles facing p and the others. On each cube face
  // those edges (and the square's sides) make a planar arrangement; each of its faces is wholly blocked or wholly free, decided at one
  // interior point by the covering triangles. The free faces are the cone. Same set as the
  // union method, with far less exact work (the test suite compares the two exactly).
  ConePtr silhouetteCone(const Vec3& p, const SphericalPolygonRepresentation& rep) const {
    struct Cover {
      HalfSpace h[3];
    };
    // It needs every body closed and p clearly outside or inside each (on a surface nearly every
    // edge would bound the blocked set): null otherwise, and the caller takes the union method.
    // Inside a closed body every ray leaves it through its boundary: nothing is free.
    bool applies = true;
    for (const auto& body : bodies_) {
      const double w = body.closed ? std::abs(windingSolidAngle(body, p)) : 0.0;
      if (body.closed && w > 3 * M_PI) return rep.make(FaceSets{});
      if (!body.closed || w > M_PI) applies = false;
    }
    if (!applies) return nullptr;
    std::vector<Cover> covers;
    std::vector<std::pair<Vector3, Vector3>> edges;
    for (const auto& body : bodies_) {
      std::vector<int> side(body.tris.size());
      int facing = 0, away = 0;
      for (std::size_t i = 0; i < body.tris.size(); ++i) {
        side[i] = orientationFrom(p, body.tris[i]);
        facing += side[i] < 0;
        away += side[i] > 0;
      }
      const int keep = facing <= away ? -1 : 1;
      for (std::size_t i = 0; i < body.tris.size(); ++i) {
        if (side[i] != keep) continue;
        const Tri& t = body.tris[i];
        const Vector3 ea = rel(t.a, p), eb = rel(t.b, p), ec = rel(t.c, p);
        auto half = [s = side[i]](const Vector3& u, const Vector3& v) {
          const auto n = CGAL::cross_product(u, v);
          return s > 0 ? HalfSpace{n.x(), n.y(), n.z()} : HalfSpace{-n.x(), -n.y(), -n.z()};
        };
        covers.push_back({{half(ea, eb), half(eb, ec), half(ec, ea)}});
        const Vec3* v[3] = {&t.a, &t.b, &t.c};
        for (int k = 0; k < 3; ++k) {
          if (side[static_cast<std::size_t>(body.neighbour[i][static_cast<std::size_t>(k)])] == keep) continue;
          edges.emplace_back(rel(*v[k], p), rel(*v[(k + 1) % 3], p));
        }
      }
    }
    FaceSets free;
    for (int face = 0; face < 6; ++face) {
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
        auto project = [&](const FT& l) {
          const Vector3 x = a + l * ab;
          const FT w = dotv(f.axis, x);
          return Point2(dotv(f.sAxis, x) / w, dotv(f.tAxis, x) / w);
        };
        const Point2 q0 = project(lo), q1 = project(hi);
        if (q0 != q1) segs.emplace_back(q0, q1);
      }
      Arrangement arr;
      CGAL::insert(arr, segs.begin(), segs.end());
      const Locator locator(arr);
      std::vector<PolygonWithHoles> parts;
      for (auto fit = arr.faces_begin(); fit != arr.faces_end(); ++fit) {
        if (fit->is_unbounded()) continue;
        const Point2 q = interiorPoint(arr, locator, fit);
        bool blocked = false;
        for (const auto& c : covers) {
          bool in = true;
          for (const auto& h : c.h) {
            // n · (axis + s sAxis + t tAxis) >= 0
            const FT v = h.x * (f.axis.x() + q.x() * f.sAxis.x() + q.y() * f.tAxis.x()) +
                         h.y * (f.axis.y() + q.x() * f.sAxis.y() + q.y() * f.tAxis.y()) +
                         h.z * (f.axis.z() + q.x() * f.sAxis.z() + q.y() * f.tAxis.z());
            if (CGAL::sign(v) == CGAL::NEGATIVE) {
              in = false;
              break;
            }
          }
          if (in) {
            blocked = true;
            break;
          }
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
    return rep.make(std::move(free));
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

  static int orientationFrom(const Vec3& p, const Tri& t) {
    const auto o = CGAL::orientation(Kernel::Point_3(p.x(), p.y(), p.z()), Kernel::Point_3(t.a.x(), t.a.y(), t.a.z()),
                                     Kernel::Point_3(t.b.x(), t.b.y(), t.b.z()), Kernel::Point_3(t.c.x(), t.c.y(), t.c.z()));
    return o == CGAL::POSITIVE ? 1 : o == CGAL::NEGATIVE ? -1 : 0;
  }

  // The spherical triangle of directions from p through the open triangle, face by face.
  static void addTriangle(const Vec3& p, const Tri& t, std::array<std::vector<Polygon>, 6>& blocked) {
    const Vec3 da = t.a - p, db = t.b - p, dc = t.c - p;
    // Cheap rejections in doubles, with a margin: all three vertex directions outside one of a
    // face pyramid's four bounding planes means the whole cone misses that face.
    const double scale = std::max({da.norm(), db.norm(), dc.norm()});
    const double eps = 1e-9 * scale;
    using K3 = Kernel;
    const K3::Vector_3 ea(FT(t.a.x()) - p.x(), FT(t.a.y()) - p.y(), FT(t.a.z()) - p.z());
    const K3::Vector_3 eb(FT(t.b.x()) - p.x(), FT(t.b.y()) - p.y(), FT(t.b.z()) - p.z());
    const K3::Vector_3 ec(FT(t.c.x()) - p.x(), FT(t.c.y()) - p.y(), FT(t.c.z()) - p.z());
    const auto orientation = CGAL::orientation(ea, eb, ec);
    if (orientation == CGAL::COPLANAR) return;
    const int s = orientation == CGAL::POSITIVE ? 1 : -1;
    auto half = [s](const K3::Vector_3& u, const K3::Vector_3& v) {
      const auto n = CGAL::cross_product(u, v);
      return s > 0 ? HalfSpace{n.x(), n.y(), n.z()} : HalfSpace{-n.x(), -n.y(), -n.z()};
    };
    const HalfSpace hs[3] = {half(ea, eb), half(eb, ec), half(ec, ea)};
    for (int face = 0; face < 6; ++face) {
      const auto& f = cubemap::faceFrame(face);
      auto outside = [&](const Vec3& plane) {
        return da.dot(plane) < -eps && db.dot(plane) < -eps && dc.dot(plane) < -eps;
      };
      if (outside(f.axis - f.sAxis) || outside(f.axis + f.sAxis) || outside(f.axis - f.tAxis) ||
          outside(f.axis + f.tAxis))
        continue;
      Polygon piece = clipFace(face, hs, 3);
      if (piece.size() >= 3) blocked[static_cast<std::size_t>(face)].push_back(std::move(piece));
    }
  }

  enum class Method { Silhouette, Union };
  Method method_ = Method::Silhouette;
  SamplingPolicy policy_ = SamplingPolicy::Exact;
  std::vector<BodyTris> bodies_;
};

const PluginManifest& manifest() {
  static const PluginManifest m{
      "exact-cgal",
      {PluginFactory{"cone", "spherical-polygon", ConeRepresentation::kInterfaceId, "1.0.0",
                     "Exact direction cones: regions of the sphere bounded by great circles, kept as planar polygon "
                     "sets on the six cube faces (gnomonic projection) with CGAL's exact kernel.",
                     {},
                     [](const ParamValues&) -> Plugin* { return new SphericalPolygonRepresentation(); }},
       PluginFactory{"accessibility", "exact-cgal", AccessibilityBackend::kInterfaceId, "1.0.0",
                     "Exact accessibility cones of points against triangle meshes (CGAL exact kernel, 2D Boolean set "
                     "operations on the cube faces); great-circle bounds for truncated segments.",
                     {ParamSpec::choice("policy", "exact", {"exact", "pessimistic", "optimistic"},
                                        "exact (half-lines, or truncated segments no triangle straddles); for "
                                        "truncated segments, pessimistic (result ⊆ exact) or optimistic (⊇ exact) "
                                        "great-circle bounds"),
                      ParamSpec::choice("method", "silhouette", {"silhouette", "union"},
                                        "half-lines: the arrangement of silhouette edges (fast), or the union of "
                                        "every covering triangle (the plain definition); same exact set")},
                     [](const ParamValues& p) -> Plugin* { return new ExactCgal(p); }}}};
  return m;
}

}  // namespace
}  // namespace vantage::plugins::exact

VANTAGE_PLUGIN_LIBRARY(vantage::plugins::exact::manifest)

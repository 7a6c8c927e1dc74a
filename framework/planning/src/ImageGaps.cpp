// GCC 12 raises false positives inside CGAL's arrangements once their templates are inlined here
// (-Wnull-dereference in In_place_list.h; -Wmaybe-uninitialized in sanitizer builds), as in the
// exact-cgal plugin: silenced for this file only, before any header those warnings point into.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// delta_min of the 2005 paper (vantage/planning/Calibration.h, smallestImageGap).
#include "vantage/planning/Calibration.h"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "vantage/Error.h"
#include "vantage/Solid.h"

namespace vantage::planning {
namespace {

using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using Polygon = CGAL::Polygon_2<EK>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<EK>;
using PolygonSet = CGAL::Polygon_set_2<EK>;

using IK = CGAL::Exact_predicates_inexact_constructions_kernel;
struct FaceData {
  int level = -1;   ///< how many constraints lie between the face and the outside
  int domain = -1;  ///< connected free region
};
using Tds = CGAL::Triangulation_data_structure_2<CGAL::Triangulation_vertex_base_2<IK>,
                                                 CGAL::Constrained_triangulation_face_base_2<
                                                     IK, CGAL::Triangulation_face_base_with_info_2<FaceData, IK>>>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<IK, Tds, CGAL::Exact_predicates_tag>;

using P2 = Eigen::Vector2d;
using Ring = std::vector<P2>;

double cross(const P2& o, const P2& a, const P2& b) { return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x(); }

double pointSegment(const P2& p, const P2& a, const P2& b) {
  const P2 ab = b - a;
  const double t = ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double segmentSegment(const P2& a, const P2& b, const P2& c, const P2& d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return 0.0;
  return std::min({pointSegment(a, c, d), pointSegment(b, c, d), pointSegment(c, a, b), pointSegment(d, a, b)});
}

double ringDistance(const Ring& a, const Ring& b) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      best = std::min(best, segmentSegment(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()]));
  return best;
}

Ring toRing(const Polygon& p) {
  Ring r;
  for (auto v = p.vertices_begin(); v != p.vertices_end(); ++v) r.emplace_back(CGAL::to_double(v->x()), CGAL::to_double(v->y()));
  return r;
}

bool insideRing(const Ring& ring, const P2& p) {
  // Crossing number.
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    if ((ring[i].y() > p.y()) != (ring[j].y() > p.y()) &&
        p.x() < (ring[j].x() - ring[i].x()) * (p.y() - ring[i].y()) / (ring[j].y() - ring[i].y()) + ring[i].x())
      in = !in;
  return in;
}

struct Part {
  Ring outer;
  std::vector<Ring> holes;
  std::set<std::size_t> bodies;
};

// The free regions inside `hole` but outside the islands: a constrained Delaunay triangulation
// of their boundaries, faces marked by how many constraints separate them from the outside
// (1: inside the hole, outside every island), grouped into connected regions; each region's
// measure is the largest smallest height of its triangles.
std::vector<double> enclosedGaps(const Ring& hole, const std::vector<const Ring*>& islands) {
  Cdt cdt;
  auto constrain = [&](const Ring& r) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      const P2& a = r[i];
      const P2& b = r[(i + 1) % r.size()];
      cdt.insert_constraint(IK::Point_2(a.x(), a.y()), IK::Point_2(b.x(), b.y()));
    }
  };
  constrain(hole);
  for (const Ring* r : islands) constrain(*r);
  // Levels by flooding from the infinite face; crossing a constrained edge adds one.
  std::vector<Cdt::Face_handle> seeds{cdt.infinite_face()};
  cdt.infinite_face()->info().level = 0;
  for (int level = 0; !seeds.empty(); ++level) {
    std::vector<Cdt::Face_handle> stack = seeds, across;
    while (!stack.empty()) {
      const Cdt::Face_handle f = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle g = f->neighbor(i);
        if (g->info().level >= 0) continue;
        if (cdt.is_constrained(Cdt::Edge(f, i))) {
          across.push_back(g);
        } else {
          g->info().level = level;
          stack.push_back(g);
        }
      }
    }
    seeds.clear();
    for (const auto& g : across)
      if (g->info().level < 0) {
        g->info().level = level + 1;
        seeds.push_back(g);
      }
  }
  std::vector<double> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().level != 1 || f->info().domain >= 0) continue;
    const int domain = static_cast<int>(out.size());
    double best = 0;
    std::vector<Cdt::Face_handle> todo{f};
    f->info().domain = domain;
    while (!todo.empty()) {
      const Cdt::Face_handle g = todo.back();
      todo.pop_back();
      const IK::Point_2 &p0 = g->vertex(0)->point(), &p1 = g->vertex(1)->point(), &p2 = g->vertex(2)->point();
      const double twiceArea = std::abs(CGAL::to_double(CGAL::area(p0, p1, p2))) * 2.0;
      const double longest = std::sqrt(std::max({CGAL::to_double(CGAL::squared_distance(p0, p1)),
                                                 CGAL::to_double(CGAL::squared_distance(p1, p2)),
                                                 CGAL::to_double(CGAL::squared_distance(p2, p0))}));
      if (longest > 0) best = std::max(best, twiceArea / longest);  // the smallest height
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle h = g->neighbor(i);
        if (cdt.is_infinite(h) || cdt.is_constrained(Cdt::Edge(g, i)) || h->info().level != 1 || h->info().domain >= 0) continue;
        h->info().domain = domain;
        todo.push_back(h);
      }
    }
    out.push_back(best);
  }
  return out;
}

std::vector<std::string> names(const VisibilityProblem& problem, const std::set<std::size_t>& bodies) {
  std::vector<std::string> out;
  for (auto b : bodies) out.push_back(problem.obstacles.bodies[b]->name);
  return out;
}

}  // namespace

std::optional<ImageGap> smallestImageGap(const VisibilityProblem& problem, const ObservationSpace& os, const Termination& stop) {
  const Vec3 c = os.middle();
  double r = 0;
  if (os.kind == ObservationSpace::Kind::Sphere) r = os.radius;
  else if (os.kind == ObservationSpace::Kind::Box || os.kind == ObservationSpace::Kind::Floor) r = 0.5 * os.bounds().diagonal().norm();
  else
    for (const auto& p : os.points) r = std::max(r, (p - c).norm());
  std::vector<bool> closed;
  for (const Body* b : problem.obstacles.bodies) closed.push_back(isClosedSolid(b->mesh));
  std::optional<ImageGap> best;
  auto offer = [&](double delta, std::size_t target, const char* kind, std::vector<std::string> bodies) {
    if (delta > 0 && (!best || delta < best->delta)) best = ImageGap{delta, target, kind, std::move(bodies)};
  };
  for (std::size_t j = 0; j < problem.targets.size(); ++j) {
    if (stop()) throw InterruptedError("stopped while measuring the gaps between obstacle images");
    const ScreenFrame f = screenFrame(problem.targets[j].point, c, r);
    if (!f.valid) continue;
    // Every body wholly in front of the near plane, as triangles in screen space (a closed body's
    // image is that of its triangles facing the target).
    std::vector<Polygon> triangles;
    std::vector<std::pair<std::size_t, P2>> witness;  // a point inside each body's image
    for (std::size_t b = 0; b < problem.obstacles.bodies.size(); ++b) {
      const TriangleMesh& mesh = problem.obstacles.bodies[b]->mesh;
      bool inFront = !mesh.vertices.empty();
      for (const auto& v : mesh.vertices) inFront = inFront && f.depth(v) > 0.01 * f.nearPlane;
      if (!inFront) continue;
      std::vector<P2> screen;
      Box3 box;
      for (const auto& v : mesh.vertices) {
        screen.push_back(f.project(v));
        box.extend(Vec3(screen.back().x(), screen.back().y(), 0));
      }
      const double tiny = 1e-12 * box.diagonal().squaredNorm();
      bool first = true;
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (closed[b] && mesh.areaNormal(t).dot(problem.targets[j].point - mesh.vertex(t, 0)) <= 0) continue;
        P2 q[3];
        for (int k = 0; k < 3; ++k) q[k] = screen[static_cast<std::size_t>(mesh.triangles[t][k])];
        const double area = cross(q[0], q[1], q[2]);
        if (std::abs(area) <= tiny) continue;
        if (area < 0) std::swap(q[1], q[2]);
        Polygon poly;
        for (const auto& p : q) poly.push_back(EK::Point_2(p.x(), p.y()));
        triangles.push_back(std::move(poly));
        if (first) witness.emplace_back(b, (q[0] + q[1] + q[2]) / 3.0);
        first = false;
      }
    }
    if (triangles.empty()) continue;
    PolygonSet set;
    set.join(triangles.begin(), triangles.end());
    std::vector<PolygonWithHoles> unions;
    set.polygons_with_holes(std::back_inserter(unions));
    std::vector<Part> parts;
    for (const auto& pwh : unions) {
      Part part;
      part.outer = toRing(pwh.outer_boundary());
      for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) part.holes.push_back(toRing(*h));
      parts.push_back(std::move(part));
    }
    // Which part holds each body: inside its outer boundary and in none of its holes.
    for (const auto& [b, p] : witness)
      for (auto& part : parts) {
        bool in = insideRing(part.outer, p);
        for (const auto& h : part.holes) in = in && !insideRing(h, p);
        if (in) {
          part.bodies.insert(b);
          break;
        }
      }
    auto nestedIn = [&](const Part& inner, const Part& outer) { return insideRing(outer.outer, inner.outer.front()); };
    for (std::size_t a = 0; a < parts.size(); ++a)
      for (std::size_t b = a + 1; b < parts.size(); ++b) {
        if (nestedIn(parts[a], parts[b]) || nestedIn(parts[b], parts[a])) continue;  // one in the other's hole
        std::set<std::size_t> both = parts[a].bodies;
        both.insert(parts[b].bodies.begin(), parts[b].bodies.end());
        offer(ringDistance(parts[a].outer, parts[b].outer), j, "between", names(problem, both));
      }
    for (const auto& part : parts)
      for (const auto& hole : part.holes) {
        std::vector<const Ring*> islands;
        std::set<std::size_t> around = part.bodies;
        for (const auto& other : parts)
          if (&other != &part && insideRing(hole, other.outer.front())) {
            islands.push_back(&other.outer);
            around.insert(other.bodies.begin(), other.bodies.end());
          }
        for (double delta : enclosedGaps(hole, islands)) offer(delta, j, "enclosed", names(problem, around));
      }
  }
  return best;
}

}  // namespace vantage::planning

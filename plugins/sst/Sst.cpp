// `sst`: the screen-space transformation of Kong, Huang and Ceglarek (2005).
//
// For each measurement target (MT) a local view frame has z toward the centre of the
// observation space (OS) at distance Dist; with the OS radius R, the perspective map
//   T_pers: (x, y, z) -> (x/z, y/z, depth(z)),   near plane d = Dist - R, far plane f = Dist + R,
// sends every line of sight from the MT to a line parallel to the depth axis, so "segment
// MT–OP meets obstacle" becomes "the screen point of the OP lies in the obstacle's screen
// polygon, and the obstacle is nearer than the OP along that line".
//   - A convex obstacle (checked: closed, every vertex behind every face plane) is reduced to
//     its silhouette: the edges between facets facing the MT and facets facing away, whose
//     projections bound a convex polygon. Depth along a line is the entry/exit interval of the
//     ray through the body's face planes.
//   - Any other body (and a convex one the MT touches or that reaches behind the MT) is handled
//     per facet: each triangle, clipped to the half-space in front of the MT, is a convex
//     screen polygon with its plane for depth.
// Point-in-convex-polygon decisions use CGAL's exact orientation predicate on the screen
// coordinates, so shared edges of adjacent facets leave no gap. Obstacles behind the MT, or
// beyond the OP along its line, do not block.
//
// Beyond the paper: when the MT lies inside the OS's bounding ball no single frustum holds all
// OPs, and the six cube-face frames (each OP in the frame of its dominant axis) are used; a
// uniform grid over the screen bins the polygons so that each OP tests only those near it.
#include <algorithm>
#include <cmath>
#include <map>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "vantage/Error.h"
#include "vantage/Parallel.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Visibility.h"

namespace vantage::plugins {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P2 = K::Point_2;

struct Plane {
  Vec3 n;     ///< outward unit normal
  double h;   ///< n · x = h on the plane
};

struct BodyInfo {
  const TriangleMesh* mesh = nullptr;
  bool convex = false;
  std::vector<Plane> planes;                          ///< one per triangle (world frame)
  std::vector<std::array<int, 2>> edgeFaces;          ///< the two triangles of each edge
  std::vector<std::array<int, 2>> edgeVertices;
};

struct ScreenPolygon {
  std::vector<P2> points;  ///< counter-clockwise, convex
  double lo[2], hi[2];
  std::vector<Plane> planes;  ///< frame coordinates; one (facet) or the body's faces (convex)
  bool convexBody = false;
};

BodyInfo analyse(const TriangleMesh& mesh, double tol) {
  BodyInfo info;
  info.mesh = &mesh;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    Vec3 n = mesh.areaNormal(t);
    const double len = n.norm();
    n = len > 0 ? Vec3(n / len) : Vec3::Zero();
    info.planes.push_back({n, n.dot(mesh.vertex(t, 0))});
  }
  std::map<std::pair<int, int>, std::vector<int>> edges;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      int a = mesh.triangles[t][k], b = mesh.triangles[t][(k + 1) % 3];
      if (a > b) std::swap(a, b);
      edges[{a, b}].push_back(static_cast<int>(t));
    }
  bool closed = !mesh.triangles.empty();
  for (const auto& [e, faces] : edges) {
    if (faces.size() != 2) {
      closed = false;
      break;
    }
    info.edgeFaces.push_back({faces[0], faces[1]});
    info.edgeVertices.push_back({e.first, e.second});
  }
  info.convex = closed;
  for (std::size_t t = 0; t < info.planes.size() && info.convex; ++t) {
    if (info.planes[t].n.squaredNorm() == 0) {
      info.convex = false;
      break;
    }
    for (const auto& v : mesh.vertices)
      if (info.planes[t].n.dot(v) - info.planes[t].h > tol) {
        info.convex = false;
        break;
      }
  }
  return info;
}

/// Convex hull (counter-clockwise) by Andrew's monotone chain with exact orientation.
std::vector<P2> hull(std::vector<P2> pts) {
  std::sort(pts.begin(), pts.end(), [](const P2& a, const P2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return {};
  std::vector<P2> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && CGAL::orientation(h[k - 2], h[k - 1], pts[i]) != CGAL::LEFT_TURN) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && CGAL::orientation(h[k - 2], h[k - 1], pts[i - 1]) != CGAL::LEFT_TURN) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h.size() >= 3 ? h : std::vector<P2>{};
}

bool insideConvex(const std::vector<P2>& poly, const P2& s) {
  for (std::size_t k = 0; k < poly.size(); ++k)
    if (CGAL::orientation(poly[k], poly[(k + 1) % poly.size()], s) == CGAL::RIGHT_TURN) return false;
  return true;
}

void finishPolygon(ScreenPolygon& p) {
  p.lo[0] = p.lo[1] = std::numeric_limits<double>::infinity();
  p.hi[0] = p.hi[1] = -std::numeric_limits<double>::infinity();
  for (const auto& q : p.points) {
    p.lo[0] = std::min(p.lo[0], q.x());
    p.lo[1] = std::min(p.lo[1], q.y());
    p.hi[0] = std::max(p.hi[0], q.x());
    p.hi[1] = std::max(p.hi[1], q.y());
  }
}

struct Frame {
  Mat3 rot;  ///< rows: the frame's x, y, z axes in world coordinates
  double minDirZ;  ///< smallest z component of a unit sight direction toward this frame's OPs
  std::vector<std::size_t> ops;
};

class Sst final : public VisibilityBackend {
 public:
  explicit Sst(const ParamValues& p) : threads_(static_cast<int>(p.getInt("threads"))) {}

  VisibilityCapabilities capabilities() const override {
    return {.exact = true, .threadSafe = true, .parallel = threads_ != 1, .tolerance = 1e-9};
  }

  VisibilityMatrix compute(const VisibilityProblem& problem, const Termination& stop,
                           ProgressReporter& progress) override {
    visibility::validate(problem);
    const double size = visibility::sceneSize(problem);
    std::vector<BodyInfo> bodies;
    for (const Body* b : problem.obstacles.bodies) bodies.push_back(analyse(b->mesh, 1e-9 * size));

    Box3 opBox;
    for (const auto& p : problem.positions) opBox.extend(p);
    const Vec3 centre = opBox.isEmpty() ? Vec3(Vec3::Zero()) : Vec3(opBox.center());
    double radius = 0;
    for (const auto& p : problem.positions) radius = std::max(radius, (p - centre).norm());

    const std::size_t n = problem.positions.size();
    std::vector<std::vector<char>> columns(problem.targets.size(), std::vector<char>(n, 0));
    std::atomic<std::size_t> tested{0};
    progress.begin("visibility", problem.targets.size());
    parallelFor(problem.targets.size(), threads_, stop, progress, [&](std::size_t j) {
      tested += target(problem, bodies, centre, radius, size, j, columns[j]);
    });
    progress.end();
    VisibilityMatrix m = visibility::assemble(problem, columns);
    m.segmentsTested = tested.load();
    return m;
  }

 private:
  std::size_t target(const VisibilityProblem& problem, const std::vector<BodyInfo>& bodies, const Vec3& centre,
                     double radius, double size, std::size_t j, std::vector<char>& column) const {
    const Vec3 mt = problem.targets[j].point;
    const double c = problem.clearance;
    // View frames: the paper's single frustum toward the OS centre, or six cube faces.
    std::vector<Frame> frames;
    const Vec3 toCentre = centre - mt;
    const double dist = toCentre.norm();
    if (dist > radius * (1 + 1e-9) + 1e-12 * size) {
      const Vec3 z = toCentre / dist;
      const Vec3 x = z.unitOrthogonal(), y = z.cross(x);
      Frame f;
      f.rot.row(0) = x;
      f.rot.row(1) = y;
      f.rot.row(2) = z;
      f.minDirZ = (dist - radius) / (dist + radius);
      frames.push_back(f);
    } else {
      for (int a = 0; a < 3; ++a)
        for (int s : {1, -1}) {
          Frame f;
          const Vec3 z = s * Vec3::Unit(a);
          const Vec3 x = Vec3::Unit((a + 1) % 3), y = z.cross(x);
          f.rot.row(0) = x;
          f.rot.row(1) = y;
          f.rot.row(2) = z;
          f.minDirZ = 1.0 / std::sqrt(3.0);
          frames.push_back(f);
        }
    }
    for (std::size_t i = 0; i < problem.positions.size(); ++i) {
      if (!visibility::admissible(problem, problem.positions[i], j)) continue;
      const Vec3 d = problem.positions[i] - mt;
      if (d.norm() <= 2 * c) {
        column[i] = 1;
        continue;
      }
      if (frames.size() == 1) {
        frames[0].ops.push_back(i);
      } else {
        int a = 0;
        d.cwiseAbs().maxCoeff(&a);
        frames[static_cast<std::size_t>(2 * a + (d[a] < 0 ? 1 : 0))].ops.push_back(i);
      }
    }
    std::size_t tested = 0;
    for (const auto& f : frames)
      if (!f.ops.empty()) tested += frame(problem, bodies, size, j, f, column);
    return tested;
  }

  std::size_t frame(const VisibilityProblem& problem, const std::vector<BodyInfo>& bodies, double size,
                    std::size_t j, const Frame& f, std::vector<char>& column) const {
    const Vec3 mt = problem.targets[j].point;
    const double c = problem.clearance;
    const double zmin = std::max(0.5 * c * f.minDirZ, 1e-12 * size);
    auto toFrame = [&](const Vec3& w) -> Vec3 { return f.rot * (w - mt); };
    auto toFramePlane = [&](const Plane& p) -> Plane {
      const Vec3 n = f.rot * p.n;
      return {n, p.h - p.n.dot(mt)};
    };

    // Screen points of the OPs and their box.
    std::vector<P2> screen(f.ops.size());
    double lo[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    double hi[2] = {-lo[0], -lo[1]};
    for (std::size_t k = 0; k < f.ops.size(); ++k) {
      const Vec3 p = toFrame(problem.positions[f.ops[k]]);
      screen[k] = P2(p.x() / p.z(), p.y() / p.z());
      lo[0] = std::min(lo[0], screen[k].x());
      lo[1] = std::min(lo[1], screen[k].y());
      hi[0] = std::max(hi[0], screen[k].x());
      hi[1] = std::max(hi[1], screen[k].y());
    }

    // Obstacle images.
    std::vector<ScreenPolygon> polys;
    auto keep = [&](ScreenPolygon&& p) {
      finishPolygon(p);
      if (p.hi[0] < lo[0] || p.lo[0] > hi[0] || p.hi[1] < lo[1] || p.lo[1] > hi[1]) return;
      polys.push_back(std::move(p));
    };
    for (const auto& body : bodies) {
      const TriangleMesh& mesh = *body.mesh;
      std::vector<Vec3> v(mesh.vertices.size());
      double vzmin = std::numeric_limits<double>::infinity(), vzmax = -vzmin;
      for (std::size_t k = 0; k < v.size(); ++k) {
        v[k] = toFrame(mesh.vertices[k]);
        vzmin = std::min(vzmin, v[k].z());
        vzmax = std::max(vzmax, v[k].z());
      }
      if (v.empty() || vzmax < zmin) continue;  // wholly behind the MT
      bool silhouette = body.convex && vzmin > zmin;
      if (silhouette) {
        double outside = -std::numeric_limits<double>::infinity();
        for (const auto& pl : body.planes) outside = std::max(outside, pl.n.dot(mt) - pl.h);
        silhouette = outside > c;
      }
      if (silhouette) {
        ScreenPolygon p;
        p.convexBody = true;
        for (const auto& pl : body.planes) p.planes.push_back(toFramePlane(pl));
        // Silhouette edges: one adjacent facet faces the MT (h < 0 in the frame), the other not.
        std::vector<P2> pts;
        for (std::size_t e = 0; e < body.edgeFaces.size(); ++e) {
          const bool f0 = p.planes[static_cast<std::size_t>(body.edgeFaces[e][0])].h < 0;
          const bool f1 = p.planes[static_cast<std::size_t>(body.edgeFaces[e][1])].h < 0;
          if (f0 == f1) continue;
          for (int a : body.edgeVertices[e]) {
            const Vec3& q = v[static_cast<std::size_t>(a)];
            pts.emplace_back(q.x() / q.z(), q.y() / q.z());
          }
        }
        p.points = hull(std::move(pts));
        if (!p.points.empty()) keep(std::move(p));
        continue;
      }
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (body.planes[t].n.squaredNorm() == 0) continue;
        const Vec3 a = v[static_cast<std::size_t>(mesh.triangles[t][0])], b = v[static_cast<std::size_t>(mesh.triangles[t][1])],
                   cc = v[static_cast<std::size_t>(mesh.triangles[t][2])];
        if (a.z() < zmin && b.z() < zmin && cc.z() < zmin) continue;
        // Clip to z >= zmin (Sutherland–Hodgman against one plane).
        const Vec3 in[3] = {a, b, cc};
        std::vector<Vec3> out;
        for (int k = 0; k < 3; ++k) {
          const Vec3& p = in[k];
          const Vec3& q = in[(k + 1) % 3];
          const bool pin = p.z() >= zmin, qin = q.z() >= zmin;
          if (pin) out.push_back(p);
          if (pin != qin) out.push_back(p + (q - p) * ((zmin - p.z()) / (q.z() - p.z())));
        }
        ScreenPolygon poly;
        for (const auto& q : out) poly.points.emplace_back(q.x() / q.z(), q.y() / q.z());
        poly.points.erase(std::unique(poly.points.begin(), poly.points.end()), poly.points.end());
        while (poly.points.size() > 1 && poly.points.front() == poly.points.back()) poly.points.pop_back();
        if (poly.points.size() < 3) continue;
        double area = 0;
        for (std::size_t k = 0; k < poly.points.size(); ++k) {
          const auto& p = poly.points[k];
          const auto& q = poly.points[(k + 1) % poly.points.size()];
          area += p.x() * q.y() - q.x() * p.y();
        }
        if (area == 0) continue;  // seen edge-on: only grazing lines touch it
        if (area < 0) std::reverse(poly.points.begin(), poly.points.end());
        poly.planes.push_back(toFramePlane(body.planes[t]));
        keep(std::move(poly));
      }
    }

    // Uniform grid over the OPs' screen box.
    const int g = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(polys.size()))), 1, 512);
    const double w0 = std::max(hi[0] - lo[0], 1e-300) / g, w1 = std::max(hi[1] - lo[1], 1e-300) / g;
    auto cellOf = [&](double x, int axis) {
      // Clamped as a double first: a polygon far off the screen box (t ~ 1e303) has no int cell.
      const double t = (x - lo[axis]) / (axis == 0 ? w0 : w1);
      if (!(t > 0)) return 0;
      return static_cast<int>(std::min(std::floor(t), static_cast<double>(g - 1)));
    };
    std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(g) * g);
    for (std::size_t k = 0; k < polys.size(); ++k) {
      const int x0 = cellOf(polys[k].lo[0], 0), x1 = cellOf(polys[k].hi[0], 0);
      const int y0 = cellOf(polys[k].lo[1], 1), y1 = cellOf(polys[k].hi[1], 1);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) grid[static_cast<std::size_t>(y) * g + x].push_back(static_cast<std::uint32_t>(k));
    }

    for (std::size_t k = 0; k < f.ops.size(); ++k) {
      const Vec3 p = toFrame(problem.positions[f.ops[k]]);
      const double len = p.norm();
      const Vec3 w = p / len;
      const double t0 = c, t1 = len - c;
      bool blocked = false;
      for (std::uint32_t id : grid[static_cast<std::size_t>(cellOf(screen[k].y(), 1)) * g + cellOf(screen[k].x(), 0)]) {
        const ScreenPolygon& poly = polys[id];
        const P2& s = screen[k];
        if (s.x() < poly.lo[0] || s.x() > poly.hi[0] || s.y() < poly.lo[1] || s.y() > poly.hi[1]) continue;
        if (!insideConvex(poly.points, s)) continue;
        if (poly.convexBody) {
          double tin = 0, tout = std::numeric_limits<double>::infinity();
          for (const auto& pl : poly.planes) {
            const double nw = pl.n.dot(w);
            if (nw < 0) tin = std::max(tin, pl.h / nw);
            else if (nw > 0) tout = std::min(tout, pl.h / nw);
            else if (pl.h < 0) tout = -1;  // parallel to a face and outside it
          }
          blocked = std::max(tin, t0) < std::min(tout, t1);
        } else {
          const double nw = poly.planes[0].n.dot(w);
          if (nw == 0) continue;
          const double t = poly.planes[0].h / nw;
          blocked = t > t0 && t < t1;
        }
        if (blocked) break;
      }
      if (!blocked) column[f.ops[k]] = 1;
    }
    return f.ops.size();
  }

  int threads_;
};

}  // namespace

VANTAGE_PLUGINS("sst",
    factoryOf<VisibilityBackend>(
        "sst", "1.0.0",
        "Screen-space transformation (Kong, Huang, Ceglarek 2005): per target a perspective view "
        "toward the observation space; convex obstacles as silhouette polygons, others per facet; "
        "exact point-in-polygon predicates (CGAL).",
        {ParamSpec::integer("threads", 1, 0, 256, "worker threads over targets (0: all cores)")},
        [](const ParamValues& p) { return new Sst(p); }))

}  // namespace vantage::plugins

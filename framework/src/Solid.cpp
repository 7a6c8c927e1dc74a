#include "vantage/Solid.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "vantage/MeshGeometry.h"

namespace vantage {

bool isClosedSolid(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  MeshDiagnostics d;
  analyseEdges(mesh, d);
  return d.closed() && d.inconsistentEdges == 0 && signedVolume(mesh) > 0;
}

namespace solid {

SolidIndex::SolidIndex(const ObstacleSet& obstacles) {
  for (const Body* b : obstacles.bodies) {
    if (!isClosedSolid(b->mesh)) continue;
    bodies_.push_back(b);
    boxes_.push_back(b->mesh.bounds());
  }
  tree_ = TriangleTree(bodies_);
  tol_ = tree_.empty() ? 0.0 : 1e-9 * tree_.bounds().diagonal().norm();
}

bool SolidIndex::holds(const Body* body) const noexcept {
  return std::find(bodies_.begin(), bodies_.end(), body) != bodies_.end();
}

bool SolidIndex::reaches(const Vec3& p, double radius) const {
  for (const Box3& b : boxes_)
    if (b.squaredExteriorDistance(p) <= radius * radius) return true;
  return false;
}

bool SolidIndex::inside(const Vec3& q) const {
  bool any = false;
  for (const Box3& b : boxes_) any = any || b.contains(q);
  if (!any) return false;
  // Directions of no special relation to the axes or to each other (a mesh's edges and faces
  // often lie along axes and diagonals).
  static const std::array<Vec3, 7> rays = {
      Vec3(0.5773, 0.6192, 0.5323).normalized(),  Vec3(-0.3187, 0.8125, -0.4881).normalized(),
      Vec3(0.7071, -0.4109, -0.5755).normalized(), Vec3(-0.6211, -0.2318, 0.7487).normalized(),
      Vec3(0.1379, -0.9436, 0.3011).normalized(),  Vec3(-0.8867, 0.3313, 0.3225).normalized(),
      Vec3(0.2447, 0.1923, -0.9503).normalized()};
  const double length = 2.0 * (tree_.bounds().diagonal().norm() + (q - tree_.bounds().center()).norm());
  std::vector<int> winding(bodies_.size());
  for (const Vec3& r : rays) {
    const Vec3 d = r * length;
    std::fill(winding.begin(), winding.end(), 0);
    // Möller–Trumbore against the whole ray; a hit within 1e-9 (relative) of an edge, a ray in a
    // facet's plane, or a hit at the origin makes the ray ambiguous.
    const bool ambiguous = tree_.walk([&](const Box3& box) { return TriangleTree::segmentMeetsBox(q, d, box); },
                                      [&](const TriangleTree::Triangle& t) {
                                        const Vec3 e1 = t.p1 - t.p0, e2 = t.p2 - t.p0;
                                        const Vec3 h = d.cross(e2);
                                        const double a = e1.dot(h);
                                        const Vec3 s = q - t.p0;
                                        if (std::abs(a) <= 1e-12 * e1.norm() * e2.norm() * length) {
                                          // Parallel to the facet: ambiguous only in its plane.
                                          const Vec3 n = e1.cross(e2);
                                          return std::abs(s.dot(n)) <= tol_ * n.norm();
                                        }
                                        const double f = 1.0 / a;
                                        const double u = f * s.dot(h);
                                        const Vec3 qv = s.cross(e1);
                                        const double v = f * d.dot(qv);
                                        const double tt = f * e2.dot(qv);
                                        constexpr double m = 1e-9;
                                        if (tt < -m || tt > 1 || u < -m || v < -m || u + v > 1 + m) return false;
                                        if (u < m || v < m || u + v > 1 - m || tt * length <= tol_) return true;
                                        // Leaving through a facet (d along its outward normal) counts +1, entering -1:
                                        // the sum is the winding number, right for overlapping shells too.
                                        winding[t.body] += a < 0 ? 1 : -1;  // a = e1 · (d × e2) = -d · (e1 × e2)
                                        return false;
                                      });
    if (ambiguous) continue;
    for (int w : winding)
      if (w > 0) return true;
    return false;
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    if (boxes_[i].contains(q) && geometry::windingNumber(bodies_[i]->mesh, q) > 0.5) return true;
  return false;
}

double SolidIndex::clearance(const Vec3& q, double cap) const {
  double best = cap;
  tree_.walk([&](const Box3& box) { return box.squaredExteriorDistance(q) < best * best; },
             [&](const TriangleTree::Triangle& t) {
               best = std::min(best, geometry::pointTriangleDistance(q, t.p0, t.p1, t.p2));
               return false;
             });
  return best;
}

bool SolidIndex::crosses(const Vec3& a, const Vec3& b) const {
  const Vec3 d = b - a;
  return tree_.walk([&](const Box3& box) { return TriangleTree::segmentMeetsBox(a, d, box); },
                    [&](const TriangleTree::Triangle& t) { return geometry::segmentHitsTriangle(a, b, t.p0, t.p1, t.p2); });
}

SolidIndex::Around SolidIndex::around(const Vec3& p, double radius, Vec3& normal) const {
  bool found = false, plane = true;
  tree_.walk([&](const Box3& box) { return box.squaredExteriorDistance(p) <= radius * radius; },
             [&](const TriangleTree::Triangle& t) {
               if (geometry::pointTriangleDistance(p, t.p0, t.p1, t.p2) > radius) return false;
               const Vec3 n = (t.p1 - t.p0).cross(t.p2 - t.p0).normalized();
               if (!found) normal = n;
               found = true;
               // One plane up to the rounding of the file's coordinates (an STL stores floats, so
               // the facets of one flat face differ in normal by about 1e-6 rad): directions that
               // close to the plane are grazing ones, where a cone's boundary lies anyway.
               plane = normal.dot(n) >= 1 - 1e-8 && std::abs(n.dot(t.p0 - p)) <= tol_ + 1e-4 * (t.p0 - p).norm();
               return !plane;
             });
  if (!found) return Around::Nothing;
  return plane ? Around::Plane : Around::Other;
}

void blockInside(CubeBitmap& free, const Vec3& point, double near, double far, const SolidIndex& solids) {
  if (solids.empty() || !std::isfinite(far) || free.none() || !solids.reaches(point, far)) return;
  const int n = free.resolution();
  const std::size_t total = free.size();
  Vec3 normal;
  const auto kind = solids.around(point, near * (1 + 1e-9) + solids.tolerance(), normal);
  if (kind == SolidIndex::Around::Nothing) {
    if (solids.inside(point)) free = CubeBitmap(n, false);
    return;
  }
  // On a face: below the plane is inside — unless the shell is inverted (a closed mesh of
  // positive volume can still hold a wrongly oriented shell), which one test below it shows.
  if (kind == SolidIndex::Around::Plane && solids.inside(point - 0.5 * near * normal)) {
    // The sign of d · n at a pixel centre, d = axis + sc sAxis + tc tAxis unnormalized: linear
    // in the face coordinates, so no direction need be built.
    for (int f = 0; f < cubemap::kFaces; ++f) {
      const auto& fr = cubemap::faceFrame(f);
      const double a = fr.axis.dot(normal), b = fr.sAxis.dot(normal), c = fr.tAxis.dot(normal);
      for (int r = 0; r < n; ++r) {
        const double tc = 2.0 * (r + 0.5) / n - 1.0, base = a + c * tc;  // as cubemap::pixelCenter
        for (int col = 0; col < n; ++col)
          if (base + b * (2.0 * (col + 0.5) / n - 1.0) < 0) free.set(cubemap::bitIndex(f, r, col, n), false);
      }
    }
    return;
  }
  // Flood fill over the free pixels of each face (see the header). Each labelled pixel keeps a
  // ball around some labelled midpoint that holds no surface (its clearance): a neighbour whose
  // midpoint lies in that ball shares the answer at once; another needs its chord tested, and
  // then starts a ball of its own. Far from the surface the balls are large and few chords are
  // tested; along the curves where the segments' midpoints meet the surface, every one is.
  const double mid = 0.5 * (near + far);
  std::vector<signed char> label(total, -1);
  struct Ball {
    Vec3 centre;
    double radius;
  };
  std::vector<Ball> balls;
  std::vector<std::uint32_t> ballOf(total, 0);
  std::vector<std::size_t> queue;
  auto testPoint = [&](int f, int r, int c) { return Vec3(point + mid * cubemap::pixelCenter(f, r, c, n)); };
  auto newBall = [&](const Vec3& q) {
    balls.push_back({q, solids.clearance(q, 2 * mid)});
    return static_cast<std::uint32_t>(balls.size() - 1);
  };
  for (int f = 0; f < cubemap::kFaces; ++f)
    for (int r0 = 0; r0 < n; ++r0)
      for (int c0 = 0; c0 < n; ++c0) {
        const std::size_t k0 = cubemap::bitIndex(f, r0, c0, n);
        if (!free.test(k0) || label[k0] >= 0) continue;
        const Vec3 q0 = testPoint(f, r0, c0);
        const signed char status = solids.inside(q0) ? 1 : 0;
        label[k0] = status;
        ballOf[k0] = newBall(q0);
        queue.assign(1, k0);
        while (!queue.empty()) {
          const std::size_t k = queue.back();
          queue.pop_back();
          const int r = static_cast<int>((k / static_cast<std::size_t>(n)) % static_cast<std::size_t>(n));
          const int c = static_cast<int>(k % static_cast<std::size_t>(n));
          const Vec3 q = testPoint(f, r, c);
          const std::array<std::pair<int, int>, 4> next = {{{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}}};
          for (const auto& [rr, cc] : next) {
            if (rr < 0 || rr >= n || cc < 0 || cc >= n) continue;
            const std::size_t kk = cubemap::bitIndex(f, rr, cc, n);
            if (!free.test(kk) || label[kk] >= 0) continue;
            const Vec3 qq = testPoint(f, rr, cc);
            const Ball& ball = balls[ballOf[k]];
            if ((qq - ball.centre).norm() < ball.radius) {
              ballOf[kk] = ballOf[k];
            } else {
              if (solids.crosses(q, qq)) continue;
              ballOf[kk] = newBall(qq);
            }
            label[kk] = status;
            queue.push_back(kk);
          }
        }
      }
  for (std::size_t k = 0; k < total; ++k)
    if (label[k] == 1) free.set(k, false);
}

}  // namespace solid
}  // namespace vantage

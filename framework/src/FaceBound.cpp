#include "vantage/FaceBound.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage::facebound {

Covering cover(std::span<const std::array<Vec3, 3>> region, double spacing, std::size_t maxPoints) {
  Covering out;
  if (region.empty() || !(spacing > 0)) return out;
  for (;;) {
    out = Covering{};
    out.spacing = spacing;
    std::vector<std::array<Vec3, 3>> stack(region.begin(), region.end());
    bool tooMany = false;
    while (!stack.empty() && !tooMany) {
      const std::array<Vec3, 3> t = stack.back();
      stack.pop_back();
      int longest = 0;
      double length = 0.0;
      for (int k = 0; k < 3; ++k) {
        const double l = (t[static_cast<std::size_t>((k + 1) % 3)] - t[static_cast<std::size_t>(k)]).norm();
        if (l > length) length = l, longest = k;
      }
      if (length > spacing) {
        // Halve across the longest edge (k, k + 1) at its midpoint.
        const std::size_t a = static_cast<std::size_t>(longest), b = static_cast<std::size_t>((longest + 1) % 3),
                          c = static_cast<std::size_t>((longest + 2) % 3);
        const Vec3 m = 0.5 * (t[a] + t[b]);
        stack.push_back({t[a], m, t[c]});
        stack.push_back({m, t[b], t[c]});
        continue;
      }
      const Vec3 centre = (t[0] + t[1] + t[2]) / 3.0;
      out.radius = std::max({out.radius, (t[0] - centre).norm(), (t[1] - centre).norm(), (t[2] - centre).norm()});
      out.points.push_back(centre);
      tooMany = out.points.size() > maxPoints;
    }
    if (!tooMany) return out;
    spacing *= 2;
  }
}

std::vector<Body> clipAbove(const ObstacleSet& obstacles, const Vec3& origin, const Vec3& normal) {
  std::vector<Body> out;
  for (const Body* body : obstacles.bodies) {
    Body cut;
    cut.name = body->name;
    cut.role = body->role;
    cut.source = body->source;
    cut.transform = body->transform;
    const TriangleMesh& m = body->mesh;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      // Sutherland-Hodgman against one plane: a triangle gives at most a quadrilateral.
      std::array<Vec3, 4> poly;
      int count = 0;
      for (int k = 0; k < 3; ++k) {
        const Vec3 p = m.vertex(t, k), q = m.vertex(t, (k + 1) % 3);
        const double dp = (p - origin).dot(normal), dq = (q - origin).dot(normal);
        if (dp > 0) poly[static_cast<std::size_t>(count++)] = p;
        if ((dp > 0) != (dq > 0) && count < 4) poly[static_cast<std::size_t>(count++)] = p + (q - p) * (dp / (dp - dq));
      }
      if (count < 3) continue;
      const int face = m.faceIds.empty() ? 0 : m.faceIds[t];
      const int base = static_cast<int>(cut.mesh.vertices.size());
      for (int k = 0; k < count; ++k) cut.mesh.vertices.push_back(poly[static_cast<std::size_t>(k)]);
      for (int k = 1; k + 1 < count; ++k) {
        cut.mesh.triangles.push_back(Vec3i(base, base + k, base + k + 1));
        cut.mesh.faceIds.push_back(face);
      }
    }
    if (!cut.mesh.triangles.empty()) out.push_back(std::move(cut));
  }
  return out;
}

CubeBitmap openHemisphere(const Vec3& normal, int n) {
  CubeBitmap bits(n, false);
  for (int f = 0; f < cubemap::kFaces; ++f)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        bool inside = true;
        for (int k = 0; k < 4 && inside; ++k) {
          // A corner on the plane (within rounding) is not inside.
          const Vec3 d = cubemap::pixelCorner(f, r, c, k, n);
          inside = d.dot(normal) > 1e-12 * d.norm() * normal.norm();
        }
        if (inside) bits.set(f, r, c);
      }
  return bits;
}

}  // namespace vantage::facebound

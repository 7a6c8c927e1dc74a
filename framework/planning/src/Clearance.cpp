// ConeClearance: the angular distance from a direction to a cone's blocked pixels.
#include "vantage/planning/Clearance.h"

#include <algorithm>
#include <cmath>

namespace vantage::planning {
namespace {

double angleBetween(const Vec3& u, const Vec3& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); }

/// A cube-map cone's own grid (the resolution it serializes with), 0 for another representation.
int ownResolution(const DirectionCone& cone) {
  if (cone.representation() != "cubemap") return 0;
  return cone.serialize().value("resolution", 0);
}

/// The pixel's four corners in order around it (corner bits: 1 the next column, 2 the next row).
constexpr int kAround[4] = {0, 1, 3, 2};

}  // namespace

double arcDistance(const Vec3& d, const Vec3& a, const Vec3& b) {
  Vec3 n = a.cross(b);
  const double length = n.norm();
  if (length < 1e-15) return angleBetween(d, a);
  n /= length;
  const Vec3 p = d - d.dot(n) * n;  // d's projection on the arc's great circle
  if (p.norm() > 1e-15 && a.cross(p).dot(n) >= 0.0 && p.cross(b).dot(n) >= 0.0)
    return std::atan2(std::abs(d.dot(n)), p.norm());
  return std::min(angleBetween(d, a), angleBetween(d, b));
}

ConeClearance::ConeClearance(const DirectionCone& cone, int resolution) {
  const int own = ownResolution(cone);
  const int n = own > 0 ? own : resolution;
  free_ = cone.rasterize(n);
  for (int face = 0; face < cubemap::kFaces; ++face)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        if (free_.test(face, r, c)) continue;
        const bool border = r == 0 || c == 0 || r == n - 1 || c == n - 1;
        if (!border && !free_.test(face, r - 1, c) && !free_.test(face, r + 1, c) && !free_.test(face, r, c - 1) &&
            !free_.test(face, r, c + 1))
          continue;  // wholly inside the blocked set: its boundary is its neighbours'
        Quad q;
        for (int k = 0; k < 4; ++k) q.corner[k] = cubemap::pixelCorner(face, r, c, kAround[k], n).normalized();
        q.centre = cubemap::pixelCenter(face, r, c, n);
        q.radius = 0.0;
        for (const auto& corner : q.corner) q.radius = std::max(q.radius, angleBetween(q.centre, corner));
        edge_.push_back(q);
      }
}

double ConeClearance::operator()(const Vec3& direction) const {
  const Vec3 d = direction.normalized();
  const int n = free_.resolution();
  const cubemap::Pixel at = cubemap::locate(d, n);
  if (!free_.test(at.face, at.row, at.col)) return 0.0;
  double best = M_PI;
  for (const Quad& q : edge_) {
    if (angleBetween(d, q.centre) - q.radius >= best) continue;
    for (int k = 0; k < 4; ++k) best = std::min(best, arcDistance(d, q.corner[k], q.corner[(k + 1) % 4]));
  }
  return best;
}

}  // namespace vantage::planning

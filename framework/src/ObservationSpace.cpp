#include "vantage/ObservationSpace.h"

#include <algorithm>
#include <limits>

namespace vantage {

bool ObservationSpace::contains(const Vec3& p) const {
  switch (kind) {
    case Kind::Sphere: return (p - center).norm() <= radius * (1 + 1e-12);
    case Kind::Box: {
      const double slack = 1e-12 * std::max(1.0, box.diagonal().norm());
      return (p.array() >= box.min().array() - slack).all() && (p.array() <= box.max().array() + slack).all();
    }
    case Kind::Points: return std::find(points.begin(), points.end(), p) != points.end();
  }
  return false;
}

Box3 ObservationSpace::bounds() const {
  Box3 b;
  switch (kind) {
    case Kind::Sphere:
      b.extend(center - Vec3::Constant(radius));
      b.extend(center + Vec3::Constant(radius));
      break;
    case Kind::Box: b = box; break;
    case Kind::Points:
      for (const auto& p : points) b.extend(p);
      break;
  }
  return b;
}

Vec3 ObservationSpace::middle() const { return kind == Kind::Sphere ? center : Vec3(bounds().center()); }

double ObservationSpace::size() const {
  if (kind == Kind::Sphere) return 2 * radius;
  const Box3 b = bounds();
  return b.isEmpty() ? 0.0 : b.sizes().maxCoeff();
}

const char* ObservationSpace::kindName() const {
  switch (kind) {
    case Kind::Sphere: return "sphere";
    case Kind::Box: return "box";
    case Kind::Points: return "points";
  }
  return "?";
}

std::vector<Vec3> latticePoints(const ObservationSpace& os, double h) {
  if (os.kind == ObservationSpace::Kind::Points) return os.points;
  std::vector<Vec3> out;
  const Vec3 m = os.middle();
  const Box3 b = os.bounds();
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil((b.min()[a] - m[a]) / h - 1e-9));
    hi[a] = static_cast<int>(std::floor((b.max()[a] - m[a]) / h + 1e-9));
  }
  for (int i = lo[0]; i <= hi[0]; ++i)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int k = lo[2]; k <= hi[2]; ++k) {
        const Vec3 p = m + h * Vec3(i, j, k);
        if (os.contains(p)) out.push_back(p);
      }
  return out;
}

double latticeCountEstimate(const ObservationSpace& os, double h) {
  if (os.kind == ObservationSpace::Kind::Points) return static_cast<double>(os.points.size());
  const Vec3 s = os.bounds().sizes();
  return (std::floor(s.x() / h) + 1) * (std::floor(s.y() / h) + 1) * (std::floor(s.z() / h) + 1);
}

ScreenFrame screenFrame(const Vec3& target, const Vec3& osCenter, double osRadius) {
  ScreenFrame f;
  f.origin = target;
  const Vec3 d = osCenter - target;
  const double dist = d.norm();
  f.nearPlane = dist - osRadius;
  f.valid = f.nearPlane > 1e-9 * std::max(dist, 1.0);
  const Vec3 z = dist > 0 ? Vec3(d / dist) : Vec3(Vec3::UnitZ());
  const Vec3 x = z.unitOrthogonal(), y = z.cross(x);
  f.rot.row(0) = x;
  f.rot.row(1) = y;
  f.rot.row(2) = z;
  return f;
}

Eigen::Vector2d ScreenFrame::project(const Vec3& world) const {
  const Vec3 p = rot * (world - origin);
  return nearPlane * Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
}

}  // namespace vantage

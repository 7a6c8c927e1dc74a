#include "vantage/ObservationSpace.h"

#include <algorithm>
#include <limits>

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>

namespace vantage {
namespace {

using FloorPoint = boost::geometry::model::d2::point_xy<double>;
using FloorPolygon = boost::geometry::model::polygon<FloorPoint>;

FloorPolygon polygonOf(const std::vector<Eigen::Vector2d>& corners) {
  FloorPolygon poly;
  for (const auto& c : corners) boost::geometry::append(poly.outer(), FloorPoint(c.x(), c.y()));
  boost::geometry::correct(poly);  // closes the ring and orients it as the model expects
  return poly;
}

}  // namespace

std::string ObservationSpace::floorProblem() const {
  if (floor.size() < 3) return "a floor polygon needs at least three corners";
  for (const auto& c : floor)
    if (!c.allFinite()) return "a floor corner is not finite";
  std::string why;
  if (!boost::geometry::is_valid(polygonOf(floor), why)) return "the floor polygon is not a simple polygon (" + why + ")";
  return "";
}

bool ObservationSpace::contains(const Vec3& p) const {
  switch (kind) {
    case Kind::Sphere: return (p - center).norm() <= radius * (1 + 1e-12);
    case Kind::Box: {
      const double slack = 1e-12 * std::max(1.0, box.diagonal().norm());
      return (p.array() >= box.min().array() - slack).all() && (p.array() <= box.max().array() + slack).all();
    }
    case Kind::Points: return std::find(points.begin(), points.end(), p) != points.end();
    case Kind::Floor: {
      const double slack = 1e-12 * std::max(1.0, bounds().diagonal().norm());
      if (p.z() < floorZ + minHeight - slack || p.z() > floorZ + maxHeight + slack) return false;
      // Built on each call: contains() is for checks, the lattice below builds it once.
      return boost::geometry::covered_by(FloorPoint(p.x(), p.y()), polygonOf(floor));
    }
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
    case Kind::Floor:
      for (const auto& c : floor) {
        b.extend(Vec3(c.x(), c.y(), floorZ + minHeight));
        b.extend(Vec3(c.x(), c.y(), floorZ + maxHeight));
      }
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
    case Kind::Floor: return "floor";
  }
  return "?";
}

std::vector<Vec3> latticePoints(const ObservationSpace& os, double h) {
  if (os.kind == ObservationSpace::Kind::Points) return os.points;
  std::vector<Vec3> out;
  const Vec3 m = os.middle();
  const Box3 b = os.bounds();
  const FloorPolygon poly = os.kind == ObservationSpace::Kind::Floor ? polygonOf(os.floor) : FloorPolygon();
  const double slack = 1e-12 * std::max(1.0, b.isEmpty() ? 1.0 : b.diagonal().norm());
  Eigen::Vector3i lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<int>(std::ceil((b.min()[a] - m[a]) / h - 1e-9));
    hi[a] = static_cast<int>(std::floor((b.max()[a] - m[a]) / h + 1e-9));
  }
  for (int i = lo[0]; i <= hi[0]; ++i)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int k = lo[2]; k <= hi[2]; ++k) {
        const Vec3 p = m + h * Vec3(i, j, k);
        const bool inside = os.kind == ObservationSpace::Kind::Floor
                                ? p.z() >= b.min().z() - slack && p.z() <= b.max().z() + slack &&
                                      boost::geometry::covered_by(FloorPoint(p.x(), p.y()), poly)
                                : os.contains(p);
        if (inside) out.push_back(p);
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

#include "vantage/ProbeCheck.h"

#include <algorithm>
#include <cmath>

#include "vantage/MeshGeometry.h"

namespace vantage {


double segmentTriangleDistance(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  // Zero when the segment meets the triangle; else the minimum is reached at an end of the
  // segment (against the triangle) or between the segment and an edge.
  if (geometry::segmentHitsTriangle(a, b, p0, p1, p2)) return 0.0;
  return std::min({geometry::pointTriangleDistance(a, p0, p1, p2), geometry::pointTriangleDistance(b, p0, p1, p2),
                   geometry::segmentSegmentDistance(a, b, p0, p1), geometry::segmentSegmentDistance(a, b, p1, p2),
                   geometry::segmentSegmentDistance(a, b, p2, p0)});
}

ProbeCheck::ProbeCheck(const ObstacleSet& obstacles, double epsilonRelative) : tree_(obstacles.bodies), solids_(obstacles) {
  eps_ = tree_.empty() ? 0.0 : epsilonRelative * tree_.bounds().diagonal().norm();
}

double ProbeCheck::segmentClearance(const Vec3& a, const Vec3& b, double cap) const {
  double best = cap;
  const Vec3 d = b - a;
  tree_.walk(
      [&](const Box3& box) {
        const Box3 grown(box.min() - Vec3::Constant(best), box.max() + Vec3::Constant(best));
        return TriangleTree::segmentMeetsBox(a, d, grown);
      },
      [&](const TriangleTree::Triangle& t) {
        best = std::min(best, segmentTriangleDistance(a, b, t.p0, t.p1, t.p2));
        return best <= 0.0;
      });
  return best;
}

namespace {

// The probe's parts but the tip ball, placed at `tip` with +z along `direction`, as world
// segments [a, b] (a sphere: a == b): a capsule that starts at the tip centre starts epsilon off
// it, and one reaching beyond the obstacles' bounds is cut there. `visit(part, a, b)` returns
// false to stop; eachPart returns false when it was stopped.
template <class Visit>
bool eachPart(std::span<const ProbePrimitive> probe, const Vec3& tip, const Vec3& direction, const Box3& bounds, double eps,
              Visit&& visit) {
  const Eigen::Matrix3d toWorld = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), direction.normalized()).toRotationMatrix();
  const double reach = 2.0 * (bounds.diagonal().norm() + (tip - bounds.center()).norm());
  for (const ProbePrimitive& part : probe) {
    if (part.shape == ProbePrimitive::Shape::Sphere) {
      if (part.part == "ball") continue;
      const Vec3 c = tip + toWorld * part.from;
      if (!visit(part, c, c)) return false;
      continue;
    }
    Vec3 a = toWorld * part.from, b = toWorld * part.to;
    const double length = (b - a).norm();
    if (length > 0) {
      const Vec3 axis = (b - a) / length;
      if (a.norm() < eps) a += (eps - a.norm()) * axis;  // starts at the tip centre: epsilon off it
      if (b.norm() > reach) b = a + std::max(0.0, reach - a.norm()) * axis;
    }
    if (!visit(part, tip + a, tip + b)) return false;
  }
  return true;
}

}  // namespace

double ProbeCheck::clearance(std::span<const ProbePrimitive> probe, const Vec3& tip, const Vec3& direction, double cap) const {
  if (tree_.empty()) return cap;
  double best = cap;
  eachPart(probe, tip, direction, tree_.bounds(), eps_, [&](const ProbePrimitive& part, const Vec3& a, const Vec3& b) {
    best = std::min(best, segmentClearance(a, b, best + part.radius) - part.radius);
    return true;
  });
  return best;
}

bool ProbeCheck::free(std::span<const ProbePrimitive> probe, const Vec3& tip, const Vec3& direction) const {
  if (tree_.empty()) return true;
  return eachPart(probe, tip, direction, tree_.bounds(), eps_, [&](const ProbePrimitive& part, const Vec3& a, const Vec3& b) {
    if (part.shape == ProbePrimitive::Shape::Sphere) return !(segmentClearance(a, a, part.radius) < part.radius || solids_.inside(a));
    // Radius 0: a segment that touches a triangle (crosses it, or runs in its plane over it, as
    // a direction parallel to a face does: the obstacle is closed) is blocked, within a
    // thousandth of epsilon; the small cap keeps the walk to nearby boxes.
    if (part.radius > 0 ? segmentClearance(a, b, part.radius) < part.radius : segmentClearance(a, b, eps_) <= 1e-3 * eps_)
      return false;
    // Clear of every surface: wholly inside or wholly outside each solid; its middle decides.
    return !solids_.inside(0.5 * (a + b));
  });
}

}  // namespace vantage

#include "vantage/MeshGeometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage::geometry {

bool segmentHitsTriangle(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3 dir = b - a;
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec3 p = dir.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0) return false;  // parallel to the plane: at most a grazing contact
  const double inv = 1.0 / det;
  const Vec3 s = a - p0;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 q = s.cross(e1);
  const double v = dir.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(q) * inv;
  return t > 0.0 && t < 1.0;
}

bool segmentHitsMesh(const Vec3& a, const Vec3& b, const TriangleMesh& mesh) {
  Box3 seg;
  seg.extend(a);
  seg.extend(b);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 p0 = mesh.vertex(t, 0), p1 = mesh.vertex(t, 1), p2 = mesh.vertex(t, 2);
    Box3 tb;
    tb.extend(p0);
    tb.extend(p1);
    tb.extend(p2);
    if (!seg.intersects(tb)) continue;
    if (segmentHitsTriangle(a, b, p0, p1, p2)) return true;
  }
  return false;
}

double windingNumber(const TriangleMesh& mesh, const Vec3& point) {
  // Sum of the signed solid angles of the triangles seen from the point (Van Oosterom and
  // Strackee's formula), over 4π.
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 a = mesh.vertex(t, 0) - point, b = mesh.vertex(t, 1) - point, c = mesh.vertex(t, 2) - point;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * M_PI);
}

bool inside(const TriangleMesh& mesh, const Vec3& point, double margin) {
  if (!mesh.bounds().contains(point)) return false;
  if (windingNumber(mesh, point) <= 0.5) return false;
  return margin <= 0.0 || distanceToMesh(mesh, point) > margin;
}

// Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9), clamped to both.
double segmentSegmentDistance(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 0 && e <= 0) return r.norm();
  if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), den = a * e - b * b;
      s = den > 0 ? std::clamp((b * f - c * e) / den, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p1 + s * d1 - (p2 + t * d2)).norm();
}

double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Region tests on the barycentric coordinates of the projection (Ericson's formulation).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (a + ab * (d1 / (d1 - d3)) - p).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (a + ac * (d2 / (d2 - d6)) - p).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))) - p).norm();
  const double den = 1.0 / (va + vb + vc);
  return (a + ab * (vb * den) + ac * (vc * den) - p).norm();
}

double distanceToMesh(const TriangleMesh& mesh, const Vec3& point) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    best = std::min(best, pointTriangleDistance(point, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2)));
  return best;
}

}  // namespace vantage::geometry

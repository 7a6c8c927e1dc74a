#pragma once
// Double-precision queries of triangle meshes that every layer uses: segment hits, winding
// numbers (inside a closed mesh), distances. Reports, the planning library and backends share
// them; a backend's hot path brings its own accelerated versions.
#include "vantage/Mesh.h"
#include "vantage/Types.h"

namespace vantage::geometry {

/// Segment (a, b) against one closed triangle (Möller–Trumbore with the segment's parameter
/// strictly inside (0, 1)).
bool segmentHitsTriangle(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1, const Vec3& p2);
/// Segment (a, b) against every triangle of a mesh.
bool segmentHitsMesh(const Vec3& a, const Vec3& b, const TriangleMesh& mesh);

/// Generalized winding number of a closed mesh about a point: about 1 inside, 0 outside.
double windingNumber(const TriangleMesh& mesh, const Vec3& point);
/// True when `point` is inside the closed mesh (winding number above one half) by more than
/// `margin` from its surface (points on the surface are not inside).
bool inside(const TriangleMesh& mesh, const Vec3& point, double margin = 0.0);
/// Distance between the closed segments [p1, q1] and [p2, q2].
double segmentSegmentDistance(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2);
/// Distance from a point to a (closed) triangle.
double pointTriangleDistance(const Vec3& point, const Vec3& a, const Vec3& b, const Vec3& c);
/// Distance from a point to the nearest triangle of a mesh.
double distanceToMesh(const TriangleMesh& mesh, const Vec3& point);

}  // namespace vantage::geometry

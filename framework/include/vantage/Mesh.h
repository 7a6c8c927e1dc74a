#pragma once
// Triangle meshes with a face (region) id per triangle.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "vantage/Types.h"

namespace vantage {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3i> triangles;  ///< indices into vertices, counter-clockwise seen from outside
  std::vector<int> faceIds;      ///< one per triangle: the CAD face or segmented region

  std::size_t triangleCount() const noexcept { return triangles.size(); }
  Vec3 vertex(std::size_t tri, int corner) const { return vertices[static_cast<std::size_t>(triangles[tri][corner])]; }
  /// Unnormalized normal (twice the area, right-hand rule).
  Vec3 areaNormal(std::size_t tri) const;
  double area(std::size_t tri) const { return 0.5 * areaNormal(tri).norm(); }
  Box3 bounds() const;
  int faceCount() const;  ///< number of distinct face ids
  void transform(const Isometry3& t);
  void append(const TriangleMesh& other);
  /// An axis-aligned box, outward-facing, one face id per side: -X +X -Y +Y -Z +Z.
  static TriangleMesh box(const Vec3& lo, const Vec3& hi);
  /// A closed polyhedron inscribed in a sphere (`segments` around, segments/2 from pole to
  /// pole), face id 0.
  static TriangleMesh sphere(const Vec3& centre, double radius, int segments = 32);
  /// A closed prism inscribed in the cylinder from `a` to `b`: side face id 0, caps 1 (at a) and 2 (at b).
  static TriangleMesh cylinder(const Vec3& a, const Vec3& b, double radius, int segments = 32);
};

/// What the file says about one face id.
struct FaceInfo {
  int id = -1;
  std::string name;                           ///< the file's name for the face; empty when it has none
  std::optional<std::array<double, 3>> colour;  ///< RGB in [0, 1], when the file gives one
  std::string surface;                        ///< "plane", "cylinder", ... ; empty when unknown
  double area = 0;                            ///< exact area of the face (B-rep), 0 when unknown
  std::string entity;                         ///< the file's own handle for it ("#1234" in STEP, "D57" in IGES)
};

/// What a loader found while cleaning a mesh; written to the report.
struct MeshDiagnostics {
  std::size_t inputTriangles = 0;
  std::size_t inputVertices = 0;
  std::size_t weldedVertices = 0;
  std::size_t degenerateRemoved = 0;
  std::size_t duplicateRemoved = 0;
  std::size_t openEdges = 0;
  std::size_t nonManifoldEdges = 0;
  std::size_t inconsistentEdges = 0;  ///< edges used twice in the same direction (orientation flips)
  int faces = 0;
  std::string faceIdSource;  ///< "segmented", "file", ...
  double signedVolume = 0.0;
  std::vector<std::string> warnings;
  bool closed() const noexcept { return openEdges == 0 && nonManifoldEdges == 0; }
};

/// Edge statistics of a mesh (open, non-manifold and inconsistently oriented edges).
void analyseEdges(const TriangleMesh& mesh, MeshDiagnostics& diag);
double signedVolume(const TriangleMesh& mesh);

}  // namespace vantage

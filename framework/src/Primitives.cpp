#include "vantage/Primitives.h"

namespace vantage {

Body boxBody(const std::string& name, BodyRole role, const Vec3& lo, const Vec3& hi) {
  Body b;
  b.name = name;
  b.role = role;
  b.mesh = TriangleMesh::box(lo, hi);
  b.source = "box";
  b.solid.kind = SolidPrimitive::Kind::Box;
  b.solid.pose.translation() = 0.5 * (lo + hi);
  b.solid.size = hi - lo;
  analyseEdges(b.mesh, b.diagnostics);
  b.diagnostics.inputTriangles = b.mesh.triangleCount();
  b.diagnostics.faces = b.mesh.faceCount();
  b.diagnostics.faceIdSource = "primitive";
  b.diagnostics.signedVolume = signedVolume(b.mesh);
  return b;
}

}  // namespace vantage

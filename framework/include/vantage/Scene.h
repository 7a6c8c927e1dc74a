#pragma once
// A scene is a set of named bodies, each a mesh already placed in world coordinates.
#include <optional>
#include <string>
#include <vector>

#include "vantage/Mesh.h"

namespace vantage {

/// What a body is to the job. Every body is an obstacle to the probe and to lines of sight;
/// a keep-out volume is space the probe may not enter (the clearance around a clamp, the
/// machine's column): an obstacle to the probe only, checked as a solid.
enum class BodyRole { Workpiece, Fixture, Obstacle, KeepOut };

const char* toString(BodyRole role);
std::optional<BodyRole> parseBodyRole(const std::string& text);

/// The exact solid behind a body given as a primitive (box, sphere, cylinder), in world
/// coordinates: collision checkers use it instead of the tessellation, so the inside counts and
/// curved surfaces are not cut by chords.
struct SolidPrimitive {
  enum class Kind { None, Box, Sphere, Cylinder };
  Kind kind = Kind::None;
  Isometry3 pose = Isometry3::Identity();  ///< centre; a cylinder's axis is the local z
  Vec3 size = Vec3::Zero();                ///< box: edge lengths; sphere: (r, r, r); cylinder: (r, r, length)
};
const char* toString(SolidPrimitive::Kind kind);

struct Body {
  std::string name;
  BodyRole role = BodyRole::Obstacle;
  TriangleMesh mesh;          ///< in world coordinates (transform and unit scale applied)
  Isometry3 transform = Isometry3::Identity();
  std::string source;         ///< file it came from, or "box" etc.
  SolidPrimitive solid;       ///< kind None for meshes
  MeshDiagnostics diagnostics;
  std::vector<FaceInfo> faces;  ///< what the file says of each face id (CAD files), else empty

  /// The file's information on a face id, or null.
  const FaceInfo* faceInfo(int id) const;
};

struct Scene {
  std::vector<Body> bodies;

  const Body* find(const std::string& name) const;
  const Body* workpiece() const;  ///< the first body with role workpiece, or null
  Box3 bounds() const;
  std::size_t triangleCount() const;
};

/// A view of some bodies of a scene, the obstacle set of one query.
struct ObstacleSet {
  std::vector<const Body*> bodies;
  static ObstacleSet all(const Scene& scene);
  std::size_t triangleCount() const;
  Box3 bounds() const;
};

}  // namespace vantage

#pragma once
// The scenes the exact pixel checks are proven on, seen from (0, 0, 1): test_reference.cpp for
// pixelWhollyFree (Reference.h), test_accessibility_conformance.cpp for pixelWhollyBlocked
// (ExactPixels.h).
#include <initializer_list>
#include <string>
#include <utility>

#include "vantage/Scene.h"

namespace vantage::test {

/// Open square plates at z = 0, one body for each [x0, x1] of `spans`, all over y in [-1, 1].
inline Scene plates(std::initializer_list<std::pair<double, double>> spans) {
  Scene scene;
  for (const auto& [x0, x1] : spans) {
    Body b;
    b.name = "plate" + std::to_string(scene.bodies.size());
    b.mesh.vertices = {Vec3(x0, -1, 0), Vec3(x1, -1, 0), Vec3(x1, 1, 0), Vec3(x0, 1, 0)};
    b.mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    b.mesh.faceIds = {0, 0};
    scene.bodies.push_back(std::move(b));
  }
  return scene;
}

/// A closed box around (0, 0, 1), its walls 1 or more away from it.
inline Scene boxAroundThePoint() {
  Scene scene;
  Body box;
  box.name = "box";
  box.mesh = TriangleMesh::box(Vec3(-2, -3, -1), Vec3(4, 2, 3));
  scene.bodies.push_back(std::move(box));
  return scene;
}

}  // namespace vantage::test

#pragma once
// Bodies made from primitives in code (programs, the Python module, tests): the mesh, the exact
// solid the collision checks use, and the mesh's diagnostics, as a config's `box:` body has them.
#include <string>

#include "vantage/Scene.h"

namespace vantage {

/// An axis-aligned box from `lo` to `hi` (lo below hi on every axis), faces 0-5: -X +X -Y +Y -Z +Z,
/// checked as the solid it is.
Body boxBody(const std::string& name, BodyRole role, const Vec3& lo, const Vec3& hi);

}  // namespace vantage

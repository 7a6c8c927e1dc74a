#pragma once
// Whether a whole cube-map pixel is blocked, decided exactly: the images of the triangles seen
// through it, on the plane of its cube face, cover it, by CGAL's exact Boolean operations
// (regularized: a free set of no measure, a seam between two images, does not count). Its own
// translation unit (ExactPixels.cpp): CGAL is heavy to compile.
#include <limits>
#include <optional>

#include "support/Reference.h"

namespace vantage::test {

/// Whether every direction of pixel (row, col) of `face` of an N x N map is blocked for the
/// segment {p + t d : t0 < t < t1} from p (a half-line when t1 is infinite), bodies as solids;
/// none where that is not decided exactly here: a triangle the pixel sees reaches within t0 of
/// p or beyond t1 (only its part between blocks), or, for a segment, the triangles leave part
/// of the pixel uncovered (there a segment crosses nothing and may lie inside a solid). A pixel
/// that sees no triangle between t0 and t1 is blocked exactly when its segments lie inside a solid.
std::optional<bool> pixelWhollyBlocked(const ReferenceCaster& ref, const Vec3& p, int face, int row, int col, int n, double t0,
                                       double t1 = std::numeric_limits<double>::infinity());

}  // namespace vantage::test

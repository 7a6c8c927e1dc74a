#pragma once
// Whether a whole cube-map pixel is blocked, decided exactly: the images of the triangles seen
// through it, on the plane of its cube face, cover it, by CGAL's exact Boolean operations
// (regularized: a free set of no measure, a seam between two images, does not count). Its own
// translation unit (ExactPixels.cpp): CGAL is heavy to compile.
#include <optional>

#include "support/Reference.h"

namespace vantage::test {

/// Whether every direction of pixel (row, col) of `face` of an N x N map is blocked for the
/// half-line from p beyond t0; none where that is not decided exactly here (a triangle the
/// pixel sees reaches within t0 of p, where only its part beyond t0 blocks).
std::optional<bool> pixelWhollyBlocked(const ReferenceCaster& ref, const Vec3& p, int face, int row, int col, int n, double t0);

}  // namespace vantage::test

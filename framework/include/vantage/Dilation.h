#pragma once
// Dilated probes (docs/design.md §2, "Probe volume"): a segment of radius r is blocked where it
// comes within r of an obstacle, GAC^{B(r)}(X) = GAC(X ↑ r). The cube-map backends draw the
// segment's cone as for a line and then clear, with blockNear, the pixels the radius blocks;
// blocking is a union, so the result keeps the line's promise and gains the radius's.
#include "vantage/Accessibility.h"
#include "vantage/CubeMap.h"
#include "vantage/TriangleTree.h"

namespace vantage::dilation {

/// The largest distance between the unit direction of a pixel's centre and the unit direction of
/// any point of the pixel (its corners bound it: the angle to a fixed direction is quasi-convex
/// over the face plane). The same for every face.
double pixelChord(int row, int col, int n);

/// Clears in `free` — a cone of `point` for the segment (near, far) as a line, `near` as the
/// backend used it — the pixels where the segment of radius `radius` comes within that radius
/// of a triangle of `tree`, under the backend's policy:
///  - centre: the pixel-centre segment is nearer than the radius to a triangle;
///  - pessimistic: some direction of the pixel may be (centre distance < r + t1 · chord, with
///    t1 the segment's reach towards that triangle and chord the pixel's pixelChord), so every
///    pixel left free is wholly free;
///  - optimistic: every direction of the pixel is (centre distance + t1 · chord < r), so no free
///    direction is lost.
/// Each triangle is tried only on the pixels of its box grown by the radius, and a node of the
/// tree is skipped when those pixels are blocked already. radius <= 0: nothing to do.
void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const TriangleTree& tree);

}  // namespace vantage::dilation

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
/// Each triangle is tried only on the free pixels of its box grown by the radius (a word of the
/// bitmap at a time), and a node of the tree is skipped when those pixels are blocked already.
/// The triangles within near + 2 r of the point go first (they block the widest bands, so the
/// others find those pixels taken), and a pixel is decided without any distance where the
/// segment lies beyond T's plane or one of its edges' planes by more than the radius, or over
/// T's inside (its height is then the distance). radius <= 0: nothing to do.
void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const TriangleTree& tree);

}  // namespace vantage::dilation

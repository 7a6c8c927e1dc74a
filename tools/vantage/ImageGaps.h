#pragma once
// δ_min of the 2005 paper: the smallest gap of the obstacles' images in the screen space of a
// target, which the lattice of observation positions must not step over (docs/calibration.md).
#include <optional>
#include <string>
#include <vector>

#include "vantage/ObservationSpace.h"
#include "vantage/Termination.h"
#include "vantage/Visibility.h"

namespace vantage::app {

struct ImageGap {
  double delta = 0.0;      ///< in length units on the near plane
  std::size_t target = 0;  ///< the target whose screen space it is in
  /// "between": two separate parts of the obstacles' image, as far apart as this; "enclosed": a
  /// hole of the image (a window through one body, or a hole that several images close around),
  /// whose fattest triangle (constrained Delaunay) has this smallest height.
  std::string kind;
  std::vector<std::string> bodies;  ///< the bodies whose images bound the gap
};

/// Per target (those outside the observation space's bounding ball), the image of every body
/// wholly in front of its near plane is the union of its projected triangles (CGAL's Boolean set
/// operations, exact); the gaps are the distances between the union's separate parts and the
/// holes of the union (minus any part inside them), each hole triangulated (CGAL's constrained
/// Delaunay triangulation) and measured by the largest smallest height of its triangles, the
/// quantity the paper's sampling theorem is stated for. Notches that open to the outside are
/// not gaps of their own. Empty when no image has a gap. Throws InterruptedError when stopped.
std::optional<ImageGap> smallestImageGap(const VisibilityProblem& problem, const ObservationSpace& os, const Termination& stop);

}  // namespace vantage::app

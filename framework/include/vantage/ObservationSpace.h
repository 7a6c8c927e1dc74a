#pragma once
// The observation space (OS) of fixture calibration: where an instrument may stand, and its
// discretization into observation positions (OPs) — lattices, the 2005 paper's sampling bound
// and its resampling.
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "vantage/Visibility.h"

namespace vantage {

struct ObservationSpace {
  /// Floor: where a tracker on a tripod may stand — a polygon of the floor (x, y, counter-
  /// clockwise or clockwise, at least three corners, simple) at height floorZ, the head's centre
  /// between minHeight and maxHeight above it.
  enum class Kind { Sphere, Box, Points, Floor };
  Kind kind = Kind::Sphere;
  Vec3 center = Vec3::Zero();
  double radius = 0.0;
  Box3 box;
  std::vector<Vec3> points;
  std::vector<Eigen::Vector2d> floor;
  double floorZ = 0.0, minHeight = 0.0, maxHeight = 0.0;

  bool contains(const Vec3& p) const;
  Box3 bounds() const;
  Vec3 middle() const;  ///< lattice origin: the sphere's centre or the box's centre
  double size() const;  ///< diameter, or the box's largest side
  const char* kindName() const;
  /// Empty when the floor polygon is a valid simple polygon (Boost.Geometry's check), else why not.
  std::string floorProblem() const;
};

/// The paper's factor: a square lattice of spacing D <= (2√2 − √6)·h puts a point in every
/// triangle whose smallest height is h.
inline const double kSamplingFactor = 2.0 * std::sqrt(2.0) - std::sqrt(6.0);

/// Points of the cubic lattice {middle + h·(i, j, k)} inside the region, in a fixed order
/// (i, then j, then k, ascending). Halving h keeps every earlier point.
std::vector<Vec3> latticePoints(const ObservationSpace& os, double h);
/// An upper estimate of how many lattice points latticePoints would return.
double latticeCountEstimate(const ObservationSpace& os, double h);

/// Screen space of one target as the paper sets it up: z toward the OS centre, screen
/// coordinates on the near plane d = Dist − R, in length units: σ(p) = d · (x/z, y/z).
struct ScreenFrame {
  Mat3 rot;         ///< rows: x, y, z axes
  Vec3 origin;      ///< the target
  double nearPlane; ///< d
  bool valid = false;  ///< false when the target lies inside the OS's bounding ball
  Eigen::Vector2d project(const Vec3& world) const;
  double depth(const Vec3& world) const { return (rot * (world - origin)).z(); }
};
ScreenFrame screenFrame(const Vec3& target, const Vec3& osCenter, double osRadius);

}  // namespace vantage

#pragma once
// The `spherical-polygon` cone representation: exact regions of S² bounded by great circles.
// The central (gnomonic) projection onto each face of the cube [-1, 1]³ maps great circles to
// straight lines, so a region is kept as six planar polygon sets in the faces' coordinates
// (sc, tc) ∈ [-1, 1]² (docs/design.md §4 frames), with CGAL's exact kernel and 2D Boolean set
// operations. Shared by the representation and the `exact-cgal` backend of this library.
// GCC 12 raises two false positives inside CGAL once its templates are inlined here:
// -Wnull-dereference in the arrangement lists (In_place_list.h) and, in sanitizer builds,
// -Wmaybe-uninitialized in Epic_converter's std::pair. Silenced for this plugin's two files
// only; this header comes first in both, before any standard header those warnings point into.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <array>
#include <optional>
#include <vector>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>

#include "vantage/Cone.h"

namespace vantage::plugins::exact {

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using FT = Kernel::FT;
using Point2 = Kernel::Point_2;
using Polygon = CGAL::Polygon_2<Kernel>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<Kernel>;
using PolygonSet = CGAL::Polygon_set_2<Kernel>;
using FaceSets = std::array<PolygonSet, 6>;

/// A half-space {d : n · d >= 0} of directions, n exact.
struct HalfSpace {
  FT x, y, z;
};

/// The face square [-1, 1]² as a counter-clockwise polygon.
const Polygon& faceSquare();
/// The part of face `face` inside every half-space: a convex polygon (empty when nothing is
/// left or what is left has no area).
Polygon clipFace(int face, const HalfSpace* halfSpaces, int count);

/// Loops read back from doubles that cross themselves and enclose less than this (in cube-face
/// coordinates, where a face is 4) are slivers that rounding broke (see splitIntoSimpleLoops).
constexpr double kSliverArea = 1e-12;
/// A closed vertex loop that may touch itself at vertices (and run out and back along an
/// antenna), split into simple counter-clockwise polygons of positive area. False when a piece
/// crosses itself, unless it encloses less than `sliverArea`: then it is dropped.
bool splitIntoSimpleLoops(const std::vector<Point2>& loop, std::vector<Polygon>& out, double sliverArea = 0);

class SphericalPolygonCone final : public DirectionCone, public ExactConeForm {
 public:
  explicit SphericalPolygonCone(FaceSets faces);
  /// A cone read back from its exact form: it serializes as `serialized` (what it serialized to
  /// where it was made), its solid angle as that says.
  SphericalPolygonCone(FaceSets faces, nlohmann::json serialized);

  std::string representation() const override { return "spherical-polygon"; }
  bool contains(const Vec3& direction) const override;
  double solidAngle() const override;
  bool isEmpty() const override;
  bool isFull() const override;
  ConePtr complement() const override;
  ConePtr intersect(const DirectionCone& other) const override;
  ConePtr unite(const DirectionCone& other) const override;
  bool isSubsetOf(const DirectionCone& other) const override;
  std::vector<Vec3> sample(std::size_t count, std::uint64_t seed) const override;
  nlohmann::json serialize() const override;
  CubeBitmap rasterize(int resolution) const override;
  /// Per face, each region's outer and hole loops with their vertices' exact rationals.
  std::string exactForm() const override;

  const FaceSets& faces() const { return faces_; }
  /// A cone of this library (keeps it loaded).
  ConePtr make(FaceSets faces) const;

 private:
  const FaceSets& facesOf(const DirectionCone& other) const;
  FaceSets faces_;
  mutable double solidAngle_ = -1;  // cached
  std::optional<nlohmann::json> serialized_;
};

class SphericalPolygonRepresentation final : public ConeRepresentation, public ExactConeReader {
 public:
  ConePtr full() const override;
  ConePtr empty() const override;
  ConePtr fromCubeBitmap(CubeBitmap bitmap) const override;
  ConePtr deserialize(const nlohmann::json& json) const override;
  ConePtr fromExactForm(const std::string& exact, const nlohmann::json& serialized) const override;
  /// A cone of this library (keeps it loaded).
  ConePtr make(FaceSets faces) const;
};

}  // namespace vantage::plugins::exact

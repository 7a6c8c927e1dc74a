#pragma once
// The raster backend's bounding-box hierarchy over a body's triangles (Hierarchy.cpp builds it):
// nodes of one cache line with their normal cones, facets in leaf order, the edges between
// facets, the largest triangles as occluders, and whether the body is a solid.
#include <cstdint>
#include <vector>

#include "vantage/Mesh.h"

namespace vantage::plugins::raster {

struct Edge {
  int a, b;    ///< vertex indices
  int f0, f1;  ///< adjacent triangles (f1 = -1: open edge)
};

/// A node of the hierarchy, one cache line: its box in single precision, rounded outwards
/// (every test on it is conservative, so a larger box only costs work), and the cone of its
/// triangles' normals.
struct alignas(64) Node {
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  ///< bounding box of the node's triangles
  float axis[3] = {0, 0, 0};  ///< the triangles' normals lie within the angle alpha of axis (|axis| = 1 within 1e-7)
  float cosAlpha = -1, sinAlpha = 1;  ///< (cos alpha <= 0: no useful cone)
  int first = 0;  ///< leaf: triangles [first, first + count) of the leaf order; inner: children first, first + 1
  int count = 0;  ///< 0: inner node
  int size = 0;   ///< triangles in the node's subtree
  Vec3 low() const { return {lo[0], lo[1], lo[2]}; }
  Vec3 high() const { return {hi[0], hi[1], hi[2]}; }
};
static_assert(sizeof(Node) == 64);

/// A triangle's corners and unit normal in one place, in leaf order: the hot loop reads them
/// in sequence instead of gathering vertices through indices.
struct Facet {
  Vec3 v[3];
  Vec3 normal;
};

struct BodyData {
  std::vector<Vec3> vertices;
  std::vector<Vec3i> triangles;   ///< vertex indices, while the hierarchy is built (then in facets)
  std::vector<Vec3> normals;      ///< unit, one per triangle, while the hierarchy is built
  std::vector<Facet> facets;      ///< the same triangles, corners and unit normals inline
  std::vector<Edge> edges;
  std::vector<Node> nodes;        ///< nodes[0] is the root
  std::vector<int> occluders;     ///< the largest triangles, drawn first
  std::vector<std::uint64_t> isOccluder;  ///< bit t: triangle t is an occluder
  bool occluder(std::size_t t) const { return (isOccluder[t >> 6] >> (t & 63)) & 1; }
  /// Closed, every edge used once in each direction, one shell of positive volume: the
  /// triangles' normals point out of the solid, so a ray from outside enters through a facet
  /// facing the point before it meets any other (see Raster::classify).
  bool solid = false;
};

/// Triangles a leaf of the hierarchy holds at most (24 measured best against 2 to 32 on CTC-01,
/// FTC-10 and FTC-10 subdivided, for median splits and again for surface-area splits, where 12
/// and 16 take fewer instructions but more time: docs/BENCHMARKS.md).
constexpr int kLeafSize = 24;
/// Levels of the hierarchy split by the surface area heuristic; deeper levels are halved at the
/// median, so that no hierarchy is deeper than kMaxDepth (kSurfaceAreaDepth + log2 of 2^31).
constexpr int kSurfaceAreaDepth = 64;
constexpr int kMaxDepth = kSurfaceAreaDepth + 32;

/// Whether a body is `solid` (BodyData::solid): its mesh closed and consistently oriented (the
/// loader's edge analysis), one connected shell among the facets kept (through their shared
/// edges), and a positive enclosed volume (an inverted mesh, a cavity or a second shell make it
/// not solid).
bool isSolid(const TriangleMesh& mesh, const BodyData& d);

/// A hierarchy of bounding boxes over a body's triangles (split by the surface area heuristic,
/// else at the median of the centroids along the longest axis; up to kLeafSize triangles a
/// leaf); reorders triangles and normals into leaf order, and fills facets and occluders.
void buildHierarchy(BodyData& d);

}  // namespace vantage::plugins::raster

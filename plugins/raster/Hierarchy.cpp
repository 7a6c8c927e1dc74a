// The raster backend's hierarchy (Hierarchy.h): the solid test, the surface-area splits, the
// build.
#include "Hierarchy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vantage/Solid.h"

namespace vantage::plugins::raster {
namespace {

/// The float nearest x from below / above.
float roundDown(double x) {
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}
float roundUp(double x) {
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) < x ? std::nextafter(f, std::numeric_limits<float>::infinity()) : f;
}

/// Half the surface area of a box (0 when empty).
double halfArea(const Box3& b) {
  if (b.isEmpty()) return 0;
  const Vec3 e = b.sizes();
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

/// Splits triangles order[first, first + count) in two by the surface area heuristic: centroids
/// binned along each axis, the plane between bins that minimises area(left) n(left) +
/// area(right) n(right) (the expected work of a query that meets the node) is chosen, and the
/// range is partitioned at it. Returns the first index of the right part, or -1 when no plane
/// separates the centroids. Compared with halving at the median this keeps a planar patch, or a
/// wall, in nodes of its own: flat boxes, whose images are thin and whose normal cones are narrow.
int splitBySurfaceArea(int first, int count, std::vector<int>& order, const std::vector<Vec3>& centroid, const std::vector<Box3>& bounds,
                       const Box3& cb) {
  constexpr int kBins = 16;
  auto bin = [&](int t, int axis) {
    const double lo = cb.min()[axis], extent = cb.max()[axis] - lo;
    return std::min(kBins - 1, static_cast<int>(kBins * ((centroid[static_cast<std::size_t>(t)][axis] - lo) / extent)));
  };
  double best = std::numeric_limits<double>::infinity();
  int bestAxis = -1, bestBin = 0;
  for (int axis = 0; axis < 3; ++axis) {
    if (!(cb.max()[axis] > cb.min()[axis])) continue;
    std::array<Box3, kBins> box;
    std::array<int, kBins> n{};
    for (int k = first; k < first + count; ++k) {
      const int t = order[static_cast<std::size_t>(k)];
      const int b = bin(t, axis);
      ++n[static_cast<std::size_t>(b)];
      box[static_cast<std::size_t>(b)].extend(bounds[static_cast<std::size_t>(t)]);
    }
    // Costs of the planes after bin i: the right parts swept from the far end, the left from the near.
    std::array<double, kBins> right{};
    Box3 acc;
    int nr = 0;
    for (int i = kBins - 1; i > 0; --i) {
      acc.extend(box[static_cast<std::size_t>(i)]);
      nr += n[static_cast<std::size_t>(i)];
      right[static_cast<std::size_t>(i - 1)] = halfArea(acc) * nr;
    }
    acc.setEmpty();
    int nl = 0;
    for (int i = 0; i + 1 < kBins; ++i) {
      acc.extend(box[static_cast<std::size_t>(i)]);
      nl += n[static_cast<std::size_t>(i)];
      if (nl == 0 || nl == count) continue;
      const double cost = halfArea(acc) * nl + right[static_cast<std::size_t>(i)];
      if (cost < best) {
        best = cost;
        bestAxis = axis;
        bestBin = i;
      }
    }
  }
  if (bestAxis < 0) return -1;
  const auto it = std::partition(order.begin() + first, order.begin() + first + count, [&](int t) { return bin(t, bestAxis) <= bestBin; });
  return static_cast<int>(it - order.begin());
}

}  // namespace

/// Whether a body is `solid` (above): its mesh closed and consistently oriented (the loader's
/// edge analysis), one connected shell among the facets kept (through their shared edges), and
/// a positive enclosed volume (an inverted mesh, a cavity or a second shell make it not solid).
bool isSolid(const TriangleMesh& mesh, const BodyData& d) {
  if (d.triangles.empty()) return false;
  MeshDiagnostics diag;
  analyseEdges(mesh, diag);
  if (!diag.closed() || diag.inconsistentEdges > 0) return false;
  // One shell only: a point on one shell could lie inside another that overlaps it.
  std::vector<int> parent(d.triangles.size());
  for (std::size_t t = 0; t < parent.size(); ++t) parent[t] = static_cast<int>(t);
  auto root = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  for (const Edge& e : d.edges) {
    if (e.f1 < 0) return false;  // open once zero-area facets are left out
    parent[static_cast<std::size_t>(root(e.f0))] = root(e.f1);
  }
  const int shell = root(0);
  for (std::size_t t = 1; t < parent.size(); ++t)
    if (root(static_cast<int>(t)) != shell) return false;
  double scale = 0;
  for (const Vec3& v : mesh.vertices) scale = std::max(scale, v.norm());
  return 6 * signedVolume(mesh) > 1e-9 * scale * scale * scale;
}

/// A hierarchy of bounding boxes over a body's triangles (split by the surface area heuristic,
/// see splitBySurfaceArea, else at the median of the centroids along the longest axis; up to
/// kLeafSize triangles a leaf); reorders triangles and normals into leaf order.
void buildHierarchy(BodyData& d) {
  const std::size_t m = d.triangles.size();
  if (m == 0) return;
  auto vtx = [&](std::size_t t, int c) -> const Vec3& { return d.vertices[static_cast<std::size_t>(d.triangles[t][c])]; };
  std::vector<int> order(m);
  std::vector<Vec3> centroid(m);
  std::vector<Box3> bounds(m);  // of each triangle, while the hierarchy is built
  for (std::size_t t = 0; t < m; ++t) {
    order[t] = static_cast<int>(t);
    centroid[t] = (vtx(t, 0) + vtx(t, 1) + vtx(t, 2)) / 3.0;
    for (int c = 0; c < 3; ++c) bounds[t].extend(vtx(t, c));
  }
  struct Job {
    int node, first, count, depth;
  };
  d.nodes.assign(1, Node{});
  std::vector<Job> jobs = {{0, 0, static_cast<int>(m), 0}};
  while (!jobs.empty()) {
    const Job j = jobs.back();
    jobs.pop_back();
    Box3 box, cb;
    for (int k = j.first; k < j.first + j.count; ++k) {
      const auto t = static_cast<std::size_t>(order[static_cast<std::size_t>(k)]);
      box.extend(bounds[t]);
      cb.extend(centroid[t]);
    }
    Node& node = d.nodes[static_cast<std::size_t>(j.node)];
    node.size = j.count;
    for (int c = 0; c < 3; ++c) {
      node.lo[c] = roundDown(box.min()[c]);
      node.hi[c] = roundUp(box.max()[c]);
    }
    Vec3 mean = Vec3::Zero();
    for (int k = j.first; k < j.first + j.count; ++k) mean += d.normals[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
    if (mean.norm() > 1e-9 * j.count) {
      const Vec3 unit = mean.normalized();
      for (int c = 0; c < 3; ++c) node.axis[c] = static_cast<float>(unit[c]);
      // The cone around the stored (rounded) axis, narrowed by a margin that covers its length's
      // rounding (|axis| within 1e-7 of 1), so that every normal lies inside it.
      const Vec3 axis(node.axis[0], node.axis[1], node.axis[2]);
      double c = 1;
      for (int k = j.first; k < j.first + j.count; ++k)
        c = std::min(c, axis.dot(d.normals[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])]) / axis.norm());
      c -= 1e-6;
      node.cosAlpha = roundDown(c);
      node.sinAlpha = roundUp(std::sqrt(std::max(0.0, 1 - c * c)) + 1e-6);
    }
    if (j.count <= kLeafSize) {
      node.first = j.first;
      node.count = j.count;
      continue;
    }
    // Below kSurfaceAreaDepth levels every split halves, which bounds the depth of the
    // hierarchy (surface-area splits may cut off little at a time) by kMaxDepth.
    int mid = j.depth < kSurfaceAreaDepth ? splitBySurfaceArea(j.first, j.count, order, centroid, bounds, cb) : -1;
    if (mid < 0) {  // (or the centroids coincide) halve at the median along the longest axis
      int axis = 0;
      cb.sizes().maxCoeff(&axis);
      mid = j.first + j.count / 2;
      std::nth_element(order.begin() + j.first, order.begin() + mid, order.begin() + j.first + j.count,
                       [&](int a, int b) { return centroid[static_cast<std::size_t>(a)][axis] < centroid[static_cast<std::size_t>(b)][axis]; });
    }
    const int l = static_cast<int>(d.nodes.size());
    d.nodes[static_cast<std::size_t>(j.node)].first = l;
    d.nodes.emplace_back();
    d.nodes.emplace_back();
    jobs.push_back({l, j.first, mid - j.first, j.depth + 1});
    jobs.push_back({l + 1, mid, j.first + j.count - mid, j.depth + 1});
  }
  std::vector<int> where(m);
  for (std::size_t k = 0; k < m; ++k) where[static_cast<std::size_t>(order[k])] = static_cast<int>(k);
  std::vector<Vec3i> tris(m);
  std::vector<Vec3> normals(m);
  for (std::size_t k = 0; k < m; ++k) {
    tris[k] = d.triangles[static_cast<std::size_t>(order[k])];
    normals[k] = d.normals[static_cast<std::size_t>(order[k])];
  }
  d.triangles = std::move(tris);
  d.normals = std::move(normals);
  for (auto& e : d.edges) {
    e.f0 = where[static_cast<std::size_t>(e.f0)];
    if (e.f1 >= 0) e.f1 = where[static_cast<std::size_t>(e.f1)];
  }
  // Occluders: the largest triangles (CAD meshes put big flat faces in few triangles), drawn
  // before the hierarchy so that it can skip what they hide.
  std::vector<int> byArea(m);
  for (std::size_t k = 0; k < m; ++k) byArea[k] = static_cast<int>(k);
  auto area = [&](int t) {
    const auto u = static_cast<std::size_t>(t);
    return (vtx(u, 1) - vtx(u, 0)).cross(vtx(u, 2) - vtx(u, 0)).squaredNorm();
  };
  const std::size_t k = std::min<std::size_t>(m, 32);
  std::partial_sort(byArea.begin(), byArea.begin() + static_cast<long>(k), byArea.end(), [&](int a, int b) { return area(a) > area(b); });
  d.occluders.assign(byArea.begin(), byArea.begin() + static_cast<long>(k));
  d.isOccluder.assign((m + 63) / 64, 0);
  for (int t : d.occluders) d.isOccluder[static_cast<std::size_t>(t) >> 6] |= 1ULL << (t & 63);
  d.facets.resize(m);
  for (std::size_t t = 0; t < m; ++t) d.facets[t] = {{vtx(t, 0), vtx(t, 1), vtx(t, 2)}, d.normals[t]};
  // The facets hold both from here on (in leaf order, as the edges' triangle numbers).
  std::vector<Vec3i>().swap(d.triangles);
  std::vector<Vec3>().swap(d.normals);
}

}  // namespace vantage::plugins::raster

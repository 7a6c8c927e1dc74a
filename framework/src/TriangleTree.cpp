#include "vantage/TriangleTree.h"

#include <algorithm>

namespace vantage {

namespace {
// Depth bound of the walk's fixed stack: a median split halves the count, so 2^60 triangles
// would be needed to come near it; below this depth the tree stops splitting.
constexpr int kMaxDepth = 60;
}  // namespace

TriangleTree::TriangleTree(std::vector<Triangle> triangles) : tris_(std::move(triangles)) {
  for (const auto& t : tris_) {
    bounds_.extend(t.p0);
    bounds_.extend(t.p1);
    bounds_.extend(t.p2);
  }
  if (!tris_.empty()) build(0, static_cast<std::uint32_t>(tris_.size()), 0);
}

namespace {
std::vector<TriangleTree::Triangle> trianglesOf(const std::vector<const Body*>& bodies) {
  std::vector<TriangleTree::Triangle> tris;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const TriangleMesh& m = bodies[i]->mesh;
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      if (m.areaNormal(t).squaredNorm() > 0) tris.push_back({m.vertex(t, 0), m.vertex(t, 1), m.vertex(t, 2), static_cast<std::uint32_t>(i)});
  }
  return tris;
}
}  // namespace

TriangleTree::TriangleTree(const std::vector<const Body*>& bodies) : TriangleTree(trianglesOf(bodies)) {}

std::uint32_t TriangleTree::build(std::uint32_t first, std::uint32_t count, int depth) {
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Box3 box, centres;
  for (std::uint32_t i = first; i < first + count; ++i) {
    const auto& t = tris_[i];
    box.extend(t.p0);
    box.extend(t.p1);
    box.extend(t.p2);
    centres.extend((t.p0 + t.p1 + t.p2) / 3.0);
  }
  nodes_[id].box = box;
  if (count <= 8 || depth >= kMaxDepth) {
    nodes_[id].first = first;
    nodes_[id].count = count;
    return id;
  }
  int axis = 0;
  centres.diagonal().maxCoeff(&axis);
  const auto mid = first + count / 2;
  std::nth_element(tris_.begin() + first, tris_.begin() + mid, tris_.begin() + first + count,
                   [axis](const Triangle& a, const Triangle& b) { return (a.p0 + a.p1 + a.p2)[axis] < (b.p0 + b.p1 + b.p2)[axis]; });
  const std::uint32_t left = build(first, mid - first, depth + 1);
  const std::uint32_t right = build(mid, first + count - mid, depth + 1);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

bool TriangleTree::segmentMeetsBox(const Vec3& a, const Vec3& d, const Box3& box) {
  double t0 = 0.0, t1 = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (a[k] < box.min()[k] || a[k] > box.max()[k]) return false;
      continue;
    }
    double ta = (box.min()[k] - a[k]) / d[k], tb = (box.max()[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace vantage

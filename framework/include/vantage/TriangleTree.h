#pragma once
// A bounding-box hierarchy over the triangles of some bodies, for the framework's own exact
// queries (segment tests of bent-probe states, point-in-solid tests). Backends bring their own,
// tuned structures; this one is small and plain: median splits on the longest axis of the
// centroids, leaves of at most 8 triangles, depth-first visits.
#include <cstdint>
#include <vector>

#include "vantage/Scene.h"
#include "vantage/Types.h"

namespace vantage {

class TriangleTree {
 public:
  struct Triangle {
    Vec3 p0, p1, p2;
    std::uint32_t body = 0;  ///< the caller's index of the body it belongs to
  };

  TriangleTree() = default;
  explicit TriangleTree(std::vector<Triangle> triangles);
  /// Every triangle of positive area of the bodies' meshes, `body` its body's index in the list.
  explicit TriangleTree(const std::vector<const Body*>& bodies);

  bool empty() const noexcept { return tris_.empty(); }
  const Box3& bounds() const noexcept { return bounds_; }
  std::size_t size() const noexcept { return tris_.size(); }
  /// The triangles in the tree's order (walk() visits these objects).
  const std::vector<Triangle>& triangles() const noexcept { return tris_; }

  /// Depth first over the nodes whose box passes `enter(box)`; `visit(triangle)` is called for
  /// every triangle of the leaves reached and returns true to stop the walk. Returns whether it
  /// was stopped.
  template <class Enter, class Visit>
  bool walk(const Enter& enter, const Visit& visit) const {
    if (nodes_.empty()) return false;
    std::uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!enter(n.box)) continue;
      if (n.count > 0) {
        for (std::uint32_t i = n.first; i < n.first + n.count; ++i)
          if (visit(tris_[i])) return true;
      } else {
        stack[top++] = n.right;
        stack[top++] = n.left;
      }
    }
    return false;
  }

  /// Whether the closed segment from a to a + d can meet the box (slab test).
  static bool segmentMeetsBox(const Vec3& a, const Vec3& d, const Box3& box);

 private:
  struct Node {
    Box3 box;
    std::uint32_t first = 0, count = 0;  ///< leaf: triangles [first, first + count)
    std::uint32_t left = 0, right = 0;   ///< inner node (count == 0)
  };
  std::uint32_t build(std::uint32_t first, std::uint32_t count, int depth);
  std::vector<Triangle> tris_;
  std::vector<Node> nodes_;
  Box3 bounds_;
};

}  // namespace vantage

#pragma once
// Independent reference geometry for the tests: a brute-force-correct ray/segment caster in
// double precision over a small bounding-volume hierarchy. It shares no code with any backend
// or with the program: its own mesh reading (readMesh: STL and OFF), its own cube-map direction
// table (pixelDirection, written from docs/design.md §4), its own solid test. Closed bodies are
// solids (docs/design.md §2): a segment that crosses no triangle is still blocked when it lies
// inside one; the caster decides that by its own edge count, volume and winding number (signed
// crossings along three rays, the majority answer); and whether a whole pixel is free, exactly
// (pixelWhollyFree: triangles clipped to the pixel's pyramid). tests/test_reference.cpp checks
// it against exhaustive and analytic answers.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "vantage/Scene.h"

namespace vantage::test {

struct RefTriangle {
  Vec3 a, b, c;
  std::size_t body = 0;
};

class ReferenceCaster {
 public:
  explicit ReferenceCaster(const ObstacleSet& obstacles) {
    for (const Body* body : obstacles.bodies) {
      const std::size_t index = solid_.size();
      solid_.push_back(closedWithVolume(body->mesh));
      for (std::size_t t = 0; t < body->mesh.triangles.size(); ++t)
        tris_.push_back({body->mesh.vertex(t, 0), body->mesh.vertex(t, 1), body->mesh.vertex(t, 2), index});
    }
    std::vector<std::size_t> idx(tris_.size());
    std::iota(idx.begin(), idx.end(), 0);
    if (!idx.empty()) build(idx, 0, idx.size());
    order_ = idx;
  }
  explicit ReferenceCaster(const Scene& scene) : ReferenceCaster(ObstacleSet::all(scene)) {}

  /// True when the open segment {o + t d : t0 < t < t1} (d unit) meets a triangle.
  bool segmentHits(const Vec3& o, const Vec3& d, double t0, double t1) const {
    if (nodes_.empty()) return false;
    return visit(0, [&](const RefTriangle& tri) { return rayTriangle(o, d, tri, t0, t1); },
                 [&](const Box3& box) { return rayBox(o, d, box, t0, t1); });
  }

  /// Solid-aware: the segment hits a triangle, or (crossing none) lies inside a solid body —
  /// then its midpoint does. Half-lines (t1 beyond the scene) always leave a solid.
  bool segmentBlocked(const Vec3& o, const Vec3& d, double t0, double t1) const {
    return segmentHits(o, d, t0, t1) || insideSolid(o + 0.5 * (t0 + t1) * d);
  }
  /// Solid-aware tube: it passes closer than r to a triangle, or its axis lies inside a solid.
  bool tubeBlocked(const Vec3& o, const Vec3& d, double t0, double t1, double r) const {
    return tubeHits(o, d, t0, t1, r) || insideSolid(o + 0.5 * (t0 + t1) * d);
  }

  /// Whether q is inside a closed body of positive volume: the winding number about q, counted
  /// as exits minus entries along a ray, is positive along at least two of three rays.
  bool insideSolid(const Vec3& q) const {
    if (nodes_.empty()) return false;
    static const std::array<Vec3, 3> rays = {Vec3(0.2672, 0.5345, 0.8018), Vec3(-0.8165, 0.4082, -0.4082),
                                             Vec3(0.4851, -0.7276, -0.4851)};
    std::vector<int> votes(solid_.size(), 0);
    for (const Vec3& r : rays) {
      std::vector<int> w(solid_.size(), 0);
      const Vec3 d = r.normalized();
      visit(0, [&](const RefTriangle& tri) {
              const Vec3 n = (tri.b - tri.a).cross(tri.c - tri.a);
              if (solid_[tri.body] && rayTriangle(q, d, tri, 0.0, std::numeric_limits<double>::infinity()))
                w[tri.body] += n.dot(d) > 0 ? 1 : -1;
              return false;
            },
            [&](const Box3& box) { return rayBox(q, d, box, 0.0, std::numeric_limits<double>::infinity()); });
      for (std::size_t b = 0; b < w.size(); ++b) votes[b] += w[b] > 0;
    }
    for (int v : votes)
      if (v >= 2) return true;
    return false;
  }

  /// True when the segment {o + t d : t0 <= t <= t1} passes closer than r to a triangle.
  bool tubeHits(const Vec3& o, const Vec3& d, double t0, double t1, double r) const {
    if (nodes_.empty()) return false;
    const Vec3 p = o + t0 * d, q = o + t1 * d;
    return visit(0, [&](const RefTriangle& tri) { return segmentTriangleDistance(p, q, tri) < r; },
                 [&](const Box3& box) {
                   Box3 grown(box.min() - Vec3::Constant(r), box.max() + Vec3::Constant(r));
                   return rayBox(o, d, grown, t0, t1);
                 });
  }

  static double pointTriangleDistance(const Vec3& p, const RefTriangle& t) {
    // Minimise over the triangle by projecting onto the plane, else onto the three edges.
    const Vec3 n = (t.b - t.a).cross(t.c - t.a);
    const double nn = n.squaredNorm();
    if (nn > 0) {
      const Vec3 q = p - n * ((p - t.a).dot(n) / nn);
      const double u = (t.b - q).cross(t.c - q).dot(n), v = (t.c - q).cross(t.a - q).dot(n), w = (t.a - q).cross(t.b - q).dot(n);
      if (u >= 0 && v >= 0 && w >= 0) return (p - q).norm();
    }
    return std::min({pointSegment(p, t.a, t.b), pointSegment(p, t.b, t.c), pointSegment(p, t.c, t.a)});
  }

  static double segmentTriangleDistance(const Vec3& p, const Vec3& q, const RefTriangle& t) {
    if (rayTriangle(p, (q - p).normalized(), t, 0.0, (q - p).norm())) return 0.0;
    double best = std::min(pointTriangleDistance(p, t), pointTriangleDistance(q, t));
    const std::array<std::pair<Vec3, Vec3>, 3> edges{{{t.a, t.b}, {t.b, t.c}, {t.c, t.a}}};
    for (const auto& [e0, e1] : edges) best = std::min(best, segmentSegment(p, q, e0, e1));
    return best;
  }

  std::size_t triangles() const { return tris_.size(); }

  /// A triangle that reaches into a pyramid from a point (blocksPartOf): the whole triangle,
  /// relative to the point, and the nearest and farthest of its part's distances from it.
  struct Clipped {
    std::array<Vec3, 3> triangle;
    double nearest = 0, farthest = 0;
  };

  /// Whether some triangle blocks a set of directions of positive measure in the pyramid from p
  /// through the spherical quad of unit directions `corners` (in order round it), at distances in
  /// (t0, t1). Not sampled: each triangle is clipped to the pyramid's four planes; it blocks unless
  /// what remains has no area, lies in a plane through p (a triangle seen edge-on, or the face
  /// p lies on: a set of directions of no measure), or lies wholly within t0 of p or beyond t1.
  bool blocksPartOf(const Vec3& p, const std::array<Vec3, 4>& corners, double t0, double t1) const {
    return eachPart(p, corners, t0, t1, [](Clipped&&) { return true; });
  }

  /// Every triangle whose part in that pyramid sees a set of directions of positive measure (as
  /// blocksPartOf clips them) and reaches between t0 and t1 of p.
  std::vector<Clipped> partsIn(const Vec3& p, const std::array<Vec3, 4>& corners, double t0, double t1) const {
    std::vector<Clipped> out;
    eachPart(p, corners, t0, t1, [&](Clipped&& c) {
      out.push_back(std::move(c));
      return false;
    });
    return out;
  }

 private:
  struct Node {
    Box3 box;
    std::size_t begin = 0, end = 0;
    int left = -1, right = -1;
  };

  // Calls `f` with each triangle that blocks part of the pyramid between t0 and t1 (blocksPartOf)
  // until it returns true; returns whether it did.
  template <class F>
  bool eachPart(const Vec3& p, const std::array<Vec3, 4>& corners, double t0, double t1, F f) const {
    if (nodes_.empty()) return false;
    const auto planes = pyramidPlanes(corners);
    return visit(0, [&](const RefTriangle& t) {
      auto c = clip(t, p, planes);
      return c && c->nearest < t1 && c->farthest > t0 && f(std::move(*c));
    }, [&](const Box3& box) { return boxMeetsPyramid(box, p, planes, t0, t1); });
  }

  // Inward unit normals of a pyramid's four sides (through its apex), from its corner directions.
  static std::array<Vec3, 4> pyramidPlanes(const std::array<Vec3, 4>& corners) {
    const Vec3 mid = (corners[0] + corners[1] + corners[2] + corners[3]).normalized();
    std::array<Vec3, 4> planes;
    for (std::size_t i = 0; i < 4; ++i) {
      planes[i] = corners[i].cross(corners[(i + 1) % 4]).normalized();
      if (planes[i].dot(mid) < 0) planes[i] = -planes[i];
    }
    return planes;
  }

  // Whether a box may hold points of the pyramid from p between t0 and t1 of it.
  static bool boxMeetsPyramid(const Box3& box, const Vec3& p, const std::array<Vec3, 4>& planes, double t0, double t1) {
    const Vec3 lo = box.min() - p, hi = box.max() - p;
    for (const Vec3& nrm : planes) {
      const Vec3 far(nrm.x() > 0 ? hi.x() : lo.x(), nrm.y() > 0 ? hi.y() : lo.y(), nrm.z() > 0 ? hi.z() : lo.z());
      if (nrm.dot(far) < 0) return false;  // the whole box behind one side
    }
    const Vec3 nearest = Vec3::Zero().cwiseMax(lo).cwiseMin(hi);
    const Vec3 farthest = lo.cwiseAbs().cwiseMax(hi.cwiseAbs());
    return nearest.norm() < t1 && farthest.norm() > t0;
  }

  // A triangle clipped to the pyramid from p (Sutherland-Hodgman: keep planes[i] . x >= 0), or
  // none where nothing of positive area is left or its plane passes through p.
  static std::optional<Clipped> clip(const RefTriangle& t, const Vec3& p, const std::array<Vec3, 4>& planes) {
    const Vec3 a = t.a - p, b = t.b - p, c = t.c - p;
    const Vec3 normal = (b - a).cross(c - a);
    const double area = 0.5 * normal.norm();
    if (!(area > 0)) return std::nullopt;
    const double reach = std::max({a.norm(), b.norm(), c.norm()});
    if (std::abs(normal.normalized().dot(a)) <= 1e-10 * reach) return std::nullopt;  // its plane passes through p
    std::vector<Vec3> poly = {a, b, c};
    for (const Vec3& nrm : planes) {
      std::vector<Vec3> next;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec3& u = poly[i];
        const Vec3& v = poly[(i + 1) % poly.size()];
        const double du = nrm.dot(u), dv = nrm.dot(v);
        if (du >= 0) next.push_back(u);
        if ((du >= 0) != (dv >= 0)) next.push_back(u + (du / (du - dv)) * (v - u));
      }
      poly.swap(next);
      if (poly.size() < 3) return std::nullopt;
    }
    Clipped out;
    double clipped = 0;
    out.nearest = std::numeric_limits<double>::infinity();
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
      clipped += 0.5 * (poly[i] - poly[0]).cross(poly[i + 1] - poly[0]).norm();
      out.nearest = std::min(out.nearest, pointTriangleDistance(Vec3::Zero(), {poly[0], poly[i], poly[i + 1], 0}));
    }
    for (const Vec3& v : poly) out.farthest = std::max(out.farthest, v.norm());
    if (!(clipped > 1e-12 * area)) return std::nullopt;
    out.triangle = {a, b, c};
    return out;
  }

  static double pointSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double l = ab.squaredNorm();
    const double t = l > 0 ? std::clamp((p - a).dot(ab) / l, 0.0, 1.0) : 0.0;
    return (a + t * ab - p).norm();
  }

  // Segment-segment distance by minimising over the parameter square: interior critical point,
  // else the four edges of the square (each a point-segment distance).
  static double segmentSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
    const Vec3 u = p1 - p0, v = q1 - q0, w = p0 - q0;
    const double a = u.dot(u), b = u.dot(v), c = v.dot(v), d = u.dot(w), e = v.dot(w);
    const double den = a * c - b * b;
    double best = std::min({pointSegment(p0, q0, q1), pointSegment(p1, q0, q1), pointSegment(q0, p0, p1), pointSegment(q1, p0, p1)});
    if (den > 1e-18 * a * c) {
      const double s = (b * e - c * d) / den, t = (a * e - b * d) / den;
      if (s >= 0 && s <= 1 && t >= 0 && t <= 1) best = std::min(best, (p0 + s * u - (q0 + t * v)).norm());
    }
    return best;
  }

  // Plane intersection then inside test with edge cross products, in double.
  static bool rayTriangle(const Vec3& o, const Vec3& d, const RefTriangle& t, double t0, double t1) {
    const Vec3 n = (t.b - t.a).cross(t.c - t.a);
    const double denom = n.dot(d);
    if (denom == 0) return false;
    const double s = n.dot(t.a - o) / denom;
    if (!(s > t0 && s < t1)) return false;
    const Vec3 x = o + s * d;
    const double u = (t.b - x).cross(t.c - x).dot(n), v = (t.c - x).cross(t.a - x).dot(n), w = (t.a - x).cross(t.b - x).dot(n);
    return u >= 0 && v >= 0 && w >= 0;
  }

  static bool rayBox(const Vec3& o, const Vec3& d, const Box3& box, double t0, double t1) {
    double lo = t0, hi = t1;
    for (int i = 0; i < 3; ++i) {
      if (d[i] == 0) {
        if (o[i] < box.min()[i] || o[i] > box.max()[i]) return false;
        continue;
      }
      double a = (box.min()[i] - o[i]) / d[i], b = (box.max()[i] - o[i]) / d[i];
      if (a > b) std::swap(a, b);
      lo = std::max(lo, a - 1e-9);
      hi = std::min(hi, b + 1e-9);
      if (lo > hi) return false;
    }
    return true;
  }

  int build(std::vector<std::size_t>& idx, std::size_t begin, std::size_t end) {
    Node node;
    node.begin = begin;
    node.end = end;
    for (std::size_t i = begin; i < end; ++i) {
      node.box.extend(tris_[idx[i]].a);
      node.box.extend(tris_[idx[i]].b);
      node.box.extend(tris_[idx[i]].c);
    }
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(node);
    if (end - begin > 8) {
      int axis;
      node.box.diagonal().maxCoeff(&axis);
      const std::size_t mid = (begin + end) / 2;
      std::nth_element(idx.begin() + static_cast<std::ptrdiff_t>(begin), idx.begin() + static_cast<std::ptrdiff_t>(mid),
                       idx.begin() + static_cast<std::ptrdiff_t>(end), [&](std::size_t x, std::size_t y) {
                         return (tris_[x].a + tris_[x].b + tris_[x].c)[axis] < (tris_[y].a + tris_[y].b + tris_[y].c)[axis];
                       });
      const int l = build(idx, begin, mid);
      const int r = build(idx, mid, end);
      nodes_[static_cast<std::size_t>(id)].left = l;
      nodes_[static_cast<std::size_t>(id)].right = r;
    }
    return id;
  }

  template <class TriTest, class BoxTest>
  bool visit(int id, const TriTest& tri, const BoxTest& box) const {
    const Node& n = nodes_[static_cast<std::size_t>(id)];
    if (!box(n.box)) return false;
    if (n.left < 0) {
      for (std::size_t i = n.begin; i < n.end; ++i)
        if (tri(tris_[order_[i]])) return true;
      return false;
    }
    return visit(n.left, tri, box) || visit(n.right, tri, box);
  }

  // Closed (every edge, as a pair of vertex indices, used by exactly two triangles, once in each
  // direction) with a positive volume (the divergence theorem over the triangles).
  static bool closedWithVolume(const TriangleMesh& m) {
    if (m.triangles.empty()) return false;
    std::map<std::pair<int, int>, int> directed;
    double volume = 0;
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      for (int k = 0; k < 3; ++k) ++directed[{m.triangles[t][k], m.triangles[t][(k + 1) % 3]}];
      volume += m.vertex(t, 0).dot(m.vertex(t, 1).cross(m.vertex(t, 2))) / 6.0;
    }
    for (const auto& [edge, count] : directed) {
      const auto back = directed.find({edge.second, edge.first});
      if (count != 1 || back == directed.end() || back->second != 1) return false;
    }
    return volume > 0;
  }

  std::vector<RefTriangle> tris_;
  std::vector<char> solid_;
  std::vector<Node> nodes_;
  std::vector<std::size_t> order_;
};

/// The unit direction at (s, t) in [0, 1]^2 of a cube face, in the layout of docs/design.md §4:
/// faces +X, -X, +Y, -Y, +Z, -Z; with a = 2s - 1, b = 2t - 1 the unnormalized direction is
/// +X (1, -b, -a), -X (-1, -b, a), +Y (a, 1, b), -Y (a, -1, -b), +Z (a, -b, 1), -Z (-a, -b, -1).
inline Vec3 faceDirection(int face, double s, double t) {
  const double a = 2 * s - 1, b = 2 * t - 1;
  switch (face) {
    case 0: return Vec3(1, -b, -a).normalized();
    case 1: return Vec3(-1, -b, a).normalized();
    case 2: return Vec3(a, 1, b).normalized();
    case 3: return Vec3(a, -1, -b).normalized();
    case 4: return Vec3(a, -b, 1).normalized();
    case 5: return Vec3(-a, -b, -1).normalized();
    default: throw std::invalid_argument("cube face " + std::to_string(face));
  }
}
/// The direction through the centre of pixel (row, col) of a face of an N x N map (column
/// along s, row along t).
inline Vec3 pixelDirection(int face, int row, int col, int n) { return faceDirection(face, (col + 0.5) / n, (row + 0.5) / n); }

/// The unit directions through the corners of pixel (row, col) of a face of an N x N map, in
/// order round it.
inline std::array<Vec3, 4> pixelCorners(int face, int row, int col, int n) {
  return {faceDirection(face, static_cast<double>(col) / n, static_cast<double>(row) / n),
          faceDirection(face, static_cast<double>(col + 1) / n, static_cast<double>(row) / n),
          faceDirection(face, static_cast<double>(col + 1) / n, static_cast<double>(row + 1) / n),
          faceDirection(face, static_cast<double>(col) / n, static_cast<double>(row + 1) / n)};
}

/// Whether every direction of pixel (row, col) of a face of an N x N map is free for the segment
/// {p + t d : t0 < t < t1}, bodies as solids — exactly, not sampled: no triangle blocks part of
/// the pixel (ReferenceCaster::blocksPartOf), and then the pixel's segments, crossing nothing,
/// are all inside a solid or all outside, judged by its centre's.
inline bool pixelWhollyFree(const ReferenceCaster& ref, const Vec3& p, int face, int row, int col, int n, double t0, double t1) {
  if (ref.blocksPartOf(p, pixelCorners(face, row, col, n), t0, t1)) return false;
  return !ref.insideSolid(p + 0.5 * (t0 + t1) * pixelDirection(face, row, col, n));
}

/// Unit directions spread over one cube-map pixel: a k x k grid including its corners and edges.
inline std::vector<Vec3> pixelSamples(int face, int row, int col, int n, int k) {
  std::vector<Vec3> out;
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j)
      out.push_back(faceDirection(face, (col + static_cast<double>(j) / (k - 1)) / n, (row + static_cast<double>(i) / (k - 1)) / n));
  return out;
}

/// A mesh file read by the reference itself, not by the program's loaders: binary or ASCII STL,
/// or OFF (triangles, or polygons as fans). Vertices with equal coordinates are merged; triangles
/// of no area are dropped; every face id is 0. Throws std::runtime_error on a file it cannot read.
inline TriangleMesh readMesh(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("reference: cannot open " + file.string());
  in.seekg(0, std::ios::end);
  std::string bytes(static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0, std::ios::beg);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!in) throw std::runtime_error("reference: cannot read " + file.string());
  TriangleMesh m;
  std::map<std::array<double, 3>, int> index;
  auto vertex = [&](double x, double y, double z) {
    const auto [it, added] = index.emplace(std::array<double, 3>{x, y, z}, static_cast<int>(m.vertices.size()));
    if (added) m.vertices.emplace_back(x, y, z);
    return it->second;
  };
  auto triangle = [&](int a, int b, int c) {
    const Vec3 n = (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
    if (a == b || b == c || a == c || n.squaredNorm() == 0) return;
    m.triangles.emplace_back(a, b, c);
    m.faceIds.push_back(0);
  };
  const std::string ext = file.extension().string();
  if (ext == ".off" || ext == ".OFF") {
    std::istringstream text(bytes);
    std::string magic;
    std::size_t nv = 0, nf = 0, ne = 0;
    text >> magic >> nv >> nf >> ne;
    if (magic != "OFF" || !text) throw std::runtime_error("reference: not an OFF file: " + file.string());
    std::vector<int> ids(nv);
    for (auto& id : ids) {
      double x, y, z;
      text >> x >> y >> z;
      id = vertex(x, y, z);
    }
    for (std::size_t f = 0; f < nf; ++f) {
      std::size_t k = 0;
      text >> k;
      std::vector<std::size_t> v(k);
      for (auto& i : v) text >> i;
      if (!text) throw std::runtime_error("reference: truncated OFF file: " + file.string());
      for (std::size_t i = 1; i + 1 < k; ++i) triangle(ids.at(v[0]), ids.at(v[i]), ids.at(v[i + 1]));
    }
    return m;
  }
  // Binary STL: an 80-byte header, a count, 50 bytes a triangle; anything else is ASCII.
  std::uint32_t count = 0;
  if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);
  if (bytes.size() >= 84 && bytes.size() == 84 + 50 * static_cast<std::size_t>(count)) {
    for (std::uint32_t t = 0; t < count; ++t) {
      int v[3];
      for (int k = 0; k < 3; ++k) {
        float xyz[3];
        std::memcpy(xyz, bytes.data() + 84 + 50 * static_cast<std::size_t>(t) + 12 + 12 * k, 12);
        v[k] = vertex(xyz[0], xyz[1], xyz[2]);
      }
      triangle(v[0], v[1], v[2]);
    }
    return m;
  }
  std::istringstream text(bytes);
  std::string word;
  std::vector<int> corners;
  while (text >> word)
    if (word == "vertex") {
      double x, y, z;
      text >> x >> y >> z;
      corners.push_back(vertex(x, y, z));
      if (corners.size() == 3) {
        triangle(corners[0], corners[1], corners[2]);
        corners.clear();
      }
    }
  if (m.triangles.empty()) throw std::runtime_error("reference: no triangles read from " + file.string());
  return m;
}

/// A scene of one body, the part in `file` as the reference reads it (readMesh), named after it.
inline Scene readScene(const std::filesystem::path& file) {
  Scene s;
  Body b;
  b.name = file.filename().string();
  b.mesh = readMesh(file);
  s.bodies.push_back(std::move(b));
  return s;
}

/// True when a direction 1e-5 rad from d disagrees with d about the segment (0, far) from p:
/// d is on (or within 1e-5 of) the boundary of the true cone, where a comparison means nothing.
inline bool nearBoundary(const ReferenceCaster& ref, const Vec3& p, const Vec3& d,
                         double far = std::numeric_limits<double>::infinity()) {
  const bool free = !ref.segmentHits(p, d, 0.0, far);
  const Vec3 e1 = d.unitOrthogonal(), e2 = d.cross(e1);
  for (const Vec3& n : std::array<Vec3, 4>{e1, -e1, e2, -e2})
    if (!ref.segmentHits(p, (d + 1e-5 * n).normalized(), 0.0, far) != free) return true;
  return false;
}

}  // namespace vantage::test

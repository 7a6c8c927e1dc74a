#include "vantage/Dilation.h"

#include <algorithm>
#include <bit>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <tuple>
#include <mutex>
#include <vector>

#include <boost/sort/spreadsort/integer_sort.hpp>

#include "vantage/MeshGeometry.h"
#include "vantage/Parallel.h"
#include "vantage/ProbeCheck.h"
#include "vantage/Visibility.h"

namespace vantage::dilation {
namespace {

/// A table per resolution, filled once by fill(n, table) (thread-safe; kept for the process).
template <class T, class Fill>
const std::vector<T>& perResolution(int n, const Fill& fill) {
  static std::mutex mutex;
  static std::map<int, std::vector<T>> tables;
  std::lock_guard lock(mutex);
  auto [it, fresh] = tables.try_emplace(n);
  if (fresh) fill(n, it->second);
  return it->second;
}

/// pixelChord for every pixel of an N x N face.
const std::vector<double>& chordTable(int n) {
  return perResolution<double>(n, [](int size, std::vector<double>& table) {
    table.resize(static_cast<std::size_t>(size) * static_cast<std::size_t>(size));
    for (int r = 0; r < size; ++r)
      for (int c = 0; c < size; ++c) {
        const Vec3 centre = cubemap::pixelCenter(4, r, c, size);
        double chord = 0.0;
        for (int k = 0; k < 4; ++k)
          chord = std::max(chord, (cubemap::pixelCorner(4, r, c, k, size).normalized() - centre).norm());
        table[static_cast<std::size_t>(r) * static_cast<std::size_t>(size) + static_cast<std::size_t>(c)] = chord;
      }
  });
}

/// pixelCenter for every pixel of every face of an N x N map, in bit order.
const std::vector<Vec3>& centreTable(int n) {
  return perResolution<Vec3>(n, [](int size, std::vector<Vec3>& table) {
    for (int f = 0; f < cubemap::kFaces; ++f)
      for (int r = 0; r < size; ++r)
        for (int c = 0; c < size; ++c) table.push_back(cubemap::pixelCenter(f, r, c, size));
  });
}

/// The pixels of face f that a box (relative to the point) can reach: the directions through its
/// part at w >= minW (face frame: w along the face's axis), as inclusive row and column ranges.
struct Rect {
  int r0 = 0, r1 = -1, c0 = 0, c1 = -1;
  bool empty() const { return r0 > r1 || c0 > c1; }
};

/// A signed unit axis as the index of its coordinate and its sign.
struct SignedAxis {
  int index = 0;
  double sign = 1.0;
};
SignedAxis signedAxis(const Vec3& axis) {
  const int i = std::abs(axis.x()) > 0.5 ? 0 : std::abs(axis.y()) > 0.5 ? 1 : 2;
  return {i, axis[i] > 0 ? 1.0 : -1.0};
}

Rect faceRect(int f, const Vec3& lo, const Vec3& hi, double minW, int n) {
  // The frames' axes are signed unit axes (cubemap::faceFrame): the box stays a box in face
  // coordinates, each range one coordinate's ends.
  static const auto axes = [] {
    std::array<std::array<SignedAxis, 3>, cubemap::kFaces> out;
    for (int face = 0; face < cubemap::kFaces; ++face) {
      const auto& fr = cubemap::faceFrame(face);
      out[static_cast<std::size_t>(face)] = {signedAxis(fr.axis), signedAxis(fr.sAxis), signedAxis(fr.tAxis)};
    }
    return out;
  }();
  const auto& ax = axes[static_cast<std::size_t>(f)];
  auto range = [&](const SignedAxis& a, double& from, double& to) {
    if (a.sign > 0) from = lo[a.index], to = hi[a.index];
    else from = -hi[a.index], to = -lo[a.index];
  };
  Rect out;
  double w0, w1, s0, s1, t0, t1;
  range(ax[0], w0, w1);
  w0 = std::max(w0, minW);
  if (!(w0 <= w1) || w1 <= 0) return out;
  range(ax[1], s0, s1);
  range(ax[2], t0, t1);
  // s / w over the box: extremes at corners, the smallest s over the largest w when s >= 0.
  const double sMin = s0 / (s0 >= 0 ? w1 : w0), sMax = s1 / (s1 >= 0 ? w0 : w1);
  const double tMin = t0 / (t0 >= 0 ? w1 : w0), tMax = t1 / (t1 >= 0 ? w0 : w1);
  if (sMin > 1 || sMax < -1 || tMin > 1 || tMax < -1) return out;
  // A margin keeps a pixel whose edge the box's image touches.
  const double h = 0.5 * n, margin = 1e-9 * n;
  auto index = [&](double v) { return std::clamp(static_cast<int>(std::floor((v + 1) * h)), 0, n - 1); };
  out.c0 = index(std::max(sMin, -1.0) - margin);
  out.c1 = index(std::min(sMax, 1.0) + margin);
  out.r0 = index(std::max(tMin, -1.0) - margin);
  out.r1 = index(std::min(tMax, 1.0) + margin);
  return out;
}

/// Calls fn(k) for every set bit k in [begin, end] of the words (low bit first), a word at a time;
/// fn returns true to stop. Returns whether it was stopped.
template <class Fn>
bool forEachSet(const std::vector<std::uint64_t>& words, std::size_t begin, std::size_t end, Fn&& fn) {
  for (std::size_t w = begin >> 6; w <= end >> 6; ++w) {
    std::uint64_t bits = words[w];
    if (w == begin >> 6) bits &= ~std::uint64_t{0} << (begin & 63);
    if (w == end >> 6 && (end & 63) != 63) bits &= (std::uint64_t{1} << ((end & 63) + 1)) - 1;
    while (bits) {
      const std::size_t k = (w << 6) + static_cast<std::size_t>(std::countr_zero(bits));
      if (fn(k)) return true;
      bits &= bits - 1;
    }
  }
  return false;
}

/// The bounding box of a triangle.
Box3 boxOf(const TriangleTree::Triangle& t) { return Box3(t.p0.cwiseMin(t.p1).cwiseMin(t.p2), t.p0.cwiseMax(t.p1).cwiseMax(t.p2)); }

}  // namespace

ObstacleIndex::ObstacleIndex(std::vector<TriangleTree::Triangle> triangles, const std::vector<bool>& closed, int threads)
    : tree_(std::move(triangles)), closed_(closed) {
  const auto& tris = tree_.triangles();
  const std::size_t n = tris.size();
  if (n == 0) return;
  planes_.resize(n);
  twins_.assign(3 * n, kNone);
  const std::size_t blocks = (n + 4095) / 4096;
  parallelFor(blocks, threads, Termination::never(), NullProgress::instance(), [&](std::size_t block) {
    for (std::size_t i = block * 4096; i < std::min(n, (block + 1) * 4096); ++i) {
      const auto& t = tris[i];
      const Vec3 raw = (t.p1 - t.p0).cross(t.p2 - t.p0);
      // A degenerate triangle has no side (zero normal: it and its neighbours are never one-sided).
      if (raw.squaredNorm() > 0) planes_[i] = {raw.normalized(), raw.normalized().dot(t.p0)};
    }
  });
  // Vertices by position (equal coordinates: one vertex, whatever the mesh's indices), then each
  // edge of a closed body's triangle by its two vertices: an edge that exactly two triangles of
  // the body share makes them twins; any other (a crack, a T-junction, three sheets) none.
  struct Corner {
    double x, y, z;
    std::uint32_t slot;  ///< 3 triangle + corner
  };
  std::vector<Corner> corners(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = tris[i];
    for (std::size_t c = 0; c < 3; ++c) {
      const Vec3& v = c == 0 ? t.p0 : c == 1 ? t.p1 : t.p2;
      corners[3 * i + c] = {v.x(), v.y(), v.z(), static_cast<std::uint32_t>(3 * i + c)};
    }
  }
  auto samePlace = [](const Corner& a, const Corner& b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
  std::sort(corners.begin(), corners.end(),
            [](const Corner& a, const Corner& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
  std::vector<std::uint32_t> id(3 * n);
  std::uint32_t next = 0;
  for (std::size_t k = 0; k < corners.size(); ++k) {
    if (k > 0 && !samePlace(corners[k - 1], corners[k])) ++next;
    id[corners[k].slot] = next;
  }
  corners = {};
  struct Edge {
    std::uint64_t key;  ///< the two vertex ids, smaller first
    std::uint32_t body, slot;  ///< slot: 3 triangle + edge
    bool operator<(const Edge& o) const { return std::tie(body, key, slot) < std::tie(o.body, o.key, o.slot); }
  };
  std::vector<Edge> edges;
  edges.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    if (tris[i].body >= closed.size() || !closed[tris[i].body]) continue;
    for (std::size_t e = 0; e < 3; ++e) {
      const std::uint64_t a = id[3 * i + e], b = id[3 * i + (e + 1) % 3];
      edges.push_back({std::min(a, b) << 32 | std::max(a, b), tris[i].body, static_cast<std::uint32_t>(3 * i + e)});
    }
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t k = 0; k < edges.size();) {
    std::size_t e = k + 1;
    while (e < edges.size() && edges[e].body == edges[k].body && edges[e].key == edges[k].key) ++e;
    if (e - k == 2 && edges[k].slot / 3 != edges[k + 1].slot / 3) {
      twins_[edges[k].slot] = edges[k + 1].slot / 3;
      twins_[edges[k + 1].slot] = edges[k].slot / 3;
    }
    k = e;
  }
  // A vertex whose triangles are not one fan about it (two cones meeting at their tips, a crack
  // through it) has its triangles never one-sided: the faces through it would not be those the
  // twins lead to. The fan is walked from one triangle across its edges at the vertex.
  std::vector<std::uint64_t> incidence(3 * n);  // (vertex id << 32 | triangle), sorted
  for (std::size_t k = 0; k < 3 * n; ++k) incidence[k] = std::uint64_t{id[k]} << 32 | (k / 3);
  boost::sort::spreadsort::integer_sort(incidence.begin(), incidence.end());
  unsafe_.assign(n, 0);
  auto corner = [&](std::uint32_t t, std::uint32_t v) {  // which corner of t is vertex v
    for (std::uint32_t c = 0; c < 3; ++c)
      if (id[3 * t + c] == v) return c;
    return 3u;
  };
  for (std::size_t k = 0; k < incidence.size();) {
    std::size_t e = k;
    const std::uint32_t v = static_cast<std::uint32_t>(incidence[k] >> 32);
    while (e < incidence.size() && (incidence[e] >> 32) == v) ++e;
    const std::size_t count = e - k;
    // Walk: from t, leave across the edge at v that was not the way in.
    const auto start = static_cast<std::uint32_t>(incidence[k] & 0xffffffffu);
    std::uint32_t t = start, from = kNone;
    std::size_t steps = 0;
    bool fan = true;
    do {
      const std::uint32_t c = corner(t, v);
      if (c == 3) { fan = false; break; }  // v twice in t's ids: degenerate
      // t's edges at v: slot c (v to next) and slot (c + 2) % 3 (previous to v).
      const std::uint32_t a = twins_[3 * t + c], b = twins_[3 * t + (c + 2) % 3];
      const std::uint32_t to = a != from ? a : b;
      if (to == kNone || a == b) { fan = false; break; }
      from = t;
      t = to;
      ++steps;
    } while (t != start && steps <= count);
    if (!fan || t != start || steps != count)
      for (std::size_t q = k; q < e; ++q) unsafe_[incidence[q] & 0xffffffffu] = 1;
    k = e;
  }
  // Shells of one body that may cross (their boxes meet: an insert modelled inside a part, two
  // solids exported as one mesh) have faces through a point that the twins do not show: their
  // triangles are tried whole. The shells are the twins' connected parts.
  std::vector<std::uint32_t> shell(n);
  for (std::size_t i = 0; i < n; ++i) shell[i] = static_cast<std::uint32_t>(i);
  auto root = [&](std::uint32_t i) {
    while (shell[i] != i) i = shell[i] = shell[shell[i]];
    return i;
  };
  for (std::size_t s = 0; s < twins_.size(); ++s)
    if (twins_[s] != kNone) {
      const std::uint32_t a = root(static_cast<std::uint32_t>(s / 3)), b = root(twins_[s]);
      if (a != b) shell[std::max(a, b)] = std::min(a, b);
    }
  // Each shell's box, kept at its root (a triangle of the shell, so of its body).
  std::vector<Box3> shellBox(n);
  std::vector<std::uint32_t> roots;
  for (std::size_t i = 0; i < n; ++i) {
    if (tris[i].body >= closed.size() || !closed[tris[i].body]) continue;
    const std::uint32_t r = root(static_cast<std::uint32_t>(i));
    if (shellBox[r].isEmpty()) roots.push_back(r);
    shellBox[r].extend(boxOf(tris[i]));
  }
  // Sweep along x: each shell against those whose boxes start before it ends.
  std::sort(roots.begin(), roots.end(), [&](std::uint32_t a, std::uint32_t b) { return shellBox[a].min().x() < shellBox[b].min().x(); });
  std::vector<char> crossing(n, 0);  // by root
  for (std::size_t a = 0; a < roots.size(); ++a)
    for (std::size_t b = a + 1; b < roots.size() && shellBox[roots[b]].min().x() <= shellBox[roots[a]].max().x(); ++b)
      if (tris[roots[a]].body == tris[roots[b]].body && shellBox[roots[a]].intersects(shellBox[roots[b]]))
        crossing[roots[a]] = crossing[roots[b]] = 1;
  for (std::size_t i = 0; i < n; ++i)
    if (crossing[root(static_cast<std::uint32_t>(i))]) unsafe_[i] = 1;
}

Vec3 ObstacleIndex::commonPlane(const std::vector<const TriangleTree::Triangle*>& triangles, const Vec3& point) const {
  if (triangles.empty()) return Vec3::Zero();
  Vec3 normal = Vec3::Zero();
  // Coordinates as files store them round to about 1e-16 of their size; a plane through the
  // point to a few times that.
  const double tol = 1e-12 * (point.cwiseAbs().maxCoeff() + tree_.bounds().diagonal().norm());
  for (const TriangleTree::Triangle* t : triangles) {
    if (t->body >= closed_.size() || !closed_[t->body]) return Vec3::Zero();
    const Vec3 raw = (t->p1 - t->p0).cross(t->p2 - t->p0);
    if (!(raw.squaredNorm() > 0)) return Vec3::Zero();
    const Vec3 u = raw.normalized();
    if (normal.isZero()) normal = u;
    else if (u.dot(normal) < 1 - 1e-12) return Vec3::Zero();
    for (const Vec3& v : {t->p0, t->p1, t->p2})
      if (std::abs(normal.dot(v - point)) > tol) return Vec3::Zero();
  }
  return normal;
}

ObstacleIndex::Sides ObstacleIndex::sides(const TriangleTree::Triangle& t, const Vec3& point, double radius) const {
  Sides out;
  const auto& tris = tree_.triangles();
  // (A triangle of another index has no twins here.)
  if (&t < tris.data() || &t >= tris.data() + tris.size()) return out;
  const auto i = static_cast<std::size_t>(&t - tris.data());
  if (t.body >= closed_.size() || !closed_[t.body] || unsafe_[i] || planes_[i].normal.isZero()) return out;
  // The products' rounding: the offsets are of the order of the coordinates.
  const double m = radius + 1e-12 * (point.cwiseAbs().maxCoeff() + std::abs(planes_[i].offset)) + 1e-300;
  auto height = [&](std::size_t k) { return planes_[k].normal.dot(point) - planes_[k].offset; };
  const double h = height(i);
  if (!(std::abs(h) > m)) return out;
  for (std::size_t e = 0; e < 3; ++e) {
    const std::uint32_t j = twins_[3 * i + e];
    if (j == kNone || planes_[j].normal.isZero()) return out;
    const double hj = height(j);
    if (!(std::abs(hj) > m)) out.nearTwins |= 1u << e;
    else if ((hj > 0) != (h > 0)) {
      out.anyOpposite = true;
      if (j > i) out.opposite |= 1u << e;
    }
  }
  out.beyond = true;
  return out;
}

unsigned ObstacleIndex::silhouetteEdges(const TriangleTree::Triangle& t, const Vec3& point, double radius) const {
  // A twin with the point within r of its plane is tried whole; one with the point beyond it
  // the other way shares the edge, which the earlier of the two tries.
  const Sides s = sides(t, point, radius);
  return s.beyond ? s.opposite : kWhole;
}

bool ObstacleIndex::oneSided(const TriangleTree::Triangle& t, const Vec3& point, double radius) const {
  const Sides s = sides(t, point, radius);
  return s.beyond && !s.anyOpposite && s.nearTwins == 0;
}

double pixelChord(int row, int col, int n) {
  return chordTable(n)[static_cast<std::size_t>(row) * static_cast<std::size_t>(n) + static_cast<std::size_t>(col)];
}

namespace {

/// What blockNear tries on the free pixels of its box: a triangle, or one of its edges (the
/// silhouette rule's), relative to the point; `edge`: q[0] q[1] only.
class Piece {
 public:
  Piece(const std::array<Vec3, 3>& q, bool edge, double near, double far, double radius, SamplingPolicy policy)
      : q_(q), edge_(edge), radius_(radius), policy_(policy) {
    const int corners = edge ? 2 : 3;
    double farthest = 0.0;
    lo0_ = hi0_ = q[0];
    for (int c = 0; c < corners; ++c) {
      farthest = std::max(farthest, q[c].norm());
      lo0_ = lo0_.cwiseMin(q[c]);
      hi0_ = hi0_.cwiseMax(q[c]);
    }
    reach_ = std::min(far, farthest + radius);
    // Every point of the piece is at least `gap` (its box's distance) from the point, so a point
    // t d of the segment with t < gap - r is farther than r from it: the segment from `start` on
    // decides (for every direction of a pixel alike).
    const double gap = std::sqrt(Box3(lo0_, hi0_).squaredExteriorDistance(Vec3::Zero()));
    start_ = std::max(near, gap - radius);
    // A ball about the centroid rejects most pixels of the box with one point-segment distance
    // before the full distance.
    centre_ = edge ? Vec3(0.5 * (q[0] + q[1])) : Vec3((q[0] + q[1] + q[2]) / 3.0);
    for (int c = 0; c < corners; ++c) ball_ = std::max(ball_, (q[c] - centre_).norm());
  }
  /// Whether any pixel can be blocked (the segment reaches past `start`).
  bool reachable(double near) const { return reach_ > near && reach_ > start_; }
  double start() const { return start_; }
  Vec3 lo() const { return lo0_ - Vec3::Constant(radius_); }
  Vec3 hi() const { return hi0_ + Vec3::Constant(radius_); }

  /// Whether the pixel of centre direction d and chord `chord` is blocked by this piece. Any
  /// direction u of the pixel has |t u - t d| <= t chord, so its segment's distance lies within
  /// [min_t dist(t d, P) - t chord, min_t dist(t d, P) + t chord].
  bool blocks(const Vec3& d, double pixelChord) {
    if (!ready_) prepare();
    const double k = pixelChord * 1.0001 + 1e-12;  // the rounding of the bound itself
    const double slack = reach_ * k;
    if (offPlane(d, policy_ == SamplingPolicy::Pessimistic ? k : 0.0)) return false;
    // The centroid is a point of the piece, which lies within `ball` of it: cheap bounds first.
    const double at = std::clamp(centre_.dot(d), start_, reach_);
    const double toCentre = (at * d - centre_).norm();
    if (policy_ == SamplingPolicy::Center) {
      if (toCentre < radius_) return true;
      if (toCentre - ball_ >= radius_) return false;
      return distanceTo(d) < radius_;
    }
    if (policy_ == SamplingPolicy::Pessimistic) {
      if (toCentre < radius_ || toCentre - ball_ >= radius_ + slack) return toCentre < radius_;
      const double dist = distanceTo(d);
      if (dist < radius_ || dist >= radius_ + slack) return dist < radius_;
      double width;
      const double g = along(d, -k, width);
      return g - (1 + k) * width - 1e-12 * reach_ < radius_;
    }
    // Optimistic.
    if (toCentre + k * at < radius_) return true;
    if (toCentre - ball_ >= radius_) return false;
    const double dist = distanceTo(d);
    if (dist >= radius_ || dist + slack < radius_) return dist < radius_;
    double width;
    return along(d, k, width) < radius_;
  }

 private:
  double pointDistance(const Vec3& x) const {
    return edge_ ? geometry::segmentSegmentDistance(x, x, q_[0], q_[1]) : geometry::pointTriangleDistance(x, q_[0], q_[1], q_[2]);
  }
  // min over t in [start, reach] of dist(t d, P) + s t, convex in t (the distance to a convex
  // set along a line, plus a linear term), by golden sections; `width` gets the last bracket.
  // The value returned is one the function takes, so it is >= the minimum.
  double along(const Vec3& d, double slope, double& width) const {
    auto fn = [&](double x) { return pointDistance(x * d) + slope * x; };
    constexpr double g = 0.3819660112501051;
    double a = start_, b = reach_, x1 = a + g * (b - a), x2 = b - g * (b - a);
    double f1 = fn(x1), f2 = fn(x2);
    for (int i = 0; i < 48; ++i) {
      if (f1 < f2) {
        b = x2, x2 = x1, f2 = f1, x1 = a + g * (b - a), f1 = fn(x1);
      } else {
        a = x1, x1 = x2, f1 = f2, x2 = b - g * (b - a), f2 = fn(x2);
      }
    }
    width = b - a;
    return std::min({f1, f2, fn(start_), fn(reach_)});
  }
  // A triangle lies in the slab of its plane, inside the three half-spaces through its edges
  // along its normal and inside the three through its edges and the point; an edge lies in the
  // plane through it and the point and between the planes across its ends. The piece grown by
  // r lies within r of those: a segment both of whose ends lie beyond one of them by more than
  // the radius (plus the slack a policy needs at that end) is that far from it. Most pixels of
  // a large triangle's box (the face a point lies on, a wall beside it) and of a far piece's are
  // decided so, before any distance is computed. Made on the first free pixel (most far pieces
  // find none in their box).
  void prepare() {
    ready_ = true;
    if (edge_) {
      const Vec3 c = q_[0].cross(q_[1]);
      cones_[0] = c.norm() > 0 ? Vec3(c.normalized()) : Vec3::Zero();
      const Vec3 e = q_[1] - q_[0];
      flat_ = e.squaredNorm() > 0;
      if (flat_) {
        planes_[0] = e.normalized();  // beyond q1: planes_[0] · x > offsets_[0]
        offsets_[0] = planes_[0].dot(q_[1]);
        planes_[1] = -planes_[0];     // beyond q0
        offsets_[1] = planes_[1].dot(q_[0]);
      }
      return;
    }
    const Vec3 normalRaw = (q_[1] - q_[0]).cross(q_[2] - q_[0]);
    flat_ = normalRaw.squaredNorm() > 0;
    if (flat_) {
      const Vec3 normal = normalRaw.normalized();
      planes_[0] = normal;
      offsets_[0] = normal.dot(q_[0]);
      for (std::size_t e = 0; e < 3; ++e) {
        const Vec3& a = q_[e];
        Vec3 m = (q_[(e + 1) % 3] - a).cross(normal).normalized();
        if (m.dot(q_[(e + 2) % 3] - a) > 0) m = -m;
        planes_[e + 1] = m;
        offsets_[e + 1] = m.dot(a);
      }
    }
    // The planes through the point and each edge, T on their inner side (normals outwards;
    // zero for an edge in line with the point): t (c · d) is largest at t = start where c · d < 0.
    for (std::size_t e = 0; e < 3; ++e) {
      const Vec3 c = q_[e].cross(q_[(e + 1) % 3]);
      const double len = c.norm();
      cones_[e] = len > 0 ? Vec3(c / len) : Vec3::Zero();
      if (cones_[e].dot(q_[(e + 2) % 3]) > 0) cones_[e] = -cones_[e];
    }
  }
  // `k`: the pixel's chord where every direction of it must be decided (pessimistic), else 0;
  // a direction u of the pixel has t |c · u - c · d| <= t k for a unit normal c.
  bool offPlane(const Vec3& d, double k) const {
    const double rounding = 1e-12 * reach_;  // (the products')
    const double m0 = radius_ + start_ * k + rounding, m1 = radius_ + reach_ * k + rounding;
    auto beyond = [&](std::size_t e) {
      const double cosine = planes_[e].dot(d);
      return start_ * cosine - offsets_[e] >= m0 && reach_ * cosine - offsets_[e] >= m1;
    };
    if (edge_) {
      // The plane through the point and the edge holds it: |c · t d| grows with t.
      if (std::abs(cones_[0].dot(d)) * start_ >= m0 && !cones_[0].isZero()) return true;
      return flat_ && (beyond(0) || beyond(1));
    }
    if (flat_) {
      const double h0 = start_ * planes_[0].dot(d) - offsets_[0], h1 = reach_ * planes_[0].dot(d) - offsets_[0];
      if ((h0 >= m0 && h1 >= m1) || (h0 <= -m0 && h1 <= -m1)) return true;
      for (std::size_t e = 1; e < 4; ++e)
        if (beyond(e)) return true;
    }
    for (std::size_t e = 0; e < 3; ++e)
      if (cones_[e].dot(d) * start_ >= m0) return true;
    return false;
  }
  // The distance from the segment (start d, reach d) to the piece. When the segment stays on one
  // side of a triangle's plane it meets the triangle nowhere, and the nearest points are an end
  // over its inside (at its height) or a point of an edge: if the foot of the end nearer the
  // plane lies in it, that end's height is the distance (the pixels along the face a point lies
  // on are all of this kind); else the farther end's height where its foot lies in it, or the
  // edges'.
  bool footIn(const Vec3& x, double h) const {
    const Vec3 foot = x - h * planes_[0];
    for (std::size_t e = 1; e < 4; ++e)
      if (planes_[e].dot(foot) - offsets_[e] > 0) return false;
    return true;
  }
  double distanceTo(const Vec3& d) const {
    const Vec3 a = start_ * d, b = reach_ * d;
    if (edge_) return geometry::segmentSegmentDistance(a, b, q_[0], q_[1]);
    if (flat_) {
      const double h0 = planes_[0].dot(a) - offsets_[0], h1 = planes_[0].dot(b) - offsets_[0];
      if ((h0 > 0 && h1 > 0) || (h0 < 0 && h1 < 0)) {
        const bool first = std::abs(h0) <= std::abs(h1);
        if (first ? footIn(a, h0) : footIn(b, h1)) return std::abs(first ? h0 : h1);
        const double overInside = (first ? footIn(b, h1) : footIn(a, h0)) ? std::abs(first ? h1 : h0)
                                                                           : std::numeric_limits<double>::infinity();
        return std::min({overInside, geometry::segmentSegmentDistance(a, b, q_[0], q_[1]),
                         geometry::segmentSegmentDistance(a, b, q_[1], q_[2]), geometry::segmentSegmentDistance(a, b, q_[2], q_[0])});
      }
    }
    return segmentTriangleDistance(a, b, q_[0], q_[1], q_[2]);
  }

  std::array<Vec3, 3> q_;
  bool edge_;
  double radius_;
  SamplingPolicy policy_;
  Vec3 lo0_, hi0_, centre_;
  double reach_ = 0.0, start_ = 0.0, ball_ = 0.0;
  bool flat_ = false, ready_ = false;
  std::array<Vec3, 4> planes_;      // unit normals: a triangle's (either side), then its edges', outwards
  std::array<double, 4> offsets_{};  // planes_[i] · x <= offsets_[i] for x in T (the first: |·|)
  std::array<Vec3, 3> cones_;
};

/// blockNear over `tree`; `rules` (whose tree it is), when given, lets the silhouette and plane
/// rules leave triangles out.
void blockNearIn(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
                 const TriangleTree& tree, const ObstacleIndex* rules) {
  if (!(radius > 0) || tree.empty() || free.none()) return;
  std::size_t freeLeft = free.count();  // kept as pixels are cleared
  const int n = free.resolution();
  const std::vector<double>& chord = chordTable(n);
  const std::vector<Vec3>& centres = centreTable(n);
  std::vector<std::size_t> blockedNow;
  // A point of the segment at distance t lies at w >= t / sqrt(3) in the frame of the face its
  // direction belongs to; nothing nearer the face plane than that can matter.
  const double minW = 0.577 * near;
  const Vec3 grow = Vec3::Constant(radius);
  auto anyFree = [&](const Vec3& lo, const Vec3& hi) {
    for (int f = 0; f < cubemap::kFaces; ++f) {
      const Rect r = faceRect(f, lo, hi, minW, n);
      if (r.empty()) continue;
      for (int row = r.r0; row <= r.r1; ++row)
        if (forEachSet(free.words(), cubemap::bitIndex(f, row, r.c0, n), cubemap::bitIndex(f, row, r.c1, n),
                       [](std::size_t) { return true; }))
          return true;
    }
    return false;
  };
  // Clears the free pixels of its box that one piece blocks; true when none is left.
  auto tryPiece = [&](Piece& piece) {
    if (!piece.reachable(near)) return false;
    const Vec3 lo = piece.lo(), hi = piece.hi();
    for (int f = 0; f < cubemap::kFaces; ++f) {
      const Rect r = faceRect(f, lo, hi, std::max(minW, 0.577 * piece.start()), n);
      if (r.empty()) continue;
      const std::size_t faceBase = cubemap::bitIndex(f, 0, 0, n);
      for (int row = r.r0; row <= r.r1; ++row) {
        // The free pixels of the row's span, a word at a time (cleared after the scan).
        blockedNow.clear();
        forEachSet(free.words(), cubemap::bitIndex(f, row, r.c0, n), cubemap::bitIndex(f, row, r.c1, n), [&](std::size_t k) {
          if (piece.blocks(centres[k], chord[k - faceBase])) blockedNow.push_back(k);
          return false;
        });
        for (std::size_t k : blockedNow) free.set(k, false);
        freeLeft -= blockedNow.size();
      }
    }
    return freeLeft == 0;
  };
  auto visit = [&](const TriangleTree::Triangle& t) {
    Piece piece({t.p0 - point, t.p1 - point, t.p2 - point}, false, near, far, radius, policy);
    return tryPiece(piece);
  };
  // Two walks: first the triangles near the point (within near + 2r: the face it lies on, its
  // neighbours), which block the widest bands, then the rest; a pixel blocked already is not
  // tried again, and the union does not depend on the order.
  const double close = near + 2 * radius;
  std::vector<const TriangleTree::Triangle*> first;
  std::vector<std::pair<double, const TriangleTree::Triangle*>> firstByDistance;
  auto enter = [&](const Box3& box, bool closeOnly) {
    const Vec3 lo = box.min() - point - grow, hi = box.max() - point + grow;
    // Out of the shell the segment sweeps: farther than far (plus the radius) or wholly
    // within near (less the radius, by the farthest corner).
    const Box3 rel(lo, hi);
    const double exterior = rel.squaredExteriorDistance(Vec3::Zero());
    if (exterior >= far * far) return false;
    if (closeOnly && exterior > close * close) return false;
    const Vec3 farthest = lo.cwiseAbs().cwiseMax(hi.cwiseAbs());
    if (farthest.norm() <= near) return false;
    return anyFree(lo, hi);
  };
  // Every triangle within `close` (not only those with free pixels: the plane rule below needs
  // them all).
  tree.walk(
      [&](const Box3& box) {
        const Box3 rel(box.min() - point - grow, box.max() - point + grow);
        const double exterior = rel.squaredExteriorDistance(Vec3::Zero());
        return exterior < far * far && exterior <= close * close;
      },
      [&](const TriangleTree::Triangle& t) {
        const double d = geometry::pointTriangleDistance(point, t.p0, t.p1, t.p2);
        if (d <= close) firstByDistance.push_back({d, &t});
        return false;
      });
  // The nearest first (the faces through the point block the widest bands); ties in the
  // walk's order.
  std::stable_sort(firstByDistance.begin(), firstByDistance.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [d, t] : firstByDistance) first.push_back(t);
  // Plane rule: when every triangle within `close` lies in one plane through the point, with one
  // outward normal, and bounds a solid, the surface there is the whole disc of radius `close`
  // about the point (an edge of it inside the ball would carry another triangle, within
  // `close`), so a direction u at elevation θ above it has its segment nearest the disc at the
  // near end, near sin θ away, and one below it starts inside the solid: the pixels blocked
  // are those with n · u < r / near, for every direction of the pixel (optimistic) or some
  // (pessimistic). The near triangles block exactly those, so they are not tried one by one.
  const Vec3 planeNormal = rules ? rules->commonPlane(first, point) : Vec3::Zero();
  if (!planeNormal.isZero()) {
    const double limit = radius / near;
    blockedNow.clear();
    forEachSet(free.words(), 0, free.size() - 1, [&](std::size_t k) {
      const std::size_t inFace = k % (static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
      const double c = policy == SamplingPolicy::Center ? 0.0 : chord[inFace] * 1.0001 + 1e-12;
      const double up = planeNormal.dot(centres[k]);
      if (policy == SamplingPolicy::Optimistic ? up + c < limit : up - (policy == SamplingPolicy::Pessimistic ? c : 0.0) < limit)
        blockedNow.push_back(k);
      return false;
    });
    for (std::size_t k : blockedNow) free.set(k, false);
    freeLeft -= blockedNow.size();
  } else {
    for (const TriangleTree::Triangle* t : first) {
      if (enter(boxOf(*t), true) && visit(*t)) break;
    }
  }
  std::sort(first.begin(), first.end());
  if (freeLeft == 0) return;
  // The silhouette rule (Dilation.h): with the near triangles tried, a triangle that lies
  // within far - r and has the point on one side of its plane by more than r is tried only on
  // the edges ObstacleIndex::silhouetteEdges names (none: not at all).
  const bool silhouettes = rules && policy != SamplingPolicy::Optimistic;
  auto edgesOf = [&](const TriangleTree::Triangle& t) {
    if (!silhouettes) return ObstacleIndex::kWhole;
    if (std::isfinite(far)) {
      const double farthest = std::sqrt(std::max({(t.p0 - point).squaredNorm(), (t.p1 - point).squaredNorm(), (t.p2 - point).squaredNorm()}));
      if (!(farthest + radius < far)) return ObstacleIndex::kWhole;
    }
    // A pessimistic pixel is blocked where some direction of it may come within r of a piece,
    // which an edge bounds more tightly than its triangle: trying edges alone would still be
    // sound, but would not give the bare tree's cone. There only triangles whose twins all face
    // the same way are left out.
    if (policy == SamplingPolicy::Pessimistic) return rules->oneSided(t, point, radius) ? 0u : ObstacleIndex::kWhole;
    return rules->silhouetteEdges(t, point, radius);
  };
  tree.walk([&](const Box3& box) { return enter(box, false); },
            [&](const TriangleTree::Triangle& t) {
              if (std::binary_search(first.begin(), first.end(), &t)) return false;
              const unsigned edges = edgesOf(t);
              if (edges == ObstacleIndex::kWhole) return visit(t);
              const std::array<Vec3, 3> q{t.p0 - point, t.p1 - point, t.p2 - point};
              for (std::size_t e = 0; e < 3; ++e) {
                if (!(edges >> e & 1u)) continue;
                Piece piece({q[e], q[(e + 1) % 3], Vec3::Zero()}, true, near, far, radius, policy);
                if (tryPiece(piece)) return true;
              }
              return false;
            });
}

}  // namespace

void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const ObstacleIndex& obstacles) {
  blockNearIn(free, point, near, far, radius, policy, obstacles.tree(), &obstacles);
}

void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const TriangleTree& tree) {
  blockNearIn(free, point, near, far, radius, policy, tree, nullptr);
}

}  // namespace vantage::dilation

#include "vantage/Dilation.h"

#include <algorithm>
#include <bit>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <mutex>
#include <vector>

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

Rect faceRect(int f, const Vec3& lo, const Vec3& hi, double minW, int n) {
  const auto& fr = cubemap::faceFrame(f);
  // The frame's axes are signed unit axes: the box stays a box in face coordinates.
  auto range = [&](const Vec3& axis, double& a, double& b) {
    const double x = axis.dot(lo), y = axis.dot(hi);
    // For a signed unit axis only one coordinate counts; lo and hi give its two ends.
    a = std::min(x, y);
    b = std::max(x, y);
  };
  Rect out;
  double w0, w1, s0, s1, t0, t1;
  range(fr.axis, w0, w1);
  w0 = std::max(w0, minW);
  if (!(w0 <= w1) || w1 <= 0) return out;
  range(fr.sAxis, s0, s1);
  range(fr.tAxis, t0, t1);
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
  if (tris.empty()) return;
  // Boxes that meet within this much share a point as far as the star is concerned.
  const double tol = 1e-9 * tree_.bounds().diagonal().norm();
  const Vec3 grow = Vec3::Constant(tol);
  // Each block of triangles finds its stars on its own (a tree walk per triangle: 5 s for a
  // million triangles on one core), then the blocks are joined in order.
  const std::size_t n = tris.size(), blocks = std::min<std::size_t>(n, 256);
  std::vector<std::vector<Plane>> planes(blocks);
  std::vector<std::uint32_t> count(n, 0);
  parallelFor(blocks, threads, Termination::never(), NullProgress::instance(), [&](std::size_t block) {
    std::vector<Plane> star;
    for (std::size_t i = block * n / blocks; i < (block + 1) * n / blocks; ++i) {
      const auto& t = tris[i];
      if (t.body >= closed.size() || !closed[t.body]) continue;
      const Box3 box(boxOf(t).min() - grow, boxOf(t).max() + grow);
      star.clear();
      bool keep = true;
      tree_.walk([&](const Box3& b) { return keep && b.intersects(box); },
                 [&](const TriangleTree::Triangle& o) {
                   if (o.body != t.body || !boxOf(o).intersects(box)) return false;
                   const Vec3 nv = (o.p1 - o.p0).cross(o.p2 - o.p0);
                   // A degenerate member has no side (the rule then cannot be used for t).
                   if (!(nv.squaredNorm() > 0) || star.size() == kMaxStar) return !(keep = false);
                   const Vec3 u = nv.normalized();
                   star.push_back({u, u.dot(o.p0)});
                   return false;
                 });
      if (!keep || star.empty()) continue;
      planes[block].insert(planes[block].end(), star.begin(), star.end());
      count[i] = static_cast<std::uint32_t>(star.size());
    }
  });
  std::size_t total = 0;
  for (const auto& p : planes) total += p.size();
  planes_.reserve(total);
  for (auto& p : planes) planes_.insert(planes_.end(), p.begin(), p.end());
  starBegin_.resize(n + 1);
  starBegin_[0] = 0;
  for (std::size_t i = 0; i < n; ++i) starBegin_[i + 1] = starBegin_[i] + count[i];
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

bool ObstacleIndex::oneSided(const TriangleTree::Triangle& t, const Vec3& point, double radius) const {
  const auto& tris = tree_.triangles();
  // (A triangle of another index has no star here.)
  if (starBegin_.empty() || &t < tris.data() || &t >= tris.data() + tris.size()) return false;
  const auto i = static_cast<std::size_t>(&t - tris.data());
  const std::uint32_t b = starBegin_[i], e = starBegin_[i + 1];
  if (b == e) return false;
  // The products' rounding: the offsets are of the order of the coordinates.
  const double m = radius + 1e-12 * (point.cwiseAbs().maxCoeff() + std::abs(planes_[b].offset)) + 1e-300;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::uint32_t k = b; k < e; ++k) {
    const double o = planes_[k].offset - planes_[k].normal.dot(point);
    lo = std::min(lo, o);
    hi = std::max(hi, o);
    if (lo <= m && hi >= -m) return false;
  }
  return lo > m || hi < -m;
}

double pixelChord(int row, int col, int n) {
  return chordTable(n)[static_cast<std::size_t>(row) * static_cast<std::size_t>(n) + static_cast<std::size_t>(col)];
}

namespace {

/// blockNear over `tree`; `rules` (whose tree it is), when given, lets the silhouette and plane
/// rules leave triangles out.
void blockNearIn(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
                 const TriangleTree& tree, const ObstacleIndex* rules) {
  if (!(radius > 0) || tree.empty() || free.none()) return;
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
  // Clears the free pixels of its box that one triangle blocks; true when none is left.
  auto visit = [&](const TriangleTree::Triangle& t) {
    const Vec3 q0 = t.p0 - point, q1 = t.p1 - point, q2 = t.p2 - point;
    const double reach = std::min(far, std::max({q0.norm(), q1.norm(), q2.norm()}) + radius);
    if (reach <= near) return false;
    const Vec3 lo0 = q0.cwiseMin(q1).cwiseMin(q2), hi0 = q0.cwiseMax(q1).cwiseMax(q2);
    const Vec3 lo = lo0 - grow, hi = hi0 + grow;
    // Every point of T is at least `gap` (its box's distance) from the point, so a point t d of
    // the segment with t < gap - r is farther than r from T: the segment from `start` on
    // decides (for every direction of a pixel alike), and its directions are those of points
    // at w >= start / sqrt(3) in their face's frame.
    const double gap = std::sqrt(Box3(lo0, hi0).squaredExteriorDistance(Vec3::Zero()));
    const double start = std::max(near, gap - radius);
    if (reach <= start) return false;
    // A ball around the triangle (about its centroid) rejects most pixels of its box with
    // one point-segment distance before the full segment-triangle distance.
    const Vec3 centre = (q0 + q1 + q2) / 3.0;
    const double ball = std::sqrt(std::max({(q0 - centre).squaredNorm(), (q1 - centre).squaredNorm(), (q2 - centre).squaredNorm()}));
    // min over t in [near, reach] of dist(t d, T) + s t, convex in t (the distance to a convex
    // set along a line, plus a linear term), by golden sections; `width` gets the last
    // bracket. The value returned is one the function takes, so it is >= the minimum.
    auto along = [&](const Vec3& d, double slope, double& width) {
      auto fn = [&](double x) { return geometry::pointTriangleDistance(x * d, q0, q1, q2) + slope * x; };
      constexpr double g = 0.3819660112501051;
      double a = start, b = reach, x1 = a + g * (b - a), x2 = b - g * (b - a);
      double f1 = fn(x1), f2 = fn(x2);
      for (int i = 0; i < 48; ++i) {
        if (f1 < f2) {
          b = x2, x2 = x1, f2 = f1, x1 = a + g * (b - a), f1 = fn(x1);
        } else {
          a = x1, x1 = x2, f1 = f2, x2 = b - g * (b - a), f2 = fn(x2);
        }
      }
      width = b - a;
      return std::min({f1, f2, fn(start), fn(reach)});
    };
    // T lies in the slab of its plane, inside the three half-spaces through its edges along its
    // normal and inside the three through its edges and the point, so T grown by r lies within
    // r of those: a segment both of whose ends lie beyond one of them by more than the radius
    // (plus the slack a policy needs at that end) is that far from T. Most pixels of a large
    // triangle's box (the face a point lies on, a wall beside it) and of a far triangle's are
    // decided so, before any distance is computed.
    // Made on the first free pixel (most far triangles find none in their box).
    bool flat = false, ready = false;
    std::array<Vec3, 4> planes;      // unit normals: T's (either side), then its edges', outwards
    std::array<double, 4> offsets{};  // planes[i] · x <= offsets[i] for x in T (the first: |·|)
    // The planes through the point and each edge, T on their inner side (normals outwards;
    // zero for an edge in line with the point): t (c · d) is largest at t = start where c · d < 0.
    std::array<Vec3, 3> cones;
    auto prepare = [&] {
      ready = true;
      const std::array<Vec3, 3> q{q0, q1, q2};
      const Vec3 normalRaw = (q1 - q0).cross(q2 - q0);
      flat = normalRaw.squaredNorm() > 0;
      if (flat) {
        const Vec3 normal = normalRaw.normalized();
        planes[0] = normal;
        offsets[0] = normal.dot(q0);
        for (std::size_t e = 0; e < 3; ++e) {
          const Vec3& a = q[e];
          Vec3 m = (q[(e + 1) % 3] - a).cross(normal).normalized();
          if (m.dot(q[(e + 2) % 3] - a) > 0) m = -m;
          planes[e + 1] = m;
          offsets[e + 1] = m.dot(a);
        }
      }
      for (std::size_t e = 0; e < 3; ++e) {
        const Vec3 c = q[e].cross(q[(e + 1) % 3]);
        const double len = c.norm();
        cones[e] = len > 0 ? Vec3(c / len) : Vec3::Zero();
        if (cones[e].dot(q[(e + 2) % 3]) > 0) cones[e] = -cones[e];
      }
    };
    // `k`: the pixel's chord where every direction of it must be decided (pessimistic), else 0;
    // a direction u of the pixel has t |c · u - c · d| <= t k for a unit normal c.
    auto offPlane = [&](const Vec3& d, double k) {
      const double rounding = 1e-12 * reach;  // (the products')
      const double m0 = radius + start * k + rounding, m1 = radius + reach * k + rounding;
      if (flat) {
        const double h0 = start * planes[0].dot(d) - offsets[0], h1 = reach * planes[0].dot(d) - offsets[0];
        if ((h0 >= m0 && h1 >= m1) || (h0 <= -m0 && h1 <= -m1)) return true;
        for (std::size_t e = 1; e < 4; ++e) {
          const double cosine = planes[e].dot(d);
          if (start * cosine - offsets[e] >= m0 && reach * cosine - offsets[e] >= m1) return true;
        }
      }
      for (std::size_t e = 0; e < 3; ++e)
        if (cones[e].dot(d) * start >= m0) return true;
      return false;
    };
    // The distance from the segment (start d, reach d) to T. When the segment stays on one side
    // of T's plane it meets T nowhere, and the nearest points are an end over T's inside (at
    // its height) or a point of an edge: if the foot of the end nearer the plane lies in T,
    // that end's height is the distance (the pixels along the face a point lies on are all of
    // this kind); else the farther end's height where its foot lies in T, or the edges'.
    auto footIn = [&](const Vec3& x, double h) {
      const Vec3 foot = x - h * planes[0];
      for (std::size_t e = 1; e < 4; ++e)
        if (planes[e].dot(foot) - offsets[e] > 0) return false;
      return true;
    };
    auto distanceTo = [&](const Vec3& d) {
      const Vec3 a = start * d, b = reach * d;
      if (flat) {
        const double h0 = planes[0].dot(a) - offsets[0], h1 = planes[0].dot(b) - offsets[0];
        if ((h0 > 0 && h1 > 0) || (h0 < 0 && h1 < 0)) {
          const bool first = std::abs(h0) <= std::abs(h1);
          if (first ? footIn(a, h0) : footIn(b, h1)) return std::abs(first ? h0 : h1);
          const double overInside = (first ? footIn(b, h1) : footIn(a, h0)) ? std::abs(first ? h1 : h0)
                                                                             : std::numeric_limits<double>::infinity();
          return std::min({overInside, geometry::segmentSegmentDistance(a, b, q0, q1), geometry::segmentSegmentDistance(a, b, q1, q2),
                           geometry::segmentSegmentDistance(a, b, q2, q0)});
        }
      }
      return segmentTriangleDistance(a, b, q0, q1, q2);
    };
    // Whether the pixel of centre direction d and chord `chord` is blocked by this triangle.
    // Any direction u of the pixel has |t u - t d| <= t chord, so its segment's distance to
    // T lies within [min_t dist(t d, T) - t chord, min_t dist(t d, T) + t chord].
    auto blocks = [&](const Vec3& d, double pixelChord) {
      const double k = pixelChord * 1.0001 + 1e-12;  // the rounding of the bound itself
      const double slack = reach * k;
      if (offPlane(d, policy == SamplingPolicy::Pessimistic ? k : 0.0)) return false;
      // The centroid is a point of T, and T lies within `ball` of it: cheap bounds first.
      const double at = std::clamp(centre.dot(d), start, reach);
      const double toCentre = (at * d - centre).norm();
      if (policy == SamplingPolicy::Center) {
        if (toCentre < radius) return true;
        if (toCentre - ball >= radius) return false;
        return distanceTo(d) < radius;
      }
      if (policy == SamplingPolicy::Pessimistic) {
        if (toCentre < radius || toCentre - ball >= radius + slack) return toCentre < radius;
        const double dist = distanceTo(d);
        if (dist < radius || dist >= radius + slack) return dist < radius;
        double width;
        const double g = along(d, -k, width);
        return g - (1 + k) * width - 1e-12 * reach < radius;
      }
      // Optimistic.
      if (toCentre + k * at < radius) return true;
      if (toCentre - ball >= radius) return false;
      const double dist = distanceTo(d);
      if (dist >= radius || dist + slack < radius) return dist < radius;
      double width;
      return along(d, k, width) < radius;
    };
    for (int f = 0; f < cubemap::kFaces; ++f) {
      const Rect r = faceRect(f, lo, hi, std::max(minW, 0.577 * start), n);
      if (r.empty()) continue;
      for (int row = r.r0; row <= r.r1; ++row) {
        // The free pixels of the row's span, a word at a time (cleared after the scan).
        blockedNow.clear();
        forEachSet(free.words(), cubemap::bitIndex(f, row, r.c0, n), cubemap::bitIndex(f, row, r.c1, n), [&](std::size_t k) {
          const std::size_t inFace = k % (static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
          if (!ready) prepare();
          if (blocks(centres[k], chord[inFace])) blockedNow.push_back(k);
          return false;
        });
        for (std::size_t k : blockedNow) free.set(k, false);
      }
    }
    return free.none();
  };
  // Two walks: first the triangles near the point (within near + 2r: the face it lies on, its
  // neighbours), which block the widest bands, then the rest; a pixel blocked already is not
  // tried again, and the union does not depend on the order.
  const double close = near + 2 * radius;
  std::vector<const TriangleTree::Triangle*> first;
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
        if (geometry::pointTriangleDistance(point, t.p0, t.p1, t.p2) <= close) first.push_back(&t);
        return false;
      });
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
  } else {
    for (const TriangleTree::Triangle* t : first) {
      if (enter(boxOf(*t), true) && visit(*t)) break;
    }
  }
  std::sort(first.begin(), first.end());
  if (free.none()) return;
  // The silhouette rule (Dilation.h): with the near triangles tried, a triangle whose star has
  // the point on one side by more than r, and which lies within far - r, is not tried.
  const bool silhouettes = rules && policy != SamplingPolicy::Optimistic;
  auto skip = [&](const TriangleTree::Triangle& t) {
    if (!silhouettes || !rules->oneSided(t, point, radius)) return false;
    if (!std::isfinite(far)) return true;
    const double farthest = std::sqrt(std::max({(t.p0 - point).squaredNorm(), (t.p1 - point).squaredNorm(), (t.p2 - point).squaredNorm()}));
    return farthest + radius < far;
  };
  tree.walk([&](const Box3& box) { return enter(box, false); },
            [&](const TriangleTree::Triangle& t) { return !std::binary_search(first.begin(), first.end(), &t) && !skip(t) && visit(t); });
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

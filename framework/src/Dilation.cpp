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
  range(fr.sAxis, s0, s1);
  range(fr.tAxis, t0, t1);
  w0 = std::max(w0, minW);
  if (!(w0 <= w1) || w1 <= 0) return out;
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

}  // namespace

double pixelChord(int row, int col, int n) {
  return chordTable(n)[static_cast<std::size_t>(row) * static_cast<std::size_t>(n) + static_cast<std::size_t>(col)];
}

void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const TriangleTree& tree) {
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
    const Vec3 lo = q0.cwiseMin(q1).cwiseMin(q2) - grow, hi = q0.cwiseMax(q1).cwiseMax(q2) + grow;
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
      double a = near, b = reach, x1 = a + g * (b - a), x2 = b - g * (b - a);
      double f1 = fn(x1), f2 = fn(x2);
      for (int i = 0; i < 48; ++i) {
        if (f1 < f2) {
          b = x2, x2 = x1, f2 = f1, x1 = a + g * (b - a), f1 = fn(x1);
        } else {
          a = x1, x1 = x2, f1 = f2, x2 = b - g * (b - a), f2 = fn(x2);
        }
      }
      width = b - a;
      return std::min({f1, f2, fn(near), fn(reach)});
    };
    // T lies in the slab of its plane and inside the three half-spaces through its edges
    // along its normal, so T grown by r lies within r of those: a segment both of whose ends
    // lie beyond one of them by more than the radius (plus the slack a policy needs) is that
    // far from T. Most pixels of a large triangle's box (the face a point lies on, a wall
    // beside it) are decided so, before any distance is computed.
    const Vec3 normalRaw = (q1 - q0).cross(q2 - q0);
    const bool flat = normalRaw.squaredNorm() > 0;
    std::array<Vec3, 4> planes;      // unit normals: T's (either side), then its edges', outwards
    std::array<double, 4> offsets{};  // planes[i] · x <= offsets[i] for x in T (the first: |·|)
    if (flat) {
      const Vec3 normal = normalRaw.normalized();
      planes[0] = normal;
      offsets[0] = normal.dot(q0);
      const std::array<Vec3, 3> q{q0, q1, q2};
      for (int e = 0; e < 3; ++e) {
        const Vec3& a = q[static_cast<std::size_t>(e)];
        const Vec3& b = q[static_cast<std::size_t>((e + 1) % 3)];
        Vec3 m = (b - a).cross(normal).normalized();
        if (m.dot(q[static_cast<std::size_t>((e + 2) % 3)] - a) > 0) m = -m;
        planes[static_cast<std::size_t>(e + 1)] = m;
        offsets[static_cast<std::size_t>(e + 1)] = m.dot(a);
      }
    }
    auto offPlane = [&](const Vec3& d, double margin) {
      if (!flat) return false;
      const double m = radius + margin + 1e-12 * reach;  // (and the rounding of the products)
      const double h0 = near * planes[0].dot(d) - offsets[0], h1 = reach * planes[0].dot(d) - offsets[0];
      if ((h0 >= m && h1 >= m) || (h0 <= -m && h1 <= -m)) return true;
      for (std::size_t e = 1; e < 4; ++e) {
        const double cosine = planes[e].dot(d);
        if (near * cosine - offsets[e] >= m && reach * cosine - offsets[e] >= m) return true;
      }
      return false;
    };
    // The distance from the segment (near d, reach d) to T. When the segment stays on one side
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
      const Vec3 a = near * d, b = reach * d;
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
      if (offPlane(d, policy == SamplingPolicy::Pessimistic ? slack : 0.0)) return false;
      // The centroid is a point of T, and T lies within `ball` of it: cheap bounds first.
      const double at = std::clamp(centre.dot(d), near, reach);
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
      const Rect r = faceRect(f, lo, hi, minW, n);
      if (r.empty()) continue;
      for (int row = r.r0; row <= r.r1; ++row) {
        // The free pixels of the row's span, a word at a time (cleared after the scan).
        blockedNow.clear();
        forEachSet(free.words(), cubemap::bitIndex(f, row, r.c0, n), cubemap::bitIndex(f, row, r.c1, n), [&](std::size_t k) {
          const std::size_t inFace = k % (static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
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
  tree.walk([&](const Box3& box) { return enter(box, true); },
            [&](const TriangleTree::Triangle& t) {
              if (geometry::pointTriangleDistance(point, t.p0, t.p1, t.p2) > close) return false;
              first.push_back(&t);
              return visit(t);
            });
  std::sort(first.begin(), first.end());
  if (free.none()) return;
  tree.walk([&](const Box3& box) { return enter(box, false); },
            [&](const TriangleTree::Triangle& t) { return !std::binary_search(first.begin(), first.end(), &t) && visit(t); });
}

}  // namespace vantage::dilation

#include "vantage/Dilation.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <vector>

#include "vantage/MeshGeometry.h"
#include "vantage/ProbeCheck.h"
#include "vantage/Visibility.h"

namespace vantage::dilation {
namespace {

/// pixelChord for every pixel of an N x N face, computed once per resolution.
const std::vector<double>& chordTable(int n) {
  static std::mutex mutex;
  static std::map<int, std::vector<double>> tables;
  std::lock_guard lock(mutex);
  auto [it, fresh] = tables.try_emplace(n);
  if (fresh) {
    it->second.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const Vec3 centre = cubemap::pixelCenter(4, r, c, n);
        double chord = 0.0;
        for (int k = 0; k < 4; ++k)
          chord = std::max(chord, (cubemap::pixelCorner(4, r, c, k, n).normalized() - centre).norm());
        it->second[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + static_cast<std::size_t>(c)] = chord;
      }
  }
  return it->second;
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

}  // namespace

double pixelChord(int row, int col, int n) {
  return chordTable(n)[static_cast<std::size_t>(row) * static_cast<std::size_t>(n) + static_cast<std::size_t>(col)];
}

void blockNear(CubeBitmap& free, const Vec3& point, double near, double far, double radius, SamplingPolicy policy,
               const TriangleTree& tree) {
  if (!(radius > 0) || tree.empty() || free.none()) return;
  const int n = free.resolution();
  const std::vector<double>& chord = chordTable(n);
  // A point of the segment at distance t lies at w >= t / sqrt(3) in the frame of the face its
  // direction belongs to; nothing nearer the face plane than that can matter.
  const double minW = 0.577 * near;
  const Vec3 grow = Vec3::Constant(radius);
  auto anyFree = [&](const Vec3& lo, const Vec3& hi) {
    for (int f = 0; f < cubemap::kFaces; ++f) {
      const Rect r = faceRect(f, lo, hi, minW, n);
      if (r.empty()) continue;
      for (int row = r.r0; row <= r.r1; ++row)
        for (int col = r.c0; col <= r.c1; ++col)
          if (free.test(f, row, col)) return true;
    }
    return false;
  };
  tree.walk(
      [&](const Box3& box) {
        const Vec3 lo = box.min() - point - grow, hi = box.max() - point + grow;
        // Out of the shell the segment sweeps: farther than far (plus the radius) or wholly
        // within near (less the radius, by the farthest corner).
        const Box3 rel(lo, hi);
        if (rel.squaredExteriorDistance(Vec3::Zero()) >= far * far) return false;
        const Vec3 farthest = lo.cwiseAbs().cwiseMax(hi.cwiseAbs());
        if (farthest.norm() <= near) return false;
        return anyFree(lo, hi);
      },
      [&](const TriangleTree::Triangle& t) {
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
        // Whether the pixel of centre direction d and chord `chord` is blocked by this triangle.
        // Any direction u of the pixel has |t u - t d| <= t chord, so its segment's distance to
        // T lies within [min_t dist(t d, T) - t chord, min_t dist(t d, T) + t chord].
        auto blocks = [&](const Vec3& d, double pixelChord) {
          const double k = pixelChord * 1.0001 + 1e-12;  // the rounding of the bound itself
          const double slack = reach * k;
          // The centroid is a point of T, and T lies within `ball` of it: cheap bounds first.
          const double at = std::clamp(centre.dot(d), near, reach);
          const double toCentre = (at * d - centre).norm();
          if (policy == SamplingPolicy::Center) {
            if (toCentre < radius) return true;
            if (toCentre - ball >= radius) return false;
            return segmentTriangleDistance(near * d, reach * d, q0, q1, q2) < radius;
          }
          if (policy == SamplingPolicy::Pessimistic) {
            if (toCentre < radius || toCentre - ball >= radius + slack) return toCentre < radius;
            const double dist = segmentTriangleDistance(near * d, reach * d, q0, q1, q2);
            if (dist < radius || dist >= radius + slack) return dist < radius;
            double width;
            const double g = along(d, -k, width);
            return g - (1 + k) * width - 1e-12 * reach < radius;
          }
          // Optimistic.
          if (toCentre + k * at < radius) return true;
          if (toCentre - ball >= radius) return false;
          const double dist = segmentTriangleDistance(near * d, reach * d, q0, q1, q2);
          if (dist >= radius || dist + slack < radius) return dist < radius;
          double width;
          return along(d, k, width) < radius;
        };
        for (int f = 0; f < cubemap::kFaces; ++f) {
          const Rect r = faceRect(f, lo, hi, minW, n);
          if (r.empty()) continue;
          for (int row = r.r0; row <= r.r1; ++row)
            for (int col = r.c0; col <= r.c1; ++col) {
              if (!free.test(f, row, col)) continue;
              const Vec3 d = cubemap::pixelCenter(f, row, col, n);
              if (blocks(d, chord[static_cast<std::size_t>(row) * static_cast<std::size_t>(n) + static_cast<std::size_t>(col)]))
                free.set(f, row, col, false);
            }
        }
        return free.none();
      });
}

}  // namespace vantage::dilation

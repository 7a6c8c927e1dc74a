#pragma once
// The raster backend's clipping and scan conversion: polygons in a face's plane (P2), their
// x-ranges over a band of rows (bandRange, innerRange), the faces' frames as coordinate picks,
// and the columns of a row inside three edge lines (RowBounds). Inline: the drawing loops use
// them per row.
#include <algorithm>
#include <array>
#include <limits>

#include "vantage/CubeMap.h"

namespace vantage::plugins::raster {

struct P2 {
  double x, y;
};

/// floor and ceil of values well inside the int range, without a library call (baseline x86-64
/// has no rounding instruction).
inline int floorInt(double x) {
  const int i = static_cast<int>(x);
  return i - (x < i);
}
inline int ceilInt(double x) {
  const int i = static_cast<int>(x);
  return i + (x > i);
}

/// The x-range of a convex polygon over the band y in [y0, y1] (y0 == y1: one line).
inline bool bandRange(const P2* poly, int count, double y0, double y1, double& xmin, double& xmax) {
  xmin = std::numeric_limits<double>::infinity();
  xmax = -xmin;
  for (int i = 0; i < count; ++i) {
    const P2& p = poly[i];
    const P2& q = poly[i + 1 == count ? 0 : i + 1];
    if (p.y >= y0 && p.y <= y1) {
      xmin = std::min(xmin, p.x);
      xmax = std::max(xmax, p.x);
    }
    const double lo = std::min(p.y, q.y), hi = std::max(p.y, q.y);
    if (lo == hi) continue;
    for (double y : {y0, y1})
      if (y >= lo && y <= hi) {
        const double x = p.x + (q.x - p.x) * ((y - p.y) / (q.y - p.y));
        xmin = std::min(xmin, x);
        xmax = std::max(xmax, x);
      }
  }
  return xmin <= xmax;
}

/// The x-range inside a convex polygon for every y of the band [y0, y1]: by convexity, the
/// intersection of its ranges on the band's two lines (empty unless the band is inside).
inline bool innerRange(const P2* poly, int count, double y0, double y1, double& xmin, double& xmax) {
  double a0, a1, b0, b1;
  if (!bandRange(poly, count, y0, y0, a0, a1) || !bandRange(poly, count, y1, y1, b0, b1)) return false;
  xmin = std::max(a0, b0);
  xmax = std::min(a1, b1);
  return xmin <= xmax;
}

/// A cube face's frame as signed coordinate picks: w = sw * x[iw], u = ss * x[is], v = st * x[it]
/// (the frames of CubeMap.h are signed unit axes).
struct FaceAxes {
  int iw, is, it;
  double sw, ss, st;
};

inline const FaceAxes& faceAxes(int f) {
  static const std::array<FaceAxes, cubemap::kFaces> axes = [] {
    std::array<FaceAxes, cubemap::kFaces> out{};
    auto pick = [](const Vec3& axis, int& i, double& sign) {
      axis.cwiseAbs().maxCoeff(&i);
      sign = axis[i];
    };
    for (int face = 0; face < cubemap::kFaces; ++face) {
      const auto& fr = cubemap::faceFrame(face);
      pick(fr.axis, out[face].iw, out[face].sw);
      pick(fr.sAxis, out[face].is, out[face].ss);
      pick(fr.tAxis, out[face].it, out[face].st);
    }
    return out;
  }();
  return axes[static_cast<std::size_t>(f)];
}

/// The columns of each row inside three edge lines A col + B row + C >= 0: an edge bounds the
/// columns from below (A > 0) or above (A < 0) by a linear function of the row, or (A = 0)
/// keeps or drops whole rows. Unused bounds are padded, so a row costs three multiply-adds and
/// three comparisons a side, without branches.
struct RowBounds {
  double loA[3] = {-1e300, -1e300, -1e300}, loB[3] = {0, 0, 0}, hiA[3] = {1e300, 1e300, 1e300}, hiB[3] = {0, 0, 0};
  double rowB[3] = {0, 0, 0}, rowC[3] = {0, 0, 0};
  int nl = 0, nh = 0, nr = 0;
  void add(double A, double B, double C) {
    // (One reciprocal per edge; exactly negated for a neighbour's opposite edge, as are the
    // products, so a bound shared by two facets stays bit for bit the same.)
    if (A > 0) {
      const double q = -1 / A;
      loA[nl] = C * q, loB[nl++] = B * q;
    } else if (A < 0) {
      const double q = -1 / A;
      hiA[nh] = C * q, hiB[nh++] = B * q;
    } else {
      rowB[nr] = B, rowC[nr++] = C;
    }
  }
  /// The columns [cl, ch] of row r within [c0, c1] (0 <= c0, c1 < 2^31); false when none.
  bool columns(int r, int c0, int c1, int& cl, int& ch) const {
    const double lo = std::max({static_cast<double>(c0), loA[0] + loB[0] * r, loA[1] + loB[1] * r, loA[2] + loB[2] * r});
    const double hi = std::min({static_cast<double>(c1), hiA[0] + hiB[0] * r, hiA[1] + hiB[1] * r, hiA[2] + hiB[2] * r});
    if (!(lo <= hi)) return false;
    for (int k = 0; k < nr; ++k)
      if (rowB[k] * r + rowC[k] < 0) return false;
    // c0 <= lo <= hi <= c1 here: truncation is floor, and ceil is one more unless whole.
    cl = static_cast<int>(lo);
    cl += cl < lo;
    ch = static_cast<int>(hi);
    return cl <= ch;
  }
};

}  // namespace vantage::plugins::raster

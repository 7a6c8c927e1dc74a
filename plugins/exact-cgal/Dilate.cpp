#include "Dilate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "vantage/CubeMap.h"
#include "vantage/MeshGeometry.h"

namespace vantage::plugins::exact::dilation {
namespace {

using Tri = std::array<Vec3, 3>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kSupports = 16;  ///< half-spaces of an outer wedge, support points of an inner one
constexpr int kSectors = 64;   ///< azimuth sectors of the inner wedges along a plane through p
constexpr int kOuterDepth = 14;
constexpr int kInnerDepth = 10;
constexpr double kRel = 1e-9;  ///< relative margin of every bound
constexpr double kNarrow = 0.97;  ///< cos 14°: the widest piece bounded by the α-neighbourhood

struct Frame {
  Vec3 u, e1, e2;  ///< right-handed: e1 × e2 = u
};

Frame frameAround(const Vec3& u) {
  const Vec3 helper = std::abs(u.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = helper.cross(u).normalized();
  return {u, e1, u.cross(e1)};
}

Vec3 around(const Frame& f, double angle) { return std::cos(angle) * f.e1 + std::sin(angle) * f.e2; }

// The smallest h (to 1e-15) with f(h) <= 0 for a decreasing f: the half-space of normal φ − h u
// then holds the set. +inf when there is none below 2^60.
template <class F>
double smallestRoot(const F& f) {
  double lo = 0, hi = 1;
  for (int grow = 0; f(hi) > 0; ++grow) {
    if (grow > 60) return kInf;
    lo = hi;
    hi *= 2;
  }
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) <= 0 ? hi : lo) = mid;
  }
  return hi;
}

double distance(const Vec3& p, const Tri& v) { return geometry::pointTriangleDistance(p, v[0], v[1], v[2]); }

double farthest(const Vec3& p, const Tri& v) {
  return std::max({(v[0] - p).norm(), (v[1] - p).norm(), (v[2] - p).norm()});
}

std::array<Tri, 4> split(const Tri& v) {
  const Vec3 ab = 0.5 * (v[0] + v[1]), bc = 0.5 * (v[1] + v[2]), ca = 0.5 * (v[2] + v[0]);
  return {Tri{v[0], ab, ca}, Tri{ab, v[1], bc}, Tri{ca, bc, v[2]}, Tri{ab, bc, ca}};
}

// The vertices relative to p, their unit directions, and the mean of those (a direction into the
// piece's cone); false when a vertex is p or the directions nearly cancel.
struct Seen {
  std::array<Vec3, 3> w, unit;
  Vec3 u;
};
bool see(const Vec3& p, const Tri& v, Seen& s) {
  Vec3 sum = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    s.w[i] = v[i] - p;
    const double len = s.w[i].norm();
    if (!(len > 0)) return false;
    s.unit[i] = s.w[i] / len;
    sum += s.unit[i];
  }
  if (sum.norm() < 1e-6) return false;
  s.u = sum.normalized();
  return true;
}

// The directions (unit, normal to u) in which the wedges touch the set: kSupports evenly spaced
// ones, and the outward normals of the piece's edges as the central projection onto the plane
// at unit distance along u shows them, which a long, thin image needs (a support line a few
// degrees off an edge's direction swings far off it at the edge's other end).
std::vector<Vec3> supportDirections(const Seen& s, const Frame& f) {
  std::vector<Vec3> out;
  for (int k = 0; k < kSupports; ++k) out.push_back(around(f, 2 * M_PI * k / kSupports));
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const Vec3 m = s.w[i].cross(s.w[j]);
    const Vec3 proj = m - m.dot(s.u) * s.u;
    if (!(proj.norm() > 1e-12 * m.norm())) continue;
    const double side = m.dot(s.w[k]);
    auto add = [&](const Vec3& phi) {
      for (const Vec3& o : out)
        if (o.dot(phi) > 1 - 1e-12) return;  // (a repeated half-space only costs exact work)
      out.push_back(phi);
    };
    if (side <= 1e-12 * m.norm() * s.w[k].norm()) add(proj.normalized());
    if (side >= -1e-12 * m.norm() * s.w[k].norm()) add(-proj.normalized());
  }
  return out;
}

// ---- outer ----

// A wedge for the piece; with `tight`, only one that follows the blocked set closely: the cone of
// T ⊕ B(r) is convex and its tangent half-spaces follow it (where the piece lies beyond near),
// but the α-neighbourhood of a wide cone is bounded by small circles, which a great circle
// leaves far behind at the middle of a long side (by atan(tan α / cos β) − α for a piece β wide
// on either side), so a piece wider than kNarrow is split first.
bool outerWedge(const Vec3& p, const Tri& v, const Tube& t, bool tight, Wedge& w) {
  Seen s;
  if (!see(p, v, s)) return false;
  const double rr = t.radius * (1 + kRel);
  const double lead = std::max(t.near, distance(p, v));
  const double sinA = lead > rr ? rr / lead : 2.0;
  double minUnit = kInf, minW = kInf;
  for (int i = 0; i < 3; ++i) {
    minUnit = std::min(minUnit, s.u.dot(s.unit[i]));
    minW = std::min(minW, s.u.dot(s.w[i]));
  }
  const bool byAngle = sinA < 1 && minUnit > sinA + 1e-9;  // the α-neighbourhood of the cone
  const bool bySum = minW > rr * (1 + 1e-9);               // the cone of T ⊕ B(r)
  if (!byAngle && !bySum) return false;
  // (The cone of T ⊕ B(r) ignores near: it follows the blocked set where T lies beyond near.)
  if (tight && minUnit < kNarrow && !(bySum && distance(p, v) >= t.near)) return false;
  const Frame f = frameAround(s.u);
  w.inward.clear();
  for (const Vec3& phi : supportDirections(s, f)) {
    double h = kInf;
    if (byAngle)
      h = std::min(h, smallestRoot([&](double x) {
                     double m = -kInf;
                     for (int i = 0; i < 3; ++i) m = std::max(m, phi.dot(s.unit[i]) - x * s.u.dot(s.unit[i]));
                     return m + sinA * std::sqrt(1 + x * x);
                   }));
    if (bySum)
      h = std::min(h, smallestRoot([&](double x) {
                     double m = -kInf;
                     for (int i = 0; i < 3; ++i) m = std::max(m, phi.dot(s.w[i]) - x * s.u.dot(s.w[i]));
                     return m + rr * std::sqrt(1 + x * x);
                   }));
    if (!std::isfinite(h)) return false;
    w.inward.push_back(h * s.u - phi);  // {d : (φ − h u) · d <= 0}
  }
  return true;
}

bool outerRefine(const Vec3& p, const Tri& v, const Tube& t, int depth, std::vector<Wedge>& out) {
  if (distance(p, v) >= t.far + t.radius) return true;
  if (farthest(p, v) < (t.near - t.radius) * (1 - kRel)) return true;  // the tube cannot reach it
  Wedge w;
  if (outerWedge(p, v, t, depth < kOuterDepth, w)) {
    out.push_back(std::move(w));
    return true;
  }
  if (depth == kOuterDepth) return false;
  for (const Tri& child : split(v))
    if (!outerRefine(p, child, t, depth + 1, out)) return false;
  return true;
}

// ---- inner ----

bool innerWedge(const Vec3& p, const Tri& v, const Tube& t, Wedge& w) {
  Seen s;
  if (!see(p, v, s)) return false;
  const double ri = t.radius * (1 - 1e-7);
  double minW = kInf;
  for (int i = 0; i < 3; ++i) minW = std::min(minW, s.u.dot(s.w[i]));
  if (!(minW > ri * (1 + 1e-9))) return false;
  const Frame f = frameAround(s.u);
  std::vector<std::pair<double, Vec3>> support;
  for (const Vec3& phi : supportDirections(s, f)) {
    const double h = smallestRoot([&](double x) {
      double m = -kInf;
      for (int i = 0; i < 3; ++i) m = std::max(m, phi.dot(s.w[i]) - x * s.u.dot(s.w[i]));
      return m + ri * std::sqrt(1 + x * x);
    });
    if (!std::isfinite(h)) return false;
    const Vec3 n = (phi - h * s.u).normalized();
    int best = 0;
    for (int i = 1; i < 3; ++i)
      if (n.dot(s.w[i]) > n.dot(s.w[best])) best = i;
    const Vec3 g = s.w[best] + ri * n;  // a point of T ⊕ B(r), relative to p
    support.emplace_back(std::atan2(g.dot(f.e2), g.dot(f.e1)), g);
  }
  std::sort(support.begin(), support.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::pair<double, Vec3>> kept;
  for (const auto& g : support)
    if (kept.empty() || g.first - kept.back().first > 1e-9) kept.push_back(g);
  if (kept.size() >= 2 && kept.back().first - kept.front().first > 2 * M_PI - 1e-9) kept.pop_back();
  if (kept.size() < 3) return false;
  // Star-shaped around u: each angular gap below π, so the edges' half-spaces towards u hold a
  // part of the polygon, which lies in the cone of the hull of the support points and u's point.
  w.inward.clear();
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const auto& a = kept[k];
    const auto& b = kept[(k + 1) % kept.size()];
    const double gap = k + 1 < kept.size() ? b.first - a.first : b.first + 2 * M_PI - a.first;
    if (gap > M_PI - 1e-6) return false;
    const Vec3 n = a.second.cross(b.second);
    if (!(n.dot(s.u) > 1e-9 * n.norm())) return false;
    w.inward.push_back(n);
  }
  return true;
}

void innerRefine(const Vec3& p, const Tri& v, const Tube& t, int depth, std::vector<Wedge>& out) {
  Wedge w;
  if (innerWedge(p, v, t, w)) {
    out.push_back(std::move(w));
    return;
  }
  if (depth == kInnerDepth) return;  // left out: an inner bound may
  for (const Tri& child : split(v)) innerRefine(p, child, t, depth + 1, out);
}

// The band along a plane through (or near) p: see the header ("Inner", near a triangle).
void innerAlongThePlane(const Vec3& p, const Tri& v, const Tube& t, std::vector<Wedge>& out) {
  const Vec3 cross = (v[1] - v[0]).cross(v[2] - v[0]);
  if (!(cross.norm() > 0)) return;
  const Vec3 normal = cross.normalized();
  const double z = (p - v[0]).dot(normal);
  const double rp = (t.radius - std::abs(z)) * (1 - kRel);
  if (!(rp > 0)) return;
  const Vec3 q = p - z * normal;
  const Frame f = frameAround(normal);
  // The triangle in the plane's coordinates around q, counter-clockwise, with inward edge normals.
  std::array<Eigen::Vector2d, 3> P;
  for (int i = 0; i < 3; ++i) P[i] = Eigen::Vector2d((v[i] - q).dot(f.e1), (v[i] - q).dot(f.e2));
  std::array<Eigen::Vector2d, 3> nu;
  double size = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d e = P[(i + 1) % 3] - P[i];
    nu[i] = Eigen::Vector2d(-e.y(), e.x());  // inward for a counter-clockwise triangle
    size = std::max(size, e.norm());
  }
  if ((P[1] - P[0]).x() * (P[2] - P[0]).y() - (P[1] - P[0]).y() * (P[2] - P[0]).x() < 0)
    for (auto& n : nu) n = -n;
  // (A point counts as inside when clear of every edge by far more than the rounding of these
  // coordinates; the annulus below is kept farther off the edges than that, even along a ray
  // that grazes one.)
  const double margin = 1e-12 * size;
  auto inside = [&](const Eigen::Vector2d& x) {
    for (int i = 0; i < 3; ++i)
      if (nu[i].dot(x - P[i]) < margin * nu[i].norm()) return false;
    return true;
  };
  // The part [lo, hi] of the ray from q at `angle` inside the triangle; false when it misses.
  auto along = [&](double angle, double& lo, double& hi) {
    const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
    lo = 0;
    hi = kInf;
    for (int i = 0; i < 3; ++i) {
      const double num = -nu[i].dot(P[i]), den = nu[i].dot(dir);
      if (den == 0) {
        if (num < 0) return false;
      } else if (den > 0) {
        lo = std::max(lo, -num / den);
      } else {
        hi = std::min(hi, -num / den);
      }
    }
    return lo < hi;
  };
  const double delta = 2 * M_PI / kSectors, half = std::cos(delta / 2 + 1e-7);
  for (int k = 0; k < kSectors; ++k) {
    // Neighbouring sectors overlap a little: no sliver of rounding is left between their wedges.
    const double a0 = k * delta - 1e-7, a1 = (k + 1) * delta + 1e-7;
    double lo = 0, hi = kInf;
    bool hit = true;
    for (double a : {a0, 0.5 * (a0 + a1), a1}) {
      double l, h;
      if (!along(a, l, h)) {
        hit = false;
        break;
      }
      lo = std::max(lo, l);
      hi = std::min(hi, h);
    }
    if (!hit || !std::isfinite(hi)) continue;
    const double rhoLo = lo * (1 + 1e-7) + 1e-9 * size;
    const double rhoHi = hi * half * (1 - 1e-7);
    if (!(rhoHi > rhoLo)) continue;
    // The annulus of feet [rhoLo, rhoHi] over the sector lies in the quadrilateral of these four
    // points (the outer arc touches the chord between the last two), which lies in the triangle.
    const Eigen::Vector2d d0(std::cos(a0), std::sin(a0)), d1(std::cos(a1), std::sin(a1));
    const double reach = rhoHi / half;
    if (!inside(rhoLo * d0) || !inside(rhoLo * d1) || !inside(reach * d0) || !inside(reach * d1)) continue;
    const double cap = 1.4;  // elevations kept below 80°: the quadrilateral stays away from the pole
    const double eMax = t.near > rp ? std::asin(rp / t.near) : cap;
    double eHi = std::min({eMax, cap, std::atan(rp / rhoLo)});
    if (std::isfinite(t.far)) eHi = std::min(eHi, std::acos(std::min(1.0, rhoLo / t.far)));
    eHi *= 1 - 1e-6;
    const double eLo = rhoHi >= t.near ? 0.0 : std::acos(rhoHi / t.near) * (1 + 1e-6) + 1e-9;
    const double top = std::atan(std::tan(eHi) * half);  // the top edge bulges up to eHi
    if (!(top > std::atan(std::tan(eLo) / half) + 1e-6)) continue;
    for (double side : {1.0, -1.0}) {
      auto dir = [&](double azimuth, double elevation) {
        return Vec3(std::cos(elevation) * around(f, azimuth) + side * std::sin(elevation) * normal);
      };
      const std::array<Vec3, 4> corner = {dir(a0, eLo), dir(a1, eLo), dir(a1, top), dir(a0, top)};
      const Vec3 centre = corner[0] + corner[1] + corner[2] + corner[3];
      Wedge w;
      for (int j = 0; j < 4; ++j) {
        Vec3 n = corner[j].cross(corner[(j + 1) % 4]);
        if (n.dot(centre) < 0) n = -n;
        w.inward.push_back(n);
      }
      out.push_back(std::move(w));
    }
  }
}

}  // namespace

Reach outer(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Tube& t, std::vector<Wedge>& out) {
  if (!(t.radius > 0)) return Reach::Wedges;
  const Tri v{a, b, c};
  const double d = distance(p, v);
  if (d >= t.far + t.radius) return Reach::Wedges;
  if (std::max(t.near, d) <= t.radius * (1 + kRel)) return Reach::Everything;
  const std::size_t before = out.size();
  if (!outerRefine(p, v, t, 0, out)) {
    out.resize(before);
    return Reach::Everything;
  }
  return Reach::Wedges;
}

Reach inner(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Tube& t, std::vector<Wedge>& out) {
  if (!(t.radius > 0)) return Reach::Wedges;
  const Tri v{a, b, c};
  const double d = distance(p, v);
  if (d + t.near < t.radius * (1 - 1e-7)) return Reach::Everything;  // the first ball meets it
  if (d >= t.far + t.radius) return Reach::Wedges;
  if (d - t.radius >= t.near * (1 + kRel) + 1e-12 * farthest(p, v) && farthest(p, v) + t.radius <= t.far * (1 - kRel))
    innerRefine(p, v, t, 0, out);
  else
    innerAlongThePlane(p, v, t, out);
  return Reach::Wedges;
}

bool facePart(const Wedge& w, int face, double pad, double box[4], std::vector<int>& active) {
  const auto& f = cubemap::faceFrame(face);
  std::vector<Eigen::Vector2d> poly = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, next;
  for (const Vec3& n : w.inward) {
    // n · (axis + x sAxis + y tAxis) >= 0, loosened by its rounding: a superset of the part.
    const double A = n.dot(f.sAxis), B = n.dot(f.tAxis), C = n.dot(f.axis);
    const double tol = 1e-9 * (std::abs(A) + std::abs(B) + std::abs(C));
    next.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d &x = poly[i], &y = poly[(i + 1) % poly.size()];
      const double vx = A * x.x() + B * x.y() + C + tol, vy = A * y.x() + B * y.y() + C + tol;
      if (vx >= 0) next.push_back(x);
      if ((vx >= 0) != (vy >= 0)) next.push_back(x + (vx / (vx - vy)) * (y - x));
    }
    poly.swap(next);
    if (poly.empty()) return false;
  }
  box[0] = box[2] = 2;
  box[1] = box[3] = -2;
  for (const auto& x : poly) {
    box[0] = std::min(box[0], x.x() - pad), box[1] = std::max(box[1], x.x() + pad);
    box[2] = std::min(box[2], x.y() - pad), box[3] = std::max(box[3], x.y() + pad);
  }
  // A half-space that every corner of the part satisfies by far more than rounding moves them is
  // redundant there, in exact arithmetic too.
  active.clear();
  for (std::size_t h = 0; h < w.inward.size(); ++h) {
    const Vec3& n = w.inward[h];
    const double A = n.dot(f.sAxis), B = n.dot(f.tAxis), C = n.dot(f.axis);
    const double slack = 1e-7 * (std::abs(A) + std::abs(B) + std::abs(C));
    for (const auto& x : poly)
      if (A * x.x() + B * x.y() + C < slack) {
        active.push_back(static_cast<int>(h));
        break;
      }
  }
  return true;
}

}  // namespace vantage::plugins::exact::dilation

namespace vantage::plugins::exact::dilation {

bool facePolygon(const Wedge& w, int face, double offset, std::vector<Eigen::Vector2d>& out) {
  out.clear();
  const auto& f = cubemap::faceFrame(face);
  // Lines a x + b y + c >= 0 with (a, b) a unit vector: the wedge's, then the square's four.
  struct Line {
    double a, b, c;
  };
  std::vector<Line> lines;
  for (const Vec3& n : w.inward) {
    const double A = n.dot(f.sAxis), B = n.dot(f.tAxis), C = n.dot(f.axis), len = std::hypot(A, B);
    if (!(len > 1e-12 * (std::abs(A) + std::abs(B) + std::abs(C)))) {
      if (C < 0) return false;  // the whole face lies outside
      lines.push_back({0, 0, 1});  // (holds everywhere; never an edge)
      continue;
    }
    lines.push_back({A / len, B / len, C / len});
  }
  const int square = static_cast<int>(lines.size());
  lines.push_back({1, 0, 1});
  lines.push_back({0, 1, 1});
  lines.push_back({-1, 0, 1});
  lines.push_back({0, -1, 1});
  // Each vertex with the line of the edge that leaves it.
  struct Corner {
    Eigen::Vector2d x;
    int edge;
  };
  // (The square's edges, counter-clockwise: bottom y >= -1, right x <= 1, top y <= 1, left x >= -1.)
  std::vector<Corner> poly = {{{-1, -1}, square + 1}, {{1, -1}, square + 2}, {{1, 1}, square + 3}, {{-1, 1}, square}}, next;
  for (int h = 0; h < square; ++h) {
    const Line& l = lines[static_cast<std::size_t>(h)];
    if (l.a == 0 && l.b == 0) continue;
    next.clear();
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Corner& x = poly[i];
      const Corner& y = poly[(i + 1) % poly.size()];
      const double vx = l.a * x.x.x() + l.b * x.x.y() + l.c, vy = l.a * y.x.x() + l.b * y.x.y() + l.c;
      if (vx >= 0) next.push_back(x);
      if ((vx >= 0) != (vy >= 0)) {
        const Eigen::Vector2d at = x.x + (vx / (vx - vy)) * (y.x - x.x);
        next.push_back({at, vx >= 0 ? h : x.edge});
      }
    }
    poly.swap(next);
    if (poly.size() < 3) return false;
  }
  // Drop corners where the edge does not turn (repeated points and the like).
  next.clear();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Corner& prev = poly[(i + poly.size() - 1) % poly.size()];
    if (prev.edge != poly[i].edge) next.push_back(poly[i]);
  }
  poly.swap(next);
  if (poly.size() < 3) return false;
  // Move every edge of the wedge by `offset` (the square's are exact and stay, so that the parts on
  // neighbouring faces still meet) and take the corners where the edges meet.
  auto moved = [&](int edge) { return lines[static_cast<std::size_t>(edge)].c + (edge < square ? offset : 0.0); };
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const int e1 = poly[(i + poly.size() - 1) % poly.size()].edge, e2 = poly[i].edge;
    const Line& l1 = lines[static_cast<std::size_t>(e1)];
    const Line& l2 = lines[static_cast<std::size_t>(e2)];
    const double det = l1.a * l2.b - l1.b * l2.a;
    if (!(std::abs(det) > 1e-6)) return false;  // nearly parallel: the moved corner runs far off
    const double c1 = moved(e1), c2 = moved(e2);
    out.emplace_back((-c1 * l2.b + c2 * l1.b) / det, (-l1.a * c2 + l2.a * c1) / det);
  }
  // Every corner must lie in every moved half-plane: then the polygon is their intersection.
  for (const auto& x : out)
    for (std::size_t e = 0; e < lines.size(); ++e)
      if (lines[e].a * x.x() + lines[e].b * x.y() + moved(static_cast<int>(e)) < -1e-12) {
        out.clear();
        return false;
      }
  return true;
}

}  // namespace vantage::plugins::exact::dilation

#include "vantage/BentProbe.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vantage/Error.h"
#include "vantage/MeshGeometry.h"
#include "vantage/Visibility.h"

namespace vantage {

namespace {
constexpr double kNoDepth = -std::numeric_limits<double>::infinity();
}

RamDepthMap::RamDepthMap(const ObstacleSet& obstacles, const Vec3& direction, int resolution) {
  if (!(direction.norm() > 0) || !direction.allFinite())
    throw InputError("", "ram direction must be a finite, non-zero vector");
  if (resolution < 1) throw InputError("", "depth-map resolution must be at least 1");
  w_ = direction.normalized();
  const Vec3 axis = std::abs(w_.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  u_ = (axis - axis.dot(w_) * w_).normalized();
  v_ = w_.cross(u_);
  double umin = std::numeric_limits<double>::infinity(), vmin = umin, umax = -umin, vmax = -umin;
  for (const Body* b : obstacles.bodies)
    for (const auto& p : b->mesh.vertices) {
      umin = std::min(umin, p.dot(u_));
      umax = std::max(umax, p.dot(u_));
      vmin = std::min(vmin, p.dot(v_));
      vmax = std::max(vmax, p.dot(v_));
    }
  if (!(umax >= umin)) return;  // nothing to block
  const double extent = std::max({umax - umin, vmax - vmin, 1e-12});
  h_ = extent / resolution;
  u0_ = umin - h_;
  v0_ = vmin - h_;
  nu_ = static_cast<int>(std::ceil((umax - umin) / h_)) + 2;
  nv_ = static_cast<int>(std::ceil((vmax - vmin) / h_)) + 2;
  depth_.assign(static_cast<std::size_t>(nu_) * static_cast<std::size_t>(nv_), kNoDepth);
  for (const Body* b : obstacles.bodies)
    for (std::size_t t = 0; t < b->mesh.triangles.size(); ++t)
      rasterize(b->mesh.vertex(t, 0), b->mesh.vertex(t, 1), b->mesh.vertex(t, 2));
  // Blocks of kBlock x kBlock cells with their largest depth: a query skips whole blocks below it.
  bu_ = (nu_ + kBlock - 1) / kBlock;
  bv_ = (nv_ + kBlock - 1) / kBlock;
  blocks_.assign(static_cast<std::size_t>(bu_) * static_cast<std::size_t>(bv_), kNoDepth);
  for (int j = 0; j < nv_; ++j)
    for (int i = 0; i < nu_; ++i) {
      double& b = blocks_[static_cast<std::size_t>(j / kBlock) * static_cast<std::size_t>(bu_) + static_cast<std::size_t>(i / kBlock)];
      b = std::max(b, depth_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nu_) + static_cast<std::size_t>(i)]);
    }
}

void RamDepthMap::rasterize(const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  using V2 = Eigen::Vector2d;
  const V2 a(p0.dot(u_), p0.dot(v_)), b(p1.dot(u_), p1.dot(v_)), c(p2.dot(u_), p2.dot(v_));
  const double da = p0.dot(w_), db = p1.dot(w_), dc = p2.dot(w_);
  const double dmax = std::max({da, db, dc});
  const V2 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  const int i0 = std::max(0, static_cast<int>(std::floor((lo.x() - u0_) / h_)));
  const int i1 = std::min(nu_ - 1, static_cast<int>(std::floor((hi.x() - u0_) / h_)));
  const int j0 = std::max(0, static_cast<int>(std::floor((lo.y() - v0_) / h_)));
  const int j1 = std::min(nv_ - 1, static_cast<int>(std::floor((hi.y() - v0_) / h_)));
  const auto cross = [](const V2& x, const V2& y) { return x.x() * y.y() - x.y() * y.x(); };
  const double area2 = cross(b - a, c - a);
  const double slack = 1e-9 * h_;
  // Separating axes: the edge normals (pointing inwards), or for a triangle seen edge-on the
  // normal of its longest edge in both senses.
  std::vector<std::pair<V2, double>> axes;  // n, offset: the triangle lies in n·x >= offset
  const bool degenerate = std::abs(area2) <= 1e-12 * std::max(h_ * h_, (hi - lo).squaredNorm());
  if (!degenerate) {
    const double s = area2 > 0 ? 1.0 : -1.0;
    const V2 pts[3] = {a, b, c};
    for (int e = 0; e < 3; ++e) {
      const V2 p = pts[e], q = pts[(e + 1) % 3];
      const V2 n(-(q - p).y() * s, (q - p).x() * s);
      axes.emplace_back(n, n.dot(p));
    }
  } else {
    V2 p = a, q = b;
    if ((c - a).squaredNorm() > (q - p).squaredNorm()) q = c;
    if ((c - b).squaredNorm() > (q - p).squaredNorm()) p = b, q = c;
    if ((q - p).squaredNorm() > 0) {
      const V2 n(-(q - p).y(), (q - p).x());
      axes.emplace_back(n, n.dot(p));
      axes.emplace_back(-n, -n.dot(p));
    }
  }
  // Depth plane over the projection: d = da + g·(x - a).
  V2 g = V2::Zero();
  if (!degenerate) {
    const V2 e1 = b - a, e2 = c - a;
    const double d1 = db - da, d2 = dc - da;
    g = V2((d1 * e2.y() - d2 * e1.y()) / area2, (e1.x() * d2 - e2.x() * d1) / area2);
  }
  // Row by row, each axis bounds the columns whose cell reaches into the triangle's half-plane.
  for (int j = j0; j <= j1; ++j) {
    const double y0 = v0_ + j * h_, y1 = y0 + h_;
    double lo_i = i0, hi_i = i1;
    for (const auto& [n, off] : axes) {
      const double need = off - slack * n.norm() - n.y() * (n.y() > 0 ? y1 : y0);  // n.x * X >= need
      if (n.x() > 0) {
        lo_i = std::max(lo_i, std::ceil((need / n.x() - u0_) / h_ - 1.0));
      } else if (n.x() < 0) {
        hi_i = std::min(hi_i, std::floor((need / n.x() - u0_) / h_));
      } else if (need > 0) {
        hi_i = lo_i - 1;
      }
    }
    if (hi_i < lo_i) continue;
    const int ia = static_cast<int>(lo_i), ib = static_cast<int>(hi_i);
    double* row = depth_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(nu_);
    if (degenerate) {
      for (int i = ia; i <= ib; ++i) row[i] = std::max(row[i], dmax);
      continue;
    }
    // Largest plane depth over a cell: at the corner the gradient points to.
    const double cy = g.y() > 0 ? y1 : y0;
    const double base = da + g.y() * (cy - a.y()) + g.x() * ((g.x() > 0 ? h_ : 0.0) + u0_ - a.x());
    for (int i = ia; i <= ib; ++i) row[i] = std::max(row[i], std::min(dmax, base + g.x() * i * h_));
  }
}

bool RamDepthMap::free(const Vec3& joint, double radius) const {
  if (depth_.empty()) return true;
  const double ju = joint.dot(u_), jv = joint.dot(v_), jd = joint.dot(w_);
  const double reach = radius + 1e-9 * h_;
  const int i0 = std::max(0, static_cast<int>(std::floor((ju - reach - u0_) / h_)));
  const int i1 = std::min(nu_ - 1, static_cast<int>(std::floor((ju + reach - u0_) / h_)));
  const int j0 = std::max(0, static_cast<int>(std::floor((jv - reach - v0_) / h_)));
  const int j1 = std::min(nv_ - 1, static_cast<int>(std::floor((jv + reach - v0_) / h_)));
  auto blockedCell = [&](int i, int j) {
    if (radius > 0) {
      const double cu = std::clamp(ju, u0_ + i * h_, u0_ + (i + 1) * h_);
      const double cv = std::clamp(jv, v0_ + j * h_, v0_ + (j + 1) * h_);
      if ((cu - ju) * (cu - ju) + (cv - jv) * (cv - jv) > reach * reach) return false;
    }
    return depth_[static_cast<std::size_t>(j) * static_cast<std::size_t>(nu_) + static_cast<std::size_t>(i)] >= jd;
  };
  // The joint's own cell first: the likeliest to block.
  const int ic = static_cast<int>(std::floor((ju - u0_) / h_)), jc = static_cast<int>(std::floor((jv - v0_) / h_));
  if (ic >= 0 && ic < nu_ && jc >= 0 && jc < nv_ && blockedCell(ic, jc)) return false;
  for (int bj = j0 / kBlock; bj <= j1 / kBlock; ++bj)
    for (int bi = i0 / kBlock; bi <= i1 / kBlock; ++bi) {
      if (blocks_[static_cast<std::size_t>(bj) * static_cast<std::size_t>(bu_) + static_cast<std::size_t>(bi)] < jd) continue;
      for (int j = std::max(j0, bj * kBlock); j <= std::min(j1, bj * kBlock + kBlock - 1); ++j)
        for (int i = std::max(i0, bi * kBlock); i <= std::min(i1, bi * kBlock + kBlock - 1); ++i)
          if (blockedCell(i, j)) return false;
    }
  return true;
}

namespace bent {

// (Zero-area triangles are left out of the tree: a segment cannot cross them.)
SegmentIndex::SegmentIndex(const ObstacleSet& obstacles) : bodies_(obstacles.bodies), tree_(bodies_) {}

const Body* SegmentIndex::hit(const Vec3& a, const Vec3& b) const {
  const Vec3 d = b - a;
  const Body* found = nullptr;
  tree_.walk([&](const Box3& box) { return TriangleTree::segmentMeetsBox(a, d, box); },
             [&](const TriangleTree::Triangle& t) {
               if (!geometry::segmentHitsTriangle(a, b, t.p0, t.p1, t.p2)) return false;
               found = bodies_[t.body];
               return true;
             });
  return found;
}

std::vector<Segment> tipSections(const Geometry& g) {
  const bool extension = g.stylusLength > 0 && g.stylusLength < g.tipLength;
  if (!extension || g.extensionRadius == g.stylusRadius) return {Segment{0.0, g.tipLength, g.stylusRadius}};
  return {Segment{0.0, g.stylusLength, g.stylusRadius}, Segment{g.stylusLength, g.tipLength, g.extensionRadius}};
}

std::vector<FeatureAccessibility> analyse(const ProbeContext& ctx, std::span<const Feature> features,
                                          const Geometry& g, const std::string& probe) {
  const auto caps = ctx.backend.capabilities();
  if (!caps.truncated)
    throw PluginError(probe + ": backend '" + ctx.backend.pluginName() +
                      "' cannot compute truncated cones, which D1 (the tip segment of length d) needs");
  const std::vector<Segment> sections = tipSections(g);
  for (const Segment& s : sections)
    if (s.radius > 0 && !caps.dilated)
      throw PluginError(probe + ": backend '" + ctx.backend.pluginName() +
                        "' cannot compute dilated cones, which D1 (a stylus of radius " + std::to_string(s.radius) +
                        ") needs");
  std::vector<Vec3> tips;
  std::vector<std::size_t> owner;
  for (std::size_t f = 0; f < features.size(); ++f) {
    if (features[f].points.empty()) throw InputError("", "feature '" + features[f].name + "' has no points");
    for (const auto& sp : features[f].points) {
      tips.push_back(sp.position + g.offset * sp.normal);
      owner.push_back(f);
    }
  }
  std::vector<FeatureAccessibility> out(features.size());
  std::vector<ConePtr> d1 = pointConesInBatches(ctx, tips, sections[0], g.batch);
  for (std::size_t s = 1; s < sections.size(); ++s) {
    const auto more = pointConesInBatches(ctx, tips, sections[s], g.batch);
    for (std::size_t i = 0; i < tips.size(); ++i) d1[i] = d1[i]->intersect(*more[i]);
  }
  for (std::size_t i = 0; i < tips.size(); ++i) {
    auto& fa = out[owner[i]];
    fa.points.push_back(tips[i]);
    fa.pointCones.push_back(d1[i]);
    fa.tipCone = fa.tipCone ? fa.tipCone->intersect(*d1[i]) : d1[i];
  }
  // Joints of every sampled tip direction of every feature.
  std::vector<Vec3> joints;
  for (std::size_t f = 0; f < out.size(); ++f) {
    auto& fa = out[f];
    // Seeded by the feature's name, not its place in this batch: a feature's samples are the
    // same whichever features share its batch (chunks of a run, ranks of a distributed one).
    std::uint64_t seed = 0xcbf29ce484222325ull;  // FNV-1a
    for (unsigned char c : features[f].name) seed = (seed ^ c) * 0x100000001b3ull;
    fa.tipSamples = fa.tipCone->isEmpty() ? std::vector<Vec3>{} : fa.tipCone->sample(g.samples, seed);
    for (const auto& v1 : fa.tipSamples)
      for (const auto& p : fa.points) joints.push_back(p + g.tipLength * v1);
  }
  const bool dilatedRam = g.ramRadius > 0 && caps.dilated;
  const auto ram = pointConesInBatches(ctx, joints, Segment{0.0, std::numeric_limits<double>::infinity(), dilatedRam ? g.ramRadius : 0.0},
                           g.batch);
  std::size_t k = 0;
  for (auto& fa : out) {
    // Unions start from an empty cone of the backend's own resolution (D1 minus itself).
    const ConePtr none = fa.tipCone->intersect(*fa.tipCone->complement());
    ConePtr d2 = none, weak = none;
    for (std::size_t s = 0; s < fa.tipSamples.size(); ++s) {
      ConePtr all;
      for (std::size_t p = 0; p < fa.points.size(); ++p, ++k) {
        all = all ? all->intersect(*ram[k]) : ram[k];
        weak = weak->unite(*ram[k]);
      }
      d2 = d2->unite(*all);
    }
    fa.gac = d2;
    fa.wgac = weak;
    fa.extra = {{"d1", fa.tipCone->serialize()},
                {"d1_solid_angle_sr", fa.tipCone->solidAngle()},
                {"d2_samples", fa.tipSamples.size()},
                {"d1_stylus_radius", g.stylusRadius},
                {"d2_ram_radius_in_cones", dilatedRam}};
  }
  return out;
}

std::vector<boost::dynamic_bitset<>> usableStates(const RamDepthMap& map, std::span<const FeatureAccessibility> results,
                                                  std::span<const ProbeState> states, const Geometry& g, const Termination& stop) {
  std::vector<boost::dynamic_bitset<>> out;
  out.reserve(results.size());
  for (const auto& r : results) {
    boost::dynamic_bitset<> bits(states.size());
    if (r.tipCone && !r.tipCone->isEmpty())
      for (std::size_t k = 0; k < states.size(); ++k) {
        if (k % 4096 == 4095 && stop()) throw InterruptedError("stopped while testing probe states");
        const Vec3& v1 = states[k].tipDirection;
        if (!r.tipCone->contains(v1)) continue;
        bool ok = true;
        for (const auto& p : r.points)
          if (!map.free(p + g.tipLength * v1, g.ramRadius)) {
            ok = false;
            break;
          }
        bits[k] = ok;
      }
    out.push_back(std::move(bits));
  }
  return out;
}

ConePtr primeCone(const RamDepthMap& map, const FeatureAccessibility& r, const ConeRepresentation& cones,
                  const Geometry& g, int resolution, const SegmentIndex* exact) {
  if (!r.tipCone) return cones.empty();
  if (r.tipCone->isEmpty()) return r.tipCone;
  CubeBitmap d1 = r.tipCone->rasterize(resolution);
  CubeBitmap prime(resolution);
  for (int face = 0; face < cubemap::kFaces; ++face)
    for (int row = 0; row < resolution; ++row)
      for (int col = 0; col < resolution; ++col) {
        const std::size_t bit = cubemap::bitIndex(face, row, col, resolution);
        if (!d1.test(bit)) continue;
        const Vec3 v1 = cubemap::pixelCenter(face, row, col, resolution);
        bool ok = true;
        for (const auto& p : r.points) {
          const Vec3 joint = p + g.tipLength * v1;
          if (map.free(joint, g.ramRadius)) continue;
          if (exact && g.ramRadius == 0 && !exact->bounds().isEmpty()) {
            const double reach = 2.0 * (exact->bounds().diagonal().norm() + (joint - exact->bounds().center()).norm());
            if (!exact->hit(joint, joint + reach * map.direction())) continue;
          }
          ok = false;
          break;
        }
        if (ok) prime.set(bit);
      }
  return cones.fromCubeBitmap(std::move(prime));
}

std::string collision(const SegmentIndex& index, const Vec3& tip, const Vec3& v1, const Vec3& v2, double d) {
  const Box3& bounds = index.bounds();
  if (bounds.isEmpty()) return {};
  const double size = bounds.diagonal().norm();
  const Vec3 joint = tip + d * v1;
  const Vec3 start = tip + 1e-7 * size * v1;
  const double reach = 2.0 * (size + (joint - bounds.center()).norm());
  if (const Body* b = index.hit(start, joint)) return b->name;
  if (const Body* b = index.hit(joint, joint + reach * v2)) return b->name;
  return {};
}

std::pair<Vec3, Vec3> headFrame(const Vec3& v2) {
  Vec3 e1 = Vec3::UnitX() - v2.x() * v2;
  if (e1.norm() < 1e-6) e1 = Vec3::UnitY() - v2.y() * v2;
  e1.normalize();
  return {e1, v2.cross(e1)};
}

Vec3 headTipDirection(const Vec3& v2, double aDeg, double bDeg) {
  const auto [e1, e2] = headFrame(v2);
  const double a = aDeg * M_PI / 180.0, b = bDeg * M_PI / 180.0;
  return (std::cos(a) * v2 + std::sin(a) * (std::cos(b) * e1 + std::sin(b) * e2)).normalized();
}

std::vector<std::pair<double, double>> Lattice::angles() const {
  std::vector<std::pair<double, double>> out;
  const double tol = 1e-9 * std::max(1.0, step);
  const bool fullTurn = bMax - bMin >= 360.0 - tol;
  std::vector<double> bs;
  for (int i = 0;; ++i) {
    const double b = bMin + i * step;
    if (b > bMax + tol) break;
    if (fullTurn && b >= bMin + 360.0 - tol) break;
    bs.push_back(b);
  }
  for (int i = 0;; ++i) {
    const double a = aMin + i * step;
    if (a > aMax + tol) break;
    if (std::abs(a) < tol) {
      // Every B gives the same tip direction: keep the B nearest 0.
      double best = bs.empty() ? 0.0 : bs.front();
      for (double b : bs)
        if (std::abs(b) < std::abs(best)) best = b;
      out.emplace_back(0.0, best);
      continue;
    }
    for (double b : bs) out.emplace_back(a, b);
  }
  return out;
}

}  // namespace bent
}  // namespace vantage

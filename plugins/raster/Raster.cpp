// `raster`: our CPU accessibility backend, a software rasterizer specialised for small cube-map
// bitmaps. Per query point the obstacle triangles are visited through a bounding-box hierarchy,
// nearest node first; a node is skipped when it lies outside the segment's shell (near, far), or
// when every pixel its box can reach is blocked already (drawing is a union, so the order changes
// the work, never the answer).
//   - center:      pixel centres whose ray meets a triangle within (near, far). Triangles are
//                  drawn without clipping: a centre is inside iff its direction lies in the cone
//                  the triangle's corners span (three edge functions, linear along a face row).
//                  For a solid body (closed, consistently oriented, one shell) the point is first
//                  placed: outside it, triangles facing away are hidden behind ones facing the
//                  point and are skipped (nodes too, by their normal cones); on one of its faces,
//                  the half-space below the face is blocked at once and everything beneath the
//                  tangent plane skipped; inside it, every half-line is blocked;
//   - pessimistic: every pixel the projected triangle touches (conservative rasterization; a
//                  triangle crossing the shell counts wholly), so free pixels are wholly free;
//   - optimistic:  a pixel is blocked only when one triangle inside the shell covers it wholly,
//                  or (half-lines) when its centre is blocked by a body and no contour edge of
//                  that body — an edge between a facet facing the point and one facing away,
//                  an open edge, or an edge of a facet the point's ε-ball cuts — touches it:
//                  the boundary of a closed body's image is made of such edges.
// (pessimistic and optimistic clip each triangle against the faces' frustums and write row spans.)
// Points are spread over all cores; each works on its own bitmap.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>

#include "Bits.h"
#include "Clip.h"
#include "Hierarchy.h"
#include "vantage/Accessibility.h"
#include "vantage/Dilation.h"
#include "vantage/Error.h"
#include "vantage/Mesh.h"
#include "vantage/MeshGeometry.h"
#include "vantage/Parallel.h"
#include "vantage/PluginLibrary.h"
#include "vantage/Solid.h"
#include "vantage/Visibility.h"

namespace vantage::plugins {
namespace {

using namespace raster;

class Raster final : public AccessibilityBackend {
 public:
  explicit Raster(const ParamValues& p)
      : n_(static_cast<int>(p.getInt("resolution"))), epsilon_(p.getDouble("epsilon")),
        threads_(static_cast<int>(p.getInt("threads"))) {
    for (int f = 0; f < cubemap::kFaces; ++f) axes_[static_cast<std::size_t>(f)] = faceAxes(f);
    const std::string policy = p.getString("policy");
    policy_ = policy == "pessimistic" ? SamplingPolicy::Pessimistic
              : policy == "optimistic" ? SamplingPolicy::Optimistic
                                       : SamplingPolicy::Center;
  }

  AccessibilityCapabilities capabilities() const override {
    return {.exact = false,
            .policies = {SamplingPolicy::Center, SamplingPolicy::Pessimistic, SamplingPolicy::Optimistic},
            .truncated = true,
            .dilated = true,
            .threadSafe = true,
            .batched = true,
            .coneRepresentation = "cubemap",
            .resolution = n_};
  }
  SamplingPolicy policy() const override { return policy_; }

  void setObstacles(const ObstacleSet& obstacles) override {
    auto bodies = std::make_shared<std::vector<BodyData>>();
    for (const Body* b : obstacles.bodies) {
      BodyData d;
      d.vertices = b->mesh.vertices;
      std::map<std::pair<int, int>, std::size_t> index;
      for (std::size_t t = 0; t < b->mesh.triangles.size(); ++t) {
        const Vec3 n = b->mesh.areaNormal(t);
        if (n.squaredNorm() == 0) continue;  // zero area: blocks nothing
        const int id = static_cast<int>(d.triangles.size());
        d.triangles.push_back(b->mesh.triangles[t]);
        d.normals.push_back(n.normalized());
        for (int k = 0; k < 3; ++k) {
          const int a = b->mesh.triangles[t][k], c = b->mesh.triangles[t][(k + 1) % 3];
          const auto key = std::minmax(a, c);
          auto [it, fresh] = index.emplace(std::make_pair(key.first, key.second), d.edges.size());
          if (fresh) d.edges.push_back({a, c, id, -1});
          else if (d.edges[it->second].f1 < 0) d.edges[it->second].f1 = id;
          else d.edges.push_back({a, c, id, -1});  // non-manifold: a third facet's edge counts as open
        }
      }
      d.solid = isSolid(b->mesh, d);
      buildHierarchy(d);
      bodies->push_back(std::move(d));
    }
    const Box3 box = obstacles.bounds();
    auto solids = std::make_shared<const solid::SolidIndex>(obstacles);
    std::vector<bool> closed;
    for (const Body* b : obstacles.bodies) closed.push_back(solids->holds(b));
    std::lock_guard lock(mutex_);
    bodies_ = bodies;
    solids_ = solids;
    closed_ = std::move(closed);
    tree_.reset();
    diagonal_ = box.isEmpty() ? 1.0 : box.diagonal().norm();
  }

  std::vector<ConePtr> pointCones(const AccessibilityQuery& query, const ConeRepresentation& cones,
                                  const Termination& stop, ProgressReporter& progress) override {
    std::shared_ptr<const std::vector<BodyData>> bodies;
    std::shared_ptr<const solid::SolidIndex> solids;
    std::shared_ptr<const dilation::ObstacleIndex> tree;
    double diagonal;
    {
      std::lock_guard lock(mutex_);
      if (!bodies_) throw PluginError("raster: pointCones called before setObstacles");
      // Dilated segments need the triangles in a plain tree with their twins (dilation::blockNear); made once.
      if (query.segment.radius > 0 && !tree_) {
        std::vector<TriangleTree::Triangle> triangles;
        for (std::size_t b = 0; b < bodies_->size(); ++b)
          for (const Facet& f : (*bodies_)[b].facets) triangles.push_back({f.v[0], f.v[1], f.v[2], static_cast<std::uint32_t>(b)});
        tree_ = std::make_shared<const dilation::ObstacleIndex>(std::move(triangles), closed_, threads_);
      }
      bodies = bodies_;
      solids = solids_;
      tree = tree_;
      diagonal = diagonal_;
    }
    const Segment& seg = query.segment;
    checkQuery("raster", query);
    const double eps = epsilon_ * diagonal;
    std::vector<CubeBitmap> out(query.points.size());
    progress.begin("cones (raster)", query.points.size());
    parallelFor(query.points.size(), threads_, stop, progress, [&](std::size_t i) {
      const double near = std::max(seg.near, eps);
      out[i] = pointCone(*bodies, query.points[i], near, seg.far, eps);
      // Segments wholly inside a solid (docs/design.md §2); optimistic cones stay supersets without.
      if (policy_ != SamplingPolicy::Optimistic) solid::blockInside(out[i], query.points[i], near, seg.far, *solids);
      // The radius, after the line's answer (docs/design.md §2, Probe volume).
      if (seg.radius > 0) dilation::blockNear(out[i], query.points[i], near, seg.far, seg.radius, policy_, *tree);
    });
    progress.end();
    std::vector<ConePtr> cs;
    cs.reserve(out.size());
    for (auto& b : out) cs.push_back(cones.fromCubeBitmap(std::move(b)));
    return cs;
  }

 private:
  // Polygon of a triangle (or segment) on face f in pixel coordinates, after clipping to the
  // face's frustum; returns the vertex count (0: misses the face).
  int clipToFace(const Vec3* in, int count, int f, P2* out) const {
    const auto& fr = cubemap::faceFrame(f);
    // Face coordinates (u, v, w): sc = u / w, tc = v / w; frustum |u| <= w, |v| <= w, w > 0.
    std::array<Vec3, 16> a, b;
    int na = count;
    for (int k = 0; k < count; ++k) a[k] = Vec3(in[k].dot(fr.sAxis), in[k].dot(fr.tAxis), in[k].dot(fr.axis));
    const double tiny = 1e-12;
    auto clip = [&](auto dist) {
      int nb = 0;
      for (int k = 0; k < na; ++k) {
        const Vec3& p = a[k];
        const Vec3& q = a[k + 1 == na ? 0 : k + 1];
        const double dp = dist(p), dq = dist(q);
        if (dp >= 0) b[nb++] = p;
        if ((dp >= 0) != (dq >= 0)) b[nb++] = p + (q - p) * (dp / (dp - dq));
        if (nb >= 15) break;
      }
      na = nb;
      std::copy(b.begin(), b.begin() + nb, a.begin());
    };
    if (count == 2) {
      // A segment: clip parametrically against the five planes.
      double t0 = 0, t1 = 1;
      const Vec3 p = a[0], d = a[1] - a[0];
      const std::array<std::pair<Vec3, double>, 5> planes = {{{Vec3(1, 0, 1), 0}, {Vec3(-1, 0, 1), 0}, {Vec3(0, 1, 1), 0},
                                                              {Vec3(0, -1, 1), 0}, {Vec3(0, 0, 1), -tiny}}};
      for (const auto& [nrm, off] : planes) {
        const double dp = nrm.dot(p) + off, dd = nrm.dot(d);
        if (dd == 0) {
          if (dp < 0) return 0;
          continue;
        }
        const double t = -dp / dd;
        if (dd > 0) t0 = std::max(t0, t);
        else t1 = std::min(t1, t);
        if (t0 > t1) return 0;
      }
      a[0] = p + t0 * d;
      a[1] = p + t1 * d;
      na = 2;
    } else {
      clip([&](const Vec3& q) { return q.z() - tiny; });
      if (na) clip([](const Vec3& q) { return q.z() - q.x(); });
      if (na) clip([](const Vec3& q) { return q.z() + q.x(); });
      if (na) clip([](const Vec3& q) { return q.z() - q.y(); });
      if (na) clip([](const Vec3& q) { return q.z() + q.y(); });
      if (na < 3) return 0;
    }
    const double h = 0.5 * n_;
    for (int k = 0; k < na; ++k) out[k] = {(a[k].x() / a[k].z() + 1) * h, (a[k].y() / a[k].z() + 1) * h};
    return na;
  }

  /// Faces a convex set of points (relative to the query point) may reach.
  static int faceOf(const Vec3& v) {
    const double ax = std::abs(v.x()), ay = std::abs(v.y()), az = std::abs(v.z());
    if (ax >= ay && ax >= az) return v.x() > 0 ? 0 : 1;
    if (ay >= az) return v.y() > 0 ? 2 : 3;
    return v.z() > 0 ? 4 : 5;
  }
  /// True when v lies strictly inside face f's frustum. (strictlyInside() below is the same
  /// test through the face frames; using this one in the clipping path too made GCC 12 inline
  /// less of the centre path: 4.5 % more instructions a point, callgrind.)
  bool inFace(const Vec3& v, int f) const {
    const FaceAxes& a = axes_[static_cast<std::size_t>(f)];
    const double w = a.sw * v[a.iw];
    return w > 0 && std::abs(v[a.is]) < w && std::abs(v[a.it]) < w;
  }
  static bool strictlyInside(const Vec3& v, int f) {
    const auto& fr = cubemap::faceFrame(f);
    const double w = v.dot(fr.axis);
    return w > 0 && std::abs(v.dot(fr.sAxis)) < w && std::abs(v.dot(fr.tAxis)) < w;
  }

  CubeBitmap pointCone(const std::vector<BodyData>& bodies, const Vec3& p, double near, double far, double eps) const {
    const int n = n_;
    const bool optimistic = policy_ == SamplingPolicy::Optimistic;
    const bool halfLine = near <= eps && std::isinf(far);
    const bool contours = optimistic && halfLine;
    Bits blocked(n), centre(contours ? n : 1, false), touched(contours ? n : 1, false);
    P2 poly[16];
    for (const BodyData& body : bodies) {
      if (contours) {
        centre.clear();
        touched.clear();
      }
      // Centre and pessimistic sampling of a solid body: where the point lies decides what must
      // be drawn (see classify).
      bool cullBack = false, belowPlane = false;
      Vec3 plane = Vec3::Zero();
      if (policy_ != SamplingPolicy::Optimistic && body.solid) {
        const Where w = classify(body, p, near);
        if (w.place == Place::Outside) {
          cullBack = true;
        } else if (w.place == Place::Surface && std::isinf(far)) {
          cullBack = belowPlane = true;
          plane = w.normal;
          blockHalfSpace(plane, policy_ == SamplingPolicy::Pessimistic, blocked);
        } else if (w.place == Place::Inside && std::isinf(far)) {
          return CubeBitmap(n, false);  // every half-line leaves the solid through its boundary
        }
      }
      // The occluders first, then the hierarchy front to back; a node is skipped when it lies
      // outside the shell, below the tangent plane of a surface point, or when its box projects
      // onto pixels that are all blocked already (its triangles could only block pixels there).
      // Drawing is a union, so the order changes nothing but the work.
      // Nodes wait in a heap by their squared distance from the point, nearest first.
      std::vector<std::pair<double, int>> heap;
      auto later = [](const std::pair<double, int>& x, const std::pair<double, int>& y) { return x.first > y.first; };
      std::size_t nextOccluder = 0;
      std::pair<double, int> next(0.0, -1);  // a node to take before the heap's top (see below)
      if (!body.nodes.empty()) heap.emplace_back(boxDistance2(body.nodes[0].low() - p, body.nodes[0].high() - p), 0);
      for (;;) {
        std::size_t first, last;
        const bool fromOccluders = nextOccluder < body.occluders.size();
        if (fromOccluders) {
          first = static_cast<std::size_t>(body.occluders[nextOccluder++]);
          last = first + 1;
        } else {
          std::pair<double, int> item;  // the squared distance to the node's box, the node
          if (next.second >= 0) {
            item = next;
            next.second = -1;
          } else {
            if (heap.empty()) break;
            std::pop_heap(heap.begin(), heap.end(), later);
            item = heap.back();
            heap.pop_back();
          }
          const auto [dmin2, index] = item;
          const Node& node = body.nodes[static_cast<std::size_t>(index)];
          const Vec3 lo = node.low() - p, hi = node.high() - p;
          if (dmin2 >= far * far) continue;
          if (lo.cwiseAbs().cwiseMax(hi.cwiseAbs()).squaredNorm() <= near * near) continue;
          if (belowPlane && plane.cwiseProduct(lo).cwiseMax(plane.cwiseProduct(hi)).sum() <= 0) continue;
          if (cullBack && facesAway(node, lo, hi)) continue;
          if (dmin2 > 0) {
            if (policy_ == SamplingPolicy::Center && node.size >= kRaySubtree) {
              // A subtree whose image holds only a few clear centres: cast their rays through it
              // rather than draw its triangles (the same test per centre, see raysBlocked).
              std::array<std::array<int, 3>, kRayCentres> open;
              int k = 0;
              const bool few = boxImageRects(lo, hi, [&](int f, int r0, int r1, int c0, int c1) {
                return blocked.forOpenRows(f, r0, r1, [&](int r) {
                  return blocked.forClear(f, r, c0, c1, [&](int c) {
                    if (k == kRayCentres) return false;
                    open[static_cast<std::size_t>(k++)] = {f, r, c};
                    return true;
                  });
                });
              });
              if (k == 0) continue;  // every pixel it may block is blocked already
              if (few) {
                std::array<Vec3, kRayCentres> dirs;
                const double step = 2.0 / n;
                for (int i = 0; i < k; ++i) {
                  const auto [f, r, c] = open[static_cast<std::size_t>(i)];
                  dirs[static_cast<std::size_t>(i)] = cubemap::faceDirection(f, (c + 0.5) * step - 1.0, (r + 0.5) * step - 1.0);
                }
                for (std::uint32_t m = raysBlocked(body, index, p, dirs.data(), k, near, far, cullBack); m; m &= m - 1) {
                  const auto [f, r, c] = open[static_cast<std::size_t>(std::countr_zero(m))];
                  blocked.set(f, r, c);
                }
                continue;
              }
            } else if (boxImageBlocked(lo, hi, blocked)) {
              continue;
            }
          }
          if (node.count == 0) {
            // The farther child waits in the heap; the nearer one too unless it is nearer than
            // everything waiting there, when it is simply next (the order stays nearest first).
            const Node& a0 = body.nodes[static_cast<std::size_t>(node.first)];
            const Node& a1 = body.nodes[static_cast<std::size_t>(node.first + 1)];
            std::pair<double, int> near0(boxDistance2(a0.low() - p, a0.high() - p), node.first),
                far0(boxDistance2(a1.low() - p, a1.high() - p), node.first + 1);
            if (far0.first < near0.first) std::swap(near0, far0);
            heap.push_back(far0);
            std::push_heap(heap.begin(), heap.end(), later);
            if (near0.first <= heap.front().first) {
              next = near0;
            } else {
              heap.push_back(near0);
              std::push_heap(heap.begin(), heap.end(), later);
            }
            for (int child : {node.first, node.first + 1}) {
              const Node& c = body.nodes[static_cast<std::size_t>(child)];
              // What the node will need when it comes out of the heap: its children's boxes,
              // or its facets (a large mesh does not fit the caches).
              if (c.count == 0) {
                __builtin_prefetch(&body.nodes[static_cast<std::size_t>(c.first)]);
                __builtin_prefetch(&body.nodes[static_cast<std::size_t>(c.first + 1)]);
              } else {
                const char* f0 = reinterpret_cast<const char*>(&body.facets[static_cast<std::size_t>(c.first)]);
                for (std::size_t b = 0; b < static_cast<std::size_t>(c.count) * sizeof(Facet); b += 64) __builtin_prefetch(f0 + b);
              }
            }
            continue;
          }
          first = static_cast<std::size_t>(node.first);
          last = first + static_cast<std::size_t>(node.count);
        }
      for (std::size_t t = first; t < last; ++t) {
        if (!fromOccluders && body.occluder(t)) continue;
        const Facet& facet = body.facets[t];
        Relative rel;
        if (!relative(facet, p, near, far, cullBack, rel)) continue;
        const Vec3& nrm = facet.normal;
        const Vec3* v = rel.v;
        const double h = rel.h;
        const bool inside = rel.inside;
        if (policy_ == SamplingPolicy::Center) {
          drawCentres(v, nrm, h, inside, near, far, blocked);
          continue;
        }
        // Faces to draw on: one, when the whole triangle is strictly inside a face's frustum.
        const int f0 = faceOf(v[0]);
        const bool one = strictlyInside(v[0], f0) && strictlyInside(v[1], f0) && strictlyInside(v[2], f0);
        for (int f = one ? f0 : 0; f < (one ? f0 + 1 : 6); ++f) {
          int count;
          if (one) {
            // Wholly inside this face's frustum: project the corners, nothing to clip.
            const auto& fr = cubemap::faceFrame(f);
            const double hn = 0.5 * n;
            for (int k = 0; k < 3; ++k) {
              const double w = v[k].dot(fr.axis);
              poly[k] = {(v[k].dot(fr.sAxis) / w + 1) * hn, (v[k].dot(fr.tAxis) / w + 1) * hn};
            }
            count = 3;
          } else {
            count = clipToFace(v, 3, f, poly);
          }
          if (count < 3) continue;
          double ymin = poly[0].y, ymax = poly[0].y;
          for (int k = 1; k < count; ++k) {
            ymin = std::min(ymin, poly[k].y);
            ymax = std::max(ymax, poly[k].y);
          }
          if (policy_ == SamplingPolicy::Pessimistic) {
            // Conservative: widened by a hair so rounding never drops a touched pixel.
            const double m = 1e-7;
            const int r0 = std::max(0, static_cast<int>(std::floor(ymin - m))), r1 = std::min(n - 1, static_cast<int>(std::floor(ymax + m)));
            for (int r = r0; r <= r1; ++r) {
              double x0, x1;
              if (!bandRange(poly, count, std::max<double>(r, ymin), std::min<double>(r + 1, ymax), x0, x1)) continue;
              blocked.span(f, r, static_cast<int>(std::floor(x0 - m)), static_cast<int>(std::floor(x1 + m)));
            }
            continue;
          }
          if (optimistic && inside) {
            // Pixels the triangle covers wholly are blocked for any segment.
            const int r0 = std::max(0, static_cast<int>(std::ceil(ymin))), r1 = std::min(n, static_cast<int>(std::floor(ymax)));
            for (int r = r0; r < r1; ++r) {  // rows wholly within the polygon's height
              double x0, x1;
              // The closed pixel square, grown by a hair, must lie inside: a polygon edge on the
              // pixel's border leaves border directions (shared with the neighbour) undecided.
              const double m = 1e-7;
              if (!innerRange(poly, count, r - m, r + 1 + m, x0, x1)) continue;
              blocked.span(f, r, static_cast<int>(std::ceil(x0 + m)), static_cast<int>(std::floor(x1 - m)) - 1);
            }
          }
          if (optimistic && !contours) continue;
          // Centre sampling (the answer for `center`, the first half of the contour test).
          Bits& target = contours ? centre : blocked;
          const int r0 = std::max(0, static_cast<int>(std::ceil(ymin - 0.5))), r1 = std::min(n - 1, static_cast<int>(std::floor(ymax - 0.5)));
          for (int r = r0; r <= r1; ++r) {
            double x0, x1;
            const double y = r + 0.5;
            if (!bandRange(poly, count, y, y, x0, x1)) continue;
            const int c0 = static_cast<int>(std::ceil(x0 - 0.5)), c1 = static_cast<int>(std::floor(x1 - 0.5));
            if (inside) {
              target.span(f, r, c0, c1);
              continue;
            }
            for (int c = std::max(c0, 0); c <= std::min(c1, n - 1); ++c) {
              const Vec3 d = cubemap::faceDirection(f, 2.0 * (c + 0.5) / n - 1.0, 2.0 * (r + 0.5) / n - 1.0);
              const double nd = nrm.dot(d);
              if (nd == 0) continue;
              const double tt = h / nd * d.norm();  // distance along the unit ray
              if (tt > near && tt < far) target.set(f, r, c);
            }
          }
          if (contours && !inside) {
            // A facet the ε-ball cuts: its edges bound what it blocks.
            for (int k = 0; k < 3; ++k) markEdge(v[k], v[(k + 1) % 3], touched);
          }
        }
      }
      }
      if (contours) {
        for (const Edge& e : body.edges) {
          const Vec3 a = body.vertices[static_cast<std::size_t>(e.a)] - p, b = body.vertices[static_cast<std::size_t>(e.b)] - p;
          bool contour = e.f1 < 0;
          if (!contour) {
            const double s0 = body.facets[static_cast<std::size_t>(e.f0)].normal.dot(a), s1 = body.facets[static_cast<std::size_t>(e.f1)].normal.dot(a);
            const double tol = 1e-12 * diagonalOf(a, b);
            contour = std::abs(s0) <= tol || std::abs(s1) <= tol || ((s0 < 0) != (s1 < 0));
          }
          if (contour) markEdge(a, b, touched);
        }
        blocked.orAndNot(centre, touched);
      }
    }
    return CubeBitmap::fromWords(n, blocked.inverted());
  }

  /// Depth-first walk of a body's hierarchy: calls visit(leaf) for every leaf whose path
  /// prune(node) does not cut, until visit returns false.
  template <class Prune, class Visit>
  static void walk(const BodyData& body, Prune&& prune, Visit&& visit) {
    if (body.nodes.empty()) return;
    std::vector<int> stack = {0};
    while (!stack.empty()) {
      const Node& node = body.nodes[static_cast<std::size_t>(stack.back())];
      stack.pop_back();
      if (prune(node)) continue;
      if (node.count == 0) {
        stack.push_back(node.first);
        stack.push_back(node.first + 1);
      } else if (!visit(node)) {
        return;
      }
    }
  }

  enum class Place { Unknown, Outside, Inside, Surface };
  struct Where {
    Place place = Place::Unknown;
    Vec3 normal = Vec3::Zero();  ///< Surface: the outward normal of the facets the point is on
  };

  /// Where a point lies relative to a solid body (BodyData::solid), for centre sampling:
  ///  - Surface: every facet within `tau` of the point lies in one plane with one normal, and the
  ///    point lies on that plane within kFlat * tau (the point is on a face, not near its edges):
  ///    a half-line into the solid (d . normal < 0) leaves it beyond tau, and one out of it meets a
  ///    facet facing the point first (but for directions within kFlat radians of the plane);
  ///  - Outside / Inside: no facet within tau, and the first facet a ray meets faces the point
  ///    (outside) or away from it (inside); a ray that passes near an edge or grazes a facet is
  ///    ambiguous, and after three such rays the answer is Unknown;
  ///  - Unknown: several planes within tau (an edge or a corner), or no clear ray: draw everything.
  static Where classify(const BodyData& body, const Vec3& p, double tau) {
    Where w;
    if (body.nodes.empty()) return w;
    int found = 0;
    bool coplanar = true;
    walk(body, [&](const Node& node) { return boxDistance2(node.low() - p, node.high() - p) > tau * tau; }, [&](const Node& node) {
      for (int t = node.first; t < node.first + node.count; ++t) {
        const auto u = static_cast<std::size_t>(t);
        const Facet& facet = body.facets[u];
        if (geometry::pointTriangleDistance(p, facet.v[0], facet.v[1], facet.v[2]) > tau) continue;
        // On the facet's plane, within the flatness tolerance (see drawCentres), and one plane.
        if (std::abs(facet.normal.dot(facet.v[0] - p)) > kFlat * tau) coplanar = false;
        if (found++ == 0) w.normal = facet.normal;
        else if (w.normal.dot(facet.normal) < 1 - 1e-12) coplanar = false;
      }
      return coplanar;
    });
    if (found > 0) {
      w.place = coplanar ? Place::Surface : Place::Unknown;
      return w;
    }
    static const std::array<Vec3, 3> rays = {Vec3(0.5773, 0.6192, 0.5323).normalized(), Vec3(-0.3187, 0.8125, -0.4881).normalized(),
                                             Vec3(0.7071, -0.4109, -0.5755).normalized()};
    for (const Vec3& d : rays) {
      const Hit hit = firstHit(body, p, d);
      if (hit.ambiguous) continue;
      w.place = hit.triangle < 0 || body.facets[static_cast<std::size_t>(hit.triangle)].normal.dot(d) < 0 ? Place::Outside : Place::Inside;
      return w;
    }
    return w;
  }

  struct Hit {
    int triangle = -1;  ///< -1: the ray meets nothing
    bool ambiguous = false;
  };

  /// The first facet a ray from p along the unit direction d meets; ambiguous when the nearest
  /// candidate passes within a hair of a facet's boundary or grazes its plane.
  static Hit firstHit(const BodyData& body, const Vec3& p, const Vec3& d) {
    Hit hit;
    double best = std::numeric_limits<double>::infinity(), nearestDoubt = best;
    const Vec3 inv(1 / d.x(), 1 / d.y(), 1 / d.z());
    auto missed = [&](const Node& node) {  // the ray's slab interval through the box
      const Vec3 a = (node.low() - p).cwiseProduct(inv), b = (node.high() - p).cwiseProduct(inv);
      const double t0 = std::max(a.cwiseMin(b).maxCoeff(), 0.0), t1 = a.cwiseMax(b).minCoeff();
      return t0 > t1 || t0 > std::min(best, nearestDoubt);
    };
    walk(body, missed, [&](const Node& node) {
      for (int t = node.first; t < node.first + node.count; ++t) {
        const auto u = static_cast<std::size_t>(t);
        const Facet& facet = body.facets[u];
        const Vec3& v0 = facet.v[0];
        const Vec3 e1 = facet.v[1] - v0, e2 = facet.v[2] - v0;
        const Vec3 pv = d.cross(e2);
        const double det = e1.dot(pv);
        const Vec3 tv = p - v0;
        const Vec3 qv = tv.cross(e1);
        const bool grazing = std::abs(facet.normal.dot(d)) < 1e-6;
        if (det == 0) {
          if (std::abs(facet.normal.dot(tv)) <= 1e-9 * (e1.norm() + tv.norm())) nearestDoubt = std::min(nearestDoubt, 0.0);
          continue;
        }
        const double bu = tv.dot(pv) / det, bv = d.dot(qv) / det, tt = e2.dot(qv) / det;
        const double m = 1e-9;
        if (tt <= 0 || bu < -m || bv < -m || bu + bv > 1 + m) continue;
        if (grazing || bu < m || bv < m || bu + bv > 1 - m) nearestDoubt = std::min(nearestDoubt, tt);
        else if (tt < best) {
          best = tt;
          hit.triangle = t;
        }
      }
      return true;
    });
    hit.ambiguous = nearestDoubt <= best;
    return hit;
  }

  /// A facet relative to the query point, once it passed the tests every drawn facet passes.
  struct Relative {
    Vec3 v[3];    ///< corners relative to the point
    double h;     ///< signed distance of the facet's plane from the point
    bool inside;  ///< wholly inside the shell (near, far): no depth test per pixel
  };

  /// False when the facet cannot block a direction within the shell (near, far): flat for centre
  /// sampling (see kFlat), facing away from a point outside a solid (`cullBack`), wholly inside
  /// the near ball or wholly beyond far.
  bool relative(const Facet& facet, const Vec3& p, double near, double far, bool cullBack, Relative& rel) const {
    rel.v[0] = facet.v[0] - p;
    const double h = rel.h = facet.normal.dot(rel.v[0]);
    // Flat for centre sampling, or facing away (hidden behind a facet that faces the point). (The
    // tests are combined with & and | rather than && and || here and in the hot loops below: one
    // branch on data the predictor cannot learn instead of several.)
    if (((policy_ == SamplingPolicy::Center) & (std::abs(h) < kFlat * near)) | (cullBack & (h >= 0))) return false;
    rel.v[1] = facet.v[1] - p;
    rel.v[2] = facet.v[2] - p;
    const double dmax2 = std::max({rel.v[0].squaredNorm(), rel.v[1].squaredNorm(), rel.v[2].squaredNorm()});
    if (dmax2 <= near * near || std::abs(h) >= far) return false;
    // The plane distance bounds the distance to the triangle from below; only near misses need
    // the exact distance.
    rel.inside = dmax2 < far * far && std::abs(h) > near;
    if (!rel.inside) {
      const double dmin = geometry::pointTriangleDistance(Vec3::Zero(), rel.v[0], rel.v[1], rel.v[2]);
      if (dmin >= far) return false;
      rel.inside = dmax2 < far * far && dmin > near;
    }
    return true;
  }

  /// Subtrees of at least kRaySubtree triangles whose image holds at most kRayCentres clear
  /// pixel centres are ray-cast instead of drawn.
  static constexpr int kRaySubtree = 8;
  static constexpr int kRayCentres = 8;

  /// Centre sampling of a few directions through a subtree, together: bit i of the result is
  /// set when the ray from p along d[i] (not unit) meets, within (near, far), a facet of the
  /// subtree that drawing would draw. The test is drawCentres' own: d lies in the cone of the
  /// facet's corners (three edge functions) and, for a facet not wholly inside the shell, the
  /// plane's distance along d is in range. The rays share the walk and each facet's set-up; a
  /// node is entered by the rays that pass through its box, a blocked ray leaves the walk.
  std::uint32_t raysBlocked(const BodyData& body, int root, const Vec3& p, const Vec3* d, int count, double near, double far,
                            bool cullBack) const {
    std::array<double, kRayCentres> length;
    for (int i = 0; i < count; ++i) length[static_cast<std::size_t>(i)] = d[i].norm();
    static_assert(kRayCentres < 32, "one bit a ray");
    const std::uint32_t all = (1U << count) - 1U;
    std::uint32_t hit = 0;
    std::array<std::pair<int, std::uint32_t>, kMaxDepth + 2> stack;  // a depth-first walk holds at most depth + 1
    int top = 0;
    stack[top++] = {root, all};
    while (top > 0) {
      const auto [index, entering] = stack[--top];
      std::uint32_t rays = entering & ~hit;
      if (rays == 0) continue;
      const Node& node = body.nodes[static_cast<std::size_t>(index)];
      const Vec3 lo = node.low() - p, hi = node.high() - p;
      // Each ray's parameter interval through the box (slabs; a zero component keeps the slab
      // whole when the point's coordinate is inside it).
      for (std::uint32_t m = rays; m; m &= m - 1) {
        const int i = std::countr_zero(m);
        const Vec3& di = d[i];
        double t0 = 0, t1 = std::numeric_limits<double>::infinity();
        bool miss = false;
        for (int a = 0; a < 3 && !miss; ++a) {
          if (di[a] == 0) {
            miss = lo[a] > 0 || hi[a] < 0;
            continue;
          }
          const double x = lo[a] / di[a], y = hi[a] / di[a];
          t0 = std::max(t0, std::min(x, y));
          t1 = std::min(t1, std::max(x, y));
          miss = t0 > t1;
        }
        if (miss || t0 * length[static_cast<std::size_t>(i)] >= far) rays &= ~(1U << i);
      }
      if (rays == 0) continue;
      if (node.count == 0) {
        if (top + 2 > static_cast<int>(stack.size())) throw PluginError("raster: a hierarchy deeper than kMaxDepth levels");  // not built
        stack[top++] = {node.first, rays};
        stack[top++] = {node.first + 1, rays};
        continue;
      }
      for (int t = node.first; t < node.first + node.count && rays; ++t) {
        const auto u = static_cast<std::size_t>(t);
        if (body.occluder(u)) continue;  // drawn first
        const Facet& facet = body.facets[u];
        Relative rel;
        if (!relative(facet, p, near, far, cullBack, rel)) continue;
        const Vec3* v = rel.v;
        Vec3 e0 = v[1].cross(v[2]), e1 = v[2].cross(v[0]), e2 = v[0].cross(v[1]);
        const double det = v[0].dot(e0);
        if (det == 0) continue;
        if (det < 0) e0 = -e0, e1 = -e1, e2 = -e2;
        for (std::uint32_t m = rays; m; m &= m - 1) {
          const int i = std::countr_zero(m);
          const Vec3& di = d[i];
          const double g0 = e0.dot(di), g1 = e1.dot(di), g2 = e2.dot(di);
          if ((g0 < 0) | (g1 < 0) | (g2 < 0)) continue;
          if (!rel.inside) {
            const double nd = facet.normal.dot(di);
            if (nd == 0) continue;
            const double tt = rel.h / nd * length[static_cast<std::size_t>(i)];
            if (!(tt > near && tt < far)) continue;
          }
          hit |= 1U << i;
          rays &= ~(1U << i);
        }
      }
      if (hit == all) return hit;
    }
    return hit;
  }

  /// Sets every pixel whose centre direction d has d . normal <= 0 (the half-space below a
  /// surface point's tangent plane); `touching`: every pixel whose closed square reaches
  /// d . normal <= sqrt(3) kFlat (|d| <= sqrt(3) on a face), which holds every direction within
  /// kFlat radians above the plane, where a ray from a point on it may still meet the face.
  void blockHalfSpace(const Vec3& normal, bool touching, Bits& blocked) const {
    const double step = 2.0 / n_, margin = touching ? std::sqrt(3.0) * kFlat : 0.0;
    for (int f = 0; f < cubemap::kFaces; ++f) {
      const FaceAxes& a = axes_[static_cast<std::size_t>(f)];
      // g = margin - normal . d, with sc = x step - 1, tc = y step - 1 in pixel coordinates (x, y).
      const double ew = -a.sw * normal[a.iw], es = -a.ss * normal[a.is], et = -a.st * normal[a.it];
      const double Bc = es * step, Br = et * step, q = Bc != 0 ? -1 / Bc : 0.0;
      if (!touching) {
        // g at the centres is linear in (column, row): a face wholly on one side is decided at
        // its corner centres.
        const double g0 = ew + (0.5 * step - 1) * (es + et), reach = n_ - 1;
        if (g0 + std::min(0.0, Bc) * reach + std::min(0.0, Br) * reach >= 0) {
          for (int r = 0; r < n_; ++r) blocked.span(f, r, 0, n_ - 1);
          continue;
        }
        if (g0 + std::max(0.0, Bc) * reach + std::max(0.0, Br) * reach < 0) continue;
      }
      for (int r = 0; r < n_; ++r) {
        double lo = 0, hi = n_ - 1;
        if (touching) {
          // The square's largest g: at the better row edge, then at column c or c + 1.
          const double val = ew - es - et + margin + Br * (Br > 0 ? r + 1 : r);
          if (Bc > 0) lo = std::max(lo, val * q - 1 - 1e-9);
          else if (Bc < 0) hi = std::min(hi, val * q + 1e-9);
          else if (val < 0) continue;
        } else {
          const double val = ew + (0.5 * step - 1) * (es + et) + Br * r;
          if (Bc > 0) lo = std::max(lo, val * q);
          else if (Bc < 0) hi = std::min(hi, val * q);
          else if (val < 0) continue;
        }
        if (lo <= hi) blocked.span(f, r, ceilInt(lo), floorInt(hi));
      }
    }
  }

  /// True when every triangle of the node faces away from the point (which is the origin; the
  /// box is relative to it): n . y >= 0 for every normal n in the node's cone and y in the box,
  /// which holds when cos(alpha) min(axis . y) >= sin(alpha) max |y|.
  static bool facesAway(const Node& node, const Vec3& lo, const Vec3& hi) {
    if (node.cosAlpha <= 0) return false;
    const Vec3 axis(node.axis[0], node.axis[1], node.axis[2]);
    const double minAxis = axis.cwiseProduct(lo).cwiseMin(axis.cwiseProduct(hi)).sum();
    if (minAxis < 0) return false;
    return node.cosAlpha * minAxis >= node.sinAlpha * lo.cwiseAbs().cwiseMax(hi.cwiseAbs()).norm();
  }

  /// Squared distance from the point (the origin) to a box given relative to it.
  static double boxDistance2(const Vec3& lo, const Vec3& hi) {
    return lo.cwiseMax(-hi).cwiseMax(0.0).squaredNorm();
  }

  /// True when every pixel the box (relative to the point, which lies outside it) may block is
  /// set in `bits` already: for `center` the pixels whose centres lie in the rectangle bounding
  /// the box's image on each face, for the other policies every pixel that rectangle touches.
  /// The box's triangles can only block pixels there, and drawing is a union.
  bool boxImageBlocked(const Vec3& lo, const Vec3& hi, const Bits& bits) const {
    return boxImageRects(lo, hi, [&](int f, int r0, int r1, int c0, int c1) { return bits.rectSet(f, r0, r1, c0, c1); });
  }

  /// Calls fn(face, r0, r1, c0, c1) for the pixel rectangle the box's image may reach on each
  /// face it reaches (see boxImageBlocked), until fn returns false; returns false when it did.
  template <class Fn>
  bool boxImageRects(const Vec3& lo, const Vec3& hi, Fn&& fn) const {
    const double hn = 0.5 * n_;
    const bool centres = policy_ == SamplingPolicy::Center;
    for (int f = 0; f < cubemap::kFaces; ++f) {
      const FaceAxes& a = axes_[static_cast<std::size_t>(f)];
      // Ranges of the face coordinates (u, v, w) over the box.
      auto range = [&](int i, double sign, double& r0, double& r1) {
        r0 = sign > 0 ? lo[i] : -hi[i];
        r1 = sign > 0 ? hi[i] : -lo[i];
      };
      double u0, u1, v0, v1, w0, w1;
      range(a.iw, a.sw, w0, w1);
      if (w1 <= 0) continue;  // wholly behind this face
      range(a.is, a.ss, u0, u1);
      range(a.it, a.st, v0, v1);
      if (u0 >= w1 || u1 <= -w1 || v0 >= w1 || v1 <= -w1) continue;  // outside its frustum
      // Bounds of u / w and v / w over the box's part in front of the face.
      // (Reciprocals once: a division costs many multiplications; the rounding is covered by
      // the slack of the pixel bounds below.)
      const double i1 = 1 / w1, i0 = w0 > 0 ? 1 / w0 : 0.0;
      auto ratio = [&](double x0, double x1, double& s0, double& s1) {
        if (w0 > 0) {
          s0 = std::min(x0 * i0, x0 * i1);
          s1 = std::max(x1 * i0, x1 * i1);
        } else {
          s0 = x0 >= 0 ? x0 * i1 : -1.0;
          s1 = x1 <= 0 ? x1 * i1 : 1.0;
        }
        s0 = std::max(s0, -1.0);
        s1 = std::min(s1, 1.0);
      };
      double s0, s1, t0, t1;
      ratio(u0, u1, s0, s1);
      ratio(v0, v1, t0, t1);
      int c0, c1, r0, r1;
      if (centres) {
        c0 = std::max(0, ceilInt((s0 + 1) * hn - 0.5 - 1e-9));
        c1 = std::min(n_ - 1, floorInt((s1 + 1) * hn - 0.5 + 1e-9));
        r0 = std::max(0, ceilInt((t0 + 1) * hn - 0.5 - 1e-9));
        r1 = std::min(n_ - 1, floorInt((t1 + 1) * hn - 0.5 + 1e-9));
      } else {
        c0 = std::max(0, floorInt((s0 + 1) * hn - 1e-7));
        c1 = std::min(n_ - 1, floorInt((s1 + 1) * hn + 1e-7));
        r0 = std::max(0, floorInt((t0 + 1) * hn - 1e-7));
        r1 = std::min(n_ - 1, floorInt((t1 + 1) * hn + 1e-7));
      }
      if (c0 <= c1 && r0 <= r1 && !fn(f, r0, r1, c0, c1)) return false;
    }
    return true;
  }

  /// A facet whose plane passes within kFlat * near of the point meets a ray beyond `near` only
  /// in directions within kFlat radians of its plane: centre sampling counts those as grazing
  /// and skips the facet (its pixels would otherwise need a depth test each, a hemisphere of them
  /// for a point on the facet).
  static constexpr double kFlat = 1e-6;

  /// Centre sampling of one triangle (vertices relative to the point) without clipping: a pixel
  /// centre's ray d meets the triangle iff d lies in the cone the vertices span, i.e. iff the
  /// three edge functions (v_i x v_i+1) . d have the sign of det(v0, v1, v2). On a face they are
  /// linear in the pixel's column and row, so each row's run of inside centres comes from three
  /// multiply-adds; triangles behind or beside a face are rejected by their vertices' outcodes.
  void drawCentres(const Vec3 v[3], const Vec3& nrm, double h, bool inside, double near, double far, Bits& blocked) const {
    // Most triangles lie inside one face's frustum (all corners on the face the first projects
    // to); then only that face is drawn, and one wholly inside the shell in that face's pixels.
    int only = faceOf(v[0]);
    if (!(inFace(v[1], only) && inFace(v[2], only) && inFace(v[0], only))) only = -1;
    if (inside && only >= 0) {
      drawInFace(v, only, blocked);
      return;
    }
    Vec3 e[3] = {v[1].cross(v[2]), v[2].cross(v[0]), v[0].cross(v[1])};
    const double det = v[0].dot(e[0]);
    if (det == 0) return;  // the triangle's plane holds the point: its cone is flat
    if (det < 0)
      for (Vec3& x : e) x = -x;
    const int n = n_;
    const double step = 2.0 / n, half = 0.5 * n;  // sc of column c is (c + 1/2) * step - 1
    for (int f = only < 0 ? 0 : only; f < (only < 0 ? cubemap::kFaces : only + 1); ++f) {
      const FaceAxes& a = axes_[static_cast<std::size_t>(f)];
      double w[3], u[3], t[3];
      for (int k = 0; k < 3; ++k) {
        w[k] = a.sw * v[k][a.iw];
        u[k] = a.ss * v[k][a.is];
        t[k] = a.st * v[k][a.it];
      }
      if ((w[0] <= 0) & (w[1] <= 0) & (w[2] <= 0)) continue;
      if (((u[0] > w[0]) & (u[1] > w[1]) & (u[2] > w[2])) | ((u[0] < -w[0]) & (u[1] < -w[1]) & (u[2] < -w[2])) |
          ((t[0] > w[0]) & (t[1] > w[1]) & (t[2] > w[2])) | ((t[0] < -w[0]) & (t[1] < -w[1]) & (t[2] < -w[2])))
        continue;
      // Edge i on this face: es * sc + et * tc + ew >= 0.
      double es[3], et[3], ew[3];
      for (int i = 0; i < 3; ++i) {
        ew[i] = a.sw * e[i][a.iw];
        es[i] = a.ss * e[i][a.is];
        et[i] = a.st * e[i][a.it];
      }
      double smin, smax, tmin, tmax;
      if (w[0] > 0 && w[1] > 0 && w[2] > 0) {
        // In front of the face: the image is the triangle of the projected corners.
        const double q0 = 1 / w[0], q1 = 1 / w[1], q2 = 1 / w[2];
        const double s0 = u[0] * q0, s1 = u[1] * q1, s2 = u[2] * q2, t0 = t[0] * q0, t1 = t[1] * q1, t2 = t[2] * q2;
        smin = std::min({s0, s1, s2}), smax = std::max({s0, s1, s2});
        tmin = std::min({t0, t1, t2}), tmax = std::max({t0, t1, t2});
      } else if (inside ? !clippedImageRect(w, u, t, 0.5 * near, smin, smax, tmin, tmax) : !imageRect(es, et, ew, smin, smax, tmin, tmax)) {
        continue;
      }
      // Rows and columns whose centres may lie in the image (widened by a hair for rounding;
      // the edge functions below decide). Nothing to do when they are all blocked already.
      auto lowIndex = [&](double x) { return std::max(0, ceilInt((std::max(x, -1.0) + 1) * half - 0.5 - 1e-7)); };
      auto highIndex = [&](double x) { return std::min(n - 1, floorInt((std::min(x, 1.0) + 1) * half - 0.5 + 1e-7)); };
      const int r0 = lowIndex(tmin), r1 = highIndex(tmax);
      if (r0 > r1) continue;
      {
        const int c0 = lowIndex(smin), c1 = highIndex(smax);
        if (c0 > c1) continue;
        if (blocked.rectSet(f, r0, r1, c0, c1)) continue;
        if (inside && (r1 - r0 + 1) * (c1 - c0 + 1) <= 4) {
          // A small image: test its few centres one by one.
          for (int r = r0; r <= r1; ++r) {
            const double tc = (r + 0.5) * step - 1.0;
            for (int c = c0; c <= c1; ++c) {
              const double sc = (c + 0.5) * step - 1.0;
              if ((es[0] * sc + et[0] * tc + ew[0] >= 0) & (es[1] * sc + et[1] * tc + ew[1] >= 0) & (es[2] * sc + et[2] * tc + ew[2] >= 0))
                blocked.set(f, r, c);
            }
          }
          continue;
        }
      }
      // E_i(col, row) = es ((col + 1/2) step - 1) + et ((row + 1/2) step - 1) + ew = c0 + cc col + cr row.
      // Per row an edge bounds the columns from below (cc > 0) or above (cc < 0) by a linear
      // function of the row, or (cc = 0) keeps or drops the whole row.
      RowBounds rows;
      for (int i = 0; i < 3; ++i) rows.add(es[i] * step, et[i] * step, ew[i] + (0.5 * step - 1) * (es[i] + et[i]));
      if (inside) {
        blocked.forOpenRows(f, r0, r1, [&](int r) {
          int cl, ch;
          if (rows.columns(r, 0, n - 1, cl, ch)) blocked.span(f, r, cl, ch);
          return true;
        });
        continue;
      }
      // Depth per pixel: the ray d = axis + sc sAxis + tc tAxis meets the plane at distance
      // h |d| / (n . d), with n . d = ndRow + ndCol * col.
      const double nw = a.sw * nrm[a.iw], ns = a.ss * nrm[a.is], nt = a.st * nrm[a.it];
      blocked.forOpenRows(f, r0, r1, [&](int r) {
        int cl, ch;
        if (!rows.columns(r, 0, n - 1, cl, ch)) return true;
        const double tc = (r + 0.5) * step - 1.0, ndRow = nw + nt * tc + ns * (0.5 * step - 1.0), ndCol = ns * step;
        for (int c = cl; c <= ch; ++c) {
          const double sc = (c + 0.5) * step - 1.0, nd = ndRow + ndCol * c;
          if (nd == 0) continue;
          const double tt = h / nd * std::sqrt(1.0 + sc * sc + tc * tc);
          if (tt > near && tt < far) blocked.set(f, r, c);
        }
        return true;
      });
    }
  }

  /// Centre sampling of a triangle wholly inside the shell and strictly inside face f's frustum
  /// (the common case): its corners are projected to pixel coordinates (x, y), where the centre
  /// of column c, row r lies at (c, r), and it is drawn there like any 2D triangle. The image
  /// is tested against what is blocked before any edge function is set up. Each edge function
  /// is computed from its endpoints in a fixed order (whichever comes first in x, then y), so
  /// that two facets sharing an edge get exactly opposite functions and the same column bound
  /// in every row: a centre on the edge is drawn by both and never falls between them.
  void drawInFace(const Vec3 v[3], int f, Bits& blocked) const {
    const FaceAxes& a = axes_[static_cast<std::size_t>(f)];
    const int n = n_;
    const double half = 0.5 * n, offset = half - 0.5;
    double x[3], y[3];
    for (int k = 0; k < 3; ++k) {
      const double q = half / (a.sw * v[k][a.iw]);
      x[k] = a.ss * v[k][a.is] * q + offset;
      y[k] = a.st * v[k][a.it] * q + offset;
    }
    // Inside the frustum, -1/2 < x, y < n - 1/2: the conversions below stay in range.
    const int c0 = std::max(0, ceilInt(std::min({x[0], x[1], x[2]}) - 1e-7)), c1 = std::min(n - 1, floorInt(std::max({x[0], x[1], x[2]}) + 1e-7));
    if (c0 > c1) return;
    const int r0 = std::max(0, ceilInt(std::min({y[0], y[1], y[2]}) - 1e-7)), r1 = std::min(n - 1, floorInt(std::max({y[0], y[1], y[2]}) + 1e-7));
    if (r0 > r1 || blocked.rectSet(f, r0, r1, c0, c1)) return;
    const double area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    if (area == 0) return;  // seen edge-on
    // Edge i: A x + B y + C >= 0 inside.
    double A[3], B[3], C[3];
    for (int i = 0; i < 3; ++i) {
      const int j = i == 2 ? 0 : i + 1;
      const bool swap = (x[j] < x[i]) | ((x[j] == x[i]) & (y[j] < y[i]));
      const int s = swap ? j : i, t = swap ? i : j;
      const double sign = (area > 0) != swap ? 1.0 : -1.0;
      const double dx = x[t] - x[s], dy = y[t] - y[s];
      A[i] = -sign * dy;
      B[i] = sign * dx;
      C[i] = sign * (dy * x[s] - dx * y[s]);
    }
    if ((r1 - r0 + 1) * (c1 - c0 + 1) <= 4) {
      // A small image: test its few centres one by one.
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c)
          if ((A[0] * c + B[0] * r + C[0] >= 0) & (A[1] * c + B[1] * r + C[1] >= 0) & (A[2] * c + B[2] * r + C[2] >= 0)) blocked.set(f, r, c);
      return;
    }
    RowBounds rows;
    for (int i = 0; i < 3; ++i) rows.add(A[i], B[i], C[i]);
    blocked.forOpenRows(f, r0, r1, [&](int r) {
      int cl, ch;
      if (rows.columns(r, c0, c1, cl, ch)) blocked.span(f, r, cl, ch);
      return true;
    });
  }

  /// The bounding box of the image on a face of a triangle (face coordinates w, u, t of its
  /// corners) that reaches behind the face's plane, for a triangle wholly farther than `near`
  /// from the point: the triangle clipped to w >= near / 2, projected (the part cut off lies
  /// within near / 2 of the plane but farther than near from the point, so it projects outside
  /// the face's square); false when the image misses the square.
  static bool clippedImageRect(const double* w, const double* u, const double* t, double wmin, double& smin, double& smax, double& tmin,
                               double& tmax) {
    smin = tmin = std::numeric_limits<double>::infinity();
    smax = tmax = -smin;
    auto add = [&](double ww, double uu, double tt) {
      const double q = 1 / ww;
      smin = std::min(smin, uu * q), smax = std::max(smax, uu * q);
      tmin = std::min(tmin, tt * q), tmax = std::max(tmax, tt * q);
    };
    for (int k = 0; k < 3; ++k) {
      const int j = k == 2 ? 0 : k + 1;
      if (w[k] >= wmin) add(w[k], u[k], t[k]);
      if ((w[k] >= wmin) != (w[j] >= wmin)) {
        const double s = (wmin - w[k]) / (w[j] - w[k]);
        add(wmin, u[k] + (u[j] - u[k]) * s, t[k] + (t[j] - t[k]) * s);
      }
    }
    if (!(smin <= smax)) return false;  // wholly behind
    smin = std::max(smin, -1.0), smax = std::min(smax, 1.0);
    tmin = std::max(tmin, -1.0), tmax = std::min(tmax, 1.0);
    return smin <= smax && tmin <= tmax;
  }

  /// The bounding box of the part of a face's square [-1, 1]^2 where the three edge functions
  /// es * sc + et * tc + ew are >= 0 (the square clipped by three lines); false when empty.
  static bool imageRect(const double* es, const double* et, const double* ew, double& smin, double& smax, double& tmin, double& tmax) {
    P2 a[8] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, b[8];
    int na = 4;
    for (int i = 0; i < 3 && na > 0; ++i) {
      int nb = 0;
      for (int k = 0; k < na; ++k) {
        const P2& p = a[k];
        const P2& q = a[k + 1 == na ? 0 : k + 1];
        const double dp = es[i] * p.x + et[i] * p.y + ew[i], dq = es[i] * q.x + et[i] * q.y + ew[i];
        if (dp >= 0) b[nb++] = p;
        if ((dp >= 0) != (dq >= 0)) {
          const double s = dp / (dp - dq);
          b[nb++] = {p.x + (q.x - p.x) * s, p.y + (q.y - p.y) * s};
        }
      }
      na = nb;
      std::copy(b, b + nb, a);
    }
    if (na == 0) return false;
    smin = smax = a[0].x;
    tmin = tmax = a[0].y;
    for (int k = 1; k < na; ++k) {
      smin = std::min(smin, a[k].x);
      smax = std::max(smax, a[k].x);
      tmin = std::min(tmin, a[k].y);
      tmax = std::max(tmax, a[k].y);
    }
    return true;
  }


  static double diagonalOf(const Vec3& a, const Vec3& b) { return std::max({1.0, a.norm(), b.norm()}); }

  /// Marks every pixel whose closed square the projected segment (a, b) touches.
  void markEdge(const Vec3& a, const Vec3& b, Bits& touched) const {
    const Vec3 seg[2] = {a, b};
    P2 q[16];
    for (int f = 0; f < 6; ++f) {
      if (clipToFace(seg, 2, f, q) < 2) continue;
      const P2 poly[2] = {q[0], q[1]};
      const double ymin = std::min(poly[0].y, poly[1].y), ymax = std::max(poly[0].y, poly[1].y);
      // Every pixel whose closed square the segment touches, widened by a hair for rounding.
      const double m = 1e-7;
      const int r0 = std::max(0, static_cast<int>(std::floor(ymin - m))), r1 = std::min(n_ - 1, static_cast<int>(std::floor(ymax + m)));
      for (int r = r0; r <= r1; ++r) {
        double x0, x1;
        if (!bandRange(poly, 2, std::max<double>(r - m, ymin), std::min<double>(r + 1 + m, ymax), x0, x1)) continue;
        touched.span(f, r, static_cast<int>(std::floor(x0 - m)), static_cast<int>(std::floor(x1 + m)));
      }
    }
  }

  int n_;
  double epsilon_;
  int threads_;
  std::array<FaceAxes, cubemap::kFaces> axes_;
  SamplingPolicy policy_;
  std::mutex mutex_;
  std::shared_ptr<const std::vector<BodyData>> bodies_;
  std::shared_ptr<const solid::SolidIndex> solids_;
  std::vector<bool> closed_;  ///< per body: a solid (solid::SolidIndex holds it)
  std::shared_ptr<const dilation::ObstacleIndex> tree_;  ///< for dilated segments, made on first use
  double diagonal_ = 1.0;
};

}  // namespace

VANTAGE_PLUGINS("raster",
    factoryOf<AccessibilityBackend>(
        "raster", "1.0.0",
        "CPU software rasterizer into cube-map bitmaps, all cores: centre, pessimistic (conservative "
        "rasterization) and optimistic (whole-pixel cover and contour edges) sampling, truncated segments.",
        {ParamSpec::integer("resolution", 32, 8, 1024, "pixels per cube-face edge (N of the 6 x N x N map)"),
         ParamSpec::choice("policy", "center", {"center", "pessimistic", "optimistic"},
                           "sampling policy: center = pixel-centre rays; pessimistic = only wholly free pixels; "
                           "optimistic = every pixel with a free direction"),
         ParamSpec::real("epsilon", 1e-6, 1e-12, 1e-2,
                         "obstacle geometry within epsilon x (scene bounding-box diagonal) of the point is ignored"),
         ParamSpec::integer("threads", 0, 0, 256, "worker threads over points (0: all cores)")},
        [](const ParamValues& p) { return new Raster(p); }))

}  // namespace vantage::plugins


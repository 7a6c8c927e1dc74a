// dilation::blockNear's two shortcuts (framework/include/vantage/Dilation.h) — the silhouette
// rule, which tries far triangles that face one way only along their silhouette edges (or not
// at all), and the plane rule,
// which blocks the band along a face at once — against the same function over the bare tree
// (each triangle within reach tried on each free pixel of its box): the same cones under
// centre and pessimistic sampling, on real parts from the sides of the cone the backends start
// from (raster's cones of the segment as a line); under optimistic sampling, where only the plane
// rule runs, the pixels it adds are blocked in every direction sampled by the solid-aware
// reference. And both rules do fire on those parts.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <utility>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "vantage/Dilation.h"
#include "vantage/Feature.h"
#include "vantage/MeshGeometry.h"
#include "vantage/Solid.h"

namespace vantage {
namespace {

using test::host;

std::vector<TriangleTree::Triangle> trianglesOf(const Scene& scene) {
  std::vector<TriangleTree::Triangle> tris;
  for (std::size_t b = 0; b < scene.bodies.size(); ++b) {
    const TriangleMesh& m = scene.bodies[b].mesh;
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
      if (m.areaNormal(t).squaredNorm() > 0) tris.push_back({m.vertex(t, 0), m.vertex(t, 1), m.vertex(t, 2), static_cast<std::uint32_t>(b)});
  }
  return tris;
}

std::vector<Vec3> surfacePoints(const TriangleMesh& mesh, int count) {
  std::vector<Vec3> points;
  for (int i = 0; i < count; ++i) {
    FaceSamplingOptions opt;
    opt.samples = 1;
    opt.seed = static_cast<std::uint64_t>(i);
    points.push_back(sampleFace(mesh, (i * 7919) % mesh.faceCount(), opt).front().position);
  }
  return points;
}

SamplingPolicy policyOf(const std::string& name) {
  return name == "center" ? SamplingPolicy::Center : name == "pessimistic" ? SamplingPolicy::Pessimistic : SamplingPolicy::Optimistic;
}

TEST(Dilation, TheShortcutsChangeNoCentreOrPessimisticPixel) {
  const int n = 32;
  // The parts alone, and CTC-01 under a bar (a clamp 15 mm over its top face, across it), whose
  // outline blocks what the part leaves free: triangles far from the points whose twins do not
  // face one way.
  for (const std::string part : {"nist_ctc01.stl", "nist_ftc10.stl", "nist_ctc01.stl+bar"}) {
    const std::string file = part.substr(0, part.find('+'));
    Scene scene = test::loadScene(file);
    Scene truth = test::readScene(test::dataDir() / file);
    const Box3 bounds = scene.bodies[0].mesh.bounds();
    if (part != file) {
      Body bar;
      bar.name = "bar";
      bar.role = BodyRole::Fixture;
      const Vec3 c = bounds.center();
      bar.mesh = TriangleMesh::box(Vec3(bounds.min().x() - 10, c.y() - 10, bounds.max().z() + 15),
                                   Vec3(bounds.max().x() + 10, c.y() + 10, bounds.max().z() + 25));
      scene.bodies.push_back(bar);
      truth.bodies.push_back(bar);
    }
    const test::ReferenceCaster ref(truth);
    const TriangleMesh& mesh = scene.bodies[0].mesh;
    const double d = bounds.diagonal().norm();
    const auto tris = trianglesOf(scene);
    const dilation::ObstacleIndex on(tris, std::vector<bool>(scene.bodies.size(), true));
    auto points = surfacePoints(mesh, test::kSanitized ? 8 : 32);
    if (part != file) {
      // And points of the top face near the bar, which sees its outline high above the band the
      // face itself blocks: the centroids of top triangles within 30 mm of it across.
      const double top = bounds.max().z(), across = bounds.center().y();
      for (std::size_t t = 0; t < mesh.triangleCount() && points.size() < (test::kSanitized ? 12u : 48u); ++t) {
        const Vec3 c = (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2)) / 3.0;
        if (mesh.areaNormal(t).normalized().z() > 0.999 && std::abs(c.z() - top) < 1e-9 && std::abs(c.y() - across) < 30) points.push_back(c);
      }
    }
    // A shaft from beyond its radius (a stylus ball larger than the shaft: the benchmark's, Ø2
    // from 2 mm), one of a radius in proportion to the part, and a short tip.
    const double inf = std::numeric_limits<double>::infinity();
    for (const Segment& seg : {Segment{2.0, inf, 1.0}, Segment{0.01 * d, inf, 0.005 * d}, Segment{0.0, 0.05 * d, 0.002 * d}}) {
      for (const std::string policy : {"center", "pessimistic", "optimistic"}) {
        auto backend = host().create<AccessibilityBackend>(
            "accessibility", "raster", test::params("accessibility", "raster", {{"resolution", std::int64_t{n}}, {"policy", policy}}));
        backend->setObstacles(ObstacleSet::all(scene));
        const double eps = 1e-6 * d;  // raster's default epsilon, as it used it for the line
        const double near = std::max(seg.near, eps);
        auto rep = host().create<ConeRepresentation>("cone", "cubemap", test::params("cone", "cubemap"));
        std::size_t dilated = 0, added = 0;
        for (const Vec3& p : points) {
          const std::vector<Vec3> one{p};
          const auto line = backend->pointCones(AccessibilityQuery{one, Segment{seg.near, seg.far, 0.0}}, *rep, Termination(),
                                                NullProgress::instance());
          CubeBitmap withRules = line[0]->rasterize(n), without = withRules;
          const CubeBitmap base = withRules;
          dilation::blockNear(withRules, p, near, seg.far, seg.radius, policyOf(policy), on);
          dilation::blockNear(without, p, near, seg.far, seg.radius, policyOf(policy), on.tree());
          dilated += (base & ~without).count();
          if (policy != "optimistic") {
            EXPECT_EQ((withRules & ~without).count() + (without & ~withRules).count(), 0u) << part << " " << policy << " near " << seg.near << " radius " << seg.radius;
            continue;
          }
          // Optimistic: the rules only block, and only pixels blocked in every direction.
          EXPECT_EQ((withRules & ~without).count(), 0u) << part;
          const CubeBitmap more = without & ~withRules;
          added += more.count();
          const double t1 = std::isinf(seg.far) ? 10 * d : seg.far;
          for (std::size_t k = 0; k < more.size(); ++k) {
            if (!more.test(k)) continue;
            const int face = static_cast<int>(k / (static_cast<std::size_t>(n) * n));
            const int row = static_cast<int>((k / n) % n), col = static_cast<int>(k % n);
            for (const Vec3& u : test::pixelSamples(face, row, col, n, 3))
              EXPECT_TRUE(ref.tubeBlocked(p, u, near, t1, seg.radius)) << part << " pixel " << face << "/" << row << "/" << col;
          }
        }
        // The comparison says something: the radius blocks pixels of its own.
        EXPECT_GT(dilated, 100u) << part << " " << policy;
        if (policy == "optimistic")
          std::printf("%s, optimistic, near %g, radius %g: the plane rule blocks %zu more pixels\n", part.c_str(), seg.near, seg.radius, added);
      }
    }
  }
}

TEST(Dilation, TheRulesFireOnASolidAndNotOnASurface) {
  const Scene scene = test::loadScene("nist_ctc01.stl");
  const TriangleMesh& mesh = scene.bodies[0].mesh;
  const auto tris = trianglesOf(scene);
  const dilation::ObstacleIndex solid(tris, {true}), surface(tris, {false});
  // The middle of the largest triangle of the top face, and a point well above the part.
  const double top = mesh.bounds().max().z();
  std::size_t best = 0;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
    if (mesh.areaNormal(t).normalized().z() > 0.999 && std::abs(mesh.vertex(t, 0).z() - top) < 1e-9 && mesh.area(t) > mesh.area(best)) best = t;
  const Vec3 onTop = (mesh.vertex(best, 0) + mesh.vertex(best, 1) + mesh.vertex(best, 2)) / 3.0;
  const Vec3 above = mesh.bounds().center() + Vec3(0, 0, mesh.bounds().diagonal().norm());
  const double radius = 1.0, close = 2.0 + 2 * radius;
  std::vector<const TriangleTree::Triangle*> near;
  for (const auto& t : solid.tree().triangles())
    if (geometry::pointTriangleDistance(onTop, t.p0, t.p1, t.p2) <= close) near.push_back(&t);
  ASSERT_FALSE(near.empty());
  const Vec3 normal = solid.commonPlane(near, onTop);
  EXPECT_NEAR(normal.z(), 1.0, 1e-12) << "the top face's plane, outwards";
  EXPECT_TRUE(surface.commonPlane(near, onTop).isZero()) << "an open body has no inside";
  // Seen from far above the middle, a triangle with a twin the point sees from the other side
  // (the top face and an outer wall: the outline; a bore's wall turning away) is not one-sided;
  // on CTC-01 more than a tenth of the triangles are, none of them of an open body.
  std::size_t oneSided = 0, onSurface = 0;
  for (const auto& t : solid.tree().triangles()) oneSided += solid.oneSided(t, above, radius) ? 1 : 0;
  for (const auto& t : surface.tree().triangles()) onSurface += surface.oneSided(t, above, radius) ? 1 : 0;
  EXPECT_FALSE(surface.oneSided(solid.tree().triangles().front(), above, radius)) << "not a triangle of that index";
  EXPECT_GT(oneSided, solid.tree().size() / 10);
  EXPECT_EQ(onSurface, 0u);
  // A point at the middle of a face lies in the plane of that face's triangles: never one-sided.
  for (const TriangleTree::Triangle* t : near) EXPECT_FALSE(solid.oneSided(*t, onTop, radius));
}

// The silhouette rule's edges, against a count made here from the triangles' positions: from
// far above CTC-01, an edge between a triangle the point sees from outside and one it sees from
// inside (both planes farther than r) is named by exactly one of the two, no other edge is, and
// a triangle that names none is one-sided exactly when its three neighbours face its way.
TEST(Dilation, SilhouetteEdgesAreTheEdgesBetweenFacesTurnedOppositeWays) {
  const Scene scene = test::loadScene("nist_ctc01.stl");
  const dilation::ObstacleIndex index(trianglesOf(scene), {true});
  const auto& tris = index.tree().triangles();
  const Vec3 above = scene.bodies[0].mesh.bounds().center() + Vec3(0, 0, scene.bodies[0].mesh.bounds().diagonal().norm());
  const double radius = 1.0;
  using Key = std::pair<std::array<double, 3>, std::array<double, 3>>;
  auto key = [](const Vec3& a, const Vec3& b) {
    std::array<double, 3> x{a.x(), a.y(), a.z()}, y{b.x(), b.y(), b.z()};
    return x < y ? Key{x, y} : Key{y, x};
  };
  auto corner = [](const TriangleTree::Triangle& t, std::size_t c) { return c == 0 ? t.p0 : c == 1 ? t.p1 : t.p2; };
  // Which side of each triangle's plane the point lies on: +1 / -1 beyond r, 0 within.
  auto side = [&](const TriangleTree::Triangle& t) {
    const Vec3 nrm = (t.p1 - t.p0).cross(t.p2 - t.p0).normalized();
    const double h = nrm.dot(above - t.p0);
    return h > radius + 1e-9 ? 1 : h < -radius - 1e-9 ? -1 : 0;
  };
  std::map<Key, std::vector<std::size_t>> byEdge;
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (std::size_t e = 0; e < 3; ++e) byEdge[key(corner(tris[i], e), corner(tris[i], (e + 1) % 3))].push_back(i);
  std::map<Key, int> named;
  std::size_t whole = 0, withEdges = 0, none = 0;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const unsigned edges = index.silhouetteEdges(tris[i], above, radius);
    if (edges == dilation::ObstacleIndex::kWhole) {
      ++whole;
      EXPECT_EQ(side(tris[i]), 0) << "CTC-01 is welded and manifold: only a plane within r makes a triangle whole";
      EXPECT_FALSE(index.oneSided(tris[i], above, radius));
      continue;
    }
    (edges ? withEdges : none) += 1;
    bool allOneWay = true;
    for (std::size_t e = 0; e < 3; ++e) {
      const auto& users = byEdge.at(key(corner(tris[i], e), corner(tris[i], (e + 1) % 3)));
      ASSERT_EQ(users.size(), 2u);
      const std::size_t j = users[0] == i ? users[1] : users[0];
      allOneWay = allOneWay && side(tris[j]) == side(tris[i]);
      if (edges >> e & 1u) ++named[key(corner(tris[i], e), corner(tris[i], (e + 1) % 3))];
    }
    EXPECT_EQ(index.oneSided(tris[i], above, radius), allOneWay) << "triangle " << i;
  }
  std::size_t opposite = 0;
  for (const auto& [k, users] : byEdge) {
    const int a = side(tris[users[0]]), b = side(tris[users[1]]);
    const int expected = a != 0 && b != 0 && a != b ? 1 : 0;
    opposite += static_cast<std::size_t>(expected);
    EXPECT_EQ(named.count(k) ? named.at(k) : 0, expected);
  }
  EXPECT_GT(opposite, 50u) << "the outline and the bores' walls turn away";
  EXPECT_GT(none, tris.size() / 4);
  std::printf("CTC-01 from above: %zu triangles whole, %zu tried along %zu silhouette edges, %zu left out\n", whole, withEdges,
              opposite, none);
}

// Where the twins do not say which faces pass through a point, a triangle is tried whole: the
// apex of a solid pinched to a point (the region |z| < ρ <= 1 about the z axis: one shell whose
// apex carries two fans), two boxes of one body that touch (shells whose boxes meet may cross),
// and a mesh with a hole called closed (edges with one triangle).
TEST(Dilation, TrianglesAtAPinchOrACrackOrOfTouchingShellsAreTriedWhole) {
  const int k = 24;
  TriangleMesh pinched;
  pinched.vertices.push_back(Vec3::Zero());
  for (int i = 0; i < k; ++i) {
    const double a = 2 * M_PI * i / k;
    pinched.vertices.push_back(Vec3(std::cos(a), std::sin(a), 1));
    pinched.vertices.push_back(Vec3(std::cos(a), std::sin(a), -1));
  }
  auto add = [&](int a, int b, int c, const Vec3& outward) {
    const Vec3 nrm = (pinched.vertices[b] - pinched.vertices[a]).cross(pinched.vertices[c] - pinched.vertices[a]);
    pinched.triangles.push_back(nrm.dot(outward) > 0 ? Vec3i(a, b, c) : Vec3i(a, c, b));
    pinched.faceIds.push_back(0);
  };
  for (int i = 0; i < k; ++i) {
    const int t0 = 1 + 2 * i, b0 = t0 + 1, t1 = 1 + 2 * ((i + 1) % k), b1 = t1 + 1;
    const double a = 2 * M_PI * (i + 0.5) / k;
    const Vec3 radial(std::cos(a), std::sin(a), 0);
    add(0, t0, t1, Vec3(0, 0, 1) - radial);   // the upper cone
    add(0, b0, b1, Vec3(0, 0, -1) - radial);  // the lower cone
    add(t0, b0, b1, radial);                  // the wall
    add(t0, b1, t1, radial);
  }
  ASSERT_TRUE(isClosedSolid(pinched));
  auto indexOf = [](const TriangleMesh& mesh) {
    Scene scene;
    Body body;
    body.name = "part";
    body.mesh = mesh;
    scene.bodies.push_back(body);
    return dilation::ObstacleIndex(trianglesOf(scene), {true});
  };
  // Off every face's plane by more than 0.2, the radius 0.01.
  const Vec3 point(5.3, 2.2, -4.7);
  const double radius = 0.01;
  {
    const dilation::ObstacleIndex index = indexOf(pinched);
    std::size_t atApex = 0, elsewhere = 0;
    for (const auto& t : index.tree().triangles()) {
      const bool apex = t.p0.isZero() || t.p1.isZero() || t.p2.isZero();
      const unsigned edges = index.silhouetteEdges(t, point, radius);
      (apex ? atApex : elsewhere) += 1;
      if (apex) EXPECT_EQ(edges, dilation::ObstacleIndex::kWhole);
      else EXPECT_NE(edges, dilation::ObstacleIndex::kWhole);
    }
    EXPECT_EQ(atApex, 2u * k);
    EXPECT_EQ(elsewhere, 2u * k);
  }
  // Two boxes of one body: apart, each is a shell of its own; touching at a corner, tried whole.
  for (const double gap : {0.5, 0.0}) {
    TriangleMesh two = TriangleMesh::box(Vec3(0, 0, 0), Vec3(1, 1, 1));
    two.append(TriangleMesh::box(Vec3(1 + gap, 1 + gap, 1 + gap), Vec3(2 + gap, 2 + gap, 2 + gap)));
    const dilation::ObstacleIndex index = indexOf(two);
    for (const auto& t : index.tree().triangles())
      EXPECT_EQ(index.silhouetteEdges(t, point, radius) == dilation::ObstacleIndex::kWhole, gap == 0.0) << "gap " << gap;
  }

  Scene ctc = test::loadScene("nist_ctc01.stl");
  auto tris = trianglesOf(ctc);
  const TriangleTree::Triangle gone = tris[tris.size() / 2];
  tris.erase(tris.begin() + static_cast<std::ptrdiff_t>(tris.size() / 2));
  const dilation::ObstacleIndex cracked(tris, {true});
  const Vec3 above = ctc.bodies[0].mesh.bounds().center() + Vec3(0, 0, ctc.bodies[0].mesh.bounds().diagonal().norm());
  std::size_t neighbours = 0;
  for (const auto& t : cracked.tree().triangles()) {
    int shared = 0;
    for (const Vec3& v : {t.p0, t.p1, t.p2}) shared += v == gone.p0 || v == gone.p1 || v == gone.p2 ? 1 : 0;
    if (shared < 2) continue;
    ++neighbours;
    EXPECT_EQ(cracked.silhouetteEdges(t, above, 1.0), dilation::ObstacleIndex::kWhole);
  }
  EXPECT_GE(neighbours, 3u);
}

}  // namespace
}  // namespace vantage

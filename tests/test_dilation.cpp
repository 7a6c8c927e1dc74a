// dilation::blockNear's two shortcuts (framework/include/vantage/Dilation.h) — the silhouette
// rule, which leaves out far triangles whose star has the point on one side, and the plane rule,
// which blocks the band along a face at once — against the same function over the bare tree
// (each triangle within reach tried on each free pixel of its box): the same cones under
// centre and pessimistic sampling, on real parts from the sides of the cone the backends start
// from (raster's cones of the segment as a line); under optimistic sampling, where only the plane
// rule runs, the pixels it adds are blocked in every direction sampled by the solid-aware
// reference. And both rules do fire on those parts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "vantage/Dilation.h"
#include "vantage/Feature.h"
#include "vantage/MeshGeometry.h"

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
  // outline blocks what the part leaves free: triangles far from the points whose stars do not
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
  // Seen from far above the middle, a star that holds both a face the point sees from outside
  // and one it sees from inside (the top face and an outer wall: the outline; a bore's wall
  // turning away) is not one-sided; on CTC-01 about a fifth of the triangles are (788 of 3,838
  // when this was written), none of them of an open body.
  std::size_t oneSided = 0, onSurface = 0;
  for (const auto& t : solid.tree().triangles()) oneSided += solid.oneSided(t, above, radius) ? 1 : 0;
  for (const auto& t : surface.tree().triangles()) onSurface += surface.oneSided(t, above, radius) ? 1 : 0;
  EXPECT_FALSE(surface.oneSided(solid.tree().triangles().front(), above, radius)) << "not a triangle of that index";
  EXPECT_GT(oneSided, solid.tree().size() / 10);
  EXPECT_EQ(onSurface, 0u);
  // A point at the middle of a face lies in the plane of that face's triangles: never one-sided.
  for (const TriangleTree::Triangle* t : near) EXPECT_FALSE(solid.oneSided(*t, onTop, radius));
}

}  // namespace
}  // namespace vantage

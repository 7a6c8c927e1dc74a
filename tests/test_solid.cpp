// Closed bodies as solids (docs/design.md §2): which meshes count as solids, the point-in-solid
// test, and blockInside on a box, where whether a segment lies inside is decided here by hand
// (a box is convex: a segment lies wholly inside iff both ends are strictly inside, wholly
// outside iff it misses the closed box by the slab test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "vantage/CubeMap.h"
#include "vantage/ProbeCheck.h"
#include "vantage/Solid.h"

using namespace vantage;

namespace {

const Vec3 kLo(0, 0, 0), kHi(10, 10, 10);

Scene boxScene() {
  Scene s;
  Body b;
  b.name = "box";
  b.mesh = TriangleMesh::box(kLo, kHi);
  s.bodies.push_back(b);
  return s;
}

bool strictlyInside(const Vec3& x) { return (x.array() > kLo.array()).all() && (x.array() < kHi.array()).all(); }

bool missesClosedBox(const Vec3& a, const Vec3& b) {
  double t0 = 0, t1 = 1;
  const Vec3 d = b - a;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (a[k] < kLo[k] || a[k] > kHi[k]) return true;
      continue;
    }
    double ta = (kLo[k] - a[k]) / d[k], tb = (kHi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 > t1;
}

struct Outcome {
  std::size_t inside = 0, outside = 0, wrong = 0;
};

// Every direction starts free (as a backend that saw no triangle would say); afterwards segments
// wholly inside must be cleared and segments wholly outside kept. Segments that cross the
// surface are a backend's to block and are not judged.
Outcome judge(const Vec3& p, double near, double far, int n = 32) {
  const Scene scene = boxScene();
  const solid::SolidIndex solids(ObstacleSet::all(scene));
  CubeBitmap free(n, true);
  solid::blockInside(free, p, near, far, solids);
  Outcome o;
  for (int f = 0; f < cubemap::kFaces; ++f)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const Vec3 d = cubemap::pixelCenter(f, r, c, n);
        const Vec3 a = p + near * d, b = p + far * d;
        const bool isFree = free.test(f, r, c);
        if (strictlyInside(a) && strictlyInside(b)) {
          ++o.inside;
          if (isFree) ++o.wrong;
        } else if (missesClosedBox(a, b)) {
          ++o.outside;
          if (!isFree) ++o.wrong;
        }
      }
  return o;
}

}  // namespace

TEST(Solid, ClosedOrientedMeshesOfPositiveVolumeAreSolids) {
  EXPECT_TRUE(isClosedSolid(TriangleMesh::box(kLo, kHi)));
  EXPECT_TRUE(isClosedSolid(TriangleMesh::sphere(Vec3(0, 0, 0), 3)));
  TriangleMesh open = TriangleMesh::box(kLo, kHi);
  open.triangles.pop_back();
  EXPECT_FALSE(isClosedSolid(open));
  TriangleMesh inverted = TriangleMesh::box(kLo, kHi);
  for (auto& t : inverted.triangles) std::swap(t[1], t[2]);
  EXPECT_FALSE(isClosedSolid(inverted));
  TriangleMesh flipped = TriangleMesh::box(kLo, kHi);
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_FALSE(isClosedSolid(flipped));
  EXPECT_FALSE(isClosedSolid(TriangleMesh{}));
}

TEST(Solid, InsideCountsOverlappingShellsAndLeavesSurfacesAndOpenMeshesOut) {
  Scene s = boxScene();
  Body two;
  two.name = "two";
  two.mesh = TriangleMesh::box(Vec3(20, 0, 0), Vec3(30, 10, 10));
  two.mesh.append(TriangleMesh::box(Vec3(25, 5, 5), Vec3(35, 15, 15)));
  s.bodies.push_back(two);
  Body open;
  open.name = "open";
  open.mesh = TriangleMesh::box(Vec3(-20, 0, 0), Vec3(-10, 10, 10));
  open.mesh.triangles.pop_back();
  s.bodies.push_back(open);
  const solid::SolidIndex solids(ObstacleSet::all(s));
  ASSERT_EQ(solids.bodies().size(), 2u);
  EXPECT_TRUE(solids.inside(Vec3(5, 5, 5)));
  EXPECT_TRUE(solids.inside(Vec3(0.001, 9.999, 5)));
  EXPECT_FALSE(solids.inside(Vec3(5, 5, 10)));  // on a face
  EXPECT_FALSE(solids.inside(Vec3(10, 10, 10)));  // on a corner
  EXPECT_FALSE(solids.inside(Vec3(5, 5, 10.001)));
  EXPECT_FALSE(solids.inside(Vec3(15, 5, 5)));
  EXPECT_TRUE(solids.inside(Vec3(27, 7, 7)));   // both shells: winding number 2
  EXPECT_TRUE(solids.inside(Vec3(32, 12, 12)));  // the second shell alone
  EXPECT_FALSE(solids.inside(Vec3(-15, 5, 5)));  // an open mesh is a surface
  EXPECT_TRUE(solids.crosses(Vec3(5, 5, 5), Vec3(5, 5, 15)));
  EXPECT_FALSE(solids.crosses(Vec3(2, 2, 2), Vec3(8, 8, 8)));
}

TEST(Solid, AroundTellsAFaceFromAnEdge) {
  const Scene s = boxScene();
  const solid::SolidIndex solids(ObstacleSet::all(s));
  Vec3 n;
  EXPECT_EQ(solids.around(Vec3(5, 5, 10), 1.0, n), solid::SolidIndex::Around::Plane);
  EXPECT_NEAR(n.z(), 1.0, 1e-12);
  EXPECT_EQ(solids.around(Vec3(9.5, 5, 10), 1.0, n), solid::SolidIndex::Around::Other);
  EXPECT_EQ(solids.around(Vec3(5, 5, 10.5), 1.0, n), solid::SolidIndex::Around::Other);  // a plane not through the point
  EXPECT_EQ(solids.around(Vec3(5, 5, 5), 1.0, n), solid::SolidIndex::Around::Nothing);
}

TEST(Solid, SegmentsWhollyInsideAreClearedAndOnlyThey) {
  struct Case {
    const char* what;
    Vec3 p;
    double near, far;
  };
  const Case cases[] = {
      {"face point, tip on the surface (one plane)", Vec3(5, 5, 10), 1e-6, 3},
      {"face point, segment starting 2 mm out (one plane)", Vec3(4, 6, 10), 2, 4},
      {"point near an edge (flooded)", Vec3(9.6, 5, 10), 1, 3},
      {"point on an edge (flooded)", Vec3(10, 5, 10), 1e-6, 4},
      {"point on a corner (flooded)", Vec3(10, 10, 10), 1e-6, 6},
      {"point inside (nothing around)", Vec3(5, 5, 5), 1, 3},
      {"point outside", Vec3(5, 5, 13), 1, 2.5},
      {"point outside, segments reaching in", Vec3(5, 5, 11), 2, 4},
  };
  for (const Case& c : cases) {
    const Outcome o = judge(c.p, c.near, c.far);
    EXPECT_EQ(o.wrong, 0u) << c.what;
    std::printf("%-52s inside %4zu, outside %4zu, wrong %zu\n", c.what, o.inside, o.outside, o.wrong);
  }
  // The cases judge something: inside and outside segments both occur.
  EXPECT_GT(judge(Vec3(9.6, 5, 10), 1, 3).inside, 100u);
  EXPECT_GT(judge(Vec3(9.6, 5, 10), 1, 3).outside, 100u);
  EXPECT_EQ(judge(Vec3(5, 5, 13), 1, 2.5).inside, 0u);
}

TEST(Solid, HalfLinesAndFarPointsAreLeftAlone) {
  const Scene s = boxScene();
  const solid::SolidIndex solids(ObstacleSet::all(s));
  CubeBitmap free(16, true);
  solid::blockInside(free, Vec3(5, 5, 10), 1e-6, std::numeric_limits<double>::infinity(), solids);
  EXPECT_TRUE(free.all());
  solid::blockInside(free, Vec3(50, 50, 50), 1, 20, solids);  // no solid within reach
  EXPECT_TRUE(free.all());
}

// ProbeCheck (the exact test of one direction that judges setup candidates) against the tests'
// own solid-aware reference caster, on CTC-01: half-lines, a 20 mm segment and a dilated
// segment, at points on faces, on an edge and at a vertex, over directions spread on the sphere.
// Directions within 1e-5 rad of the reference's cone boundary are left out.
TEST(ProbeCheck, AgreesWithTheReferenceOnARealPart) {
  const Scene scene = vantage::test::loadScene("nist_ctc01.stl");
  const auto& mesh = scene.bodies[0].mesh;
  const double diag = mesh.bounds().diagonal().norm(), eps = 1e-6 * diag;
  const ProbeCheck check(ObstacleSet::all(scene));
  const vantage::test::ReferenceCaster ref(scene);
  std::vector<Vec3> points;
  for (std::size_t t : {std::size_t{0}, mesh.triangleCount() / 3, mesh.triangleCount() / 2, mesh.triangleCount() - 1})
    points.push_back((mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2)) / 3.0);
  points.push_back(0.5 * (mesh.vertex(7, 0) + mesh.vertex(7, 1)));
  points.push_back(mesh.vertex(11, 2));
  struct Probe {
    double near, far, radius;
  };
  std::size_t compared = 0, blocked = 0;
  for (const Probe& pr : {Probe{0, 1e6, 0}, Probe{0, 20, 0}, Probe{2, 40, 1}}) {
    const std::vector<ProbePrimitive> geometry = {
        {ProbePrimitive::Shape::Capsule, "stylus", Vec3(0, 0, pr.near), Vec3(0, 0, pr.far), pr.radius}};
    auto refBlocked = [&](const Vec3& p, const Vec3& d) {
      const double t0 = std::max(pr.near, eps), t1 = std::min(pr.far, 10 * diag);
      return pr.radius > 0 ? ref.tubeBlocked(p, d, t0, t1, pr.radius) : ref.segmentBlocked(p, d, t0, t1);
    };
    for (const Vec3& p : points)
      for (int i = 0; i < 200; ++i) {
        // Fibonacci sphere.
        const double z = 1 - (2 * i + 1) / 200.0, phi = i * M_PI * (3 - std::sqrt(5.0));
        const Vec3 d(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi), z);
        const bool truth = refBlocked(p, d);
        const Vec3 e1 = d.unitOrthogonal(), e2 = d.cross(e1);
        bool boundary = false;
        for (const Vec3& off : {e1, Vec3(-e1), e2, Vec3(-e2)}) boundary = boundary || refBlocked(p, (d + 1e-5 * off).normalized()) != truth;
        if (boundary) continue;
        ++compared;
        blocked += truth;
        EXPECT_EQ(check.free(geometry, p, d), !truth) << "point " << p.transpose() << " direction " << d.transpose() << " near "
                                                      << pr.near << " far " << pr.far << " radius " << pr.radius;
      }
  }
  EXPECT_GT(compared, 2500u);
  EXPECT_GT(blocked, 500u);
  EXPECT_GT(compared - blocked, 500u);
}

// The tests' reference caster (support/Reference.h) checked itself: its hierarchy against an
// exhaustive search with another segment-triangle test, its solid and tube answers against a
// box's analytic ones, its exact pixel check against a plate's and a box's, its own file reading
// against the program's loader, and its direction table against the cube-map layout the reports
// are read by.
#include <gtest/gtest.h>

#include <random>

#include "support/Fixtures.h"
#include "support/PixelScenes.h"
#include "support/Reference.h"
#include "vantage/CubeMap.h"

using namespace vantage;
using namespace vantage::test;

namespace {

// Signed volume of the tetrahedron (a, b, c, d), times six.
double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) { return (b - a).cross(c - a).dot(d - a); }

// Segment (p, q) crosses triangle (a, b, c) through its interior: p and q on opposite sides of
// its plane, and the line pq on the same side of the three edges (signed volumes, no plane
// intersection point computed; the reference intersects the plane).
bool crosses(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double sp = orient(a, b, c, p), sq = orient(a, b, c, q);
  if (!((sp > 0 && sq < 0) || (sp < 0 && sq > 0))) return false;
  const double e0 = orient(p, q, a, b), e1 = orient(p, q, b, c), e2 = orient(p, q, c, a);
  return (e0 > 0 && e1 > 0 && e2 > 0) || (e0 < 0 && e1 < 0 && e2 < 0);
}

// Distance from a point to the solid box [lo, hi].
double boxDistance(const Vec3& x, const Vec3& lo, const Vec3& hi) { return (x.cwiseMax(lo).cwiseMin(hi) - x).norm(); }

// Distance from the segment {o + t d : t0 <= t <= t1} to the solid box: the distance to a
// convex set is convex along a line, so a ternary search finds its minimum.
double segmentBoxDistance(const Vec3& o, const Vec3& d, double t0, double t1, const Vec3& lo, const Vec3& hi) {
  double a = t0, b = t1;
  for (int i = 0; i < 200; ++i) {
    const double m1 = a + (b - a) / 3, m2 = b - (b - a) / 3;
    if (boxDistance(o + m1 * d, lo, hi) < boxDistance(o + m2 * d, lo, hi)) b = m2;
    else a = m1;
  }
  return std::min({boxDistance(o + 0.5 * (a + b) * d, lo, hi), boxDistance(o + t0 * d, lo, hi), boxDistance(o + t1 * d, lo, hi)});
}

Vec3 randomDirection(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

TEST(Reference, TheHierarchyAnswersAsAnExhaustiveSearch) {
  const Scene scene = readScene(dataDir() / "nist_ctc01.stl");
  const ReferenceCaster ref(scene);
  const TriangleMesh& mesh = scene.bodies[0].mesh;
  const Box3 box = mesh.bounds();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t hits = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 o = box.min() + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(box.sizes() * 1.2) - 0.1 * box.sizes();
    const Vec3 d = randomDirection(rng);
    const double t1 = (k % 2 ? 0.1 : 2.0) * box.diagonal().norm();
    bool any = false;
    for (std::size_t t = 0; t < mesh.triangleCount() && !any; ++t) any = crosses(o, o + t1 * d, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2));
    EXPECT_EQ(ref.segmentHits(o, d, 0.0, t1), any) << "segment from (" << o.transpose() << ") along (" << d.transpose() << ")";
    hits += any;
  }
  EXPECT_GT(hits, 300u);
  EXPECT_LT(hits, 1700u);
}

TEST(Reference, InsideAndTubesOfABoxAreTheAnalyticAnswers) {
  const Vec3 lo(0, 0, 0), hi(10, 6, 4);
  Scene scene;
  Body b;
  b.name = "box";
  b.mesh = TriangleMesh::box(lo, hi);
  scene.bodies.push_back(b);
  const ReferenceCaster ref(scene);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-5, 15);
  std::size_t inside = 0, blocked = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 q(u(rng), 0.6 * u(rng), 0.4 * u(rng));
    // Inside by `margin` (> 0), or outside by the distance to the box.
    const double margin = std::min({(q - lo).minCoeff(), (hi - q).minCoeff()});
    if ((margin > 0 ? margin : boxDistance(q, lo, hi)) > 1e-6) {
      EXPECT_EQ(ref.insideSolid(q), margin > 0) << q.transpose();
      inside += margin > 0;
    }
    const Vec3 d = randomDirection(rng);
    const double t0 = 0.5, t1 = 0.5 + 8 * u(rng) / 15 + 4, r = (k % 3) * 0.5;
    const double dist = segmentBoxDistance(q, d, t0, t1, lo, hi);
    if (std::abs(dist - r) < 1e-6) continue;
    const bool expected = r > 0 ? dist < r : dist == 0;
    EXPECT_EQ(r > 0 ? ref.tubeBlocked(q, d, t0, t1, r) : ref.segmentBlocked(q, d, t0, t1), expected)
        << "from (" << q.transpose() << ") along (" << d.transpose() << "), " << t0 << " to " << t1 << ", radius " << r
        << ": distance " << dist;
    blocked += expected;
  }
  EXPECT_GT(inside, 100u);
  EXPECT_GT(blocked, 300u);
}

// The exact pixel check (pixelWhollyFree) against answers worked out by hand: from (0, 0, 1)
// above an open square plate [-1, 1]^2 at z = 0, a direction (-a, -b, -1) of the -Z face hits
// the plate at (-a, -b, 0), inside it for every (a, b) of the face: each -Z pixel is blocked
// (not wholly free), every other one wholly free — the side faces' pixels along their lower
// edge touch the plate only along it, a set of no measure. Truncated at t1 = 1.2, the hit lies
// at sqrt(1 + a^2 + b^2): a -Z pixel is wholly free exactly when that exceeds 1.2 over all of
// it (a^2 + b^2 >= 0.44 at its point nearest the face's centre). A closed box around the point
// blocks every pixel; and a pixel the dense samples find partly blocked is never called free.
TEST(Reference, ItsExactPixelCheckIsTheAnalyticAnswer) {
  const ReferenceCaster ref(plates({{-1, 1}}));
  const Vec3 p(0, 0, 1);
  const int n = 8;
  std::size_t truncatedFree = 0;
  for (int face = 0; face < 6; ++face)
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col) {
        EXPECT_EQ(pixelWhollyFree(ref, p, face, row, col, n, 1e-9, 100), face != 5) << face << " " << row << " " << col;
        if (face != 5) continue;
        // The pixel's point nearest the face's centre, in the face's (a, b) = (2s - 1, 2t - 1).
        auto nearest = [&](int i) {
          const double lo = 2.0 * i / n - 1, hi = 2.0 * (i + 1) / n - 1;
          return lo > 0 ? lo : hi < 0 ? hi : 0.0;
        };
        const double a = nearest(col), bb = nearest(row);
        const bool free = a * a + bb * bb >= 0.44;
        EXPECT_EQ(pixelWhollyFree(ref, p, face, row, col, n, 1e-9, 1.2), free) << row << " " << col;
        truncatedFree += free;
      }
  EXPECT_GT(truncatedFree, 8u);
  EXPECT_LT(truncatedFree, 56u);

  const ReferenceCaster inBox(boxAroundThePoint());
  for (int face = 0; face < 6; ++face)
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col) EXPECT_FALSE(pixelWhollyFree(inBox, p, face, row, col, n, 1e-9, 100));

  // Against dense samples, on CTC-01 from a point on its top face: a pixel called wholly free
  // has no blocked sample; one with a blocked sample off the face's plane is not called free.
  const Scene part = readScene(dataDir() / "nist_ctc01.stl");
  const ReferenceCaster ctc(part);
  Vec3 q = Vec3::Zero();  // just above the top face (z = 0), amid its features: the centre of its largest triangle
  double largest = 0;
  const TriangleMesh& mesh = part.bodies.at(0).mesh;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Vec3 nrm = mesh.areaNormal(t);
    if (nrm.z() > 0 && std::abs(mesh.vertex(t, 0).z()) < 1e-9 && nrm.norm() > largest) {
      largest = nrm.norm();
      q = (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2)) / 3 + Vec3(0, 0, 1e-3);
    }
  }
  ASSERT_GT(largest, 0);
  const double t1 = 10 * part.bounds().diagonal().norm();
  std::size_t called = 0, partly = 0;
  for (int face = 0; face < 6; ++face)
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col) {
        const bool whole = pixelWhollyFree(ctc, q, face, row, col, n, 1e-6, t1);
        bool sampledBlocked = false;
        for (const auto& d : pixelSamples(face, row, col, n, 12)) sampledBlocked = sampledBlocked || ctc.segmentBlocked(q, d, 1e-6, t1);
        if (whole) {
          EXPECT_FALSE(sampledBlocked) << face << " " << row << " " << col;
        }
        called += whole;
        partly += sampledBlocked;
      }
  EXPECT_GT(called, 50u);
  EXPECT_GT(partly, 50u);
}

// The reference reads the parts itself; the program's loader gives the same triangles (each
// as its three corners, in order up to rotation, within the files' single precision: a text
// file's decimals are rounded to floats by each reader its own way), so the two meet only in
// the file.
TEST(Reference, ItsOwnReadingOfThePartsIsTheLoaders) {
  for (const char* part : {"nist_ctc01.stl", "gmsh_lever.stl", "cgal_anchor.off"}) {
    const TriangleMesh mine = readMesh(dataDir() / part);
    const Body theirs = loadBody(part, "part");
    ASSERT_EQ(mine.triangleCount(), theirs.mesh.triangleCount()) << part;
    const double tol = 1e-6 * mine.bounds().diagonal().norm();
    auto corners = [](const TriangleMesh& m, std::size_t t) {
      std::array<Vec3, 3> v = {m.vertex(t, 0), m.vertex(t, 1), m.vertex(t, 2)};
      return v;
    };
    // Each of the loader's triangles is one of the reference's, the same corners in the same
    // cyclic order (the same orientation), matched one to one.
    std::vector<char> used(mine.triangleCount(), 0);
    std::size_t unmatched = 0;
    for (std::size_t t = 0; t < theirs.mesh.triangleCount(); ++t) {
      const auto v = corners(theirs.mesh, t);
      bool found = false;
      for (std::size_t u = 0; u < mine.triangleCount() && !found; ++u) {
        if (used[u]) continue;
        const auto w = corners(mine, u);
        for (int r = 0; r < 3 && !found; ++r)
          if ((v[0] - w[r]).norm() < tol && (v[1] - w[(r + 1) % 3]).norm() < tol && (v[2] - w[(r + 2) % 3]).norm() < tol) {
            used[u] = 1;
            found = true;
          }
      }
      unmatched += !found;
    }
    EXPECT_EQ(unmatched, 0u) << part << ": the loader has triangles the reference did not read";
  }
}

// Its own direction table is the cube-map layout of docs/design.md §4, the one every report's
// bitmaps are in (the tests read backends' bitmaps by it).
TEST(Reference, ItsDirectionTableIsTheCubeMapLayout) {
  // Written out from the design's table: face +Z, N = 2, pixel (row 0, col 0) has s = t = 1/4,
  // a = b = -1/2, direction (a, -b, 1) = (-1/2, 1/2, 1).
  EXPECT_LT((pixelDirection(4, 0, 0, 2) - Vec3(-0.5, 0.5, 1).normalized()).norm(), 1e-15);
  EXPECT_LT((pixelDirection(1, 1, 0, 2) - Vec3(-1, -0.5, -0.5).normalized()).norm(), 1e-15);
  for (int n : {1, 3, 8})
    for (int face = 0; face < 6; ++face)
      for (int row = 0; row < n; ++row)
        for (int col = 0; col < n; ++col) {
          const Vec3 d = pixelDirection(face, row, col, n);
          EXPECT_LT((d - cubemap::pixelCenter(face, row, col, n)).norm(), 1e-14) << face << " " << row << " " << col;
          const auto px = cubemap::locate(d, n);
          EXPECT_EQ(px.face, face);
          EXPECT_EQ(px.row, row);
          EXPECT_EQ(px.col, col);
        }
}

}  // namespace

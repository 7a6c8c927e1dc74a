// Exact cones (`spherical-polygon`, `exact-cgal`): the set algebra against cube-map bitmaps,
// point cones against the brute-force ray caster, and the discrete backends' promises checked
// exactly — a pessimistic cone's pixels lie wholly inside the exact cone, the exact cone wholly
// inside an optimistic one's.
#include <array>
#include <chrono>
#include <random>

#include <gtest/gtest.h>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/Accessibility.h"
#include "vantage/Cone.h"
#include "vantage/Error.h"

namespace vantage::test {
namespace {

std::shared_ptr<ConeRepresentation> exactCones() {
  return host().create<ConeRepresentation>("cone", "spherical-polygon", params("cone", "spherical-polygon"));
}

std::shared_ptr<AccessibilityBackend> exactBackend(const std::string& policy = "exact") {
  return host().create<AccessibilityBackend>("accessibility", "exact-cgal",
                                             params("accessibility", "exact-cgal", {{"policy", policy}}));
}

CubeBitmap randomBitmap(int n, std::uint32_t seed, double density) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution bit(density);
  CubeBitmap b(n);
  for (std::size_t k = 0; k < b.size(); ++k) b.set(k, bit(rng));
  return b;
}

// True when a direction 1e-5 rad away disagrees with d about the segment (0, far): d is on (or
// within 1e-5 of) the boundary of the true cone, where a comparison means nothing.
bool nearBoundary(const ReferenceCaster& ref, const Vec3& p, const Vec3& d, double far) {
  const bool free = !ref.segmentHits(p, d, 0.0, far);
  const Vec3 e1 = d.unitOrthogonal(), e2 = d.cross(e1);
  for (const Vec3& n : std::array<Vec3, 4>{e1, -e1, e2, -e2})
    if (!ref.segmentHits(p, (d + 1e-5 * n).normalized(), 0.0, far) != free) return true;
  return false;
}

// Points 1 mm off faces of a body (the first triangle's centroid of each face, along its
// normal): tip centres of a Ø2 probe, outside the material.
std::vector<Vec3> offFaces(const Scene& scene, std::initializer_list<int> faces, double offset = 1.0) {
  std::vector<Vec3> out;
  const auto& mesh = scene.bodies[0].mesh;
  for (int face : faces)
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      if (mesh.faceIds[t] == face) {
        const Vec3 a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
        out.push_back((a + b + c) / 3.0 + offset * (b - a).cross(c - a).normalized());
        break;
      }
  return out;
}

Vec3 randomDirection(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

TEST(SphericalPolygon, SetAlgebraAgreesWithCubeBitmaps) {
  auto rep = exactCones();
  EXPECT_NEAR(rep->full()->solidAngle(), 4 * M_PI, 1e-12);
  EXPECT_TRUE(rep->full()->isFull());
  EXPECT_TRUE(rep->empty()->isEmpty());
  EXPECT_EQ(rep->empty()->solidAngle(), 0.0);
  const CubeBitmap a = randomBitmap(8, 1, 0.5), b = randomBitmap(8, 2, 0.6);
  const auto ca = rep->fromCubeBitmap(a), cb = rep->fromCubeBitmap(b);
  EXPECT_EQ(ca->representation(), "spherical-polygon");
  // Pixel squares are exact: solid angles equal the bitmaps' exact per-pixel sums.
  EXPECT_NEAR(ca->solidAngle(), a.solidAngle(), 1e-9);
  EXPECT_EQ(ca->rasterize(8), a);
  EXPECT_EQ(ca->intersect(*cb)->rasterize(8), a & b);
  EXPECT_EQ(ca->unite(*cb)->rasterize(8), a | b);
  EXPECT_EQ(ca->complement()->rasterize(8), ~a);
  EXPECT_NEAR(ca->complement()->solidAngle(), 4 * M_PI - a.solidAngle(), 1e-9);
  EXPECT_TRUE(ca->intersect(*cb)->isSubsetOf(*ca));
  EXPECT_FALSE(ca->isSubsetOf(*ca->intersect(*cb)));
  EXPECT_TRUE(ca->unite(*ca->complement())->isFull());
  EXPECT_TRUE(ca->intersect(*ca->complement())->isEmpty());
  // A finer raster of an 8x8 cone: every 4x4 block of the 32x32 map equals one pixel.
  const CubeBitmap fine = ca->rasterize(32);
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < 32; ++r)
      for (int c = 0; c < 32; ++c) ASSERT_EQ(fine.test(f, r, c), a.test(f, r / 4, c / 4));
  // Membership is exact: pixel centres in, directions of unset pixels out.
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < 8; ++r)
      for (int c = 0; c < 8; ++c) EXPECT_EQ(ca->contains(cubemap::pixelCenter(f, r, c, 8)), a.test(f, r, c));
  // Samples lie inside, deterministically.
  const auto s1 = ca->sample(50, 7), s2 = ca->sample(50, 7);
  ASSERT_EQ(s1.size(), 50u);
  EXPECT_EQ(s1, s2);
  for (const auto& d : s1) EXPECT_TRUE(ca->contains(d));
  // Mixing representations is refused with a reason.
  auto cubes = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  EXPECT_THROW(ca->intersect(*cubes->fromCubeBitmap(a)), PluginError);
}

TEST(SphericalPolygon, SerializationRoundTripsAndBadInputIsRefused) {
  auto rep = exactCones();
  const auto cone = rep->fromCubeBitmap(randomBitmap(4, 3, 0.4));
  const nlohmann::json j = cone->serialize();
  EXPECT_EQ(j["representation"], "spherical-polygon");
  EXPECT_NEAR(j["solid_angle_sr"].get<double>(), cone->solidAngle(), 1e-12);
  const auto back = rep->deserialize(j);
  EXPECT_NEAR(back->solidAngle(), cone->solidAngle(), 1e-9);
  EXPECT_EQ(back->rasterize(16), cone->rasterize(16));
  for (const auto& v : j["faces"][0]["regions"][0]["outer"]) EXPECT_NEAR(Vec3(v[0], v[1], v[2]).norm(), 1.0, 1e-12);
  EXPECT_THROW(rep->deserialize(nlohmann::json::array()), InputError);
  EXPECT_THROW(rep->deserialize({{"representation", "cubemap"}}), InputError);
  nlohmann::json broken = j;
  broken["faces"][0]["face"] = "+W";
  EXPECT_THROW(rep->deserialize(broken), InputError);
  broken = j;
  broken["faces"][0]["regions"][0]["outer"] = {{1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(rep->deserialize(broken), InputError);
  broken = j;
  broken["faces"][0]["regions"][0]["outer"][0] = {"x", 0, 0};
  EXPECT_THROW(rep->deserialize(broken), InputError);
}

// Points 1 mm above faces of CTC-01: the exact cone against the brute-force ray caster on random
// directions, leaving out the few whose neighbours (1e-5 rad away) disagree with the reference,
// that is, the directions on the cone's boundary.
TEST(ExactCgal, PointConesAgreeWithBruteForceRayCasting) {
  const Scene scene = loadScene("nist_ctc01.stl");
  const ReferenceCaster ref(scene);
  auto backend = exactBackend();
  backend->setObstacles(ObstacleSet::all(scene));
  auto rep = exactCones();
  // Three points off faces (top, bottom, the lug bore), one far above, one inside the material.
  std::vector<Vec3> points = offFaces(scene, {3, 68, 77});
  ASSERT_EQ(points.size(), 3u);
  points.push_back(Vec3(0, 0, 160));
  points.push_back(offFaces(scene, {3}, -2.0)[0]);
  const auto t0 = std::chrono::steady_clock::now();
  const auto cones = backend->pointCones({points, Segment{}}, *rep, Termination{}, NullProgress::instance());
  const double perPoint = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 4;
  RecordProperty("seconds_per_point", std::to_string(perPoint));
  std::mt19937 rng(11);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::size_t checked = 0, wrong = 0;
    for (int k = 0; k < 1500; ++k) {
      const Vec3 d = randomDirection(rng);
      const bool free = !ref.segmentHits(points[i], d, 0.0, 1e9);
      if (nearBoundary(ref, points[i], d, 1e9)) continue;
      ++checked;
      if (cones[i]->contains(d) != free) ++wrong;
    }
    EXPECT_EQ(wrong, 0u) << "point " << points[i].transpose();
    EXPECT_GT(checked, 1400u);
  }
  // Off a flat face a point sees at most the half-space in front (and, the part being finite,
  // something); far above, more than the upper hemisphere; inside, nothing.
  EXPECT_GT(cones[0]->solidAngle(), 0.5);
  EXPECT_LT(cones[0]->solidAngle(), 4 * M_PI - 0.5);
  EXPECT_GT(cones[3]->solidAngle(), 2 * M_PI);
  EXPECT_TRUE(cones[4]->isEmpty());
}

// The silhouette method and the plain union of every covering triangle give the same set,
// exactly (inclusion both ways), on points off CTC-01's faces and off the gmsh lever's faces.
TEST(ExactCgal, SilhouetteAndUnionMethodsAgreeExactly) {
  const Scene ctc = loadScene("nist_ctc01.stl");
  auto rep = exactCones();
  auto silhouette = exactBackend(), plain = host().create<AccessibilityBackend>(
                                        "accessibility", "exact-cgal",
                                        params("accessibility", "exact-cgal", {{"method", std::string("union")}}));
  auto compare = [&](const Scene& s, const std::vector<Vec3>& pts) {
    silhouette->setObstacles(ObstacleSet::all(s));
    plain->setObstacles(ObstacleSet::all(s));
    const auto a = silhouette->pointCones({pts, Segment{}}, *rep, Termination{}, NullProgress::instance());
    const auto b = plain->pointCones({pts, Segment{}}, *rep, Termination{}, NullProgress::instance());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      EXPECT_TRUE(a[i]->isSubsetOf(*b[i])) << "point " << pts[i].transpose();
      EXPECT_TRUE(b[i]->isSubsetOf(*a[i])) << "point " << pts[i].transpose();
    }
  };
  compare(ctc, offFaces(ctc, {77, 20}));
  const Scene scene = loadScene("gmsh_lever.stl");
  const std::vector<Vec3> points = offFaces(scene, {0, 3, 6});
  ASSERT_EQ(points.size(), 3u);
  compare(scene, points);

}

// DESIGN.md §2's promises of the discrete backends, proven with exact sets: the pixels a
// pessimistic cone calls free lie wholly inside the exact cone, and the exact cone lies
// wholly inside the pixels an optimistic cone calls free. Centre sampling converges.
TEST(ExactCgal, DiscretePromisesHoldPixelForPixel) {
  const Scene scene = loadScene("nist_ctc01.stl");
  auto exact = exactBackend();
  exact->setObstacles(ObstacleSet::all(scene));
  auto rep = exactCones();
  auto cubes = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  const std::vector<Vec3> points = offFaces(scene, {3, 68});
  const auto truth = exact->pointCones({points, Segment{}}, *rep, Termination{}, NullProgress::instance());
  for (const std::string backendName : {"discrete-gl", "raster"}) {
    double previous = 1.0;
    for (int n : {32, 64}) {
      std::size_t differ = 0, total = 0;
      for (const std::string policy : {"pessimistic", "optimistic", "center"}) {
        if (!supports(backendName, policy)) continue;
        SCOPED_TRACE(backendName + " " + policy + " N=" + std::to_string(n));
        auto b = host().create<AccessibilityBackend>(
            "accessibility", backendName,
            params("accessibility", backendName, {{"resolution", std::int64_t{n}}, {"policy", policy}}));
        b->setObstacles(ObstacleSet::all(scene));
        const auto discrete = b->pointCones({points, Segment{}}, *cubes, Termination{}, NullProgress::instance());
        for (std::size_t i = 0; i < points.size(); ++i) {
          const auto pixels = rep->fromCubeBitmap(discrete[i]->rasterize(n));
          if (policy == "pessimistic") {
            EXPECT_TRUE(pixels->isSubsetOf(*truth[i])) << "point " << i;
          }
          if (policy == "optimistic") {
            EXPECT_TRUE(truth[i]->isSubsetOf(*pixels)) << "point " << i;
          }
          if (policy == "center") {
            const CubeBitmap x = discrete[i]->rasterize(n), y = truth[i]->rasterize(n);
            differ += ((x & ~y) | (y & ~x)).count();
            total += x.size();
          }
        }
      }
      if (total) {
        const double fraction = static_cast<double>(differ) / static_cast<double>(total);
        RecordProperty(backendName + "_center_mismatch_N" + std::to_string(n), std::to_string(fraction));
        EXPECT_LE(fraction, previous + 1e-12) << backendName << " centre disagreement grew at N=" << n;
        EXPECT_LT(fraction, 0.02);
        previous = fraction;
      }
    }
  }
}

TEST(ExactCgal, TruncatedSegmentsGetBoundsAndExactRefusesStraddlers) {
  const Scene scene = loadScene("nist_ctc01.stl");
  auto rep = exactCones();
  const std::vector<Vec3> points = offFaces(scene, {3});
  Segment seg;
  seg.far = 30;
  auto pess = exactBackend("pessimistic"), opt = exactBackend("optimistic"), ex = exactBackend();
  for (auto* b : {pess.get(), opt.get(), ex.get()}) b->setObstacles(ObstacleSet::all(scene));
  const auto lo = pess->pointCones({points, seg}, *rep, Termination{}, NullProgress::instance());
  const auto hi = opt->pointCones({points, seg}, *rep, Termination{}, NullProgress::instance());
  const auto whole = ex->pointCones({points, Segment{}}, *rep, Termination{}, NullProgress::instance());
  EXPECT_TRUE(whole[0]->isSubsetOf(*lo[0])) << "a shorter segment sees at least as much";
  EXPECT_TRUE(lo[0]->isSubsetOf(*hi[0]));
  EXPECT_LE(lo[0]->solidAngle(), hi[0]->solidAngle());
  // Brute force: the truth for 30 mm lies between the bounds (boundary directions left out).
  const ReferenceCaster ref(scene);
  std::mt19937 rng(5);
  std::size_t checked = 0;
  for (int k = 0; k < 1000; ++k) {
    const Vec3 d = randomDirection(rng);
    const bool free = !ref.segmentHits(points[0], d, 0.0, 30.0);
    if (nearBoundary(ref, points[0], d, 30.0)) continue;
    ++checked;
    if (lo[0]->contains(d)) {
      EXPECT_TRUE(free) << "pessimistic bound holds a blocked direction " << d.transpose();
    }
    if (!hi[0]->contains(d)) {
      EXPECT_FALSE(free) << "optimistic bound misses a free direction " << d.transpose();
    }
  }
  EXPECT_GT(checked, 900u);
  EXPECT_THROW(ex->pointCones({points, seg}, *rep, Termination{}, NullProgress::instance()), PluginError);
}

// Degenerate input: a point on a triangle's plane, on an edge, coplanar and collinear triangles
// — no crash, a documented answer (triangles whose plane holds the point block nothing).
TEST(ExactCgal, DegenerateInputHasADocumentedAnswer) {
  Scene s;
  Body b;
  b.name = "flat";
  b.mesh.vertices = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(0, 10, 0), Vec3(10, 10, 0), Vec3(20, 0, 0), Vec3(30, 0, 0)};
  b.mesh.triangles = {{0, 1, 2}, {1, 3, 2}, {0, 4, 5}};  // two coplanar, one collinear (zero area)
  b.mesh.faceIds = {0, 0, 1};
  s.bodies.push_back(b);
  auto backend = exactBackend();
  backend->setObstacles(ObstacleSet::all(s));
  auto rep = exactCones();
  const std::vector<Vec3> points = {Vec3(5, 5, 0), Vec3(5, 0, 0), Vec3(5, 5, 3)};
  const auto cones = backend->pointCones({points, Segment{}}, *rep, Termination{}, NullProgress::instance());
  EXPECT_TRUE(cones[0]->isFull()) << "on the plane: only directions in the plane meet it (measure zero)";
  EXPECT_TRUE(cones[1]->isFull());
  // Above the square: the square blocks a cone below; directions up are free.
  EXPECT_TRUE(cones[2]->contains(Vec3::UnitZ()));
  EXPECT_FALSE(cones[2]->contains(-Vec3::UnitZ()));
  EXPECT_NEAR(cones[2]->solidAngle() + cones[2]->complement()->solidAngle(), 4 * M_PI, 1e-9);
  // A cone of the wrong representation is refused.
  auto cubes = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  EXPECT_THROW(backend->pointCones({points, Segment{}}, *cubes, Termination{}, NullProgress::instance()), PluginError);
}


// The inspection job on exact cones: the T-slot example with exact-cgal. The plan's setup lies
// in every assigned feature's exact GAC (read back from the report), each feature carries its
// GAC rasterized as gac_cubemap, and the plan has as many setups as Embree's.
TEST(ExactInTheJob, TSlotPlannedFromExactCones) {
  TempDir dir;
  std::string text = readText(sourceDir() / "configs/examples/tslot.yaml");
  auto swap = [&](const std::string& key, const std::string& line) {
    const auto at = text.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    text.replace(at, text.find('\n', at) - at, line);
  };
  swap("accessibility:", "accessibility: {plugin: exact-cgal}");
  swap("cone:", "cone: {plugin: spherical-polygon}");
  swap("output:", "output: {dir: out, images: false, raster_resolution: 16}");
  const json exact = runToReport(dir.write("exact.yaml", text), dir.path() / "exact");
  const json discrete = runToReport(sourceDir() / "configs/examples/tslot.yaml", dir.path() / "discrete");
  EXPECT_EQ(exact["cover"]["size"], discrete["cover"]["size"]);
  auto rep = exactCones();
  for (const auto& f : exact["features"]) {
    EXPECT_EQ(f["gac"]["representation"], "spherical-polygon");
    EXPECT_EQ(f["gac_cubemap"]["resolution"], 16);
    const auto gac = rep->deserialize(f["gac"]);
    EXPECT_NEAR(gac->solidAngle(), f["solid_angle_sr"].get<double>(), 1e-9);
    if (!f["planned"].get<bool>()) continue;
    const auto& setup = exact["setups"][f["setup"].get<std::size_t>()]["direction"];
    EXPECT_TRUE(gac->contains(Vec3(setup[0], setup[1], setup[2]))) << f["name"];
  }
}

}  // namespace
}  // namespace vantage::test

// Exact cones (`spherical-polygon`, `exact-cgal`): the set algebra against cube-map bitmaps,
// point cones against the brute-force ray caster, and the discrete backends' promises checked
// exactly — a pessimistic cone's pixels lie wholly inside the exact cone, the exact cone wholly
// inside an optimistic one's.
#include <array>
#include <chrono>
#include <random>

#include <gtest/gtest.h>

#include <fstream>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/Accessibility.h"
#include "vantage/Cone.h"
#include "vantage/Error.h"
#include "vantage/Feature.h"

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


// The tip-centre region of a face of a body: its triangles moved by `offset` along its normal.
FaceRegion faceRegion(const Body& body, int face, double offset = 0.0) {
  FaceRegion r{body.name + ":" + std::to_string(face), {}};
  for (std::size_t t = 0; t < body.mesh.triangles.size(); ++t)
    if (body.mesh.faceIds[t] == face) {
      const Vec3 n = body.mesh.areaNormal(t).normalized();
      r.triangles.push_back({body.mesh.vertex(t, 0) + offset * n, body.mesh.vertex(t, 1) + offset * n,
                             body.mesh.vertex(t, 2) + offset * n});
    }
  return r;
}

ConePtr faceCone(AccessibilityBackend& backend, const FaceRegion& region) {
  const auto cones = backend.faceCones({std::span<const FaceRegion>(&region, 1), Segment{}}, *exactCones(), Termination{},
                                       NullProgress::instance());
  return cones.at(0);
}

bool sameSet(const DirectionCone& a, const DirectionCone& b) { return a.isSubsetOf(b) && b.isSubsetOf(a); }

// Does the ray from the origin in direction d meet the box [lo, hi] (slab test)?
bool rayMeetsBox(const Vec3& d, const Vec3& lo, const Vec3& hi) {
  double t0 = 0, t1 = 1e30;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (0 < lo[k] || 0 > hi[k]) return false;
      continue;
    }
    double a = lo[k] / d[k], b = hi[k] / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1;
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
  // A vertex far beyond its face's cell (found by fuzz_cone_spherical_polygon: the solid angle
  // came out beyond 4 pi), and one that is not a unit vector: refused.
  const double c = 1 / std::sqrt(3.0);
  const nlohmann::json square = {{-c, -c, c}, {c, -c, c}, {c, c, c}, {-c, c, c}};
  nlohmann::json face = {{"representation", "spherical-polygon"},
                         {"faces", {{{"face", "+Z"}, {"regions", {{{"outer", square}}}}}}}};
  EXPECT_NEAR(rep->deserialize(face)->solidAngle(), 4 * M_PI / 6, 1e-9);
  nlohmann::json far = face;
  far["faces"][0]["regions"][0]["outer"][2] = {5.77e257, c, c};
  EXPECT_THROW(rep->deserialize(far), InputError);
  far["faces"][0]["regions"][0]["outer"][2] = {2 * c, 2 * c, 2 * c};
  EXPECT_THROW(rep->deserialize(far), InputError);
  const Vec3 beside = Vec3(3, 0.2, 1).normalized();  // a unit vector of face +X's cell
  far["faces"][0]["regions"][0]["outer"][2] = {beside.x(), beside.y(), beside.z()};
  EXPECT_THROW(rep->deserialize(far), InputError);
  // The fuzzer's input itself, kept among the fuzzer's seeds.
  std::ifstream found(sourceDir() / "tests/fuzz/seeds/cone-spherical-polygon/regression-vertex-beyond-its-face.json");
  ASSERT_TRUE(found.good());
  EXPECT_THROW(rep->deserialize(nlohmann::json::parse(found)), InputError);
  // A bow tie on +Z crosses itself with real area: refused. The same crossing shrunk to a
  // sliver (as rounding leaves of an exact sliver) is dropped.
  auto bowTie = [](double h) {
    const double pts[4][2] = {{-0.5, -h}, {0.5, h}, {0.5, -h}, {-0.5, 3 * h}};
    nlohmann::json loop = nlohmann::json::array();
    for (const auto& p : pts) {
      const Vec3 d = Vec3(p[0], p[1], 1).normalized();
      loop.push_back({d.x(), d.y(), d.z()});
    }
    return nlohmann::json{{"representation", "spherical-polygon"},
                          {"faces", {{{"face", "+Z"}, {"regions", {{{"outer", loop}, {"holes", nlohmann::json::array()}}}}}}}};
  };
  EXPECT_THROW(rep->deserialize(bowTie(0.1)), InputError);
  EXPECT_TRUE(rep->deserialize(bowTie(1e-13))->isEmpty());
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

// docs/design.md §2's promises of the discrete backends, proven with exact sets: the pixels a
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
  // The solid angle between the bounds: what the small-circle arcs leave undecided.
  RecordProperty("pessimistic_sr", std::to_string(lo[0]->solidAngle()));
  RecordProperty("optimistic_sr", std::to_string(hi[0]->solidAngle()));
  RecordProperty("between_bounds_sr", std::to_string(hi[0]->solidAngle() - lo[0]->solidAngle()));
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

// Dilated segments (Dilate.h): the pessimistic cone lies inside the optimistic one, set for set,
// and the truth — the tests' solid-aware tube reference — lies between them on random
// directions: tip centres 1.5 mm off CTC-01's faces with a Ø2 shaft from the centre, shafts
// that start at 2 mm from points on the faces (half-lines and 40 mm segments), and a point above
// the part. Both bounds are tight: what lies between them is a small share of the sphere. Each
// lies inside the same policy's cone of the axis (radius 0).
TEST(ExactCgal, DilatedSegmentsAreBoundedFromBothSides) {
  const Scene scene = loadScene("nist_ctc01.stl");
  const ReferenceCaster ref(scene);
  const double diagonal = scene.bounds().diagonal().norm();
  auto rep = exactCones();
  auto pess = exactBackend("pessimistic"), opt = exactBackend("optimistic");
  for (auto* b : {pess.get(), opt.get()}) {
    b->setObstacles(ObstacleSet::all(scene));
    EXPECT_TRUE(b->capabilities().dilated);
  }
  EXPECT_FALSE(exactBackend()->capabilities().dilated) << "the exact policy has no exact dilated cones";
  struct Case {
    std::vector<Vec3> points;
    Segment seg;
  };
  std::vector<Vec3> offset = offFaces(scene, {3, 68, 77}, 1.5), onFace = offFaces(scene, {3, 68, 77}, 0.0);
  offset.push_back(Vec3(0, 0, 160));
  if (kSanitized) {  // (a few seconds a point under the sanitizers: the top face and the bore)
    offset = {offset[0], offset[2]};
    onFace = {onFace[2]};
  }
  const std::vector<Case> cases = {{offset, Segment{0.0, std::numeric_limits<double>::infinity(), 1.0}},
                                   {onFace, Segment{2.0, std::numeric_limits<double>::infinity(), 1.0}},
                                   {onFace, Segment{2.0, 40.0, 1.0}}};
  std::mt19937 rng(23);
  for (const auto& c : cases) {
    const auto lo = pess->pointCones({c.points, c.seg}, *rep, Termination{}, NullProgress::instance());
    const auto hi = opt->pointCones({c.points, c.seg}, *rep, Termination{}, NullProgress::instance());
    // Thicker probes see less (docs/design.md §2), bound for bound.
    const Segment axis{c.seg.near, c.seg.far, 0.0};
    const auto loThin = pess->pointCones({c.points, axis}, *rep, Termination{}, NullProgress::instance());
    const auto hiThin = opt->pointCones({c.points, axis}, *rep, Termination{}, NullProgress::instance());
    const double t0 = std::max(c.seg.near, 1e-6 * diagonal), t1 = std::isinf(c.seg.far) ? 10 * diagonal : c.seg.far;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      SCOPED_TRACE("point " + std::to_string(i) + " near " + std::to_string(c.seg.near) + " far " + std::to_string(c.seg.far));
      EXPECT_TRUE(lo[i]->isSubsetOf(*hi[i]));
      EXPECT_TRUE(lo[i]->isSubsetOf(*loThin[i]));
      EXPECT_TRUE(hi[i]->isSubsetOf(*hiThin[i]));
      std::size_t freeSeen = 0, blockedSeen = 0;
      for (int k = 0; k < 600; ++k) {
        const Vec3 d = randomDirection(rng);
        const bool blocked = ref.tubeBlocked(c.points[i], d, t0, t1, c.seg.radius);
        (blocked ? blockedSeen : freeSeen) += 1;
        if (lo[i]->contains(d)) {
          EXPECT_FALSE(blocked) << "pessimistic holds a blocked direction " << d.transpose();
        }
        if (!hi[i]->contains(d)) {
          EXPECT_TRUE(blocked) << "optimistic leaves out a free direction " << d.transpose();
        }
      }
      EXPECT_GT(freeSeen, 0u);
      EXPECT_GT(blockedSeen, 0u);
      const double between = hi[i]->solidAngle() - lo[i]->solidAngle();
      std::printf("dilated, point %zu near %g far %g: pessimistic %.4f sr, optimistic %.4f sr, between %.4f sr\n", i, c.seg.near,
                  c.seg.far, lo[i]->solidAngle(), hi[i]->solidAngle(), between);
      // (A segment of finite length leaves what lies in the part to the solids rule, which only the
      // pessimistic bound applies: between them lie the directions into the part.)
      if (!std::isfinite(c.seg.far)) {
        EXPECT_LT(between, 0.05 * 4 * M_PI);
      }
    }
  }
}

// A shaft of radius 1 that starts 2 from a point in the middle of a large slab loses the half-space
// below and the band within asin(1/2) = 30° of the face's plane: its free set is the cap
// 2π (1 − 1/2) = π, derived by hand. The pessimistic bound lies inside the cap and the optimistic
// one holds it, each within 3 % of it (the discrete backends' test allows four pixels either side
// of the rim at N = 64, 22 %); both block 3° to 25° above the plane at every azimuth
// and free 35° and above (the slab is solid: the segment below the face lies in it).
TEST(ExactCgal, AShaftOnAFaceLosesTheBandAlongIt) {
  Scene s;
  Body body;
  body.name = "slab";
  body.mesh = TriangleMesh::box(Vec3(-500, -500, -50), Vec3(500, 500, 0));
  s.bodies.push_back(body);
  const std::vector<Vec3> points = {Vec3(0.3, -0.2, 0.0)};
  auto rep = exactCones();
  const double cap = M_PI;
  for (const double far : {std::numeric_limits<double>::infinity(), 30.0})
    for (const char* policy : {"pessimistic", "optimistic"}) {
      SCOPED_TRACE(std::string(policy) + " far " + std::to_string(far));
      auto b = exactBackend(policy);
      b->setObstacles(ObstacleSet::all(s));
      const auto cones = b->pointCones({points, Segment{2.0, far, 1.0}}, *rep, Termination{}, NullProgress::instance());
      const double omega = cones[0]->solidAngle();
      if (std::string(policy) == "pessimistic") {
        EXPECT_LE(omega, cap + 1e-9);
        EXPECT_GE(omega, 0.97 * cap);
      } else {
        EXPECT_GE(omega, cap - 1e-9);
        if (!std::isfinite(far)) {
          EXPECT_LE(omega, 1.03 * cap);  // (with far 30 the directions into the slab stay free)
        }
      }
      for (double azimuth = 0; azimuth < 360; azimuth += 15) {
        const double a = azimuth * M_PI / 180;
        auto at = [&](double elevation) {
          const double e = elevation * M_PI / 180;
          return Vec3(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
        };
        for (double e : {-60.0, -10.0, 3.0, 10.0, 20.0, 25.0}) {
          // (A segment of finite length below the face lies in the slab, which only the solids
          // rule blocks; optimistic cones need no such rule, a superset staying one.)
          if (e < 0 && std::isfinite(far) && std::string(policy) == "optimistic") continue;
          EXPECT_FALSE(cones[0]->contains(at(e))) << azimuth << " " << e;
        }
        for (double e : {35.0, 40.0, 60.0, 90.0}) EXPECT_TRUE(cones[0]->contains(at(e))) << azimuth << " " << e;
      }
    }
}

// Closed parts are solids for every policy (docs/design.md §2): a segment wholly inside CTC-01's
// 50 mm plate crosses no triangle and is blocked. From a point on the top face, segments (2, 40)
// downwards lie in the plate; from a point 20 mm below the top face, segments (0, 5) lie in it in
// every direction (no triangle is within 5 mm, so even the exact policy computes them) and the
// cone is empty. The pessimistic cones agree with the solid-aware reference.
TEST(ExactCgal, SegmentsInsideASolidAreBlocked) {
  const Scene scene = loadScene("nist_ctc01.stl");
  const ReferenceCaster ref(scene);
  auto rep = exactCones();
  const std::vector<Vec3> top = offFaces(scene, {3}, 0.0), deep = offFaces(scene, {3}, -20.0);
  auto pess = exactBackend("pessimistic"), ex = exactBackend();
  for (auto* b : {pess.get(), ex.get()}) b->setObstacles(ObstacleSet::all(scene));
  for (const Segment& seg : {Segment{2.0, 40.0, 0.0}, Segment{2.0, 40.0, 1.0}}) {
    const auto cone = pess->pointCones({top, seg}, *rep, Termination{}, NullProgress::instance()).at(0);
    EXPECT_FALSE(cone->contains(Vec3(0, 0, -1))) << "radius " << seg.radius;
    EXPECT_LE(cone->solidAngle(), 2 * M_PI + 1e-9) << "radius " << seg.radius;
    EXPECT_GT(cone->solidAngle(), 1.0) << "radius " << seg.radius;
    std::mt19937 rng(3);
    for (int k = 0; k < 600; ++k) {
      const Vec3 d = randomDirection(rng);
      if (!cone->contains(d)) continue;
      EXPECT_FALSE(seg.radius > 0 ? ref.tubeBlocked(top[0], d, seg.near, seg.far, seg.radius) : ref.segmentBlocked(top[0], d, seg.near, seg.far))
          << d.transpose();
    }
  }
  ASSERT_TRUE(ref.insideSolid(deep[0]));
  for (auto* b : {pess.get(), ex.get()}) {
    const auto cone = b->pointCones({deep, Segment{0.0, 5.0, 0.0}}, *rep, Termination{}, NullProgress::instance()).at(0);
    EXPECT_TRUE(cone->isEmpty()) << static_cast<int>(b->policy()) << ": " << cone->solidAngle() << " sr";
  }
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


// A square against a box: the square's cone is the complement of the central projection of the
// box's Minkowski difference with the square, here the box [2, 4] × [−1, 1] × [0, 1] — checked
// against a slab test of that box on random directions.
TEST(ExactFaces, ASquareAgainstABoxIsTheComplementOfTheirMinkowskiDifference) {
  Scene s;
  Body box;
  box.name = "box";
  box.mesh = TriangleMesh::box(Vec3(3, 0, 0), Vec3(4, 1, 1));
  s.bodies.push_back(box);
  auto backend = exactBackend();
  backend->setObstacles(ObstacleSet::all(s));
  const FaceRegion square{"square", {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)}, {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)}}};
  const auto cone = faceCone(*backend, square);
  const Vec3 lo(2, -1, 0), hi(4, 1, 1);
  std::mt19937 rng(5);
  std::size_t checked = 0, wrong = 0, blocked = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 d = randomDirection(rng);
    const bool hit = rayMeetsBox(d, lo, hi);
    const Vec3 e1 = d.unitOrthogonal(), e2 = d.cross(e1);
    bool edge = false;
    for (const Vec3& n : std::array<Vec3, 4>{e1, -e1, e2, -e2}) edge = edge || rayMeetsBox((d + 1e-6 * n).normalized(), lo, hi) != hit;
    if (edge) continue;
    ++checked;
    blocked += hit;
    if (cone->contains(d) == hit) ++wrong;
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(checked, 2900u);
  EXPECT_GT(blocked, 100u);
}

// Faces of a closed body, on its surface (no offset): a plate's underside sees the open lower
// half-space; its top face sees nothing once a tower stands on it (the points under the tower
// are inside it), and a strip of the top beside the tower sees the quarter sphere away from it.
// Bad regions and segments are refused by name.
TEST(ExactFaces, FacesOnTheSurfaceAndAFaceTouchingAFixture) {
  Scene s;
  Body plate;
  plate.name = "plate";
  plate.mesh = TriangleMesh::box(Vec3(0, 0, -1), Vec3(10, 10, 0));  // face ids -X +X -Y +Y -Z +Z
  s.bodies.push_back(plate);
  auto backend = exactBackend();
  backend->setObstacles(ObstacleSet::all(s));
  const auto under = faceCone(*backend, faceRegion(plate, 4));
  EXPECT_NEAR(under->solidAngle(), 2 * M_PI, 1e-9);
  EXPECT_TRUE(under->contains(Vec3(0.3, 0.2, -1).normalized()));
  EXPECT_FALSE(under->contains(Vec3(0.3, 0.2, 1).normalized()));
  const auto top = faceCone(*backend, faceRegion(plate, 5));
  EXPECT_NEAR(top->solidAngle(), 2 * M_PI, 1e-9);

  Body tower;
  tower.name = "tower";
  tower.role = BodyRole::Fixture;
  tower.mesh = TriangleMesh::box(Vec3(4, 4, 0), Vec3(6, 6, 2));
  s.bodies.push_back(tower);
  backend->setObstacles(ObstacleSet::all(s));
  EXPECT_TRUE(faceCone(*backend, faceRegion(plate, 5))->isEmpty()) << "points under the tower see nothing";
  const FaceRegion strip{"strip", {{Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(4, 10, 0)}, {Vec3(0, 0, 0), Vec3(4, 10, 0), Vec3(0, 10, 0)}}};
  const auto beside = faceCone(*backend, strip);
  EXPECT_TRUE(beside->contains(Vec3(-1, 0.1, 1).normalized()));
  EXPECT_FALSE(beside->contains(Vec3(1, 0.1, 0.5).normalized())) << "towards the tower";
  EXPECT_FALSE(beside->contains(Vec3(-1, 0.1, -0.01).normalized())) << "into the plate";
  // From points ever closer to the tower's wall every direction towards +x meets it: what is
  // left is the quarter sphere x < 0 < z, exactly.
  EXPECT_NEAR(beside->solidAngle(), M_PI, 1e-9);
  // A zero-area triangle in a region changes nothing.
  FaceRegion sliver = strip;
  sliver.triangles.push_back({Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(4, 0, 0)});
  EXPECT_TRUE(sameSet(*faceCone(*backend, sliver), *beside));

  EXPECT_THROW(faceCone(*backend, FaceRegion{"nothing", {}}), PluginError);
  const FaceRegion* one = &strip;
  EXPECT_THROW(backend->faceCones({std::span<const FaceRegion>(one, 1), Segment{0.0, 5.0, 0.0}}, *exactCones(), Termination{},
                                  NullProgress::instance()),
               PluginError);
  auto embree = host().create<AccessibilityBackend>("accessibility", "embree", params("accessibility", "embree"));
  EXPECT_FALSE(embree->capabilities().faces);
  EXPECT_THROW(embree->faceCones({std::span<const FaceRegion>(one, 1), Segment{}}, *exactCones(), Termination{},
                                 NullProgress::instance()),
               PluginError);
}

// A face's exact cone against its sampled points: it lies in every sampled point's exact cone
// (up to 1e-6 sr: the points are on the face only up to rounding)
// (and the ray caster finds its directions free from those points and from the face's corners);
// the intersection of the sampled cones shrinks towards it as the samples grow. On faces of the
// gmsh lever, CGAL's anchor and NIST CTC-01, on the surface (no offset) as the paper prescribes.
TEST(ExactFaces, AFaceConeLiesInEveryPointConeAndSamplingConverges) {
  auto backend = exactBackend();
  auto rep = exactCones();
  for (const auto& [file, faces] : std::vector<std::pair<std::string, std::vector<int>>>{{"gmsh_lever.stl", {9, 0}},
                                                                                         {"cgal_anchor.off", {3}},
                                                                                         {"nist_ctc01.stl", {26}}}) {
    const Scene scene = loadScene(file);
    const ReferenceCaster ref(scene);
    backend->setObstacles(ObstacleSet::all(scene));
    for (int face : faces) {
      SCOPED_TRACE(file + " face " + std::to_string(face));
      const FaceRegion region = faceRegion(scene.bodies[0], face);
      ASSERT_FALSE(region.triangles.empty());
      const auto t0 = std::chrono::steady_clock::now();
      const auto exact = faceCone(*backend, region);
      RecordProperty(file + "_face" + std::to_string(face) + "_seconds",
                     std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
      double previous = 4 * M_PI + 1;
      const int finest = kSanitized ? 8 : 16;  // the sanitizer build: fewer sampled points
      for (int n : {4, finest}) {
        const auto samples = sampleFace(scene.bodies[0].mesh, face, FaceSamplingOptions{n, 0.0, 7});
        // A sampled point is on the face only up to rounding (1e-15 either way); the backend
        // takes it to be on the face (ExactCgal.PointsWithinRoundingOfTheSurfaceAreOnIt).
        std::vector<Vec3> points;
        for (const auto& sp : samples) points.push_back(sp.position);
        const auto cones = backend->pointCones({points, Segment{}}, *rep, Termination{}, NullProgress::instance());
        ConePtr sampled = cones[0];
        for (const auto& c : cones) {
          EXPECT_LT(exact->intersect(*c->complement())->solidAngle(), 1e-6);
          sampled = sampled->intersect(*c);
        }
        EXPECT_LE(sampled->solidAngle(), previous + 1e-12);
        previous = sampled->solidAngle();
        RecordProperty(file + "_face" + std::to_string(face) + "_gap_sr_" + std::to_string(n),
                       std::to_string(sampled->solidAngle() - exact->solidAngle()));
        if (n == finest) {
          EXPECT_GE(sampled->solidAngle(), exact->solidAngle() - 1e-6);
          std::vector<Vec3> from = points;
          for (const auto& t : region.triangles) from.insert(from.end(), t.begin(), t.end());
          std::mt19937 rng(static_cast<std::uint32_t>(face));
          int wrong = 0;
          for (const Vec3& d : exact->sample(kSanitized ? 40 : 200, 3))
            for (const Vec3& p : from)
              if (ref.segmentHits(p, d, 1e-7, 1e9) && !nearBoundary(ref, p, d, 1e9)) ++wrong;
          EXPECT_EQ(wrong, 0);
        }
      }
    }
  }
}

// docs/design.md §2's identities, exactly: a face split in two has the intersection of the halves'
// cones, and obstacles split in two give the intersection of their cones; the union method (the
// boundary vertices' cones from every covering triangle) gives the same face cone.
TEST(ExactFaces, SplittingTheFaceOrTheObstaclesIntersectsTheCones) {
  Scene scene = loadScene("gmsh_lever.stl");
  Body post;
  post.name = "post";
  post.role = BodyRole::Fixture;
  post.mesh = TriangleMesh::box(Vec3(-80, -60, -30), Vec3(-70, -40, -2));
  scene.bodies.push_back(post);
  auto backend = exactBackend();
  const FaceRegion whole = faceRegion(scene.bodies[0], 9);
  FaceRegion first{"first", {}}, second{"second", {}};
  for (std::size_t t = 0; t < whole.triangles.size(); ++t) (t % 3 == 0 ? first : second).triangles.push_back(whole.triangles[t]);
  backend->setObstacles(ObstacleSet::all(scene));
  const auto all = faceCone(*backend, whole);
  EXPECT_LT(all->solidAngle(), 2 * M_PI - 0.01) << "the post under the lever takes some of the lower half-space";
  EXPECT_TRUE(sameSet(*all, *faceCone(*backend, first)->intersect(*faceCone(*backend, second))));
  backend->setObstacles(ObstacleSet{{&scene.bodies[0]}});
  const auto lever = faceCone(*backend, whole);
  backend->setObstacles(ObstacleSet{{&scene.bodies[1]}});
  const auto byPost = faceCone(*backend, whole);
  EXPECT_TRUE(sameSet(*all, *lever->intersect(*byPost)));

  auto plain = host().create<AccessibilityBackend>("accessibility", "exact-cgal",
                                                   params("accessibility", "exact-cgal", {{"method", std::string("union")}}));
  backend->setObstacles(ObstacleSet::all(scene));
  plain->setObstacles(ObstacleSet::all(scene));
  const FaceRegion wall = faceRegion(scene.bodies[0], 0);
  EXPECT_TRUE(sameSet(*faceCone(*backend, wall), *faceCone(*plain, wall)));
}

// The inspection job on exact cones: the T-slot example with exact-cgal. The plan's setup lies
// in every assigned feature's exact GAC (read back from the report), each feature carries its
// GAC rasterized as gac_cubemap (the face features' the cone of the whole face: gac_from), and
// the plan has as many setups as Embree's.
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
  // And a face: the top of the left lip (a box's +Z face, id 5), 3 mm above it.
  swap("  - {name: lip-top", "  - {name: lip-top, face: 5, body: lip-left, samples: 3}");
  const json exact = runToReport(dir.write("exact.yaml", text), dir.path() / "exact");
  const json discrete = runToReport(sourceDir() / "configs/examples/tslot.yaml", dir.path() / "discrete");
  // The clamp stands on the lip's top: the whole face's exact cone is empty, where Embree's
  // sampled points see past it. For the features both plan, the plans need as many setups.
  std::set<int> used;
  for (std::size_t f = 0; f < exact["features"].size(); ++f)
    if (exact["features"][f]["planned"].get<bool>()) used.insert(discrete["features"][f]["setup"].get<int>());
  EXPECT_EQ(exact["cover"]["size"].get<std::size_t>(), used.size());
  EXPECT_FALSE(exact["features"][1]["planned"].get<bool>()) << "the lip under the clamp";
  auto rep = exactCones();
  int whole = 0;
  for (const auto& f : exact["features"]) {
    whole += f["probe"]["gac_from"] == "face";
    EXPECT_EQ(f["gac"]["representation"], "spherical-polygon");
    EXPECT_EQ(f["gac_cubemap"]["resolution"], 16);
    const auto gac = rep->deserialize(f["gac"]);
    EXPECT_NEAR(gac->solidAngle(), f["solid_angle_sr"].get<double>(), 1e-9);
    if (!f["planned"].get<bool>()) continue;
    const auto& setup = exact["setups"][f["setup"].get<std::size_t>() - 1]["direction"];
    EXPECT_TRUE(gac->contains(Vec3(setup[0], setup[1], setup[2]))) << f["name"];
  }
  EXPECT_GT(whole, 0) << "face features get the cone of the whole face";
}

// A sampled point of a face is off the face's plane by rounding. Within 1e-9 of the scene's
// size of a triangle, a point counts as on it: just inside a face it sees what a point exactly on
// it sees (at most the open half-space outside); 1e-3 inside it sees nothing.
TEST(ExactCgal, PointsWithinRoundingOfTheSurfaceAreOnIt) {
  Scene s;
  s.bodies.push_back(loadBody("cgal_anchor.off", "anchor"));
  const auto& mesh = s.bodies[0].mesh;
  // The anchor's first triangle, seen from its centroid and from points just off it.
  const Vec3 a = mesh.vertex(0, 0), b = mesh.vertex(0, 1), c = mesh.vertex(0, 2);
  const Vec3 n = (b - a).cross(c - a).normalized();
  const Vec3 centroid = (a + b + c) / 3.0;
  auto backend = exactBackend();
  backend->setObstacles(ObstacleSet::all(s));
  auto rep = exactCones();
  const std::vector<Vec3> points = {centroid, centroid - 1e-12 * n, centroid + 1e-12 * n, centroid - 1e-3 * n};
  const auto cones = backend->pointCones({points, Segment{}}, *rep, Termination{}, NullProgress::instance());
  ASSERT_FALSE(cones[0]->isEmpty()) << "the centroid of an outer triangle sees something";
  // Moved by 1e-12 the point sees the other triangles a little differently; what matters is that
  // the face's own triangle blocks nothing: the cones differ by next to nothing.
  for (int k : {1, 2}) {
    const double apart = cones[k]->intersect(*cones[0]->complement())->solidAngle() +
                         cones[0]->intersect(*cones[k]->complement())->solidAngle();
    EXPECT_LT(apart, 1e-6) << (k == 1 ? "1e-12 inside" : "1e-12 outside") << " counts as on the surface";
  }
  EXPECT_TRUE(cones[3]->isEmpty()) << "inside the solid nothing is free";
  EXPECT_LE(cones[0]->solidAngle(), 2 * M_PI + 1e-9) << "no more than the open half-space above the face";
}

// The backend spreads points and faces over threads; the cones do not depend on how many.
TEST(ExactCgal, SameConesWithOneOrTwoThreads) {
  const Scene s = loadScene("gmsh_lever.stl");
  const std::vector<Vec3> points = offFaces(s, {0, 3, 9, 14}, 0.5);
  const std::vector<FaceRegion> faces = {faceRegion(s.bodies[0], 9), faceRegion(s.bodies[0], 0, 1.0)};
  auto rep = exactCones();
  std::vector<ConePtr> out[2];
  for (int k = 0; k < 2; ++k) {
    auto b = host().create<AccessibilityBackend>("accessibility", "exact-cgal",
                                                 params("accessibility", "exact-cgal", {{"threads", std::int64_t{k + 1}}}));
    b->setObstacles(ObstacleSet::all(s));
    out[k] = b->pointCones({points, Segment{}}, *rep, Termination{}, NullProgress::instance());
    for (auto& c : b->faceCones({faces, Segment{}}, *rep, Termination{}, NullProgress::instance())) out[k].push_back(c);
  }
  ASSERT_EQ(out[0].size(), points.size() + faces.size());
  for (std::size_t i = 0; i < out[0].size(); ++i) {
    EXPECT_TRUE(sameSet(*out[0][i], *out[1][i])) << i;
    EXPECT_EQ(out[0][i]->serialize(), out[1][i]->serialize()) << i;
  }
}

// A well tilted away from every axis: its floor's exact cone is a narrow cone round the well's
// axis that holds no pixel centre of the candidate lattice (resolution 1: the six axes). The
// job then draws candidates from the cone itself, and the plan covers the floor.
TEST(ExactInTheJob, ThinConesGetCandidatesFromTheConesThemselves) {
  TempDir dir;
  const std::string tilt = "transform: {rotation_deg: [35, 25, 0]}";
  const std::string text = "task: inspection\nscene:\n  bodies:\n"
      "    - {name: floor, box: {min: [-3, -3, -2], max: [3, 3, 0]}, " + tilt + "}\n"
      "    - {name: east, box: {min: [1, -3, 0], max: [3, 3, 12]}, " + tilt + "}\n"
      "    - {name: west, box: {min: [-3, -3, 0], max: [-1, 3, 12]}, " + tilt + "}\n"
      "    - {name: north, box: {min: [-1, 1, 0], max: [1, 3, 12]}, " + tilt + "}\n"
      "    - {name: south, box: {min: [-1, -3, 0], max: [1, -1, 12]}, " + tilt + "}\n"
      "features:\n"
      "  - {name: well-floor, points: [[0, 0, 0]]}\n"
      "  - {name: far-away, points: [[60, 60, 60]]}\n"
      "accessibility: {plugin: exact-cgal}\n"
      "cone: {plugin: spherical-polygon}\n"
      "candidates: {resolution: 1}\n"
      "output: {dir: out, images: false, raster_resolution: 16}\n";
  const json r = runToReport(dir.write("well.yaml", text), dir.path() / "out");
  EXPECT_GE(r["candidates"]["from_cones"].get<int>(), 1);
  EXPECT_EQ(r["cover"]["size"], 1) << "one direction up the well also sees the free point";
  auto rep = exactCones();
  for (const auto& f : r["features"]) {
    ASSERT_TRUE(f["planned"].get<bool>()) << f["name"];
    const auto gac = rep->deserialize(f["gac"]);
    const auto& d = r["setups"][f["setup"].get<std::size_t>() - 1]["direction"];
    EXPECT_TRUE(gac->contains(Vec3(d[0], d[1], d[2]))) << f["name"];
    if (f["name"] == "well-floor") {
      EXPECT_GT(gac->solidAngle(), 0.0);
      EXPECT_LT(gac->solidAngle(), 0.1) << "a narrow cone";
      for (const Vec3& axis : std::array<Vec3, 3>{Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()}) {
        EXPECT_FALSE(gac->contains(axis));
        EXPECT_FALSE(gac->contains(-axis));
      }
    }
  }
}

}  // namespace
}  // namespace vantage::test

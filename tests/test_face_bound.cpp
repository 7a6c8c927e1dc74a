// Sound face cones (docs/design.md §2, Discrete cones; vantage/FaceBound.h): under pessimistic
// sampling a planar face's GAC with `face_bound: sound` lies inside the cone of every point of
// the face, not only of the sampled points. Checked against dense points of the face cast with
// the tests' own reference (support/Reference.h), and shown to be needed: the GAC of three
// sampled points fails the same check.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "vantage/FaceBound.h"
#include "vantage/Feature.h"
#include "vantage/Probe.h"

using namespace vantage;
using namespace vantage::test;

namespace {

TEST(FaceBound, TheCoveringPointsLeaveNoPointOfTheRegionFartherThanTheirRadius) {
  // A square in two triangles and a sliver beside it.
  const std::vector<std::array<Vec3, 3>> region = {{Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(100, 100, 0)},
                                                   {Vec3(0, 0, 0), Vec3(100, 100, 0), Vec3(0, 100, 0)},
                                                   {Vec3(100, 0, 0), Vec3(300, 0.5, 0), Vec3(100, 1, 0)}};
  const facebound::Covering c = facebound::cover(region, 10.0);
  ASSERT_FALSE(c.points.empty());
  EXPECT_LE(c.radius, 10.0);
  EXPECT_GT(c.radius, 3.0);  // not a degenerate answer
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int k = 0; k < 20000; ++k) {
    const auto& t = region[static_cast<std::size_t>(k % 3)];
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const Vec3 p = t[0] + a * (t[1] - t[0]) + b * (t[2] - t[0]);
    double best = 1e300;
    for (const Vec3& q : c.points) best = std::min(best, (p - q).norm());
    ASSERT_LE(best, c.radius + 1e-9) << p.transpose();
  }
  // Too many points for the budget: the spacing doubles, the promise stays.
  const facebound::Covering coarse = facebound::cover(region, 0.5, 500);
  EXPECT_LE(coarse.points.size(), 500u);
  EXPECT_GT(coarse.spacing, 0.5);
}

TEST(FaceBound, ClippingKeepsWhatLiesAboveThePlane) {
  Body box;
  box.name = "box";
  box.mesh = TriangleMesh::box(Vec3(0, 0, 0), Vec3(10, 10, 10));
  ObstacleSet set;
  set.bodies.push_back(&box);
  const auto cut = facebound::clipAbove(set, Vec3(0, 0, 4), Vec3(0, 0, 1));
  ASSERT_EQ(cut.size(), 1u);
  double area = 0;
  for (std::size_t t = 0; t < cut[0].mesh.triangleCount(); ++t) {
    area += cut[0].mesh.area(t);
    for (int k = 0; k < 3; ++k) EXPECT_GE(cut[0].mesh.vertex(t, k).z(), 4 - 1e-12);
  }
  EXPECT_NEAR(area, 100 + 4 * 10 * 6, 1e-9);  // the top and the upper 6 mm of the four sides
  EXPECT_TRUE(facebound::clipAbove(set, Vec3(0, 0, 11), Vec3(0, 0, 1)).empty());
}

TEST(FaceBound, PixelsOfTheOpenHemisphereAreWhollyInIt) {
  const Vec3 n = Vec3(1, 2, 3).normalized();
  const CubeBitmap bits = facebound::openHemisphere(n, 16);
  EXPECT_NEAR(bits.solidAngle(), 2 * M_PI, 0.6);
  EXPECT_LT(bits.solidAngle(), 2 * M_PI);
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < 16; ++r)
      for (int c = 0; c < 16; ++c)
        if (bits.test(f, r, c)) {
          for (const Vec3& d : pixelSamples(f, r, c, 16, 4)) ASSERT_GT(d.dot(n), 0);
        }
}

// A slab whose top face is the feature and a wall beside it (5 mm off its +x edge, 40 mm tall):
// points near that edge lose the low directions towards +x, which three samples away from the
// edge do not see.
struct WallScene {
  Scene scene;
  Feature top;
  WallScene() {
    Body slab;
    slab.name = "slab";
    slab.role = BodyRole::Workpiece;
    slab.mesh = TriangleMesh::box(Vec3(0, 0, -10), Vec3(100, 100, 0));
    Body wall;
    wall.name = "wall";
    wall.role = BodyRole::Fixture;
    wall.mesh = TriangleMesh::box(Vec3(105, -20, -10), Vec3(115, 120, 40));
    scene.bodies = {slab, wall};
    top.name = "top";
    top.body = "slab";
    top.face = 5;  // +Z
    // Three points near the middle, as a sparse sampling would place them.
    for (const Vec3& p : {Vec3(30, 40, 0), Vec3(55, 60, 0), Vec3(45, 25, 0)}) top.points.push_back({p, Vec3::UnitZ(), 5});
  }
};

struct Checked {
  std::size_t violations = 0, pixels = 0;
  double omega = 0;
};

Checked gacAgainstDensePoints(const std::string& backendName, const std::string& bound) {
  WallScene w;
  auto backend = host().create<AccessibilityBackend>(
      "accessibility", backendName,
      params("accessibility", backendName, {{"resolution", std::int64_t{16}}, {"policy", std::string("pessimistic")}}));
  backend->setObstacles(ObstacleSet::all(w.scene));
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  auto probe = host().create<ProbeModel>("probe", "straight",
                                         params("probe", "straight", {{"face_bound", bound}, {"bound_spacing", 8.0}}));
  Termination stop;
  ProbeContext ctx{w.scene, *backend, *cones, stop, NullProgress::instance()};
  const std::vector<Feature> features = {w.top};
  const auto results = probe->analyse(ctx, features);
  const CubeBitmap gac = results[0].gac->rasterize(16);
  EXPECT_EQ(results[0].extra.value("gac_sound", false), bound == "sound");
  // Dense points of the face, inside it by 1e-3 mm, its corners' neighbourhoods included.
  std::vector<Vec3> dense;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 8; ++j) dense.push_back(Vec3(1e-3 + i * (100 - 2e-3) / 8, 1e-3 + j * (100 - 2e-3) / 8, 0));
  const ReferenceCaster ref(w.scene);
  Checked out;
  out.omega = gac.solidAngle();
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < 16; ++r)
      for (int c = 0; c < 16; ++c) {
        if (!gac.test(f, r, c)) continue;
        ++out.pixels;
        bool bad = false;
        for (const Vec3& d : pixelSamples(f, r, c, 16, 4))
          for (const Vec3& p : dense)
            if (!bad && ref.segmentBlocked(p, d, 1e-6, 1e4)) bad = true;
        out.violations += bad;
      }
  return out;
}

TEST(FaceBound, ASoundPessimisticFaceGacHoldsForEveryPointOfTheFace) {
  for (const std::string backend : {"raster", "discrete-gl"}) {
    if (!supports(backend, "pessimistic", Segment{0, std::numeric_limits<double>::infinity(), 1.0})) continue;
    const Checked sound = gacAgainstDensePoints(backend, "sound");
    EXPECT_EQ(sound.violations, 0u) << backend;
    EXPECT_GT(sound.omega, 2.0) << backend << ": the bound must not be trivially empty";
    // The three samples' GAC claims directions that points near the wall do not have.
    const Checked sampled = gacAgainstDensePoints(backend, "samples");
    EXPECT_GT(sampled.violations, 10u) << backend;
    EXPECT_GT(sampled.omega, sound.omega) << backend;
    std::printf("%s: sound GAC %.3f sr, %zu free pixels, %zu violations; three samples' GAC %.3f sr, %zu of %zu pixels violated\n",
                backend.c_str(), sound.omega, sound.pixels, sound.violations, sampled.omega, sampled.violations, sampled.pixels);
  }
}

}  // namespace

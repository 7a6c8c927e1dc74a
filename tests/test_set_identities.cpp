// The set identities of docs/design.md §2 on real parts, through the straight probe and every
// accessibility backend: feature unions, obstacle unions and inclusions, GAC within WGAC,
// segment monotonicity.
#include <gtest/gtest.h>

#include "support/Fixtures.h"
#include "vantage/Feature.h"
#include "vantage/Probe.h"

using namespace vantage;
using namespace vantage::test;

namespace {

struct PartSetup {
  Scene scene;
  std::vector<Feature> features;
};

// The part split into two bodies by face id (X = X1 ∪ X2) and features on three faces.
PartSetup makeSetup(const std::string& part) {
  PartSetup s;
  Body whole = loadBody(part, "part");
  Body a = whole, b = whole;
  a.name = "half-a";
  b.name = "half-b";
  a.mesh.triangles.clear();
  a.mesh.faceIds.clear();
  b.mesh.triangles.clear();
  b.mesh.faceIds.clear();
  for (std::size_t t = 0; t < whole.mesh.triangleCount(); ++t) {
    Body& dst = whole.mesh.faceIds[t] % 2 ? a : b;
    dst.mesh.triangles.push_back(whole.mesh.triangles[t]);
    dst.mesh.faceIds.push_back(whole.mesh.faceIds[t]);
  }
  s.scene.bodies = {a, b};
  const int faces = whole.mesh.faceCount();
  for (int f : {1, faces / 2, faces - 2}) {
    Feature fe;
    fe.name = "face" + std::to_string(f);
    FaceSamplingOptions opt;
    opt.samples = 3;
    opt.inset = 1e-3 * whole.mesh.bounds().diagonal().norm();
    fe.points = sampleFace(whole.mesh, f, opt);
    s.features.push_back(fe);
  }
  return s;
}

class Identities : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {
 protected:
  void SetUp() override {
    const auto& [backendName, policy] = GetParam();
    if (!supports(backendName, policy)) GTEST_SKIP() << backendName << " declares no " << policy << " policy";
  }
  std::vector<FeatureAccessibility> run(const ObstacleSet& obstacles, const std::vector<Feature>& features, Segment seg) {
    const auto& [backendName, policy] = GetParam();
    auto backend = host().create<AccessibilityBackend>(
        "accessibility", backendName, params("accessibility", backendName, {{"resolution", std::int64_t{32}}, {"policy", policy}}));
    auto probe = host().create<ProbeModel>(
        "probe", "straight", params("probe", "straight", {{"near", seg.near}, {"far", seg.far}, {"radius", seg.radius}}));
    auto rep = host().create<ConeRepresentation>("cone", "cubemap", {});
    backend->setObstacles(obstacles);
    Termination stop;
    ProbeContext ctx{setup.scene, *backend, *rep, stop, NullProgress::instance()};
    return probe->analyse(ctx, features);
  }
  PartSetup setup = makeSetup("nist_ctc01.stl");
};

// Each side of an identity comes from calls of its own (another feature list, another obstacle
// set), so that a probe that built a feature's cones differently from its points' cones, or a
// backend whose cones depended on the batch they were computed in, would break it.
TEST_P(Identities, FeatureUnionIntersectsAndObstacleUnionIntersects) {
  const ObstacleSet all = ObstacleSet::all(setup.scene);
  ObstacleSet onlyA, onlyB;
  onlyA.bodies = {&setup.scene.bodies[0]};
  onlyB.bodies = {&setup.scene.bodies[1]};
  Feature merged;
  merged.name = "f1+f2";
  merged.points = setup.features[0].points;
  merged.points.insert(merged.points.end(), setup.features[1].points.begin(), setup.features[1].points.end());
  // α(X, F1 ∪ F2) = α(X, F1) ∩ α(X, F2);  ω(X, F1 ∪ F2) = ω(X, F1) ∪ ω(X, F2)
  const auto m = run(all, {merged}, {});
  const auto f1 = run(all, {setup.features[0]}, {});
  const auto f2 = run(all, {setup.features[1]}, {});
  EXPECT_EQ(m[0].gac->rasterize(32), f1[0].gac->intersect(*f2[0].gac)->rasterize(32));
  EXPECT_EQ(m[0].wgac->rasterize(32), f1[0].wgac->unite(*f2[0].wgac)->rasterize(32));
  const auto x = run(all, setup.features, {});
  const auto a = run(onlyA, setup.features, {});
  const auto b = run(onlyB, setup.features, {});
  for (std::size_t f = 0; f < setup.features.size(); ++f) {
    // α(X1 ∪ X2, F) = α(X1, F) ∩ α(X2, F), and X1 ⊆ X ⇒ α(X1) ⊇ α(X)
    EXPECT_EQ(x[f].gac->rasterize(32), a[f].gac->intersect(*b[f].gac)->rasterize(32)) << f;
    EXPECT_TRUE(x[f].gac->isSubsetOf(*a[f].gac)) << f;
    EXPECT_TRUE(x[f].gac->isSubsetOf(*b[f].gac)) << f;
    // A feature's GAC and WGAC are the intersection and the union of its points' cones (so GAC ⊆
    // WGAC), each point here a feature of its own in a call of its own. discrete-gl draws a
    // point's cube map at its place in an atlas as tall as the batch, and its float arithmetic
    // there decides a pixel a contour edge grazes: alone, a point's optimistic cone can differ
    // from its cone in a batch by a pixel along an edge (one of nine points here, at N = 32).
    // Its other policies, and every other backend, give a point the same cone in any batch.
    const bool contours = std::get<0>(GetParam()) == "discrete-gl" && std::get<1>(GetParam()) == "optimistic";
    const std::size_t slack = contours ? setup.features[f].points.size() : 0;
    ConePtr gac, wgac;
    for (const auto& p : setup.features[f].points) {
      Feature one;
      one.name = "one point";
      one.points = {p};
      const ConePtr c = run(all, {one}, {})[0].gac;
      gac = gac ? gac->intersect(*c) : c;
      wgac = wgac ? wgac->unite(*c) : c;
    }
    ASSERT_TRUE(gac) << f;
    auto differ = [](const ConePtr& one, const ConePtr& other) {
      const CubeBitmap p = one->rasterize(32), q = other->rasterize(32);
      return (p & ~q).count() + (q & ~p).count();
    };
    EXPECT_LE(differ(x[f].gac, gac), slack) << f;
    EXPECT_LE(differ(x[f].wgac, wgac), slack) << f;
    EXPECT_TRUE(x[f].gac->isSubsetOf(*x[f].wgac)) << f;
  }
}

TEST_P(Identities, ShorterSegmentsSeeMore) {
  const ObstacleSet all = ObstacleSet::all(setup.scene);
  const double d = setup.scene.bounds().diagonal().norm();
  const auto wide = run(all, setup.features, {0.0, std::numeric_limits<double>::infinity(), 0.0});
  const auto mid = run(all, setup.features, {0.01 * d, 0.5 * d, 0.0});
  const auto narrow = run(all, setup.features, {0.05 * d, 0.2 * d, 0.0});
  for (std::size_t f = 0; f < setup.features.size(); ++f) {
    // (a, b) ⊆ (a', b') ⇒ GAC_(a,b) ⊇ GAC_(a',b')
    EXPECT_TRUE(wide[f].gac->isSubsetOf(*mid[f].gac)) << f;
    EXPECT_TRUE(mid[f].gac->isSubsetOf(*narrow[f].gac)) << f;
  }
}

TEST_P(Identities, ThickerProbesSeeLess) {
  const ObstacleSet all = ObstacleSet::all(setup.scene);
  const double d = setup.scene.bounds().diagonal().norm();
  if (!supports(std::get<0>(GetParam()), std::get<1>(GetParam()), {0.02 * d, std::numeric_limits<double>::infinity(), 0.01 * d}))
    GTEST_SKIP() << "no dilated segments";
  const auto thin = run(all, setup.features, {0.02 * d, std::numeric_limits<double>::infinity(), 0.0});
  const auto thick = run(all, setup.features, {0.02 * d, std::numeric_limits<double>::infinity(), 0.01 * d});
  for (std::size_t f = 0; f < setup.features.size(); ++f) EXPECT_TRUE(thick[f].gac->isSubsetOf(*thin[f].gac)) << f;
}

INSTANTIATE_TEST_SUITE_P(Backends, Identities,
                         ::testing::Combine(::testing::Values("discrete-gl", "embree", "raster"),
                                            ::testing::Values("center", "pessimistic", "optimistic")));

}  // namespace

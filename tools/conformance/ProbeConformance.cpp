// The probe suite: a probe analysed with the reference raster backend (its defaults) on the kit's
// cell returns one result per feature with a cone per point, a GAC within every point cone within
// the WGAC; its point cones agree with its own geometry — the assembly placed at the tip centre
// along a direction is free (the brute-force caster, bodies as solids) exactly where the cone has
// that direction, away from the edges of the free region; another obstacle never adds a direction;
// its description and geometry are well formed.
#include "Kit.h"
#include "support/Reference.h"
#include "vantage/Probe.h"

namespace vantage::kit {
namespace {

// Wider than the reference backend's pixels (32 per cube-face edge: about 0.05 rad).
constexpr double kEdge = 0.12;

class ProbeConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (!has("accessibility", "raster") || !has("cone", "cubemap"))
      GTEST_SKIP() << "the reference backend 'raster' and cone representation 'cubemap' are not installed";
    probe = make<ProbeModel>("probe", GetParam());
    backend = make<AccessibilityBackend>("accessibility", "raster");
    cones = make<ConeRepresentation>("cone", "cubemap");
  }

  std::vector<FeatureAccessibility> analyse(const Scene& scene, const std::vector<Feature>& features) {
    backend->setObstacles(ObstacleSet::all(scene));
    const Termination never;
    const ProbeContext ctx{scene, *backend, *cones, never, NullProgress::instance()};
    return probe->analyse(ctx, features);
  }

  // Single points on the plate (normal +z): in the open, by the wall, under the bridge, in a
  // corner; and one feature of three of them.
  static std::vector<Feature> features() {
    std::vector<Feature> out;
    const std::vector<std::pair<std::string, Vec3>> points = {
        {"open", Vec3(30, 30, 0)}, {"by_wall", Vec3(8, 0, 0)}, {"under_bridge", Vec3(-20, 0, 0)}, {"corner", Vec3(-45, -45, 0)}};
    for (const auto& [name, p] : points) {
      Feature f;
      f.name = name;
      f.points.push_back({p, Vec3::UnitZ(), -1});
      out.push_back(f);
    }
    Feature three;
    three.name = "three";
    for (std::size_t k : {0u, 1u, 3u}) three.points.push_back({points[k].second, Vec3::UnitZ(), -1});
    out.push_back(three);
    return out;
  }

  std::shared_ptr<ProbeModel> probe;
  std::shared_ptr<AccessibilityBackend> backend;
  std::shared_ptr<ConeRepresentation> cones;
};

TEST_P(ProbeConformance, OneResultPerFeatureWithAConePerPoint) {
  const Scene scene = cell();
  const auto fs = features();
  const auto results = analyse(scene, fs);
  ASSERT_EQ(results.size(), fs.size());
  for (std::size_t f = 0; f < fs.size(); ++f) {
    const auto& r = results[f];
    SCOPED_TRACE("feature '" + fs[f].name + "'");
    ASSERT_TRUE(r.gac && r.wgac) << "no GAC or WGAC";
    if (probe->bent()) {
      EXPECT_TRUE(r.tipCone) << "a bent probe's result has its tip cone D1";
    }
    ASSERT_EQ(r.pointCones.size(), fs[f].points.size());
    ASSERT_EQ(r.points.size(), fs[f].points.size());
    for (std::size_t k = 0; k < r.pointCones.size(); ++k) {
      ASSERT_TRUE(r.pointCones[k]) << "point " << k << " has no cone";
      EXPECT_TRUE(r.points[k].allFinite());
      if (probe->bent()) continue;  // its GAC is D2, of ram directions; its point cones are of tip directions
      EXPECT_TRUE(r.gac->isSubsetOf(*r.pointCones[k])) << "the GAC holds a direction point " << k << "'s cone lacks";
      EXPECT_TRUE(r.pointCones[k]->isSubsetOf(*r.wgac)) << "point " << k << "'s cone holds a direction the WGAC lacks";
    }
  }
}

TEST_P(ProbeConformance, PointConesAgreeWithTheProbesGeometryAwayFromEdges) {
  if (probe->bent()) GTEST_SKIP() << "a bent probe's cones are of ram directions; its tip states are not checked by this kit yet";
  const Scene scene = cell();
  const test::ReferenceCaster ref(scene);
  const auto fs = features();
  const auto results = analyse(scene, fs);
  ASSERT_EQ(results.size(), fs.size());
  const auto directions = sphereDirections(600);
  std::size_t free = 0, blocked = 0;
  for (std::size_t f = 0; f + 1 < fs.size(); ++f) {
    ASSERT_EQ(results[f].points.size(), 1u);
    const Vec3 tip = results[f].points[0];
    // The assembly along d, placed at the tip centre; the ball touches the part by design.
    auto hits = [&](const Vec3& d) {
      const Mat3 r = frameAlong(d);
      ProbeState state;
      state.setupDirection = state.tipDirection = d;
      for (const auto& part : probe->geometry(state)) {
        if (part.part == "ball") continue;
        const Vec3 a = tip + r * part.from, b = tip + r * (part.shape == ProbePrimitive::Shape::Capsule ? part.to : part.from);
        const double len = (b - a).norm();
        const Vec3 u = len > 0 ? Vec3((b - a) / len) : d;
        const double t1 = std::max(len, 1e-9);
        if (part.radius > 0 ? ref.tubeBlocked(a, u, 0, t1, part.radius) : ref.segmentBlocked(a, u, 0, t1)) return true;
      }
      return false;
    };
    for (const Vec3& d : directions) {
      const auto answer = clearly(hits, d, kEdge);
      if (!answer) continue;
      (*answer ? blocked : free) += 1;
      EXPECT_EQ(results[f].pointCones[0]->contains(d), !*answer)
          << "feature '" << fs[f].name << "', direction (" << d.transpose() << "): the probe's geometry is "
          << (*answer ? "blocked" : "free") << " for every direction within " << kEdge << " rad, the cone says the opposite";
      if (HasFailure()) return;
    }
  }
  EXPECT_GT(free, 0u) << "no direction is free for the probe anywhere in the cell";
  EXPECT_GT(blocked, 0u);
}

TEST_P(ProbeConformance, AnotherObstacleNeverAddsADirection) {
  const auto fs = features();
  const auto plate = analyse(cell(false), fs);
  const auto all = analyse(cell(true), fs);
  ASSERT_EQ(plate.size(), fs.size());
  ASSERT_EQ(all.size(), fs.size());
  for (std::size_t f = 0; f < fs.size(); ++f) {
    // A bent probe's D2 is built from samples of D1, which change with the obstacles: its tip
    // cone D1 is the set that may only shrink.
    const bool bent = probe->bent() && all[f].tipCone && plate[f].tipCone;
    const auto& a = bent ? all[f].tipCone : all[f].gac;
    const auto& b = bent ? plate[f].tipCone : plate[f].gac;
    EXPECT_TRUE(a->isSubsetOf(*b)) << "feature '" << fs[f].name << "': the wall and bridge added " << (bent ? "tip " : "")
                                   << "directions";
  }
}

TEST_P(ProbeConformance, DescriptionAndGeometryAreWellFormed) {
  EXPECT_TRUE(probe->describe().is_object()) << probe->describe().dump();
  const Segment s = probe->segment();
  EXPECT_GE(s.near, 0.0);
  EXPECT_GT(s.far, s.near);
  EXPECT_GE(s.radius, 0.0);
  EXPECT_TRUE(std::isfinite(s.radius));
  for (const Vec3& d : sphereDirections(12)) {
    ProbeState state;
    state.setupDirection = state.tipDirection = d;
    for (const auto& part : probe->geometry(state)) {
      EXPECT_TRUE(part.from.allFinite() && part.to.allFinite()) << part.part;
      EXPECT_TRUE(part.radius >= 0 && std::isfinite(part.radius)) << part.part << " radius " << part.radius;
    }
  }
  if (probe->bent()) {
    EXPECT_GT(probe->tipLength(), 0.0) << "a bent probe's tip segment has a length";
  }
}

INSTANTIATE_TEST_SUITE_P(Plugin, ProbeConformance, ::testing::ValuesIn(subjects("probe")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ProbeConformance);

}  // namespace
}  // namespace vantage::kit

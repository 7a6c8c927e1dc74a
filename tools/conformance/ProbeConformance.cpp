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

// A bent probe's tip states: for a few ram directions v2, the states it offers hold v2 and unit
// tip directions; every state it calls usable for a feature is collision-free at every point of
// it by the kit's own check: the stylus (and extension) along v1 and the ram or head along v2 from
// the joint, placed as geometry() gives them (the probe frame's +z turned onto v1 by the shortest
// rotation), against the caster with the bodies as solids, counted only where every direction
// within 0.12 rad collides as well (the states are discrete, the edges of the free regions
// uncertain); the batch call gives what one call per setup gives.
TEST_P(ProbeConformance, ABentProbesUsableStatesAreCollisionFree) {
  if (!probe->bent()) GTEST_SKIP() << "a straight probe has no tip states";
  const Scene scene = cell();
  const auto fs = features();
  const auto results = analyse(scene, fs);
  ASSERT_EQ(results.size(), fs.size());
  const test::ReferenceCaster ref(scene);
  const double reach = 4 * scene.bounds().diagonal().norm();
  backend->setObstacles(ObstacleSet::all(scene));
  const Termination never;
  const ProbeContext ctx{scene, *backend, *cones, never, NullProgress::instance()};
  const std::vector<Vec3> setups = {Vec3::UnitZ(), Vec3(0.4, 0, 1).normalized(), Vec3(-0.3, 0.3, 1).normalized()};
  std::vector<std::vector<ProbeState>> statesOf;
  std::vector<std::vector<boost::dynamic_bitset<>>> singles;
  std::size_t usableOpen = 0;
  for (const Vec3& v2 : setups) {
    const auto states = probe->states(v2, results);
    ASSERT_FALSE(states.empty()) << "no states for ram direction " << v2.transpose();
    for (const auto& s : states) {
      ASSERT_LT((s.setupDirection.normalized() - v2).norm(), 1e-9) << "a state of another ram direction";
      ASSERT_NEAR(s.tipDirection.norm(), 1.0, 1e-9) << "a tip direction that is not a unit vector";
    }
    const auto usable = probe->usableStates(ctx, results, v2, states);
    ASSERT_EQ(usable.size(), fs.size()) << "one bitset per feature";
    for (std::size_t f = 0; f < fs.size(); ++f) {
      ASSERT_EQ(usable[f].size(), states.size()) << "one bit per state";
      if (fs[f].name == "open") usableOpen += usable[f].count();
      for (std::size_t k = 0; k < states.size(); ++k) {
        if (!usable[f][k]) continue;
        const ProbeState& s = states[k];
        const Mat3 toWorld = Eigen::Quaterniond::FromTwoVectors(s.tipDirection, Vec3::UnitZ()).inverse().toRotationMatrix();
        const auto parts = probe->geometry(s);
        double ballRadius = 0;
        for (const auto& part : parts)
          if (part.part == "ball") ballRadius = part.radius;
        for (const Vec3& p : results[f].points) {
          for (const auto& part : parts) {
            if (part.part == "ball" || part.shape != ProbePrimitive::Shape::Capsule) continue;
            const Vec3 a = p + toWorld * part.from, b = p + toWorld * part.to;
            const bool alongTip = std::abs((b - a).normalized().dot(s.tipDirection)) > 1 - 1e-9 && (a - p).norm() < 1e6;
            std::optional<bool> collides;
            if (part.part == "stylus" || part.part == "extension" || alongTip) {
              // Turned about the tip centre: its own length, from where it starts along v1.
              const double t0 = std::max((a - p).norm(), ballRadius + 0.5), t1 = (b - p).norm();
              if (t1 <= t0) continue;
              const auto blocked = [&](const Vec3& d) { return ref.tubeHits(p, d, t0, t1, part.radius) || ref.insideSolid(p + t1 * d); };
              if (blocked(s.tipDirection)) collides = clearly(blocked, s.tipDirection, kEdge);
            } else {
              // The ram or head: a half-line (or a long segment) from the joint along v2.
              const double length = std::min((b - a).norm(), reach);
              const auto blocked = [&](const Vec3& d) { return ref.tubeHits(a, d, 0.0, length, part.radius) || ref.insideSolid(a); };
              if (blocked((b - a).normalized())) collides = clearly(blocked, (b - a).normalized(), kEdge);
            }
            EXPECT_NE(collides, std::optional<bool>(true))
                << "feature '" << fs[f].name << "', ram " << v2.transpose() << ", tip " << s.tipDirection.transpose()
                << ": called usable, but its " << part.part << " collides at " << p.transpose();
          }
        }
      }
    }
    statesOf.push_back(states);
    singles.push_back(usable);
  }
  EXPECT_GT(usableOpen, 0u) << "no state is usable at the open point";
  const auto batch = probe->usableStatesBatch(ctx, results, setups, statesOf);
  ASSERT_EQ(batch.size(), setups.size());
  for (std::size_t s = 0; s < setups.size(); ++s) EXPECT_EQ(batch[s], singles[s]) << "the batch differs for setup " << s;
}

INSTANTIATE_TEST_SUITE_P(Plugin, ProbeConformance, ::testing::ValuesIn(subjects("probe")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ProbeConformance);

}  // namespace
}  // namespace vantage::kit

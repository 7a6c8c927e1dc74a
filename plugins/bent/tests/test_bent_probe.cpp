// Bent probes and articulating heads: the ram depth test against brute-force rays, the head
// lattice, grouped set cover against enumeration, the paper's Proposition 7.1 on a real part, and
// every PIP of the example plans checked segment by segment with the reference caster.
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/BentProbe.h"
#include "vantage/Cone.h"
#include "vantage/Error.h"
#include "vantage/Feature.h"
#include "vantage/MeshGeometry.h"
#include "vantage/Probe.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"

namespace vantage::test {
namespace {

Vec3 fromJson(const json& j) { return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>()); }

Vec3 randomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// A direction perpendicular to v, and a second one.
std::pair<Vec3, Vec3> perpendiculars(const Vec3& v) {
  const Vec3 a = std::abs(v.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = (a - a.dot(v) * v).normalized();
  return {e1, v.cross(e1)};
}

TEST(RamDepthMap, NeverAcceptsABlockedRamAndAcceptsMostFreeOnes) {
  const Scene scene = loadScene("nist_ctc01.stl");
  const ObstacleSet all = ObstacleSet::all(scene);
  const ReferenceCaster ref(all);
  const Box3 box = scene.bounds();
  const double size = box.diagonal().norm();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(0, 1);
  std::vector<Vec3> dirs = {Vec3::UnitZ(), -Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitY()};
  for (int i = 0; i < 6; ++i) dirs.push_back(randomUnit(rng));
  std::size_t freeByRays = 0, acceptedFree = 0, checked = 0;
  for (const auto& v : dirs) {
    const RamDepthMap map(all, v, 512);
    const auto [e1, e2] = perpendiculars(v);
    for (int k = 0; k < (kSanitized ? 150 : 600); ++k) {
      const Vec3 j = box.min() + Vec3(u01(rng), u01(rng), u01(rng)).cwiseProduct(box.diagonal());
      if (geometry::inside(scene.bodies[0].mesh, j)) continue;
      ++checked;
      const bool rayFree = !ref.segmentHits(j, v, 0.0, 4 * size);
      if (map.free(j)) {
        EXPECT_TRUE(rayFree) << "depth map accepted a blocked ram at " << j.transpose() << " along " << v.transpose();
      }
      if (rayFree) {
        ++freeByRays;
        acceptedFree += map.free(j) ? 1 : 0;
      }
      // With a radius: the tube beyond the joint must be clear when the map says free.
      const double r = 4.0;
      if (map.free(j, r)) {
        EXPECT_FALSE(ref.tubeHits(j, v, r, 4 * size, r * (1 - 1e-9))) << "radius " << r << " at " << j.transpose();
        for (int a = 0; a < 8; ++a) {
          const double t = a * M_PI / 4;
          EXPECT_FALSE(ref.segmentHits(j + 0.999 * r * (std::cos(t) * e1 + std::sin(t) * e2), v, 0.0, 4 * size));
        }
      }
    }
  }
  ASSERT_GT(checked, kSanitized ? 750u : 3000u);
  ASSERT_GT(freeByRays, kSanitized ? 250u : 1000u);
  const double rate = static_cast<double>(acceptedFree) / static_cast<double>(freeByRays);
  RecordProperty("accepted_free_fraction", std::to_string(rate));
  EXPECT_GT(rate, 0.95) << "the conservative test refuses too many free rams at 512 cells";
}

TEST(RamDepthMap, EmptyObstaclesAreAlwaysFree) {
  const RamDepthMap map(ObstacleSet{}, Vec3::UnitZ(), 64);
  EXPECT_TRUE(map.free(Vec3::Zero(), 10.0));
  EXPECT_THROW(RamDepthMap(ObstacleSet{}, Vec3::Zero(), 64), InputError);
  EXPECT_THROW(RamDepthMap(ObstacleSet{}, Vec3(NAN, 0, 1), 64), InputError);
}

TEST(HeadLattice, Ph10DefaultsAndTipDirections) {
  bent::Lattice lattice;  // A 0..105, B -180..180, 7.5 degrees
  const auto angles = lattice.angles();
  // A = 0 once; 14 further A values times 48 distinct B values.
  EXPECT_EQ(angles.size(), 1u + 14u * 48u);
  std::set<std::pair<double, double>> unique(angles.begin(), angles.end());
  EXPECT_EQ(unique.size(), angles.size());
  std::mt19937_64 rng(3);
  std::vector<Vec3> ramDirs = {Vec3::UnitZ(), -Vec3::UnitX(), Vec3::UnitX(), randomUnit(rng), randomUnit(rng)};
  for (const auto& v2 : ramDirs) {
    const auto [e1, e2] = bent::headFrame(v2);
    EXPECT_NEAR(e1.norm(), 1, 1e-12);
    EXPECT_NEAR(e1.dot(v2), 0, 1e-12);
    EXPECT_NEAR(e2.dot(v2), 0, 1e-12);
    EXPECT_NEAR(e2.dot(e1), 0, 1e-12);
    std::set<std::tuple<long, long, long>> tips;
    for (const auto& [a, b] : angles) {
      EXPECT_NEAR(std::fmod(a, 7.5), 0, 1e-9);
      EXPECT_GE(a, 0);
      EXPECT_LE(a, 105);
      EXPECT_GE(b, -180);
      EXPECT_LT(b, 180);
      const Vec3 v1 = bent::headTipDirection(v2, a, b);
      // The angle by atan2 (acos is ill-conditioned near 0: one ulp of the dot product is 1e-6 degrees).
      EXPECT_NEAR(std::atan2(v1.cross(v2).norm(), v1.dot(v2)) * 180 / M_PI, a, 1e-7);
      tips.emplace(std::lround(v1.x() * 1e6), std::lround(v1.y() * 1e6), std::lround(v1.z() * 1e6));
    }
    EXPECT_EQ(tips.size(), angles.size()) << "two lattice orientations give the same tip direction";
  }
  bent::Lattice half{0, 90, 0, 90, 30};
  EXPECT_EQ(half.angles().size(), 1u + 3u * 4u);  // B = 0, 30, 60, 90 (not a full turn: both ends)
}

// Grouped set cover: the exact solver against enumeration of every subset, with covers and costs
// worked out here (rows as column masks; a subset's cost: its rows' costs plus the charge of each
// group it uses once), not by the library's setcover::covers and totalCost.
TEST(GroupedSetCover, ExactMatchesEnumeration) {
  std::mt19937_64 rng(11);
  auto exact = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  auto greedy = host().create<SetCoverSolver>("set-cover", "greedy", params("set-cover", "greedy"));
  auto exhaustive = host().create<SetCoverSolver>("set-cover", "exhaustive", params("set-cover", "exhaustive"));
  EXPECT_TRUE(exact->capabilities().grouped);
  EXPECT_FALSE(exhaustive->capabilities().grouped);
  const Termination never;
  for (int trial = 0; trial < 40; ++trial) {
    SetCoverProblem p;
    p.columns = 7;
    const std::size_t rows = 12, groups = 4;
    std::vector<unsigned> mask(rows, 0u);
    std::vector<double> cost(rows), charge(groups);
    std::vector<std::size_t> group(rows);
    for (std::size_t r = 0; r < rows; ++r) {
      boost::dynamic_bitset<> row(p.columns);
      for (std::size_t c = 0; c < p.columns; ++c)
        if ((rng() % 3) == 0) {
          row[c] = true;
          mask[r] |= 1u << c;
        }
      p.rows.push_back(row);
      cost[r] = 1.0 + static_cast<double>(rng() % 3);
      p.costs.push_back(cost[r]);
      group[r] = rng() % groups;
      p.groups.push_back(group[r]);
    }
    for (std::size_t g = 0; g < groups; ++g) {
      charge[g] = static_cast<double>(rng() % 6);
      p.groupCosts.push_back(charge[g]);
    }
    const unsigned all = (1u << p.columns) - 1;
    auto coversAll = [&](const std::vector<std::size_t>& chosen) {
      unsigned got = 0;
      for (std::size_t r : chosen) got |= mask.at(r);
      return got == all;
    };
    auto costOf = [&](const std::vector<std::size_t>& chosen) {
      double c = 0;
      unsigned usedGroups = 0;
      for (std::size_t r : chosen) {
        c += cost.at(r);
        if (!(usedGroups & (1u << group[r]))) c += charge[group[r]];
        usedGroups |= 1u << group[r];
      }
      return c;
    };
    double best = std::numeric_limits<double>::infinity();
    for (std::uint32_t subset = 1; subset < (1u << rows); ++subset) {
      std::vector<std::size_t> chosen;
      for (std::size_t r = 0; r < rows; ++r)
        if (subset & (1u << r)) chosen.push_back(r);
      if (coversAll(chosen)) best = std::min(best, costOf(chosen));
    }
    const auto e = exact->solve(p, never);
    const auto g = greedy->solve(p, never);
    if (!std::isfinite(best)) {
      EXPECT_EQ(e.status, SetCoverStatus::Infeasible);
      continue;
    }
    ASSERT_TRUE(e.optimal()) << e.note;
    EXPECT_TRUE(coversAll(e.chosen));
    EXPECT_DOUBLE_EQ(e.cost, best) << "trial " << trial;
    EXPECT_DOUBLE_EQ(costOf(e.chosen), e.cost);
    EXPECT_TRUE(coversAll(g.chosen));
    EXPECT_DOUBLE_EQ(costOf(g.chosen), g.cost);
    EXPECT_GE(g.cost + 1e-9, best);
    EXPECT_LE(g.lowerBound, best + 1e-9);
    EXPECT_THROW(exhaustive->solve(p, never), PluginError);
  }
  SetCoverProblem bad;
  bad.columns = 1;
  bad.rows.push_back(boost::dynamic_bitset<>(1, 1));
  bad.groups = {3};
  bad.groupCosts = {1.0};
  EXPECT_THROW(exact->solve(bad, never), InputError);
}

// Features of a real part for the direct API tests.
std::vector<Feature> ctc01Features(const Scene& scene, std::initializer_list<int> faces, int samples) {
  std::vector<Feature> out;
  for (int face : faces) {
    Feature f;
    f.name = "face" + std::to_string(face);
    f.body = "part";
    f.face = face;
    FaceSamplingOptions opt;
    opt.samples = samples;
    opt.inset = 2.0;
    f.points = sampleFace(scene.bodies[0].mesh, face, opt);
    out.push_back(std::move(f));
  }
  return out;
}

// True when the state (v1, v2) leaves every tip centre collision-free, by the reference caster.
bool stateFree(const ReferenceCaster& ref, const std::vector<Vec3>& tips, const Vec3& v1, const Vec3& v2, double d,
               double size) {
  for (const auto& p : tips) {
    if (ref.segmentHits(p, v1, 1e-7 * size, d)) return false;
    if (ref.segmentHits(p + d * v1, v2, 0.0, 4 * size)) return false;
  }
  return true;
}

// Directions of a cube-map cone whose neighbourhood (a pixel's width around) is wholly inside, or
// wholly outside, the cone: away from its boundary.
std::vector<Vec3> awayFromBoundary(const DirectionCone& cone, int n, bool insideCone, std::size_t limit) {
  std::vector<Vec3> out;
  const double step = 2.5 / n;
  for (int face = 0; face < cubemap::kFaces && out.size() < limit; ++face)
    for (int r = 1; r < n && out.size() < limit; r += 3)
      for (int c = 1; c < n && out.size() < limit; c += 3) {
        const Vec3 d = cubemap::pixelCenter(face, r, c, n);
        const auto [e1, e2] = perpendiculars(d);
        bool uniform = cone.contains(d) == insideCone;
        for (int a = 0; a < 8 && uniform; ++a) {
          const double t = a * M_PI / 4;
          uniform = cone.contains((d + step * (std::cos(t) * e1 + std::sin(t) * e2)).normalized()) == insideCone;
        }
        if (uniform) out.push_back(d);
      }
  return out;
}

// Proposition 7.1: for v2 in D2 some v1 in D1 makes (v1, v2) collision-free; for v2 outside D2
// none does. D2 is built from every D1 pixel centre (samples larger than D1), and the v1 searched
// are those same directions, so the test compares the composition of D2 with brute force.
TEST(BentProbe, Proposition71OnNistCtc01) {
  const Scene scene = loadScene("nist_ctc01.stl");
  const ReferenceCaster ref(scene);
  const double size = scene.bounds().diagonal().norm();
  auto backend = host().create<AccessibilityBackend>("accessibility", "embree",
                                                     params("accessibility", "embree", {{"resolution", std::int64_t{16}}}));
  backend->setObstacles(ObstacleSet::all(scene));
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  auto probe = host().create<ProbeModel>("probe", "bent",
                                         params("probe", "bent", {{"tip_length", 25.0}, {"samples", std::int64_t{100000}}}));
  Termination stop;
  ProbeContext ctx{scene, *backend, *cones, stop, NullProgress::instance()};
  const auto features = ctc01Features(scene, {3, 48, 20}, 3);
  const auto results = probe->analyse(ctx, features);
  ASSERT_EQ(results.size(), features.size());
  std::size_t insideChecked = 0, outsideChecked = 0;
  for (std::size_t f = 0; f < results.size(); ++f) {
    const auto& r = results[f];
    ASSERT_TRUE(r.tipCone);
    ASSERT_FALSE(r.gac->isEmpty()) << features[f].name;
    // (D2 within the WGAC holds by how both are built, from the same ram cones, so it is not
    // asserted here; D2 itself is checked against the brute force below.)
    const auto v1s = r.tipCone->sample(100000, 0);
    EXPECT_EQ(v1s.size(), r.tipSamples.size());
    for (const auto& v2 : awayFromBoundary(*r.gac, 16, true, 12)) {
      bool some = false;
      for (const auto& v1 : v1s)
        if (stateFree(ref, r.points, v1, v2, 25.0, size)) {
          some = true;
          break;
        }
      EXPECT_TRUE(some) << features[f].name << ": v2 " << v2.transpose() << " in D2 but no v1 in D1 works";
      ++insideChecked;
    }
    for (const auto& v2 : awayFromBoundary(*r.gac, 16, false, 12)) {
      for (const auto& v1 : v1s)
        ASSERT_FALSE(stateFree(ref, r.points, v1, v2, 25.0, size))
            << features[f].name << ": v2 " << v2.transpose() << " outside D2, but v1 " << v1.transpose() << " works";
      ++outsideChecked;
    }
  }
  EXPECT_GT(insideChecked, 10u);
  EXPECT_GT(outsideChecked, 10u);
}

// D2 grows with the number of D1 samples it is built from (a union over more joints), and D1'
// for a setup is inside D1.
TEST(BentProbe, MoreSamplesGiveALargerD2AndD1PrimeIsInsideD1) {
  const Scene scene = loadScene("nist_ctc01.stl");
  auto backend = host().create<AccessibilityBackend>("accessibility", "embree",
                                                     params("accessibility", "embree", {{"resolution", std::int64_t{16}}}));
  backend->setObstacles(ObstacleSet::all(scene));
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  Termination stop;
  ProbeContext ctx{scene, *backend, *cones, stop, NullProgress::instance()};
  const auto features = ctc01Features(scene, {77}, 3);
  double previous = -1;
  for (std::int64_t samples : {1, 4, 16, 64}) {
    auto probe = host().create<ProbeModel>("probe", "bent", params("probe", "bent", {{"samples", samples}}));
    const auto r = probe->analyse(ctx, features).at(0);
    const double sr = r.gac->solidAngle();
    EXPECT_GE(sr + 1e-12, previous) << samples << " samples";
    previous = sr;
    if (samples == 64) {
      const auto v2 = r.gac->sample(1, 0).at(0);
      const auto prime = probe->tipConeForSetup(ctx, r, v2);
      ASSERT_TRUE(prime);
      EXPECT_TRUE(prime->isSubsetOf(*r.tipCone));
      EXPECT_FALSE(prime->isEmpty()) << "v2 from D2 leaves no D1' direction";
    }
  }
}

// Every PIP of a plan, checked by brute force: the tip segment from each probed point along v1
// for length d, and the ram from there along v2 (and, for a head radius, a tube around it).
void checkPlan(const json& report, const Scene& scene, bool head, double headRadius) {
  const ReferenceCaster ref(scene);
  const double size = scene.bounds().diagonal().norm();
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  std::map<std::string, json> features;
  for (const auto& f : report["features"]) features[f["name"]] = f;
  ASSERT_FALSE(report["pips"].empty());
  std::size_t planned = 0;
  for (const auto& f : report["features"]) planned += f["planned"].get<bool>() ? 1 : 0;
  EXPECT_EQ(report["pips"].size(), planned);
  for (const auto& pip : report["pips"]) {
    const std::string name = pip["feature"];
    const Vec3 v1 = fromJson(pip["tip_direction"]), v2 = fromJson(pip["setup_direction"]);
    const double d = pip["tip_length"];
    EXPECT_NEAR(v1.norm(), 1, 1e-9);
    EXPECT_NEAR(v2.norm(), 1, 1e-9);
    const auto d1 = cones->deserialize(features.at(name)["probe"]["d1"]);
    EXPECT_TRUE(d1->contains(v1)) << name << ": tip direction outside D1";
    if (head) {
      ASSERT_TRUE(pip["head_angles"].is_array()) << name;
      const double a = pip["head_angles"][0], b = pip["head_angles"][1];
      EXPECT_NEAR(std::remainder(a, 7.5), 0, 1e-9) << name << ": A is not a lattice angle";
      EXPECT_NEAR(std::remainder(b, 7.5), 0, 1e-9) << name << ": B is not a lattice angle";
      EXPECT_LT((bent::headTipDirection(v2, a, b) - v1).norm(), 1e-9) << name << ": v1 is not the lattice orientation";
    } else {
      EXPECT_TRUE(pip["head_angles"].is_null());
    }
    ASSERT_FALSE(pip["points"].empty());
    for (const auto& pj : pip["points"]) {
      const Vec3 p = fromJson(pj);
      EXPECT_FALSE(ref.segmentHits(p, v1, 1e-7 * size, d)) << name << ": tip segment hits at " << p.transpose();
      const Vec3 joint = p + d * v1;
      EXPECT_FALSE(ref.segmentHits(joint, v2, 0.0, 4 * size)) << name << ": ram hits from " << joint.transpose();
      if (headRadius > 0) {
        EXPECT_FALSE(ref.tubeHits(joint, v2, headRadius, 4 * size, headRadius * (1 - 1e-9))) << name << ": head tube hits";
      }
    }
  }
}

TEST(BentPlanning, Ph10PlanOfNistCtc01IsCollisionFreeAndDeterministic) {
  TempDir out;
  const auto config = sourceDir() / "configs/examples/ctc01-ph10.yaml";
  const json a = runToReport(config, out.path() / "a");
  EXPECT_EQ(a["plugins"]["probe"]["name"], "articulating-head");
  EXPECT_TRUE(a["cover"]["optimal"].get<bool>()) << a["cover"].dump();
  EXPECT_GE(a["cover"]["size"].get<int>(), 1);
  EXPECT_GE(a["cover"]["orientations"].get<int>(), a["cover"]["size"].get<int>());
  EXPECT_EQ(a["cover"]["setup_lower_bound"].get<double>(), a["cover"]["size"].get<double>());
  checkPlan(a, loadScene("nist_ctc01.stl"), true, 5.0);
  // Every setup lists its orientations, and those hold every PIP of the setup.
  for (const auto& s : a["setups"]) EXPECT_FALSE(s["orientations"].empty());
  // The objective's levels, each proven; the tilt is the orientations' angles to their setup's
  // direction up the ram, summed here from the setups.
  double tilt = 0.0;
  for (const auto& s : a["setups"]) {
    const Vec3 up = Vec3(s["direction"][0].get<double>(), s["direction"][1].get<double>(), s["direction"][2].get<double>()).normalized();
    for (const auto& o : s["orientations"]) {
      const Vec3 t(o["tip_direction"][0].get<double>(), o["tip_direction"][1].get<double>(), o["tip_direction"][2].get<double>());
      tilt += std::acos(std::clamp(t.normalized().dot(up), -1.0, 1.0)) * 180 / M_PI;
    }
  }
  const json& levels = a["cover"]["levels"];
  ASSERT_EQ(levels.size(), 4u) << a["cover"].dump();
  EXPECT_EQ(levels[3]["level"], "clearance_deg");
  double least = 180.0;
  for (const auto& pip : a["pips"]) least = std::min(least, pip["clearance_deg"].get<double>());
  EXPECT_NEAR(levels[3]["value"].get<double>(), least, 1e-9);
  EXPECT_GT(least, 0.0);
  EXPECT_EQ(levels[0]["level"], "setups");
  EXPECT_EQ(levels[0]["value"].get<double>(), a["cover"]["size"].get<double>());
  EXPECT_EQ(levels[1]["value"].get<double>(), a["cover"]["orientations"].get<double>());
  EXPECT_NEAR(levels[2]["value"].get<double>(), tilt, 1e-6);
  EXPECT_NEAR(a["cover"]["tilt_deg"].get<double>(), tilt, 1e-6);
  for (const auto& l : levels) EXPECT_TRUE(l["proven"].get<bool>()) << l.dump();
  const json b = runToReport(config, out.path() / "b");
  EXPECT_EQ(a["pips"], b["pips"]);
  EXPECT_EQ(a["setups"], b["setups"]);
}

// The claim "optimal" of a PH10 example's plan checked in the test, not taken from the solver:
// its setups are the fewest, since no fewer of the candidate setup directions (the six axes and
// the centres of the candidate cube map's pixels that some feature's D2 holds: all of them are
// tried here, a superset) serve every measured feature — even counting a direction as serving a
// feature as soon as some head state of the lattice (A every 7.5 degrees to 105, B every 7.5
// about the ram, from either of the part's x and y axes made square to it) leaves the thin tip
// segment and the thin ram from the joint free by the reference caster at every point (no
// stylus or head radius, no solids, no table, no probing angle: the plan's rules only take
// coverage away). The same rule serves each feature from its own setup: it is no stricter than
// the plan's. Checked for plans of two setups: no single direction serves them all.
void expectNoSingleSetupServesEveryFeature(const json& r, const std::string& mesh, double stylus) {
  ASSERT_EQ(r["cover"]["size"].get<int>(), 2) << r["cover"].dump();
  ASSERT_EQ(r["candidates"]["kind"], "cubemap");
  ASSERT_EQ(r["candidates"]["tip_samples"].get<int>(), 0);
  const int n = r["candidates"]["resolution"].get<int>();
  const Scene part = readScene(dataDir() / mesh);
  const ReferenceCaster ref(part);
  const double size = part.bounds().diagonal().norm();
  std::vector<Vec3> candidates = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
  for (int face = 0; face < 6; ++face)
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col) candidates.push_back(pixelDirection(face, row, col, n));
  std::vector<std::vector<Vec3>> measured;  // the measured features' tip centres
  std::vector<Vec3> assigned;               // their setups' directions
  for (const auto& f : r["features"])
    if (!f["setup"].is_null()) {
      measured.emplace_back();
      for (const auto& p : f["points"]) measured.back().push_back(fromJson(p));
      assigned.push_back(fromJson(r["setups"][f["setup"].get<std::size_t>() - 1]["direction"]).normalized());
    }
  ASSERT_GE(measured.size(), 2u);
  auto serves = [&](const Vec3& v2, const std::vector<Vec3>& tips) {
    for (const Vec3& axis : std::array<Vec3, 2>{Vec3::UnitX(), Vec3::UnitY()}) {
      const Vec3 square = axis - axis.dot(v2) * v2;
      if (square.norm() < 1e-6) continue;
      const Vec3 e1 = square.normalized(), e2 = v2.cross(e1);
      for (int a = 0; a <= 14; ++a)
        for (int b = a == 0 ? 47 : 0; b < 48; ++b) {  // A = 0: one state
          const double ar = a * 7.5 * M_PI / 180, br = (b * 7.5 - 180) * M_PI / 180;
          const Vec3 v1 = std::cos(ar) * v2 + std::sin(ar) * (std::cos(br) * e1 + std::sin(br) * e2);
          if (stateFree(ref, tips, v1, v2, stylus, size)) return true;
        }
    }
    return false;
  };
  for (std::size_t f = 0; f < measured.size(); ++f) EXPECT_TRUE(serves(assigned[f], measured[f])) << "feature " << f;
  for (const Vec3& v2 : candidates) {
    bool all = true;
    for (std::size_t f = 0; f < measured.size() && all; ++f) all = serves(v2, measured[f]);
    EXPECT_FALSE(all) << "the direction (" << v2.transpose() << ") alone serves every measured feature";
  }
}

// CTC-01 with the PH10 head: two setups are the fewest; two orientations for two setups, and
// a tilt of 0, are then the least too.
TEST(BentPlanning, TheCtc01Ph10PlanNeedsItsTwoSetups) {
  TempDir out;
  const json r = runToReport(sourceDir() / "configs/examples/ctc01-ph10.yaml", out.path());
  expectNoSingleSetupServesEveryFeature(r, "nist_ctc01.stl", 30);
  EXPECT_EQ(r["cover"]["orientations"].get<int>(), 2);
  EXPECT_EQ(r["cover"]["tilt_deg"].get<double>(), 0.0);
}

// The thin-walled bracket (CTC-03) with the PH10 head: two setups are the fewest, and two
// orientations for two setups the least. (That no other pair of orientations tilts less than
// its 15 degrees is the solver's proof, not checked here.)
TEST(BentPlanning, TheCtc03Ph10PlanNeedsItsTwoSetups) {
  TempDir out;
  const json r = runToReport(sourceDir() / "configs/examples/ctc03-ph10.yaml", out.path());
  expectNoSingleSetupServesEveryFeature(r, "nist_ctc03.stl", 40);
  EXPECT_EQ(r["cover"]["orientations"].get<int>(), 2);
}

TEST(BentPlanning, Ph10PlanOfTheThinWalledBracket) {
  TempDir out;
  const json r = runToReport(sourceDir() / "configs/examples/ctc03-ph10.yaml", out.path());
  EXPECT_TRUE(r["cover"]["optimal"].get<bool>());
  Scene scene;
  scene.bodies.push_back(loadBody("nist_ctc03.stl", "bracket"));
  checkPlan(r, scene, true, 5.0);
}

TEST(BentPlanning, BentProbePlanWithTwoThreadsMatchesOne) {
  TempDir dir;
  const std::string base = R"(task: inspection
scene: {bodies: [{name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}]}
features:
  - {name: top, face: 3, samples: 3}
  - {name: side, face: 48, samples: 3}
  - {name: lug-hole, face: 77, samples: 3}
accessibility: {plugin: embree, params: {resolution: 16}}
candidates: {resolution: 3}
output: {images: false}
)";
  const auto one = dir.write("one.yaml", base + "probe: {plugin: bent, params: {tip_length: 20, ball_radius: 1, threads: 1}}\n");
  const auto two = dir.write("two.yaml", base + "probe: {plugin: bent, params: {tip_length: 20, ball_radius: 1, threads: 2}}\n");
  const json a = runToReport(one, dir.path() / "a"), b = runToReport(two, dir.path() / "b");
  EXPECT_EQ(a["pips"], b["pips"]);
  checkPlan(a, loadScene("nist_ctc01.stl"), false, 0.0);
}

// The bent probe works with every backend that computes truncated cones, and the plans each
// gives pass the same brute-force check; their D1 cones agree up to a few boundary pixels.
TEST(BentPlanning, EveryTruncatingBackendGivesCollisionFreePlans) {
  TempDir dir;
  std::map<std::string, json> reports;
  for (const std::string backend : {"embree", "raster", "discrete-gl"}) {
    if (!supports(backend, "center", Segment{0.0, 20.0, 0.0})) continue;
    const auto file = dir.write(backend + ".yaml", R"(task: inspection
scene: {bodies: [{name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}]}
features:
  - {name: top, face: 3, samples: 3}
  - {name: side, face: 48, samples: 2}
  - {name: lug-hole, face: 77, samples: 2}
probe: {plugin: bent, params: {tip_length: 20, ball_radius: 1, samples: 6}}
accessibility: {plugin: )" + backend + R"(, params: {resolution: 16, policy: center}}
candidates: {resolution: 3}
output: {images: false}
)");
    reports[backend] = runToReport(file, dir.path() / backend);
    SCOPED_TRACE(backend);
    checkPlan(reports[backend], loadScene("nist_ctc01.stl"), false, 0.0);
  }
  ASSERT_TRUE(reports.count("embree"));
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  for (const auto& [name, r] : reports) {
    for (std::size_t f = 0; f < r["features"].size(); ++f) {
      const auto mine = cones->deserialize(r["features"][f]["probe"]["d1"]);
      const auto ref = cones->deserialize(reports["embree"]["features"][f]["probe"]["d1"]);
      const auto diff = mine->intersect(*ref->complement())->unite(*ref->intersect(*mine->complement()));
      EXPECT_LT(diff->solidAngle() / (4 * M_PI), 0.02) << name << " D1 of feature " << f;
    }
  }
}

TEST(BentPlanning, BadInputIsNamed) {
  TempDir dir;
  const std::string base = R"(task: inspection
scene: {bodies: [{name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}]}
features: [{name: top, face: 3, samples: 2}]
accessibility: {plugin: embree, params: {resolution: 8}}
output: {images: false}
)";
  auto expectFailure = [&](const std::string& extra, const std::string& needle) {
    const auto file = dir.write("bad.yaml", base + extra);
    const auto r = cli("validate " + file.string());
    EXPECT_NE(r.exit, 0) << extra;
    EXPECT_NE(r.out.find(needle), std::string::npos) << r.out;
  };
  expectFailure("probe: {plugin: articulating-head, params: {a_range: [90, 0]}}\n", "a_range");
  expectFailure("probe: {plugin: articulating-head, params: {b_range: [-360, 360]}}\n", "b_range");
  expectFailure("probe: {plugin: articulating-head, params: {step_deg: 0}}\n", "step_deg");
  expectFailure("probe: {plugin: bent, params: {tip_length: -1}}\n", "tip_length");
  expectFailure("probe: {plugin: bent, params: {tip_lenght: 20}}\n", "tip_lenght");
  // The exhaustive solver cannot honour the setup charges of a bent-probe plan.
  const auto file = dir.write("exh.yaml", base + "probe: {plugin: bent}\nsetup_cover: {plugin: exhaustive}\n");
  const auto r = cli("run --quiet --out " + (dir.path() / "o").string() + " " + file.string());
  EXPECT_NE(r.exit, 0);
  EXPECT_NE(r.out.find("group charges"), std::string::npos) << r.out;
}

TEST(Features, AllFacesExpandsIntoOneFeaturePerFace) {
  TempDir dir;
  const auto file = dir.write("all.yaml", R"(task: inspection
scene: {bodies: [{name: part, mesh: @DATA@/cgal_anchor.off, role: workpiece}]}
features: [{all_faces: true, samples: 1, prefix: f}]
accessibility: {plugin: embree, params: {resolution: 8}}
)");
  const auto r = cli("validate " + file.string());
  ASSERT_EQ(r.exit, 0) << r.out;
  const Scene scene = loadScene("cgal_anchor.off");
  const std::set<int> ids(scene.bodies[0].mesh.faceIds.begin(), scene.bodies[0].mesh.faceIds.end());
  EXPECT_NE(r.out.find(std::to_string(ids.size()) + " features"), std::string::npos) << r.out;
  const auto bad = dir.write("bad.yaml", R"(task: inspection
scene: {bodies: [{name: part, mesh: @DATA@/cgal_anchor.off, role: workpiece}]}
features: [{all_faces: true, name: x}]
accessibility: {plugin: embree}
)");
  const auto rb = cli("validate " + bad.string());
  EXPECT_NE(rb.exit, 0);
  EXPECT_NE(rb.out.find("name"), std::string::npos) << rb.out;
}

}  // namespace
}  // namespace vantage::test

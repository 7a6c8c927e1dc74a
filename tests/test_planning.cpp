// The planning library on its own (vantage/planning): problems built in code, no YAML, no CLI;
// this program links the framework and the planning library only. Each step is called
// directly: the candidates and their rows, the cover with approach feedback, the blockers, the
// problem's checks, a stop part-way; the whole plan is checked against brute-force ray casting
// against the solid boxes, written here. The calibration planner likewise: its matrix against
// brute-force segment tests (tests/support/VisibilityReference.h), its cover against every
// smaller set of positions, its steps and checks one by one. The approach checks' chunks (a
// distributed run's) through a cluster in one process.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <bit>
#include <random>
#include <set>

#include "support/Fixtures.h"
#include "support/VisibilityReference.h"
#include "vantage/CubeMap.h"
#include "vantage/Guard.h"
#include "vantage/Primitives.h"
#include "vantage/planning/Clearance.h"
#include "vantage/planning/Calibration.h"
#include "vantage/planning/Distribution.h"
#include "vantage/planning/Inspection.h"
#include "vantage/planning/Steps.h"

using namespace vantage;
using namespace vantage::test;
namespace planning = vantage::planning;

namespace {

// A 100 x 100 x 10 plate with a 20 mm wall standing on it, next to the feature at the centre.
std::shared_ptr<const Scene> plateScene() {
  auto s = std::make_shared<Scene>();
  s->bodies.push_back(boxBody("plate", BodyRole::Workpiece, Vec3(-50, -50, -10), Vec3(50, 50, 0)));
  s->bodies.push_back(boxBody("wall", BodyRole::Fixture, Vec3(10, -50, 0), Vec3(12, 50, 20)));
  return s;
}

Feature pointFeature(const std::string& name, const Vec3& p, const Vec3& normal) {
  Feature f;
  f.name = name;
  f.points.push_back({p, normal, -1});
  return f;
}

// Independent of the planner: a half-line from p along d misses every box (slab test).
bool rayMissesBoxes(const Scene& scene, const Vec3& p, const Vec3& d) {
  for (const auto& b : scene.bodies) {
    const Vec3 lo = b.solid.pose.translation() - b.solid.size / 2, hi = b.solid.pose.translation() + b.solid.size / 2;
    double t0 = 0, t1 = 1e30;
    bool hit = true;
    for (int i = 0; i < 3 && hit; ++i) {
      if (std::abs(d[i]) < 1e-15) {
        hit = p[i] >= lo[i] && p[i] <= hi[i];
        continue;
      }
      double a = (lo[i] - p[i]) / d[i], c = (hi[i] - p[i]) / d[i];
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
      hit = t0 <= t1;
    }
    if (hit) return false;
  }
  return true;
}

planning::InspectionProblem plateProblem(const std::string& backend = "raster") {
  planning::InspectionProblem p;
  p.scene = plateScene();
  p.features = {pointFeature("top", Vec3(0, 0, 0.5), Vec3::UnitZ()), pointFeature("below", Vec3(0, 0, -10.5), -Vec3::UnitZ()),
                pointFeature("buried", Vec3(-20, 0, -5), Vec3::UnitZ()),
                pointFeature("beside_wall", Vec3(9.5, 0, 0.5), Vec3::UnitZ())};
  p.probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight"));
  p.backend = host().create<AccessibilityBackend>("accessibility", backend, params("accessibility", backend));
  const std::string rep = p.backend->capabilities().coneRepresentation;
  p.cones = host().create<ConeRepresentation>("cone", rep, params("cone", rep));
  p.solver = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  // Any direction (the cube map's): these tests are about the candidates and the cover; stable
  // setups and the table have tests of their own (test_setups.cpp).
  p.setups.from = planning::SetupSource::Any;
  return p;
}

// A verifier written here: refuses the listed (feature point, setup direction) pairs, verifies
// the rest with a straight path.
class RefusingVerifier final : public ApproachVerifier {
 public:
  std::vector<std::pair<Vec3, Vec3>> refused;  // (point, setup direction)
  std::size_t calls = 0;
  ApproachResult verify(const ApproachRequest& request, const Termination&) override {
    ++calls;
    ApproachResult r;
    for (const auto& [p, d] : refused)
      if ((p - request.point).norm() < 1e-9 && (d - request.state.setupDirection).norm() < 1e-9) {
        r.status = ApproachStatus::NoPath;
        r.reason = "refused by the test";
        return r;
      }
    r.status = ApproachStatus::Verified;
    r.path = {request.point + 50 * request.state.setupDirection, request.point};
    r.length = 50;
    r.planner = "straight line";
    return r;
  }
  std::vector<ApproachObstacle> obstacles(const Scene& scene) override {
    std::vector<ApproachObstacle> out;
    for (const auto& b : scene.bodies) out.push_back({b.name, toString(b.role), "test"});
    return out;
  }
};

}  // namespace

TEST(PlanningLibrary, APlanBuiltInCodeServesEveryAccessibleFeatureFromAFreeDirection) {
  const planning::InspectionProblem problem = plateProblem();
  const planning::InspectionPlan plan = planning::planInspection(problem);
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete);
  ASSERT_EQ(plan.cones.size(), 4u);
  EXPECT_EQ(plan.accessibleCount(), 3u);
  // The buried point: inaccessible, and the plate alone blocks every direction.
  ASSERT_EQ(plan.blockers.count(2), 1u);
  bool plate = false;
  for (const auto& b : plan.blockers.at(2))
    if (b.body == "plate") {
      plate = true;
      EXPECT_FALSE(b.aloneLeavesAccessible);
      EXPECT_NEAR(b.blockedSolidAngle, 4 * M_PI, 1e-6);
    }
  EXPECT_TRUE(plate);
  EXPECT_EQ(plan.plan.assigned[2], -1);
  // One horizontal direction passes over the plate from the top point, under it from the point
  // below, and beside the wall: one setup, proven optimal.
  EXPECT_EQ(plan.plan.cover.size, 1u);
  EXPECT_TRUE(plan.plan.cover.optimal);
  ASSERT_EQ(plan.plan.pips.size(), 3u);
  std::set<std::size_t> served;
  for (const auto& pip : plan.plan.pips) {
    served.insert(pip.feature);
    const Vec3 d = pip.setupDirection.normalized();
    for (const auto& p : plan.cones[pip.feature].points)
      EXPECT_TRUE(rayMissesBoxes(*problem.scene, p, d)) << problem.features[pip.feature].name << " from " << d.transpose();
    EXPECT_EQ(plan.plan.setups[pip.setup].direction, pip.setupDirection);
    // Margins of every straight-probe PIP, with the clearance of the probe to the nearest body.
    ASSERT_EQ(plan.margins.count(pip.feature), 1u);
    EXPECT_GT(plan.margins.at(pip.feature).clearanceMm, 0.0);
    EXPECT_TRUE(plan.margins.at(pip.feature).angleRad.has_value());
  }
  EXPECT_EQ(served, (std::set<std::size_t>{0, 1, 3}));

  // From the vertical directions only, the top and the point below need a setup each.
  planning::InspectionProblem vertical = problem;
  vertical.candidates.directions = {Vec3(0, 0, 3), Vec3(0, 0, -1)};
  const planning::InspectionPlan two = planning::planInspection(vertical);
  EXPECT_EQ(two.plan.cover.size, 2u);
  EXPECT_EQ(two.plan.candidates.kind, "list");
  EXPECT_EQ(two.plan.setupDirection(0), Vec3::UnitZ());
  EXPECT_EQ(two.plan.setupDirection(1), -Vec3::UnitZ());
  EXPECT_EQ(two.plan.setupDirection(3), Vec3::UnitZ());
}

TEST(PlanningLibrary, TheSamePlanTwice) {
  const planning::InspectionProblem problem = plateProblem();
  const auto a = planning::planInspection(problem), b = planning::planInspection(problem);
  ASSERT_EQ(a.plan.pips.size(), b.plan.pips.size());
  for (std::size_t i = 0; i < a.plan.pips.size(); ++i) {
    EXPECT_EQ(a.plan.pips[i].feature, b.plan.pips[i].feature);
    EXPECT_EQ(a.plan.pips[i].setupDirection, b.plan.pips[i].setupDirection);
  }
}

TEST(PlanningLibrary, ListedCandidatesTakeTheirRowsFromTheRowTestAndDropDominatedOnes) {
  planning::CandidateOptions options;
  options.directions = {Vec3(0, 0, 2), Vec3(0.1, 0, 1), Vec3(0, 0, -1)};
  // Column 0: upward directions; 1: downward; 2: tilted towards +x.
  const planning::RowTest rowOf = [](const Vec3& d) {
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);  // the planner normalizes listed directions
    boost::dynamic_bitset<> row(3);
    row[0] = d.z() > 0;
    row[1] = d.z() < 0;
    row[2] = d.x() > 0.05;
    return row;
  };
  const auto dropped = planning::straightCandidates({}, options, 0, false, rowOf);
  EXPECT_EQ(dropped.summary.kind, "list");
  EXPECT_EQ(dropped.summary.directions, 3u);
  EXPECT_EQ(*dropped.summary.distinct, 3u);
  ASSERT_EQ(*dropped.summary.nonDominated, 2u);  // +z serves a subset of the tilted direction's row
  EXPECT_GT(dropped.directions[0].x(), 0.0);
  const auto kept = planning::straightCandidates({}, options, 0, true, rowOf);
  EXPECT_EQ(kept.directions.size(), 3u);
  EXPECT_EQ(kept.problem.rows[0], rowOf(Vec3::UnitZ()));
}

TEST(PlanningLibrary, CubeMapCandidatesStartWithTheSixAxes) {
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  const std::vector<ConePtr> gacs = {cones->full(), cones->full()};
  std::vector<Vec3> asked;
  const planning::RowTest rowOf = [&asked](const Vec3& d) {
    asked.push_back(d);
    boost::dynamic_bitset<> row(2);
    row[0] = d.z() > 0.5;
    row[1] = d.z() < -0.5;
    return row;
  };
  const auto c = planning::straightCandidates(gacs, {}, 4, false, rowOf);
  EXPECT_EQ(c.summary.kind, "cubemap");
  EXPECT_EQ(*c.summary.resolution, 4);
  EXPECT_EQ(c.summary.directions, 6u * 4 * 4);
  EXPECT_EQ(*c.summary.axes, 6u);
  ASSERT_GE(asked.size(), 6u);
  EXPECT_EQ(asked[4], Vec3::UnitZ());
  EXPECT_EQ(asked[5], -Vec3::UnitZ());
  // Non-dominated rows: one serving column 0, one serving column 1; the axes come first.
  ASSERT_EQ(c.directions.size(), 2u);
  EXPECT_EQ(c.directions[0], Vec3::UnitZ());
  EXPECT_EQ(c.directions[1], -Vec3::UnitZ());
}

TEST(PlanningLibrary, ApproachFailuresArePlannedAroundAndNamed) {
  planning::InspectionProblem problem = plateProblem();
  problem.features = {pointFeature("a", Vec3(0, 0, 0.5), Vec3::UnitZ()), pointFeature("b", Vec3(5, 0, 0.5), Vec3::UnitZ()),
                      pointFeature("c", Vec3(-5, 0, 0.5), Vec3::UnitZ())};
  std::vector<FeatureAccessibility> cones(3);
  for (std::size_t f = 0; f < 3; ++f) cones[f].points = {problem.features[f].points[0].position};
  // Rows: +z serves a, b, c; +x serves a; -x serves b; c is served by +z only.
  planning::CandidateSet cand;
  cand.directions = {Vec3::UnitZ(), Vec3::UnitX(), -Vec3::UnitX()};
  cand.problem.columns = 3;
  for (const char* bits : {"111", "001", "010"}) cand.problem.rows.emplace_back(std::string(bits));  // bit 0 is the last char
  auto verifier = std::make_shared<RefusingVerifier>();
  verifier->refused = {{cones[0].points[0], Vec3::UnitZ()}, {cones[2].points[0], Vec3::UnitZ()}};
  planning::ApproachCheck check(verifier, *problem.scene, *problem.probe, problem.features, cones, Termination());
  const planning::SetupPlan plan =
      planning::coverSetups(problem, {0, 1, 2}, cand, &check, Termination(), NullProgress::instance());
  // a moves to +x; b stays on +z (verified there); c has no verified candidate left.
  EXPECT_EQ(plan.approachRejected, 2u);
  ASSERT_EQ(plan.approachRejections.size(), 2u);
  EXPECT_EQ(plan.approachRejections[0].reason, "point 0: refused by the test");
  EXPECT_EQ(plan.unapproachable, (std::vector<std::size_t>{2}));
  EXPECT_EQ(plan.assigned[2], -1);
  ASSERT_GE(plan.assigned[0], 0);
  ASSERT_GE(plan.assigned[1], 0);
  EXPECT_EQ(plan.setupDirection(0), Vec3::UnitX());
  for (const auto& pip : plan.pips) {
    ASSERT_TRUE(pip.approach.has_value());
    EXPECT_TRUE(pip.approach->verified) << pip.feature;
  }
  ASSERT_FALSE(plan.warnings.empty());
  EXPECT_NE(plan.warnings.back().find("'c'"), std::string::npos) << plan.warnings.back();
  // Each (feature, state) was asked once: the cache answers the PIPs' outcomes.
  EXPECT_EQ(verifier->calls, check.calls());
}

namespace {

// The angle between two directions, written here.
double angleOf(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)); }

// The smallest angle from d to a blocked pixel's outline, by dense sampling of every blocked
// pixel's four edges (an upper bound of the exact distance, within the sampling step).
double sampledClearance(const CubeBitmap& free, const Vec3& d) {
  const int n = free.resolution();
  double best = M_PI;
  for (int face = 0; face < 6; ++face)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        if (free.test(face, r, c)) continue;
        for (int i = 0; i <= 64; ++i) {
          const double t = i / 64.0;
          for (const auto& [s, u] : {std::pair{c + t, double(r)}, std::pair{c + t, r + 1.0}, std::pair{double(c), r + t},
                                     std::pair{c + 1.0, r + t}})
            best = std::min(best, angleOf(d, cubemap::faceDirection(face, 2 * s / n - 1, 2 * u / n - 1)));
        }
      }
  return best;
}

}  // namespace

TEST(Clearance, TheDistanceToTheNearestBlockedPixelAgreesWithDenseSampling) {
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  // A cap of 50 degrees around a skew axis, on a 16 x 16 map (pixels free by their centres).
  const int n = 16;
  const Vec3 axis = Vec3(1, 2, 3).normalized();
  CubeBitmap bits(n);
  for (int face = 0; face < 6; ++face)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (angleOf(cubemap::pixelCenter(face, r, c, n), axis) < 50 * M_PI / 180) bits.set(face, r, c);
  const ConePtr cap = cones->fromCubeBitmap(bits);
  const planning::ConeClearance clearance(*cap);
  EXPECT_EQ(clearance.resolution(), n);  // a cube-map cone's own pixels
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  int free = 0, blocked = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 d = Vec3(g(rng), g(rng), g(rng)).normalized();
    const cubemap::Pixel at = cubemap::locate(d, n);
    const double value = clearance(d);
    if (!bits.test(at.face, at.row, at.col)) {
      EXPECT_EQ(value, 0.0);
      ++blocked;
      continue;
    }
    ++free;
    const double sampled = sampledClearance(bits, d);
    // Never more than any sampled boundary point; within a sample step (under 0.1 degree) of them.
    EXPECT_LE(value, sampled + 1e-12) << d.transpose();
    EXPECT_GT(value, sampled - 2e-3) << d.transpose();
  }
  EXPECT_GT(free, 20);
  EXPECT_GT(blocked, 100);
  // Every direction free: pi.
  EXPECT_EQ(planning::ConeClearance(*cones->full())(Vec3::UnitZ()), M_PI);
}

TEST(Clearance, TheUpperHemisphereIsExactToTheEquator) {
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  const int n = 8;  // even: the equator runs along pixel edges
  CubeBitmap bits(n);
  for (int face = 0; face < 6; ++face)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (cubemap::pixelCenter(face, r, c, n).z() > 0) bits.set(face, r, c);
  const planning::ConeClearance clearance(*cones->fromCubeBitmap(bits));
  EXPECT_NEAR(clearance(Vec3::UnitZ()), M_PI / 2, 1e-12);
  for (double deg : {5.0, 30.0, 60.0, 89.0}) {
    const double a = deg * M_PI / 180;
    EXPECT_NEAR(clearance(Vec3(std::cos(a) * 0.6, std::cos(a) * 0.8, std::sin(a))), a, 1e-12) << deg;
  }
  EXPECT_NEAR(planning::arcDistance(Vec3::UnitZ(), Vec3::UnitX(), Vec3::UnitY()), M_PI / 2, 1e-15);
  // Beyond the arc's ends: the angle to the nearer end.
  EXPECT_NEAR(planning::arcDistance(-Vec3::UnitX(), Vec3(1, 1, 0).normalized(), Vec3::UnitY()), M_PI / 2, 1e-12);
}

TEST(PlanningLibrary, AmongTheFewestSetupsThePlanHasTheLargestClearance) {
  planning::InspectionProblem problem = plateProblem();
  // The top point, one beside the wall and one below the plate; eight listed directions, the
  // first of each side the least clear.
  problem.features = {pointFeature("top", Vec3(-20, 10, 0.5), Vec3::UnitZ()),
                      pointFeature("beside_wall", Vec3(9.5, 0, 0.5), Vec3::UnitZ()),
                      pointFeature("below", Vec3(0, 0, -10.5), -Vec3::UnitZ())};
  problem.candidates.directions = {Vec3(0.9, 0, 0.3),  Vec3(-0.9, 0.1, 0.3), Vec3(-0.3, 0, 1), Vec3(0, 0, 1),
                                   Vec3(0.2, 0.9, -0.3), Vec3(0, 0, -1),    Vec3(0.4, 0, -1), Vec3(0.5, 0.5, 1)};
  problem.margins = false;
  const planning::InspectionPlan plan = planning::planInspection(problem);
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete);
  ASSERT_EQ(plan.accessibleCount(), 3u);
  // Brute force over every set of listed directions: which serve which feature (slab tests,
  // written here), the fewest that serve all, and of those the largest smallest clearance, each
  // feature measured from its clearest direction in the set.
  const auto& dirs = problem.candidates.directions;
  const std::size_t nd = dirs.size(), nf = problem.features.size();
  std::vector<std::vector<double>> clear(nd, std::vector<double>(nf, -1.0));
  for (std::size_t f = 0; f < nf; ++f) {
    const planning::ConeClearance in(*plan.cones[f].gac);
    for (std::size_t k = 0; k < nd; ++k)
      if (rayMissesBoxes(*problem.scene, problem.features[f].points[0].position, dirs[k].normalized()))
        clear[k][f] = in(dirs[k].normalized());
  }
  std::size_t fewest = nd + 1;
  double best = -1.0;
  for (unsigned mask = 1; mask < (1u << nd); ++mask) {
    const auto size = static_cast<std::size_t>(std::popcount(mask));
    if (size > fewest) continue;
    double least = M_PI;
    bool covers = true;
    for (std::size_t f = 0; f < nf && covers; ++f) {
      double most = -1.0;
      for (std::size_t k = 0; k < nd; ++k)
        if (mask >> k & 1U) most = std::max(most, clear[k][f]);
      covers = most >= 0.0;
      least = std::min(least, most);
    }
    if (!covers) continue;
    if (size < fewest) {
      fewest = size;
      best = -1.0;
    }
    best = std::max(best, least);
  }
  ASSERT_EQ(fewest, 2u);
  EXPECT_EQ(plan.plan.cover.size, fewest);
  ASSERT_EQ(plan.plan.cover.levels.size(), 2u);
  EXPECT_EQ(plan.plan.cover.levels[0].name, "setups");
  EXPECT_TRUE(plan.plan.cover.levels[0].proven);
  EXPECT_EQ(plan.plan.cover.levels[1].name, "clearance_deg");
  EXPECT_TRUE(plan.plan.cover.levels[1].proven);
  EXPECT_NEAR(plan.plan.cover.levels[1].value, best * 180 / M_PI, 1e-9);
  // Each PIP: its setup's clearance, the largest of the plan's setups that serve it.
  ASSERT_EQ(plan.plan.pips.size(), nf);
  double least = 180.0;
  for (const auto& pip : plan.plan.pips) {
    ASSERT_TRUE(pip.clearanceDeg.has_value());
    const planning::ConeClearance in(*plan.cones[pip.feature].gac);
    EXPECT_NEAR(*pip.clearanceDeg, in(pip.setupDirection) * 180 / M_PI, 1e-9);
    for (const auto& s : plan.plan.setups) {
      if (rayMissesBoxes(*problem.scene, problem.features[pip.feature].points[0].position, s.direction.normalized())) {
        EXPECT_LE(in(s.direction) * 180 / M_PI, *pip.clearanceDeg + 1e-9) << problem.features[pip.feature].name;
      }
    }
    least = std::min(least, *pip.clearanceDeg);
  }
  EXPECT_NEAR(least, plan.plan.cover.levels[1].value, 1e-9);
}

// The guard at the plugin boundary holds a verifier to a transit's ends: a verified path must run
// from the request's start to its point.
TEST(PlanningLibrary, AVerifiedTransitMustRunFromItsStartToItsPoint) {
  class Skipping final : public ApproachVerifier {
   public:
    ApproachResult verify(const ApproachRequest& request, const Termination&) override {
      ApproachResult r;
      r.status = ApproachStatus::Verified;
      r.path = {request.point + Vec3(0, 0, 50), request.point};  // from its own start, not the request's
      r.length = 50;
      return r;
    }
    std::vector<ApproachObstacle> obstacles(const Scene&) override { return {}; }
  };
  const auto scene = plateScene();
  ApproachRequest q;
  q.scene = scene.get();
  q.point = Vec3(0, 0, 6);
  const auto checked = guarded(std::shared_ptr<ApproachVerifier>(std::make_shared<Skipping>()));
  EXPECT_EQ(checked->verify(q, Termination()).status, ApproachStatus::Verified) << "an approach may start where the verifier likes";
  q.start = Vec3(-20, 0, 6);
  try {
    checked->verify(q, Termination());
    ADD_FAILURE() << "a transit that skips its start was taken";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("does not run from the request's start to its point"), std::string::npos) << e.what();
  }
}

// Approach checks travel between ranks as encoded requests and answers: every number arrives
// as it left, an item is answered up to its first failure, and an answer that stops early
// without a failure (or answers more than was asked) is refused, naming the item.
TEST(PlanningLibrary, ApproachChunksCarryEveryNumberAndRefuseAPartialAnswer) {
  // Verified unless the point lies below z = 0; the path ends at the point.
  class Below final : public ApproachVerifier {
   public:
    ApproachResult verify(const ApproachRequest& q, const Termination&) override {
      ApproachResult r;
      r.status = q.point.z() < 0 ? ApproachStatus::InvalidGoal : ApproachStatus::Verified;
      if (r.status == ApproachStatus::Verified) r.path = {q.start.value_or(q.point + Vec3(0, 0, 1.0 / 3.0)), q.point};
      r.length = 1.0 / 7.0;
      r.planner = "below";
      r.reason = r.status == ApproachStatus::Verified ? "" : "under the floor";
      return r;
    }
    std::vector<ApproachObstacle> obstacles(const Scene&) override { return {}; }
  };
  // Two ranks in one process: each chunk computed here, its answer passed through `tamper`.
  class InProcess final : public planning::Cluster {
   public:
    std::function<std::string(std::string)> tamper = [](std::string s) { return s; };
    int rank() const override { return 0; }
    int ranks() const override { return 2; }
    void deal(const std::string&, const std::string&, const std::string&, const std::vector<std::string>& payloads,
              const std::vector<std::size_t>&, const std::function<std::string(const std::string&)>& local,
              const std::function<void(std::size_t, const std::string&)>& accept, const std::function<std::string(std::size_t)>&,
              const Termination&, ProgressReporter&) override {
      for (std::size_t k = 0; k < payloads.size(); ++k) accept(k, tamper(local(payloads[k])));
    }
    void serve(const planning::TaskHandler&) override {}
    std::vector<double> busySeconds() const override { return {0, 0}; }
    std::vector<std::size_t> chunksComputed() const override { return {0, 0}; }
    std::map<std::string, std::vector<std::size_t>> chunksByTask() const override { return {}; }
  };
  const auto scene = plateScene();
  const std::vector<ProbePrimitive> probe = {{ProbePrimitive::Shape::Sphere, "ball", Vec3::Zero(), Vec3::Zero(), 1.0 / 3.0},
                                             {ProbePrimitive::Shape::Capsule, "stylus", Vec3::Zero(), Vec3(0, 0.1, 30), 0.25}};
  std::vector<std::vector<ApproachRequest>> items;
  for (int k = 0; k < 5; ++k) {
    std::vector<ApproachRequest> item;
    for (int i = 0; i < 3; ++i) {
      ApproachRequest q;
      q.scene = scene.get();
      q.probe = probe;
      q.state.setupDirection = Vec3(0.1 * k, 0.2, 1).normalized();
      q.state.tipDirection = Vec3(1, 0.3 * i, 0.7).normalized();
      q.state.indexed = k % 2 == 1;
      q.state.headA = 7.5 * k;
      q.state.headB = -15.0 * i;
      q.point = Vec3(1.0 / 3.0 + k, 2.0 / 7.0, k == 2 && i == 1 ? -1.0 : 5.0 + i);  // item 3 fails at its second point
      q.normal = Vec3(0, 0, 1);
      if (k == 4) q.start = Vec3(std::nextafter(1.0, 2.0), -2, 9);
      item.push_back(q);
    }
    items.push_back(item);
  }
  const auto back = planning::decodeApproachItems(planning::encodeApproachItems(items), *scene);
  ASSERT_EQ(back.size(), items.size());
  for (std::size_t k = 0; k < items.size(); ++k)
    for (std::size_t i = 0; i < items[k].size(); ++i) {
      const ApproachRequest &a = items[k][i], &b = back[k][i];
      EXPECT_EQ(b.scene, scene.get());
      EXPECT_EQ(b.point, a.point);
      EXPECT_EQ(b.normal, a.normal);
      EXPECT_EQ(b.start, a.start);
      EXPECT_EQ(b.state.setupDirection, a.state.setupDirection);
      EXPECT_EQ(b.state.tipDirection, a.state.tipDirection);
      EXPECT_EQ(b.state.indexed, a.state.indexed);
      EXPECT_EQ(b.state.headA, a.state.headA);
      EXPECT_EQ(b.state.headB, a.state.headB);
      ASSERT_EQ(b.probe.size(), a.probe.size());
      for (std::size_t p = 0; p < a.probe.size(); ++p) {
        EXPECT_EQ(b.probe[p].shape, a.probe[p].shape);
        EXPECT_EQ(b.probe[p].part, a.probe[p].part);
        EXPECT_EQ(b.probe[p].from, a.probe[p].from);
        EXPECT_EQ(b.probe[p].to, a.probe[p].to);
        EXPECT_EQ(b.probe[p].radius, a.probe[p].radius);
      }
    }
  Below verifier;
  InProcess cluster;
  const auto here = planning::answerApproaches(verifier, items, Termination());
  const auto dealt = planning::dealtApproaches(cluster, verifier, items, "approach checks", Termination(), NullProgress::instance());
  ASSERT_EQ(dealt.size(), items.size());
  for (std::size_t k = 0; k < items.size(); ++k) {
    SCOPED_TRACE(k);
    ASSERT_EQ(dealt[k].results.size(), k == 2 ? 2u : 3u);  // up to the first failure
    ASSERT_EQ(dealt[k].results.size(), here[k].results.size());
    for (std::size_t i = 0; i < dealt[k].results.size(); ++i) {
      EXPECT_EQ(dealt[k].results[i].status, here[k].results[i].status);
      EXPECT_EQ(dealt[k].results[i].path, here[k].results[i].path);
      EXPECT_EQ(dealt[k].results[i].length, here[k].results[i].length);
      EXPECT_EQ(dealt[k].results[i].planner, "below");
      EXPECT_EQ(dealt[k].results[i].reason, here[k].results[i].reason);
    }
  }
  // A rank that drops an item's last answer, or answers one item twice over.
  for (const bool drop : {true, false}) {
    cluster.tamper = [drop](std::string s) {
      auto j = nlohmann::json::from_cbor(s);
      if (drop) j[0].erase(j[0].size() - 1);
      else j[0].push_back(j[0][0]);
      const auto v = nlohmann::json::to_cbor(j);
      return std::string(v.begin(), v.end());
    };
    try {
      planning::dealtApproaches(cluster, verifier, items, "approach checks", Termination(), NullProgress::instance());
      ADD_FAILURE() << "a partial answer was taken";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("do not answer item 1 of 5"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(planning::decodeApproachAnswers(planning::encodeApproachAnswers(here), 4), InputError);
  EXPECT_THROW(planning::decodeApproachItems("not cbor", *scene), InputError);
}

TEST(PlanningLibrary, BlockersAreTheBodiesThatAloneRemoveDirections) {
  const planning::InspectionProblem problem = plateProblem();
  std::vector<FeatureAccessibility> cones;
  problem.backend->setObstacles(ObstacleSet::all(*problem.scene));
  planning::computeCones(problem, cones, Termination(), NullProgress::instance());
  ASSERT_EQ(cones.size(), 4u);
  const auto blockers = planning::findBlockers(problem, cones, Termination(), NullProgress::instance());
  ASSERT_EQ(blockers.size(), 1u);
  ASSERT_EQ(blockers.count(2), 1u);
  std::set<std::string> names;
  for (const auto& b : blockers.at(2)) names.insert(b.body);
  // The buried point is inside the plate; the wall, 30 mm away, removes some directions too.
  EXPECT_EQ(names, (std::set<std::string>{"plate", "wall"}));
  for (const auto& b : blockers.at(2))
    if (b.body == "wall") {
      EXPECT_TRUE(b.aloneLeavesAccessible);
    }
}

TEST(PlanningLibrary, AProblemThatCannotBePlannedNamesThePartToChange) {
  auto part = [](const planning::InspectionProblem& p) {
    try {
      planning::checkProblem(p);
    } catch (const planning::ProblemError& e) {
      return e.part() + ": " + e.what();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(part(plateProblem()), "accepted");
  auto p = plateProblem();
  p.solver = nullptr;
  EXPECT_EQ(part(p).rfind("setup_cover:", 0), 0u) << part(p);
  p = plateProblem();
  p.cones = host().create<ConeRepresentation>("cone", "spherical-polygon", params("cone", "spherical-polygon"));
  EXPECT_EQ(part(p).rfind("cone: backend 'raster' produces cubemap cones", 0), 0u) << part(p);
  p = plateProblem();
  p.candidates.directions = {Vec3::UnitZ(), Vec3::Zero()};
  p.setups.from = planning::SetupSource::Stable;
  EXPECT_EQ(part(p).rfind("candidates: candidates apply to setups from: any, not from: stable", 0), 0u) << part(p);
  p.setups.from = planning::SetupSource::Any;
  EXPECT_EQ(part(p).rfind("candidates: candidate direction 1", 0), 0u) << part(p);
  p = plateProblem();
  p.features.push_back(pointFeature("nowhere", Vec3::Zero(), Vec3::UnitZ()));
  p.features.back().body = "no-such-body";
  EXPECT_EQ(part(p).rfind("features: feature 'nowhere' names body 'no-such-body'", 0), 0u) << part(p);
  // A dilated probe on a backend that cannot dilate: the backends able to are named.
  p = plateProblem("exact-cgal");
  ASSERT_FALSE(p.backend->capabilities().dilated);
  p.probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight", {{"radius", 1.0}}));
  try {
    planning::checkProblem(p, [](bool, bool dilated) { return std::vector<std::string>{dilated ? "raster" : "?"}; });
    ADD_FAILURE() << "accepted a dilated probe on a backend that cannot dilate";
  } catch (const planning::ProblemError& e) {
    EXPECT_EQ(e.part(), "accessibility");
    EXPECT_NE(std::string(e.what()).find("cannot compute dilated cones"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("backends that can: raster"), std::string::npos) << e.what();
  }
  // A bent probe needs a solver that honours group charges.
  p = plateProblem();
  p.probe = host().create<ProbeModel>("probe", "bent", params("probe", "bent"));
  p.solver = host().create<SetCoverSolver>("set-cover", "exhaustive", params("set-cover", "exhaustive"));
  EXPECT_EQ(part(p).rfind("setup_cover: set-cover solver 'exhaustive' cannot honour the setup charges", 0), 0u) << part(p);
}

namespace {
// Stops the run once its first stage (the cones) is a third of the way through.
class StopPartWay final : public ProgressReporter {
 public:
  std::atomic<bool> stop{false};
  void begin(const std::string&, std::size_t total) override {
    if (total_ == 0) total_ = total;
  }
  void advance(std::size_t done) override {
    if (3 * done >= total_) stop = true;
  }
  void end() override {}
  void message(const std::string&) override {}

 private:
  std::atomic<std::size_t> total_{0};
};
}  // namespace

TEST(PlanningLibrary, AStopReturnsThePlanWithTheConesFinished) {
  planning::InspectionProblem problem = plateProblem();
  problem.features.clear();
  // 40 features of 20 points: the cones are computed in chunks of about 256 points.
  for (int i = 0; i < 40; ++i) {
    Feature f;
    f.name = "f" + std::to_string(i);
    for (int k = 0; k < 20; ++k) f.points.push_back({Vec3(-40 + 2.0 * i, -40 + 4.0 * k, 0.5), Vec3::UnitZ(), -1});
    problem.features.push_back(std::move(f));
  }
  StopPartWay progress;
  const Termination stop([&progress] { return progress.stop.load(); });
  const planning::InspectionPlan plan = planning::planInspection(problem, stop, progress);
  EXPECT_EQ(plan.status, planning::PlanStatus::Interrupted);
  EXPECT_EQ(plan.stoppedIn, "accessibility");
  EXPECT_FALSE(plan.stopReason.empty());
  EXPECT_GT(plan.cones.size(), 0u);
  EXPECT_LT(plan.cones.size(), problem.features.size());
  EXPECT_TRUE(plan.plan.pips.empty());
}

namespace {

// A 5 mm wall through the whole cell, taller than the observation space, between targets on the
// floor: no position sees both sides.
planning::CalibrationProblem wallCell(const std::string& backend = "embree-rays") {
  planning::CalibrationProblem p;
  auto scene = std::make_shared<Scene>();
  scene->bodies.push_back(boxBody("wall", BodyRole::Obstacle, Vec3(-2.5, -70, 0), Vec3(2.5, 70, 70)));
  p.scene = scene;
  for (const auto& [name, point] : std::vector<std::pair<std::string, Vec3>>{
           {"west", Vec3(-30, 3, 5)}, {"east", Vec3(30, -3, 5)}, {"north", Vec3(-20, 50, 5)}}) {
    MeasurementTarget t;
    t.name = name;
    t.point = point;
    p.targets.push_back(t);
  }
  p.space.kind = ObservationSpace::Kind::Box;
  p.space.box = Box3(Vec3(-60, -60, 1), Vec3(60, 60, 61));
  p.discretization.spacing = 13.0;
  p.backend = host().create<VisibilityBackend>("visibility", backend, params("visibility", backend));
  p.solver = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  return p;
}

bool insideBox(const Vec3& p, const Vec3& lo, const Vec3& hi) { return (p.array() > lo.array()).all() && (p.array() < hi.array()).all(); }

}  // namespace

// The whole calibration plan of a problem built in code: every matrix entry as brute-force
// segment tests decide it (grazing lines aside), no position inside the wall, and a cover no
// smaller set of positions achieves, each seen target measured from a station that sees it.
TEST(CalibrationPlanning, APlanBuiltInCodeIsCheckedAgainstBruteForce) {
  const planning::CalibrationProblem problem = wallCell();
  const planning::CalibrationPlan plan = planning::planCalibration(problem);
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete) << plan.stopReason;
  ASSERT_GT(plan.positions.size(), 100u);
  ASSERT_EQ(plan.matrix.rows.size(), plan.positions.size());
  // The positions: the lattice less those inside the wall, each once.
  const Vec3 lo(-2.5, -70, 0), hi(2.5, 70, 70);
  std::size_t inWall = 0;
  for (const auto& q : latticePoints(problem.space, 13.0)) inWall += insideBox(q, lo, hi);
  EXPECT_GT(inWall, 0u);
  EXPECT_EQ(plan.removedInside.at("wall"), inWall);
  EXPECT_EQ(plan.positions.size() + inWall, latticePoints(problem.space, 13.0).size());
  for (const auto& q : plan.positions) EXPECT_FALSE(insideBox(q, lo, hi)) << q.transpose();
  // The matrix, against brute force.
  VisibilityProblem ref;
  for (const auto& b : problem.scene->bodies) ref.obstacles.bodies.push_back(&b);
  ref.targets = problem.targets;
  ref.positions = plan.positions;
  ref.clearance = plan.clearance;
  std::size_t ones = 0;
  for (std::size_t i = 0; i < plan.positions.size(); ++i)
    for (std::size_t j = 0; j < problem.targets.size(); ++j) {
      const bool truth = test::refVisible(ref, i, j);
      ones += truth;
      if (plan.matrix.rows[i].test(j) != truth) {
        EXPECT_LT(test::grazeDistance(ref, i, j), 1e-6) << "position " << i << " target " << j;
      }
    }
  EXPECT_GT(ones, plan.positions.size());  // the cell is not blind
  EXPECT_EQ(plan.seen.count(), 3u);
  EXPECT_TRUE(plan.unseen.empty());
  // The cover: every target from one of its stations, and no smaller set of positions sees all.
  const auto& cover = plan.cover;
  ASSERT_TRUE(cover.optimal());
  ASSERT_FALSE(cover.stations.empty());
  for (std::size_t j = 0; j < 3; ++j) {
    ASSERT_GE(cover.stationOf[j], 0);
    const std::size_t station = cover.stations[static_cast<std::size_t>(cover.stationOf[j])];
    EXPECT_TRUE(plan.matrix.rows[station].test(j));
  }
  const std::size_t n = plan.positions.size();
  bool smaller = false;
  for (std::size_t a = 0; a < n && !smaller; ++a) {
    if (cover.stations.size() > 1 && plan.matrix.rows[a].count() == 3) smaller = true;
    for (std::size_t b = a + 1; b < n && cover.stations.size() > 2 && !smaller; ++b)
      smaller = (plan.matrix.rows[a] | plan.matrix.rows[b]).count() == 3;
  }
  EXPECT_FALSE(smaller) << cover.stations.size() << " stations where fewer positions see every target";
  EXPECT_EQ(cover.stations.size(), 2u);  // one on each side of the wall
  // The same plan again, and from a second backend.
  const planning::CalibrationPlan again = planning::planCalibration(problem);
  EXPECT_EQ(again.cover.stations, cover.stations);
  EXPECT_EQ(again.matrix.rows, plan.matrix.rows);
  const planning::CalibrationPlan fcl = planning::planCalibration(wallCell("fcl-rays"));
  EXPECT_EQ(fcl.positions, plan.positions);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < n; ++i) differ += (fcl.matrix.rows[i] ^ plan.matrix.rows[i]).count();
  EXPECT_LE(differ, n / 100) << "the backends disagree beyond grazing lines";
}

// The steps on their own: the rounds of resampling, the spacing kept within max_positions, a
// keep-out volume that removes positions and blocks nothing, the station cover of a matrix
// written by hand, and unseen targets explained.
TEST(CalibrationPlanning, EachStepOnItsOwn) {
  planning::CalibrationProblem problem = wallCell();
  // Rounds: halving from the initial spacing down to (at most) the spacing.
  planning::Discretization d;
  d.resample = true;
  d.initialSpacing = 40;
  EXPECT_EQ(planning::samplingRounds(problem.space, d, 4.0), (std::vector<double>{40, 20, 10, 5, 2.5}));
  d.resample = false;
  EXPECT_EQ(planning::samplingRounds(problem.space, d, 4.0), std::vector<double>{4.0});
  // The spacing: given, coarsened until the lattice has at most max_positions.
  problem.discretization.spacing = 1.0;
  problem.discretization.maxPositions = 500;
  const VisibilityProblem vis = planning::visibilityProblem(problem);
  const planning::SpacingChoice c = planning::chooseSpacing(problem, vis);
  EXPECT_FALSE(c.boundMet);
  EXPECT_EQ(c.bound, 1.0);
  EXPECT_LE(latticeCountEstimate(problem.space, c.spacing), 500.0);
  EXPECT_GT(latticeCountEstimate(problem.space, c.spacing / 1.25), 500.0);
  const planning::CalibrationPlan coarse = planning::planCalibration(problem);
  ASSERT_EQ(coarse.status, planning::PlanStatus::Complete);
  EXPECT_LE(coarse.positions.size(), 500u);
  ASSERT_FALSE(coarse.warnings.empty());
  EXPECT_NE(coarse.warnings.front().find("the sampling bound is not met"), std::string::npos) << coarse.warnings.front();
  // A keep-out volume keeps positions out of it and lets every sight line through.
  auto scene = std::make_shared<Scene>(*problem.scene);
  scene->bodies.push_back(boxBody("aisle", BodyRole::KeepOut, Vec3(20, -60, 0), Vec3(60, 60, 70)));
  problem.scene = scene;
  problem.discretization = {};
  problem.discretization.spacing = 13.0;
  const planning::CalibrationPlan kept = planning::planCalibration(problem);
  ASSERT_EQ(kept.status, planning::PlanStatus::Complete);
  EXPECT_GT(kept.removedInside.at("aisle"), 0u);
  for (const auto& q : kept.positions) EXPECT_FALSE(insideBox(q, Vec3(20, -60, 0), Vec3(60, 60, 70))) << q.transpose();
  ASSERT_EQ(planning::visibilityProblem(problem).obstacles.bodies.size(), 1u);  // the wall alone blocks
  EXPECT_EQ(kept.seen.count(), 3u);  // "east", inside the aisle, is seen through it
  // The station cover of a matrix written by hand: five targets, the last seen by none.
  VisibilityMatrix m;
  m.targets = 5;
  for (const std::string row : {"11000", "01100", "00110", "10010", "11100"}) {
    boost::dynamic_bitset<> r(5);
    for (std::size_t j = 0; j < 5; ++j) r[j] = row[j] == '1';
    m.rows.push_back(r);
  }
  const planning::StationCover cover = planning::coverStations(m, *problem.solver);
  EXPECT_TRUE(cover.optimal());
  EXPECT_EQ(cover.stations.size(), 2u);
  EXPECT_EQ(cover.candidates, 3u);  // 11000 and 01100 lie within 11100
  EXPECT_EQ(cover.stationOf[4], -1);
  for (std::size_t j = 0; j < 4; ++j) {
    ASSERT_GE(cover.stationOf[j], 0) << j;
    const auto s = static_cast<std::size_t>(cover.stationOf[j]);
    EXPECT_TRUE(m.rows[cover.stations[s]].test(j));
    EXPECT_NE(std::find(cover.assignment[s].begin(), cover.assignment[s].end(), j), cover.assignment[s].end());
  }
  // Unseen targets explained: inside the wall, facing away from every position, behind the wall.
  VisibilityProblem unseen;
  const auto cell = wallCell();
  unseen.obstacles.bodies = {&cell.scene->bodies.front()};
  MeasurementTarget buried, down, behind;
  buried.name = "buried";
  buried.point = Vec3(0, 0, 20);
  down.name = "down";
  down.point = Vec3(-40, 40, 30);
  down.normal = -Vec3::UnitZ();
  down.acceptanceDeg = 10;
  behind.name = "behind";
  behind.point = Vec3(-10, 0, 5);
  unseen.targets = {buried, down, behind};
  unseen.positions = {Vec3(30, 0, 5), Vec3(30, 5, 10), Vec3(40, -5, 30)};
  unseen.clearance = 1e-3;
  const auto inside = planning::targetsInside(unseen);
  EXPECT_EQ(inside, (std::vector<std::string>{"wall", "", ""}));
  const auto why = planning::explainUnseen(unseen, boost::dynamic_bitset<>(3), inside);
  ASSERT_EQ(why.size(), 3u);
  EXPECT_EQ(why[0].reason, "inside body 'wall'");
  EXPECT_EQ(why[1].reason, "no position is within the instrument's range and elevation limits and the target's acceptance angle");
  EXPECT_EQ(why[1].admissiblePositions, 0u);
  EXPECT_EQ(why[2].reason, "every line of sight is blocked");
  EXPECT_EQ(why[2].admissiblePositions, 3u);
  EXPECT_EQ(why[2].blockedBy.at("wall"), 3u);
}

// What cannot be planned is refused before any work, naming the part to change.
TEST(CalibrationPlanning, AProblemThatCannotBePlannedNamesThePartToChange) {
  auto part = [](const planning::CalibrationProblem& p) -> std::string {
    try {
      planning::checkCalibration(p);
      return "";
    } catch (const planning::ProblemError& e) {
      return e.part() + ": " + e.what();
    }
  };
  EXPECT_EQ(part(wallCell()), "");
  auto p = wallCell();
  p.targets.clear();
  EXPECT_EQ(part(p), "targets: at least one target is needed");
  p = wallCell();
  p.targets[1].name = "west";
  EXPECT_EQ(part(p), "targets: duplicate target name 'west'");
  p = wallCell();
  p.targets[0].normal = Vec3(0, 0, 2);
  EXPECT_EQ(part(p).rfind("targets: target 'west': its normal must be a unit vector", 0), 0u) << part(p);
  p = wallCell();
  p.space.kind = ObservationSpace::Kind::Sphere;
  p.space.radius = 0;
  EXPECT_EQ(part(p).rfind("observation_space: a sphere needs", 0), 0u) << part(p);
  p = wallCell();
  p.discretization.spacing = -1.0;
  EXPECT_EQ(part(p), "observation_space: the spacing must be greater than 0");
  p = wallCell();
  p.instrument.minRange = 50;
  p.instrument.maxRange = 10;
  EXPECT_EQ(part(p).rfind("instrument: max_range must be greater than min_range", 0), 0u) << part(p);
  p = wallCell();
  p.solver = nullptr;
  EXPECT_EQ(part(p), "station_cover: no set-cover solver is given");
  // planCalibration() checks first.
  EXPECT_THROW(planning::planCalibration(p), planning::ProblemError);
  // Every position inside a body: an input error saying so.
  p = wallCell();
  p.space.kind = ObservationSpace::Kind::Points;
  p.space.points = {Vec3(0, 0, 10), Vec3(1, 1, 30)};
  try {
    planning::planCalibration(p);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no observation position is left outside the obstacles (2 lie inside bodies)"),
              std::string::npos)
        << e.what();
  }
}

// A stop returns an interrupted plan that says where it stopped.
TEST(CalibrationPlanning, AStopReturnsAnInterruptedPlan) {
  const planning::CalibrationPlan plan = planning::planCalibration(wallCell(), Termination([] { return true; }));
  EXPECT_EQ(plan.status, planning::PlanStatus::Interrupted);
  EXPECT_EQ(plan.stoppedIn, "visibility");
  EXPECT_FALSE(plan.stopReason.empty());
  EXPECT_TRUE(plan.cover.stations.empty());
}

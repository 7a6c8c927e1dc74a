// The measurement sequence and its cycle time (vantage/planning/Sequence.h), on the planning
// library alone: the move-time model against hand-computed cases, the exact open-path solver
// against brute force over every order, the heuristic and its bound on larger cases, and whole
// plans whose sequence, routes and seconds are worked out by hand; and the bent cover's third
// level (the least tilted orientations), whose choice the sequence starts from.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "vantage/Approach.h"
#include "vantage/Primitives.h"
#include "vantage/planning/Clearance.h"
#include "vantage/planning/Inspection.h"
#include "vantage/planning/Sequence.h"

using namespace vantage;
using namespace vantage::test;
namespace planning = vantage::planning;

namespace {

planning::PathProblem randomProblem(std::size_t n, unsigned seed, bool symmetric) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(1.0, 10.0);
  planning::PathProblem p;
  p.n = n;
  p.cost.assign(n * n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    p.start.push_back(u(rng));
    p.end.push_back(u(rng));
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) p.cost[i * n + j] = symmetric && j < i ? p.cost[j * n + i] : u(rng);
  }
  return p;
}

/// The least cost over every order of the nodes.
double bruteForce(const planning::PathProblem& p) {
  std::vector<std::size_t> order(p.n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  double best = std::numeric_limits<double>::infinity();
  do best = std::min(best, planning::pathCost(p, order));
  while (std::next_permutation(order.begin(), order.end()));
  return best;
}

bool isPermutation(std::vector<std::size_t> order, std::size_t n) {
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < order.size(); ++k)
    if (order[k] != k) return false;
  return order.size() == n;
}

planning::InspectionProblem problemFor(const Scene& scene, std::vector<Feature> features, double offset) {
  planning::InspectionProblem p;
  p.scene = std::make_shared<const Scene>(scene);
  p.features = std::move(features);
  p.probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight", {{"offset", offset}}));
  p.backend = host().create<AccessibilityBackend>("accessibility", "raster",
                                                  params("accessibility", "raster", {{"resolution", std::int64_t{16}}}));
  p.cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  p.solver = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  p.findBlockers = false;
  p.setups.from = planning::SetupSource::Axes;
  // Probed from above, not with the stylus flat along the face (a 2 mm ball allows both).
  p.setups.maxProbeAngleDeg = 45.0;
  return p;
}

Feature pointsFeature(const std::string& name, const std::vector<Vec3>& points, const Vec3& normal) {
  Feature f;
  f.name = name;
  for (const auto& x : points) f.points.push_back({x, normal, -1});
  return f;
}

/// The hand-written move time: from rest to rest at speed v with acceleration a.
double handMove(double d, double v = 200.0, double a = 1000.0) {
  if (d <= 0) return 0.0;
  return d >= v * v / a ? d / v + v / a : 2.0 * std::sqrt(d / a);
}

}  // namespace

// A trapezoidal speed profile: 100 mm at 200 mm/s and 1000 mm/s^2 cruises (0.5 s) and spends
// 0.2 s more speeding up and braking; 10 mm never reaches the speed (2 sqrt(10/1000) s); the two
// meet at v^2/a = 40 mm.
TEST(CycleTime, MovesFollowATrapezoidalSpeedProfile) {
  planning::MachineModel m;
  EXPECT_NEAR(m.moveSeconds(100.0), 0.7, 1e-12);
  EXPECT_NEAR(m.moveSeconds(10.0), 0.2, 1e-12);
  EXPECT_NEAR(m.moveSeconds(40.0), 0.4, 1e-12);
  EXPECT_NEAR(m.moveSeconds(40.0 - 1e-9), 0.4, 1e-9);
  EXPECT_EQ(m.moveSeconds(0.0), 0.0);
  m.moveSpeed = 500.0;
  m.acceleration = 2000.0;
  EXPECT_NEAR(m.moveSeconds(300.0), 300.0 / 500.0 + 500.0 / 2000.0, 1e-12);
}

// Held-Karp against every order, on asymmetric and symmetric instances of up to 8 nodes; the
// bound never exceeds the optimum and the heuristic never beats it.
TEST(PathSolvers, TheExactSolverMatchesBruteForceAndTheBoundHolds) {
  for (std::size_t n = 1; n <= 8; ++n)
    for (unsigned seed = 0; seed < 6; ++seed) {
      SCOPED_TRACE(::testing::Message() << "n " << n << " seed " << seed);
      const auto p = randomProblem(n, 100 * static_cast<unsigned>(n) + seed, seed % 2 == 1);
      const double best = bruteForce(p);
      const auto exact = planning::solvePathExactly(p);
      ASSERT_TRUE(isPermutation(exact.order, n));
      EXPECT_NEAR(exact.cost, best, 1e-9);
      EXPECT_NEAR(planning::pathCost(p, exact.order), best, 1e-9);
      EXPECT_TRUE(exact.optimal);
      EXPECT_LE(planning::pathLowerBound(p), best + 1e-9);
      const auto heuristic = planning::solvePathHeuristically(p);
      ASSERT_TRUE(isPermutation(heuristic.order, n));
      EXPECT_GE(heuristic.cost, best - 1e-9);
      EXPECT_LE(heuristic.lowerBound, best + 1e-9);
    }
}

// On 60 points in the plane the heuristic improves on nearest neighbour from any start it
// tried and stays above the spanning-tree bound; on 12 its result is within the exact optimum's
// reach (never below it).
TEST(PathSolvers, TheHeuristicImprovesOnNearestNeighbourAndKeepsItsBound) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (std::size_t n : {12u, 60u}) {
    std::vector<Vec3> x;
    for (std::size_t k = 0; k < n; ++k) x.emplace_back(u(rng), u(rng), 0.0);
    planning::PathProblem p;
    p.n = n;
    p.cost.assign(n * n, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      p.start.push_back(0.0);
      p.end.push_back(0.0);
      for (std::size_t j = 0; j < n; ++j) p.cost[i * n + j] = (x[i] - x[j]).norm();
    }
    const auto h = planning::solvePathHeuristically(p);
    ASSERT_TRUE(isPermutation(h.order, n));
    for (std::size_t s = 0; s < n; ++s) EXPECT_LE(h.cost, planning::pathCost(p, planning::nearestNeighbourPath(p, s)) + 1e-9);
    EXPECT_GE(h.cost, h.lowerBound - 1e-9);
    EXPECT_GT(h.lowerBound, 0.0);
    if (n <= 16) {
      EXPECT_GE(h.cost, planning::solvePathExactly(p).cost - 1e-9);
    }
  }
}

// Two points on a box's top face, a 2 mm ball: down 3 mm from the clearance plane (10 above the
// top) to the first approach point (7 above the face), the touch (5 mm at 4 mm/s, the retract
// at the move speed), straight across 20 mm to the other approach point, the touch, up 3 mm.
TEST(Sequence, TwoPointsOnAFaceAreJoinedByAStraightMoveWorkedOutByHand) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  const auto plan = planning::planInspection(problemFor(s, {pointsFeature("top", {{-10, 0, 0}, {10, 0, 0}}, Vec3::UnitZ())}, 2.0));
  ASSERT_EQ(plan.plan.setups.size(), 1u);
  const auto& seq = plan.sequence;
  ASSERT_EQ(seq.setups.size(), 1u);
  const auto& moves = seq.setups[0].moves;
  std::vector<planning::MoveKind> kinds;
  for (const auto& m : moves) kinds.push_back(m.kind);
  using K = planning::MoveKind;
  EXPECT_EQ(kinds, (std::vector<K>{K::Descend, K::Probe, K::Direct, K::Probe, K::Rise}));
  const double touch = 5.0 / 4.0 + handMove(5.0);
  EXPECT_NEAR(moves[0].seconds, handMove(3.0), 1e-12);
  EXPECT_NEAR(moves[1].seconds, touch, 1e-12);
  EXPECT_NEAR(moves[2].seconds, handMove(20.0), 1e-12);
  EXPECT_LT((moves[2].waypoints.front() - Vec3(-10, 0, 7)).norm() * (moves[2].waypoints.front() - Vec3(10, 0, 7)).norm(), 1e-9);
  EXPECT_NEAR(seq.cycle.total, 2 * handMove(3.0) + 2 * touch + handMove(20.0), 1e-12);
  EXPECT_NEAR(seq.cycle.probing, 2 * touch, 1e-12);
  EXPECT_NEAR(seq.cycle.moves, 2 * handMove(3.0) + handMove(20.0), 1e-12);
  EXPECT_EQ(seq.cycle.setupChanges, 0.0);
  EXPECT_EQ(seq.cycle.indexChanges, 0.0);
  EXPECT_TRUE(seq.optimal);
  EXPECT_NEAR(seq.lowerBound, seq.cycle.total, 1e-9);
}

// A wall between the points: the straight move would cut it, so the probe goes up to the
// clearance plane (10 above the wall's top), across and down; the reference sees the straight
// move blocked and the route free.
TEST(Sequence, AMoveThatWouldCutAWallGoesOverTheClearancePlane) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  s.bodies.push_back(boxBody("wall", BodyRole::Workpiece, Vec3(-2, -20, 0), Vec3(2, 20, 8)));
  const auto plan = planning::planInspection(problemFor(s, {pointsFeature("top", {{-10, 0, 0}, {10, 0, 0}}, Vec3::UnitZ())}, 2.0));
  const auto& moves = plan.sequence.setups.at(0).moves;
  ASSERT_EQ(moves.size(), 5u);
  const auto& across = moves[2];
  EXPECT_EQ(across.kind, planning::MoveKind::Clearance);
  ASSERT_EQ(across.waypoints.size(), 4u);
  EXPECT_NEAR(across.waypoints[1].z(), 18.0, 1e-9);
  EXPECT_NEAR(across.seconds, 2 * handMove(11.0) + handMove(20.0), 1e-12);
  const ReferenceCaster ref(s);
  const Vec3 a = across.waypoints.front(), b = across.waypoints.back();
  EXPECT_TRUE(ref.tubeHits(a, (b - a).normalized(), 0.0, (b - a).norm(), 2.0)) << "the straight move would be free";
  for (std::size_t k = 0; k + 1 < across.waypoints.size(); ++k) {
    const Vec3 p = across.waypoints[k], q = across.waypoints[k + 1];
    EXPECT_FALSE(ref.tubeHits(p, (q - p).normalized(), 0.0, (q - p).norm(), 2.0 - 1e-6)) << "segment " << k;
  }
  // Without straight moves, the first plan takes the clearance route too, and is slower.
  planning::InspectionProblem p = problemFor(s, {pointsFeature("top", {{-10, 0, 0}, {10, 0, 0}}, Vec3::UnitZ())}, 2.0);
  p.sequence.directMoves = false;
  EXPECT_EQ(planning::planInspection(p).sequence.setups.at(0).moves.at(2).kind, planning::MoveKind::Clearance);
}

// Points around a box's top in a scrambled feature order: the optimised sequence is never
// slower than the feature order or nearest neighbour, is proven optimal (Held-Karp), and the
// others report that optimum as their bound.
TEST(Sequence, TheOptimisedOrderIsNoSlowerThanTheFeatureOrderOrNearestNeighbour) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  s.bodies.push_back(boxBody("boss", BodyRole::Workpiece, Vec3(-5, -5, 0), Vec3(5, 5, 12)));
  const std::vector<Vec3> ring = {{-15, -15, 0}, {15, 15, 0}, {-15, 15, 0}, {15, -15, 0}, {0, -15, 0}, {0, 15, 0}, {-15, 0, 0}, {15, 0, 0}};
  double seconds[3];
  double bound = 0.0;
  for (int m = 0; m < 3; ++m) {
    planning::InspectionProblem p = problemFor(s, {pointsFeature("ring", ring, Vec3::UnitZ())}, 1.0);
    p.sequence.method = m == 0 ? planning::SequenceMethod::Optimised : m == 1 ? planning::SequenceMethod::FeatureOrder
                                                                              : planning::SequenceMethod::NearestNeighbour;
    const auto plan = planning::planInspection(p);
    ASSERT_EQ(plan.sequence.setups.size(), 1u);
    const auto& seq = plan.sequence.setups[0];
    EXPECT_EQ(seq.order.size(), ring.size());
    seconds[m] = plan.sequence.cycle.total;
    if (m == 0) {
      EXPECT_TRUE(seq.optimal);
      EXPECT_EQ(seq.solver, "held-karp");
      bound = seq.lowerBound;
      EXPECT_NEAR(bound, seq.seconds, 1e-9);
    } else {
      EXPECT_FALSE(plan.sequence.optimal);
      EXPECT_NEAR(seq.lowerBound, bound, 1e-9);
    }
    // The parts add up; every move's seconds are its segments' (the probe stops at each waypoint).
    const auto& c = plan.sequence.cycle;
    EXPECT_NEAR(c.total, c.setupChanges + c.indexChanges + c.moves + c.probing, 1e-9);
    for (const auto& mv : seq.moves) {
      if (mv.kind == planning::MoveKind::Probe || mv.kind == planning::MoveKind::Index) continue;
      double t = 0.0;
      for (std::size_t k = 0; k + 1 < mv.waypoints.size(); ++k) t += handMove((mv.waypoints[k + 1] - mv.waypoints[k]).norm());
      EXPECT_NEAR(mv.seconds, t, 1e-12);
      EXPECT_TRUE(mv.verified) << mv.collision;
    }
  }
  EXPECT_LE(seconds[0], seconds[1] + 1e-9);
  EXPECT_LE(seconds[0], seconds[2] + 1e-9);
  EXPECT_LT(seconds[0], seconds[1]) << "the scrambled order should cost more";
}

// Two setups: one setup change of the machine's time between them.
TEST(Sequence, EachSetupAfterTheFirstCostsASetupChange) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  planning::InspectionProblem p = problemFor(
      s, {pointsFeature("top", {{0, 0, 0}}, Vec3::UnitZ()), pointsFeature("bottom", {{0, 0, -10}}, -Vec3::UnitZ())}, 1.0);
  p.machine.setupChangeTime = 120.0;
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.setups.size(), 2u);
  EXPECT_EQ(plan.sequence.setups.size(), 2u);
  EXPECT_NEAR(plan.sequence.cycle.setupChanges, 120.0, 1e-12);
  EXPECT_GE(plan.sequence.cycle.total, 120.0);
  EXPECT_NEAR(plan.sequence.lowerBound, plan.sequence.cycle.total, 1e-9);
}

// The measuring volume is a rule of the setup: a part taller than the Z travel with the
// clearance plane (10 high, 10 mm above it: 20 against 15) is measured in no setup, and the
// feature is named unmeasurable for it; with 25 mm of travel it is planned, and standing on its
// side (40 high) it would still not fit.
TEST(Sequence, ASetupThePartDoesNotFitTheMeasuringVolumeInIsNotPlanned) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  planning::InspectionProblem p = problemFor(s, {pointsFeature("top", {{0, 0, 0}}, Vec3::UnitZ())}, 1.0);
  p.machine.volume = Vec3(700, 1000, 15);
  const auto refused = planning::planInspection(p);
  EXPECT_TRUE(refused.plan.setups.empty());
  ASSERT_EQ(refused.plan.unmeasurable.size(), 1u);
  EXPECT_NE(refused.plan.unmeasurable[0].reason.find("machine.volume"), std::string::npos) << refused.plan.unmeasurable[0].reason;
  EXPECT_NE(refused.plan.unmeasurable[0].reason.find("does not fit the measuring volume 700 x 1000 x 15"), std::string::npos)
      << refused.plan.unmeasurable[0].reason;
  p.machine.volume = Vec3(700, 1000, 25);
  const auto planned = planning::planInspection(p);
  ASSERT_EQ(planned.plan.setups.size(), 1u);
  EXPECT_TRUE(planned.plan.unmeasurable.empty());
  // On its side (+X up the ram) the box is 40 + 10 high: over 25.
  const planning::SetupRules rules(s, p.machine, p.setups);
  EXPECT_TRUE(rules.outOfVolume(Vec3::UnitX()));
  EXPECT_FALSE(rules.outOfVolume(Vec3::UnitZ()));
}

namespace {
/// A PH10-like head (20 mm stylus, 1 mm ball, 15 degree steps) over a scene set up along +Z,
/// the stylus at most 30 degrees off each point's normal.
planning::InspectionProblem headProblem(const Scene& s, std::vector<Feature> features) {
  planning::InspectionProblem p;
  p.scene = std::make_shared<const Scene>(s);
  p.features = std::move(features);
  p.probe = host().create<ProbeModel>(
      "probe", "articulating-head",
      params("probe", "articulating-head",
             {{"stylus_length", 20.0}, {"ball_radius", 1.0}, {"head_radius", 4.0}, {"step_deg", 15.0}, {"samples", std::int64_t{8}}}));
  p.backend = host().create<AccessibilityBackend>("accessibility", "raster",
                                                  params("accessibility", "raster", {{"resolution", std::int64_t{16}}}));
  p.cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  p.solver = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  p.findBlockers = false;
  p.setups.from = planning::SetupSource::List;
  p.setups.directions = {Vec3::UnitZ()};
  p.setups.maxProbeAngleDeg = 30.0;  // no one orientation serves the top and a side
  return p;
}
}  // namespace

// An articulating head on a box standing on its base: the top from A = 0, each side from
// A = 90 — three orientations in one setup, two head indexes. Each index happens with the
// joint the stylus length and ball above the clearance plane (the reference sees the ball of
// that reach about the joint clear of the part), costs the machine's index time, and the
// parts of the cycle add up.
TEST(Sequence, HeadIndexesHappenClearOfThePartAndCostTheIndexTime) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  planning::InspectionProblem p = headProblem(
      s, {pointsFeature("top", {{0, 0, 0}, {10, 10, 0}}, Vec3::UnitZ()), pointsFeature("east", {{20, 0, -5}}, Vec3::UnitX()),
          pointsFeature("west", {{-20, 0, -5}}, -Vec3::UnitX())});
  p.machine.indexTime = 2.5;
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.setups.size(), 1u);
  ASSERT_EQ(plan.sequence.setups.size(), 1u);
  const auto& seq = plan.sequence.setups[0];
  EXPECT_EQ(seq.order.size(), 4u);
  EXPECT_EQ(seq.indexChanges, 2u);
  EXPECT_NEAR(plan.sequence.cycle.indexChanges, 2 * 2.5, 1e-12);
  const ReferenceCaster ref(s);
  const double top = 0.0 + p.machine.clearance;  // the clearance plane over the box's top
  std::size_t indexes = 0;
  for (std::size_t k = 0; k < seq.moves.size(); ++k) {
    const auto& m = seq.moves[k];
    EXPECT_TRUE(m.verified) << planning::toString(m.kind) << " " << k << ": " << m.collision;
    if (m.kind != planning::MoveKind::Index) continue;
    ++indexes;
    EXPECT_EQ(m.seconds, 2.5);
    // The ball before the index, and the joint: the orientation of the move before it.
    const auto& before = plan.plan.pips.at(*seq.moves.at(k - 1).pip).state.tipDirection.normalized();
    const Vec3 joint = m.waypoints.front() + 20.0 * before;
    EXPECT_GE(joint.z(), top + 20.0 + 1.0 - 1e-9);
    EXPECT_FALSE(ref.tubeHits(joint, Vec3::UnitZ(), 0.0, 1e-9, 21.0));
    // The ball after it lies the stylus length from the same joint, along the next orientation.
    const Vec3 after = plan.plan.pips.at(*m.pip).state.tipDirection.normalized();
    EXPECT_LT((m.waypoints.back() - (joint - 20.0 * after)).norm(), 1e-9);
  }
  EXPECT_EQ(indexes, 2u);
  const auto& c = plan.sequence.cycle;
  EXPECT_NEAR(c.total, c.setupChanges + c.indexChanges + c.moves + c.probing, 1e-9);
  EXPECT_LE(plan.sequence.lowerBound, c.total + 1e-9);
}

// Neighbour lists: on 300 points in the plane the search over each node's 10 nearest as
// candidates, with the costs given by a function, returns every node once, stays above the
// full search's bound and within 10 % of the full search's path; its own bound, from boundOf,
// is the full problem's.
TEST(PathSolvers, CandidateListsStayCloseToTheFullSearch) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  const std::size_t n = 300;
  std::vector<Vec3> x;
  for (std::size_t k = 0; k < n; ++k) x.emplace_back(u(rng), u(rng), 0.0);
  planning::PathProblem full;
  full.n = n;
  full.start.assign(n, 0.0);
  full.end.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) full.cost.push_back((x[i] - x[j]).norm());
  planning::PathProblem listed = full;
  listed.cost.clear();
  listed.costOf = [&x](std::size_t i, std::size_t j) { return (x[i] - x[j]).norm(); };
  listed.boundOf = listed.costOf;
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<std::size_t> others;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i) others.push_back(j);
    std::partial_sort(others.begin(), others.begin() + 10, others.end(),
                      [&](std::size_t a, std::size_t b) { return (x[a] - x[i]).norm() < (x[b] - x[i]).norm(); });
    listed.neighbours.emplace_back(others.begin(), others.begin() + 10);
  }
  const auto a = planning::solvePathHeuristically(full);
  const auto b = planning::solvePathHeuristically(listed);
  ASSERT_TRUE(isPermutation(b.order, n));
  EXPECT_NEAR(b.cost, planning::pathCost(full, b.order), 1e-9);
  EXPECT_NEAR(b.lowerBound, a.lowerBound, 1e-9);
  EXPECT_GE(b.cost, a.lowerBound - 1e-9);
  EXPECT_LE(b.cost, 1.10 * a.cost) << "full search " << a.cost;
  EXPECT_LT(b.cost, planning::pathCost(full, planning::nearestNeighbourPath(full, 0)) - 1e-9) << "the local search did nothing";
}

namespace {

/// Points scattered over the top of a 200 mm box with a wall across its middle (none under it).
planning::InspectionProblem pointsOnABoxWithAWall(std::size_t n) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-100, -100, -10), Vec3(100, 100, 0)));
  s.bodies.push_back(boxBody("wall", BodyRole::Workpiece, Vec3(-2, -100, 0), Vec3(2, 100, 8)));
  std::mt19937 rng(static_cast<unsigned>(n));
  std::uniform_real_distribution<double> u(-90.0, 90.0);
  std::vector<Vec3> points;
  while (points.size() < n) {
    const Vec3 x(u(rng), u(rng), 0.0);
    if (std::abs(x.x()) > 6.0) points.push_back(x);
  }
  planning::InspectionProblem p = problemFor(s, {pointsFeature("top", points, Vec3::UnitZ())}, 1.0);
  p.setups.from = planning::SetupSource::List;
  p.setups.directions = {Vec3::UnitZ()};
  return p;
}

/// Every point of the plan once, every move verified, the straight moves clear of the wall (the
/// reference's tube of the ball's radius), and the parts adding up to at least the bound.
void expectARunnableSequence(const planning::InspectionPlan& plan, const Scene& scene, std::size_t points) {
  const auto& seq = plan.sequence.setups.at(0);
  auto order = seq.order;
  std::sort(order.begin(), order.end());
  EXPECT_EQ(order.size(), points);
  EXPECT_EQ(std::unique(order.begin(), order.end()), order.end()) << "a point is measured twice";
  const ReferenceCaster ref(scene);
  std::size_t direct = 0, over = 0;
  for (const auto& m : seq.moves) {
    ASSERT_TRUE(m.verified) << m.collision;
    if (m.kind == planning::MoveKind::Direct) {
      ++direct;
      const Vec3 a = m.waypoints.front(), b = m.waypoints.back();
      EXPECT_FALSE(ref.tubeHits(a, (b - a).normalized(), 0.0, (b - a).norm(), 1.0 - 1e-6));
    }
    if (m.kind == planning::MoveKind::Clearance) ++over;
  }
  EXPECT_GT(direct, points / 2);
  EXPECT_GE(over, 1u) << "the wall is crossed over the clearance plane at least once";
  EXPECT_GE(seq.seconds, seq.lowerBound - 1e-9);
  EXPECT_GT(seq.lowerBound, 0.0);
}

}  // namespace

// Two points on a plate either side of a wall 15 mm high, a tower in a corner raising the
// clearance plane to 210 mm: the straight move between them meets the wall, and the way over the
// clearance plane is long. With an approach verifier the sequencer takes its planned transit over
// the wall instead — swept here against the solids (ball and stylus every 0.25 mm), quicker than
// the clearance route (the same plan with planned transits off), the setup's lower bound still
// below its time.
TEST(Sequence, APlannedTransitGoesOverAWallWhereTheStraightMoveMeetsIt) {
  Scene s;
  s.bodies.push_back(boxBody("plate", BodyRole::Workpiece, Vec3(-50, -50, -10), Vec3(50, 50, 0)));
  s.bodies.push_back(boxBody("wall", BodyRole::Fixture, Vec3(-1, -30, 0), Vec3(1, 30, 15)));
  s.bodies.push_back(boxBody("tower", BodyRole::Fixture, Vec3(40, 40, 0), Vec3(50, 50, 200)));
  auto p = problemFor(s, {pointsFeature("west", {{-10, 0, 0}}, Vec3::UnitZ()), pointsFeature("east", {{10, 0, 0}}, Vec3::UnitZ())}, 1.0);
  p.setups.from = planning::SetupSource::List;
  p.setups.directions = {Vec3::UnitZ()};
  p.approach = host().create<ApproachVerifier>("approach", "ompl-approach", params("approach", "ompl-approach", {{"time_limit_s", 2.0}}));
  const auto on = planning::planInspection(p);
  p.sequence.plannedTransits = false;
  const auto off = planning::planInspection(p);
  ASSERT_EQ(on.sequence.setups.size(), 1u);
  ASSERT_EQ(off.sequence.setups.size(), 1u);
  const auto& seq = on.sequence.setups[0];
  EXPECT_EQ(seq.transits, 1u);
  EXPECT_EQ(off.sequence.setups[0].transits, 0u);
  const planning::Move* transit = nullptr;
  const planning::Move* over = nullptr;
  for (const auto& m : seq.moves)
    if (m.kind == planning::MoveKind::Transit) transit = &m;
  for (const auto& m : off.sequence.setups[0].moves)
    if (m.kind == planning::MoveKind::Clearance) over = &m;
  ASSERT_NE(transit, nullptr);
  ASSERT_NE(over, nullptr);
  EXPECT_TRUE(transit->verified);
  EXPECT_FALSE(transit->planner.empty());
  // From one approach point (5 mm over its point) to the other, over the wall's top, under the
  // clearance plane.
  const Vec3 west(-10, 0, 1 + 5), east(10, 0, 1 + 5);
  const Vec3 from = transit->waypoints.front(), to = transit->waypoints.back();
  EXPECT_TRUE(((from - west).norm() < 1e-9 && (to - east).norm() < 1e-9) || ((from - east).norm() < 1e-9 && (to - west).norm() < 1e-9))
      << from.transpose() << " -> " << to.transpose();
  double highest = -1e9;
  const ReferenceCaster ref(s);
  for (std::size_t i = 0; i + 1 < transit->waypoints.size(); ++i) {
    const Vec3 a = transit->waypoints[i], b = transit->waypoints[i + 1];
    const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.25)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 c = a + (b - a) * (static_cast<double>(k) / n);
      highest = std::max(highest, c.z());
      ASSERT_FALSE(ref.insideSolid(c) || ref.tubeHits(c, Vec3::UnitZ(), 0.0, 1e-9, 1.0 - 1e-6) ||
                   ref.tubeHits(c, Vec3::UnitZ(), 0.0, 1e4, 1e-6))
          << "the ball or stylus meets a body at " << c.transpose();
    }
  }
  EXPECT_GT(highest, 15.0 + 1.0) << "the ball passes over the wall";
  EXPECT_LT(highest, 200.0) << "not over the clearance plane";
  EXPECT_LT(transit->seconds, over->seconds);
  EXPECT_LT(on.sequence.cycle.total, off.sequence.cycle.total);
  EXPECT_LE(seq.lowerBound, seq.seconds + 1e-9);
  EXPECT_GT(seq.lowerBound, 0.0);
  // Solved exactly, the transits are priced before solving: the sequence is proven optimal.
  EXPECT_TRUE(seq.optimal);
  // Solved heuristically (above exact_up_to), the transit is taken as the sequence is built and
  // the bound taken again with every route at no more than its straight move: still below.
  p.sequence.plannedTransits = true;
  p.sequence.exactUpTo = 1;
  const auto heuristic = planning::planInspection(p);
  ASSERT_EQ(heuristic.sequence.setups.size(), 1u);
  const auto& h = heuristic.sequence.setups[0];
  EXPECT_EQ(h.transits, 1u);
  EXPECT_LE(h.lowerBound, h.seconds + 1e-9);
  EXPECT_LT(h.lowerBound, off.sequence.setups[0].lowerBound) << "the bound allows for transits";
  EXPECT_NEAR(h.seconds, seq.seconds, 0.5);
}

// A setup of 1000 scattered points (more than sequence.all_pairs_up_to): the routes are worked
// out to each point's 16 nearest, the rest priced over the clearance plane and checked where
// taken; the sequence is runnable and quicker than nearest neighbour, with the same bound.
// (docs/BENCHMARKS.md times it against every pair's routes.)
TEST(Sequence, ALargeSetupIsSequencedOverNeighbourLists) {
  const auto p = pointsOnABoxWithAWall(1000);
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.sequence.setups.size(), 1u);
  const auto& seq = plan.sequence.setups[0];
  EXPECT_EQ(seq.solver, "nearest-neighbour+2-opt+or-opt (16 nearest)");
  expectARunnableSequence(plan, *p.scene, 1000);
  planning::InspectionProblem q = p;
  q.sequence.method = planning::SequenceMethod::NearestNeighbour;
  const auto other = planning::planInspection(q);
  EXPECT_LT(plan.sequence.cycle.total, other.sequence.cycle.total);
  EXPECT_NEAR(other.sequence.lowerBound, plan.sequence.lowerBound, 1e-6);
}

// The same 150 points with every pair's route and over neighbour lists: each sequence is above
// the other's bound (both are bounds on every order), and the lists cost at most 5 % more moving.
TEST(Sequence, NeighbourListsAgreeWithEveryPairsRoutes) {
  auto p = pointsOnABoxWithAWall(150);
  p.sequence.allPairsUpTo = 1000;
  const auto all = planning::planInspection(p);
  p.sequence.allPairsUpTo = 0;
  const auto listed = planning::planInspection(p);
  const std::size_t points = all.sequence.setups.at(0).order.size();
  EXPECT_EQ(all.sequence.setups.at(0).solver, "nearest-neighbour+2-opt+or-opt");
  EXPECT_EQ(listed.sequence.setups.at(0).solver, "nearest-neighbour+2-opt+or-opt (16 nearest)");
  expectARunnableSequence(all, *p.scene, points);
  expectARunnableSequence(listed, *p.scene, points);
  EXPECT_GE(listed.sequence.cycle.total, all.sequence.lowerBound - 1e-9);
  EXPECT_GE(all.sequence.cycle.total, listed.sequence.lowerBound - 1e-9);
  EXPECT_LE(listed.sequence.cycle.moves, 1.05 * all.sequence.cycle.moves) << "every pair: " << all.sequence.cycle.moves;
}

// The last level of the bent cover: a point on the east side of a box, its normal +X, the
// stylus at most 40 degrees off it, a fixture wall south of it. The least tilt is A = 60 (the
// stylus 30 degrees above the horizontal), at which three head angles B serve the point — the
// stylus due east or 15 degrees either way — at equal cost; the plan takes the one whose tip
// direction lies farthest inside the point's D1, as a brute force over the head's states
// (each checked here against the solids: stylus, ram, probing angle) finds it.
TEST(BentCover, AmongCoversOfTheSameCostTheClearestOrientationIsTaken) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  s.bodies.push_back(boxBody("wall", BodyRole::Fixture, Vec3(20, -9, -10), Vec3(40, -7, 0)));
  auto p = headProblem(s, {pointsFeature("top", {{0, 0, 0}}, Vec3::UnitZ()), pointsFeature("side", {{20, 0, -5}}, Vec3::UnitX())});
  p.setups.maxProbeAngleDeg = 40.0;
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.setups.size(), 1u);
  ASSERT_EQ(plan.plan.cover.orientations, 2u);
  const planning::Pip* side = nullptr;
  for (const auto& pip : plan.plan.pips)
    if (p.features[pip.feature].name == "side") side = &pip;
  ASSERT_NE(side, nullptr);
  EXPECT_NEAR(side->state.headA, 60.0, 1e-9);
  const ReferenceCaster ref(s);
  const planning::ConeClearance d1(*plan.cones[side->feature].tipCone);
  const Vec3 tip(21, 0, -5);  // the ball centre in contact
  double best = -1.0;
  std::size_t usable = 0;
  for (const auto& st : p.probe->states(Vec3::UnitZ(), plan.cones)) {
    if (std::abs(st.headA - 60.0) > 1e-9) continue;
    const Vec3 t = st.tipDirection.normalized();
    if (std::acos(std::clamp(t.x(), -1.0, 1.0)) * 180 / M_PI > 40.0 + 1e-9) continue;
    if (ref.segmentBlocked(tip, t, 1e-6, 20.0) || ref.tubeBlocked(tip + 20.0 * t, Vec3::UnitZ(), 0.0, 1e3, 4.0)) continue;
    ++usable;
    best = std::max(best, d1(t) * 180 / M_PI);
  }
  EXPECT_EQ(usable, 3u);
  ASSERT_TRUE(side->clearanceDeg.has_value());
  EXPECT_NEAR(*side->clearanceDeg, best, 1e-9);
  EXPECT_GT(side->state.tipDirection.y(), 0.1) << "the stylus turned away from the wall";
  const auto& levels = plan.plan.cover.levels;
  ASSERT_EQ(levels.size(), 4u);
  double least = 180.0;
  for (const auto& pip : plan.plan.pips) least = std::min(least, *pip.clearanceDeg);
  EXPECT_NEAR(levels[3].value, least, 1e-9);
  for (const auto& l : levels) EXPECT_TRUE(l.proven) << l.name;
}

// The third level of the bent cover: a box set up top up and bottom up, a point on each of the
// top and bottom and one on the east side whose normal leans a little down (1, 0, -0.2), the
// stylus at most 30 degrees off each normal. Either setup can take the side point in a second
// orientation — three orientations either way — tilted from the ram axis at least 71 degrees
// with the top up (A = 75 on the 15 degree lattice) and 49 with the bottom up (A = 60): the plan
// takes A = 60 in the bottom-up setup, and reports 60 degrees of tilt in all.
TEST(BentCover, AmongTheFewestOrientationsTheLeastTiltedAreTaken) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  auto p = headProblem(s, {pointsFeature("top", {{0, 0, 0}}, Vec3::UnitZ()), pointsFeature("bottom", {{0, 0, -10}}, -Vec3::UnitZ()),
                           pointsFeature("side", {{20, 0, -5}}, Vec3(1, 0, -0.2).normalized())});
  p.setups.directions = {Vec3::UnitZ(), -Vec3::UnitZ()};
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.setups.size(), 2u);
  ASSERT_EQ(plan.plan.cover.orientations, 3u);
  bool sideSeen = false;
  for (const auto& pip : plan.plan.pips) {
    const double tilt = std::acos(std::clamp(pip.state.tipDirection.normalized().dot(pip.setupDirection.normalized()), -1.0, 1.0)) * 180 / M_PI;
    EXPECT_NEAR(tilt, pip.state.headA, 1e-6);
    if (p.features[pip.feature].name != "side") {
      EXPECT_NEAR(tilt, 0.0, 1e-6) << p.features[pip.feature].name;
      continue;
    }
    sideSeen = true;
    EXPECT_NEAR(tilt, 60.0, 1e-6);
    EXPECT_LT(pip.setupDirection.z(), 0.0) << "the side point is measured with the bottom up";
  }
  EXPECT_TRUE(sideSeen);
  EXPECT_NEAR(plan.plan.cover.tiltDeg, 60.0, 1e-6);
  EXPECT_TRUE(plan.plan.cover.optimal);
  // The levels, in order, each proven by the exact solver.
  const auto& levels = plan.plan.cover.levels;
  ASSERT_EQ(levels.size(), 4u);
  EXPECT_EQ(levels[3].name, "clearance_deg");
  double least = 180.0;
  for (const auto& pip : plan.plan.pips) {
    ASSERT_TRUE(pip.clearanceDeg.has_value());
    // The tip direction's clearance in the feature's D1.
    EXPECT_NEAR(*pip.clearanceDeg, planning::ConeClearance(*plan.cones[pip.feature].tipCone)(pip.state.tipDirection) * 180 / M_PI, 1e-9);
    least = std::min(least, *pip.clearanceDeg);
  }
  EXPECT_NEAR(levels[3].value, least, 1e-9);
  EXPECT_EQ(levels[0].name, "setups");
  EXPECT_EQ(levels[0].value, 2.0);
  EXPECT_EQ(levels[1].name, "orientations");
  EXPECT_EQ(levels[1].value, 3.0);
  EXPECT_EQ(levels[2].name, "tilt_deg");
  EXPECT_NEAR(levels[2].value, 60.0, 1e-6);
  for (const auto& l : levels) EXPECT_TRUE(l.proven) << l.name;
}

// The measuring volume holds for the bent planner too: the box 10 high with the 10 mm clearance
// plane does not fit 15 mm of Z travel, so no orientation of the head measures its top.
TEST(BentCover, ASetupThePartDoesNotFitTheMeasuringVolumeInServesNothing) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  auto p = headProblem(s, {pointsFeature("top", {{0, 0, 0}}, Vec3::UnitZ())});
  p.machine.volume = Vec3(700, 1000, 15);
  const auto refused = planning::planInspection(p);
  EXPECT_TRUE(refused.plan.setups.empty());
  ASSERT_EQ(refused.plan.unmeasurable.size(), 1u);
  EXPECT_NE(refused.plan.unmeasurable[0].reason.find("does not fit the measuring volume 700 x 1000 x 15 (machine.volume)"), std::string::npos)
      << refused.plan.unmeasurable[0].reason;
  p.machine.volume = Vec3(700, 1000, 25);
  EXPECT_EQ(planning::planInspection(p).plan.setups.size(), 1u);
}

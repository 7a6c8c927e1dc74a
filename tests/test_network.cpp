// Station networks (vantage/planning/Network.h, docs/calibration.md "Registration"): the links
// through shared reference points and the fewest stations that cover the targets and form one
// network, against brute force written here: every subset of positions of growing size, its
// coverage counted and its links and connectivity found by a search of its own. Then a plan of a
// cell built in code: which reference points each position sees against brute-force segment
// tests, the plan's stations one network of links the brute force confirms, no smaller network.
#include <gtest/gtest.h>

#include <functional>
#include <optional>
#include <random>
#include <tuple>

#include "support/Fixtures.h"
#include "support/VisibilityReference.h"
#include "vantage/Primitives.h"
#include "vantage/planning/Calibration.h"
#include "vantage/planning/Network.h"

using namespace vantage;
using namespace vantage::test;
namespace planning = vantage::planning;

namespace {

using Rows = std::vector<boost::dynamic_bitset<>>;

boost::dynamic_bitset<> bits(const std::string& s) {
  boost::dynamic_bitset<> b(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) b[k] = s[k] == '1';
  return b;
}

std::shared_ptr<SetCoverSolver> solver(const std::string& name) {
  return host().create<SetCoverSolver>("set-cover", name, params("set-cover", name));
}

/// Brute force: two positions are linked when they share at least k points and some shared point
/// lies at least minOffset from the line through some two others.
bool bruteLinked(const boost::dynamic_bitset<>& a, const boost::dynamic_bitset<>& b, const std::vector<Vec3>& points,
                 std::size_t k, double minOffset) {
  std::vector<Vec3> shared;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (a.test(i) && b.test(i)) shared.push_back(points[i]);
  if (shared.size() < k) return false;
  for (std::size_t i = 0; i < shared.size(); ++i)
    for (std::size_t j = 0; j < shared.size(); ++j) {
      if ((shared[j] - shared[i]).norm() < 1e-9) continue;
      const Vec3 u = (shared[j] - shared[i]).normalized();
      for (const auto& p : shared)
        if ((p - shared[i]).cross(u).norm() >= minOffset) return true;
    }
  return false;
}

bool bruteConnected(const std::vector<std::size_t>& set, const Rows& refs, const std::vector<Vec3>& points, std::size_t k,
                    double minOffset) {
  if (set.size() <= 1) return true;
  std::vector<char> reached(set.size(), 0);
  reached.at(0) = 1;
  for (bool grew = true; grew;) {
    grew = false;
    for (std::size_t i = 0; i < set.size(); ++i)
      for (std::size_t j = 0; j < set.size(); ++j)
        if (reached[i] && !reached[j] && bruteLinked(refs[set[i]], refs[set[j]], points, k, minOffset)) reached[j] = grew = true;
  }
  return std::all_of(reached.begin(), reached.end(), [](char c) { return c != 0; });
}

/// Per target: how many rows see it.
std::vector<std::size_t> heldBy(const Rows& rows) {
  std::vector<std::size_t> held(rows.front().size(), 0);
  for (const auto& row : rows)
    for (std::size_t c = 0; c < row.size(); ++c) held[c] += row.test(c);
  return held;
}

/// Every target some row sees is seen min(r, how many rows see it) times by the set.
bool bruteCovers(const std::vector<std::size_t>& set, const Rows& rows, std::size_t r, const std::vector<std::size_t>& held) {
  for (std::size_t c = 0; c < held.size(); ++c) {
    std::size_t got = 0;
    for (auto s : set) got += rows[s].test(c);
    if (got < std::min(held[c], r)) return false;
  }
  return true;
}
bool bruteCovers(const std::vector<std::size_t>& set, const Rows& rows, std::size_t r) { return bruteCovers(set, rows, r, heldBy(rows)); }

/// The smallest network by enumeration (subsets of growing size), or none.
std::optional<std::size_t> bruteSmallest(const Rows& rows, const Rows& refs, const std::vector<Vec3>& points, std::size_t k,
                                         std::size_t r, double minOffset) {
  const std::size_t n = rows.size();
  const auto held = heldBy(rows);
  for (std::size_t size = 1; size <= n; ++size) {
    std::vector<std::size_t> idx(size);
    std::function<bool(std::size_t, std::size_t)> pick = [&](std::size_t at, std::size_t from) {
      if (at == size) return bruteCovers(idx, rows, r, held) && (k == 0 || bruteConnected(idx, refs, points, k, minOffset));
      for (std::size_t i = from; i < n; ++i) {
        idx[at] = i;
        if (pick(at + 1, i + 1)) return true;
      }
      return false;
    };
    if (pick(0, 0)) return size;
  }
  return std::nullopt;
}

}  // namespace

TEST(Network, PointsOffOneLineAndTheLinksTheyMake) {
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(20, 0, 0), Vec3(5, 0.4, 0)};
  EXPECT_FALSE(planning::offOneLine(line, 0.5));  // 0.4 from the line
  EXPECT_TRUE(planning::offOneLine(line, 0.3));
  EXPECT_FALSE(planning::offOneLine({Vec3(0, 0, 0), Vec3(0, 0, 9)}, 1e-9));  // two points are always on one line
  EXPECT_FALSE(planning::offOneLine({Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)}, 1e-9));
  // linkOf: at least k shared points, off one line; the shared points listed.
  const std::vector<Vec3> points = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(20, 0, 0), Vec3(0, 10, 0), Vec3(0, 0, 10)};
  EXPECT_EQ(planning::linkOf(bits("11110"), bits("11011"), points, 3, 1.0), (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_TRUE(planning::linkOf(bits("11100"), bits("11111"), points, 3, 1.0).empty());  // 0, 1, 2 are collinear
  EXPECT_TRUE(planning::linkOf(bits("11010"), bits("11001"), points, 3, 1.0).empty());  // two shared
  EXPECT_EQ(planning::linkOf(bits("11010"), bits("11001"), points, 0, 1.0), std::vector<std::size_t>{});
  // The graph and its parts.
  const auto graph = planning::linkGraph({bits("11010"), bits("11011"), bits("00111"), bits("10101")}, points, 3, 1.0);
  ASSERT_EQ(graph.size(), 4u);
  EXPECT_EQ(graph[0], std::vector<std::size_t>{1});
  EXPECT_EQ(graph[2], std::vector<std::size_t>{});  // shares 3, 4 with position 1 and 2, 4 with position 3
  const auto parts = planning::connectedParts(graph, {0, 1, 2, 3});
  EXPECT_EQ(parts, (std::vector<std::vector<std::size_t>>{{0, 1}, {2}, {3}}));
}

// Random matrices: for every solver the network is a valid one, and the exact solvers find the
// smallest with a proof; the greedy one's is no smaller and its bound no larger.
TEST(Network, TheFewestLinkedStationsAreTheOnesBruteForceFinds) {
  std::mt19937 random(20261218);
  std::uniform_real_distribution<double> coordinate(0.0, 100.0), coin(0.0, 1.0);
  const auto exact = solver("exact"), exhaustive = solver("exhaustive"), greedy = solver("greedy");
  std::size_t networks = 0, infeasible = 0, needingMore = 0;
  for (int instance = 0; instance < 60; ++instance) {
    const std::size_t n = 8 + instance % 3, targets = 5, refs = 7;
    std::vector<Vec3> points;
    for (std::size_t i = 0; i < refs; ++i) points.push_back(Vec3(coordinate(random), coordinate(random), coordinate(random)));
    Rows rows(n, boost::dynamic_bitset<>(targets)), seen(n, boost::dynamic_bitset<>(refs));
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < targets; ++c) rows[i][c] = coin(random) < 0.3;
      for (std::size_t c = 0; c < refs; ++c) seen[i][c] = coin(random) < 0.55;
    }
    planning::Registration reg;
    reg.sharedPoints = 3 + instance % 2;
    reg.redundancy = instance % 4 == 3 ? 2 : 1;
    const double minOffset = 1.0;
    const auto truth = bruteSmallest(rows, seen, points, reg.sharedPoints, reg.redundancy, minOffset);
    const auto plain = bruteSmallest(rows, seen, points, 0, reg.redundancy, minOffset);
    for (const auto& s : {exact, exhaustive, greedy}) {
      SCOPED_TRACE("instance " + std::to_string(instance) + ", solver " + s->pluginName());
      const planning::NetworkCover net = planning::networkCover(rows, seen, points, reg, minOffset, *s);
      if (!truth) {
        EXPECT_EQ(net.status, SetCoverStatus::Infeasible) << net.note;
        EXPECT_TRUE(net.stations.empty());
        continue;
      }
      ASSERT_NE(net.status, SetCoverStatus::Infeasible) << net.note;
      EXPECT_TRUE(net.connected);
      EXPECT_TRUE(bruteCovers(net.stations, rows, reg.redundancy));
      EXPECT_TRUE(bruteConnected(net.stations, seen, points, reg.sharedPoints, minOffset)) << net.note;
      EXPECT_LE(net.lowerBound, static_cast<double>(*truth) + 1e-9) << "a bound above the optimum";
      if (s->capabilities().constrained) {
        EXPECT_EQ(net.status, SetCoverStatus::Optimal) << net.note;
        EXPECT_EQ(net.stations.size(), *truth) << net.note;
      } else {
        EXPECT_GE(net.stations.size(), *truth);
        if (net.status == SetCoverStatus::Optimal) {
          EXPECT_EQ(net.stations.size(), *truth);
        }
      }
    }
    if (truth) {
      ++networks;
      needingMore += *truth > *plain;
    } else {
      ++infeasible;
    }
  }
  // The instances are not all of one kind: some have no network, some need more stations than
  // the plain cover to form one.
  EXPECT_GT(networks, 20u);
  EXPECT_GT(infeasible, 0u);
  EXPECT_GT(needingMore, 0u);
}

// The cheapest cover's stations share nothing; the network takes the pair that links, or adds a
// station that sees no target at all to link the two.
TEST(Network, ALinkIsForcedWhereTheCheapestCoverHasNone) {
  const std::vector<Vec3> points = {Vec3(0, 0, 0), Vec3(100, 0, 0), Vec3(0, 100, 0), Vec3(0, 0, 100),
                                    Vec3(100, 100, 0), Vec3(100, 0, 100)};
  planning::Registration reg;
  reg.sharedPoints = 3;
  // Targets A (positions 0, 1) and B (positions 2, 3); 0 and 2 share no point, 1 and 2 two,
  // only 1 and 3 share three (points 0, 1, 2, off one line).
  const Rows rows = {bits("10"), bits("10"), bits("01"), bits("01")};
  const Rows refs = {bits("000111"), bits("111000"), bits("110000"), bits("111000")};
  const auto exact = solver("exact");
  const auto net = planning::networkCover(rows, refs, points, reg, 1.0, *exact);
  EXPECT_EQ(net.status, SetCoverStatus::Optimal) << net.note;
  EXPECT_EQ(net.stations, (std::vector<std::size_t>{1, 3}));
  // No pair links: a fifth position that sees no target but shares three points with both.
  const Rows rows2 = {bits("10"), bits("01"), bits("00")};
  const Rows refs2 = {bits("111000"), bits("000111"), bits("111111")};
  for (const auto& s : {exact, solver("greedy")}) {
    const auto net2 = planning::networkCover(rows2, refs2, points, reg, 1.0, *s);
    EXPECT_EQ(net2.stations, (std::vector<std::size_t>{0, 1, 2})) << s->pluginName() << ": " << net2.note;
    EXPECT_TRUE(net2.connected);
  }
  // Points on one line link nothing.
  const std::vector<Vec3> line = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(20, 0, 0), Vec3(30, 0, 0), Vec3(40, 0, 0), Vec3(50, 0, 0)};
  const auto none = planning::networkCover(rows2, refs2, line, reg, 1.0, *exact);
  EXPECT_EQ(none.status, SetCoverStatus::Infeasible);
  EXPECT_NE(none.note.find("no network of linked positions"), std::string::npos) << none.note;
}

namespace {

// A 30 mm wall across the cell, lower than the observation space; targets on the floor facing
// away from it on both sides (no position sees both "west" and "east"); reference points on
// stands above the wall (seen from both sides, not from everywhere) and on the floor.
planning::CalibrationProblem networkCell() {
  planning::CalibrationProblem p;
  auto scene = std::make_shared<Scene>();
  scene->bodies.push_back(boxBody("wall", BodyRole::Obstacle, Vec3(-2.5, -70, 0), Vec3(2.5, 70, 30)));
  scene->bodies.push_back(boxBody("screen", BodyRole::Obstacle, Vec3(-40, 20, 0), Vec3(-35, 70, 60)));
  p.scene = scene;
  for (const auto& [name, point, normal] : std::vector<std::tuple<std::string, Vec3, Vec3>>{
           {"west", Vec3(-30, 3, 5), -Vec3::UnitX()}, {"east", Vec3(30, -3, 5), Vec3::UnitX()}, {"north", Vec3(-20, 50, 5), Vec3::Zero()}}) {
    MeasurementTarget t;
    t.name = name;
    t.point = point;
    t.normal = normal;
    t.acceptanceDeg = normal.squaredNorm() > 0 ? 80.0 : 180.0;
    p.targets.push_back(t);
  }
  for (const auto& [name, point] : std::vector<std::pair<std::string, Vec3>>{
           {"r1", Vec3(0, -40, 40)}, {"r2", Vec3(0, 40, 40)}, {"r3", Vec3(0, 0, 52)}, {"r4", Vec3(-50, -50, 2)},
           {"r5", Vec3(50, 50, 2)}}) {
    MeasurementTarget t;
    t.name = name;
    t.point = point;
    p.registration.references.push_back(t);
  }
  p.registration.sharedPoints = 3;
  p.space.kind = ObservationSpace::Kind::Box;
  p.space.box = Box3(Vec3(-60, -60, 1), Vec3(60, 60, 61));
  p.discretization.spacing = 20.0;
  p.backend = host().create<VisibilityBackend>("visibility", "embree-rays", params("visibility", "embree-rays"));
  p.solver = solver("exact");
  return p;
}

}  // namespace

TEST(Network, APlanOfACellIsOneNetworkBruteForceConfirms) {
  const planning::CalibrationProblem problem = networkCell();
  const planning::CalibrationPlan plan = planning::planCalibration(problem);
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete) << plan.stopReason;
  ASSERT_EQ(plan.references.size(), 5u);
  ASSERT_EQ(plan.referenceMatrix.rows.size(), plan.positions.size());
  // Which reference points each position sees, against brute-force segment tests.
  VisibilityProblem ref;
  for (const auto& b : problem.scene->bodies) ref.obstacles.bodies.push_back(&b);
  ref.targets = plan.references;
  ref.positions = plan.positions;
  ref.clearance = plan.clearance;
  std::size_t ones = 0;
  for (std::size_t i = 0; i < plan.positions.size(); ++i)
    for (std::size_t k = 0; k < plan.references.size(); ++k) {
      const bool truth = refVisible(ref, i, k);
      ones += truth;
      if (plan.referenceMatrix.rows[i].test(k) != truth) {
        EXPECT_LT(grazeDistance(ref, i, k), 1e-6) << i << " " << k;
      }
    }
  EXPECT_GT(ones, plan.positions.size());
  EXPECT_LT(ones, plan.positions.size() * plan.references.size());  // not every point from everywhere
  // The stations: one network, every link brute force confirms, each seen target measured.
  const auto& cover = plan.cover;
  EXPECT_TRUE(cover.registration);
  EXPECT_TRUE(cover.connected);
  ASSERT_TRUE(cover.optimal()) << cover.note;
  std::vector<Vec3> points;
  for (const auto& r : plan.references) points.push_back(r.point);
  EXPECT_TRUE(bruteConnected(cover.stations, plan.referenceMatrix.rows, points, 3, cover.minOffset));
  EXPECT_EQ(cover.links.empty(), cover.stations.size() == 1);
  for (const auto& l : cover.links) {
    ASSERT_LT(l.a, l.b);
    ASSERT_LT(l.b, cover.stations.size());
    EXPECT_GE(l.shared.size(), 3u);
    for (auto k : l.shared) {
      EXPECT_TRUE(plan.referenceMatrix.rows[cover.stations[l.a]].test(k));
      EXPECT_TRUE(plan.referenceMatrix.rows[cover.stations[l.b]].test(k));
    }
  }
  for (std::size_t j = 0; j < problem.targets.size(); ++j) {
    ASSERT_GE(cover.stationOf[j], 0);
    EXPECT_TRUE(plan.matrix.rows[cover.stations[static_cast<std::size_t>(cover.stationOf[j])]].test(j));
  }
  // No smaller network: by enumeration over the positions (one and two at a time suffice here).
  const auto truth = bruteSmallest(plan.matrix.rows, plan.referenceMatrix.rows, points, 3, 1, cover.minOffset);
  ASSERT_TRUE(truth.has_value());
  EXPECT_EQ(cover.stations.size(), *truth);
  EXPECT_GE(cover.stations.size(), 2u);  // no position sees both "west" and "east"
  for (const auto& row : plan.matrix.rows) EXPECT_FALSE(row.test(0) && row.test(1));
  // The same plan again.
  EXPECT_EQ(planning::planCalibration(problem).cover.stations, cover.stations);
}

TEST(Network, WithoutANetworkThePlanSaysSo) {
  planning::CalibrationProblem problem = networkCell();
  // Every reference point behind the screen's corner: none shared by stations on both sides.
  problem.registration.references.resize(1);
  problem.registration.references[0].point = Vec3(-50, 60, 2);
  const planning::CalibrationPlan plan = planning::planCalibration(problem);
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete);
  EXPECT_FALSE(plan.cover.connected);
  EXPECT_EQ(plan.cover.stations.size(), 2u);  // the plain cover, said not to be a network
  auto warned = [](const planning::CalibrationPlan& p, const std::string& what) {
    return std::any_of(p.warnings.begin(), p.warnings.end(), [&](const std::string& w) { return w.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(warned(plan, "the stations cannot be tied into one network: no network of linked positions")) << plan.cover.note;
  // And without registration a plan of two stations warns that nothing ties them.
  problem.registration = {};
  const planning::CalibrationPlan plain = planning::planCalibration(problem);
  EXPECT_TRUE(warned(plain, "2 stations and no registration asked for"));
  // Redundancy alone: every target from two stations where two positions see it, still no frame.
  problem.registration.redundancy = 2;
  const planning::CalibrationPlan twice = planning::planCalibration(problem);
  ASSERT_EQ(twice.status, planning::PlanStatus::Complete);
  EXPECT_TRUE(twice.cover.optimal()) << twice.cover.note;
  for (std::size_t j = 0; j < problem.targets.size(); ++j) {
    std::size_t from = 0, seenBy = 0;
    for (auto s : twice.cover.stations) from += twice.matrix.rows[s].test(j);
    for (const auto& row : twice.matrix.rows) seenBy += row.test(j);
    EXPECT_GE(from, std::min<std::size_t>(2, seenBy)) << problem.targets[j].name;
  }
  EXPECT_TRUE(warned(twice, "stations and no registration asked for"));
}

TEST(Network, ARegistrationThatCannotBePlannedNamesThePart) {
  auto part = [](const planning::CalibrationProblem& p) -> std::string {
    try {
      planning::checkCalibration(p);
      return "";
    } catch (const planning::ProblemError& e) {
      return e.part() + std::string(": ") + e.what();
    }
  };
  planning::CalibrationProblem p = networkCell();
  EXPECT_EQ(part(p), "");
  p.registration.sharedPoints = 2;
  EXPECT_EQ(part(p).rfind("registration: shared_points must be at least 3", 0), 0u) << part(p);
  p.registration.sharedPoints = 0;
  EXPECT_EQ(part(p).rfind("registration: reference points are given but no registration", 0), 0u) << part(p);
  p = networkCell();
  p.registration.references[1].name = "west";
  EXPECT_EQ(part(p).rfind("references: reference point 'west': the name is taken", 0), 0u) << part(p);
  p = networkCell();
  p.registration.references[0].point.x() = std::nan("");
  EXPECT_EQ(part(p), "references: reference point 'r1': its point is not finite");
  p = networkCell();
  p.registration.references.clear();
  EXPECT_EQ(part(p).rfind("registration: registration needs reference points", 0), 0u) << part(p);
  p.registration.targetsAsReferences = true;
  EXPECT_EQ(part(p), "");
  p.registration.redundancy = 0;
  EXPECT_EQ(part(p), "registration: the redundancy must be at least 1");
}

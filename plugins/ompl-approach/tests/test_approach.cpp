// Approach verification (`ompl-approach`): every returned path is checked by a sweep of our own —
// the probe assembly at dense samples of each segment keeps clear of the scene (reference caster
// distances) — and an impossible goal ends with a clear outcome within the time limit.
#include <atomic>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/Approach.h"
#include "vantage/BentProbe.h"
#include "vantage/Error.h"
#include "vantage/Probe.h"

namespace vantage::test {
namespace {

Body box(const std::string& name, const Vec3& lo, const Vec3& hi) {
  Body b;
  b.name = name;
  b.role = BodyRole::Obstacle;
  b.mesh = TriangleMesh::box(lo, hi);
  return b;
}

// A floor with a shelf above its -x half: a tip on the floor under the shelf is reachable only by
// coming down beside the shelf and sliding in under it.
Scene shelfScene() {
  Scene s;
  s.bodies.push_back(box("floor", Vec3(-60, -60, -10), Vec3(60, 60, 0)));
  s.bodies.push_back(box("shelf", Vec3(-60, -60, 20), Vec3(10, 60, 30)));
  return s;
}

// A head: ball 1, stylus 30 (radius 0.5), head radius 0.8 (the head is a capsule from the joint,
// so its round end must clear the floor when the stylus lies 1 mm above it).
constexpr double kHead = 0.8;
std::shared_ptr<ProbeModel> head() {
  return host().create<ProbeModel>(
      "probe", "articulating-head",
      params("probe", "articulating-head",
             {{"stylus_length", 30.0}, {"ball_radius", 1.0}, {"stylus_radius", 0.5}, {"head_radius", kHead}}));
}

std::shared_ptr<ApproachVerifier> verifier(double timeLimit = 1.0, const std::string& planner = "RRTConnect") {
  return host().create<ApproachVerifier>(
      "approach", "ompl-approach",
      params("approach", "ompl-approach", {{"time_limit_s", timeLimit}, {"planner", planner}}));
}

ProbeState state(const Vec3& v1, const Vec3& v2) {
  ProbeState s;
  s.tipDirection = v1.normalized();
  s.setupDirection = v2.normalized();
  return s;
}

// Our own sweep: ball, stylus and head at every sample of every segment, by distance to the
// reference caster's triangles. The last segment (the approach move onto the surface) allows
// the ball to touch at its end.
void expectClearPath(const ApproachResult& r, const Scene& scene, const ProbeState& s, double d, double ball,
                     double stylus, double headRadius) {
  ASSERT_EQ(r.status, ApproachStatus::Verified) << r.reason;
  ASSERT_GE(r.path.size(), 3u);
  const ReferenceCaster ref(scene);
  const double size = scene.bounds().diagonal().norm();
  double length = 0;
  for (std::size_t i = 0; i + 1 < r.path.size(); ++i) {
    const Vec3 a = r.path[i], b = r.path[i + 1];
    length += (b - a).norm();
    const bool last = i + 2 == r.path.size();
    const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 c = a + (b - a) * (static_cast<double>(k) / n);
      const double ballR = last ? ball * (1 - 0.05 - 1e-3) : ball;
      EXPECT_FALSE(ref.tubeHits(c, s.tipDirection, 0.0, 1e-9, ballR)) << "ball at " << c.transpose() << " (segment " << i << ")";
      EXPECT_FALSE(ref.tubeHits(c, s.tipDirection, ball, d, stylus)) << "stylus at " << c.transpose();
      EXPECT_FALSE(ref.tubeHits(c + d * s.tipDirection, s.setupDirection, 0.0, 4 * size, headRadius))
          << "head at " << c.transpose();
    }
  }
  EXPECT_NEAR(length, r.length, 1e-6 * size);
}

TEST(OmplApproach, StraightDownWhenNothingIsInTheWay) {
  const Scene scene = shelfScene();
  auto probe = head();
  const ProbeState s = state(Vec3::UnitZ(), Vec3::UnitZ());
  ApproachRequest req{&scene, probe->geometry(s), s, Vec3(40, 0, 1), Vec3::UnitZ()};
  const auto r = verifier()->verify(req, Termination{});
  EXPECT_EQ(r.planner, "direct");
  expectClearPath(r, scene, s, 30, 1, 0.5, kHead);
  EXPECT_LT((r.path.back() - req.point).norm(), 1e-12);
  // The retract move: back off along the normal by retract_distance (default 5).
  ASSERT_EQ(r.retract.size(), 2u);
  EXPECT_LT((r.retract[0] - req.point).norm(), 1e-12);
  EXPECT_LT((r.retract[1] - (req.point + 5.0 * Vec3::UnitZ())).norm(), 1e-12);
}

Body keepOut(const std::string& name, const Vec3& lo, const Vec3& hi) {
  Body b = box(name, lo, hi);
  b.role = BodyRole::KeepOut;
  b.solid.kind = SolidPrimitive::Kind::Box;
  b.solid.pose.translation() = 0.5 * (lo + hi);
  b.solid.size = hi - lo;
  return b;
}

// A keep-out volume is a solid: a probe wholly inside it collides, which the same box as bare
// triangles would not notice.
TEST(OmplApproach, AKeepOutVolumeIsSolid) {
  std::vector<ProbePrimitive> ballOnly(1);
  ballOnly[0].part = "ball";
  ballOnly[0].shape = ProbePrimitive::Shape::Sphere;
  ballOnly[0].radius = 1.0;
  const ProbeState s = state(Vec3::UnitZ(), Vec3::UnitZ());
  Scene solid = shelfScene();
  solid.bodies.push_back(keepOut("zone", Vec3(20, -20, 0), Vec3(58, 20, 18)));
  // A closed mesh box is a solid too; one with a face missing is only its surface.
  Scene closed = shelfScene();
  closed.bodies.push_back(box("zone", Vec3(20, -20, 0), Vec3(58, 20, 18)));
  Scene hollow = closed;
  hollow.bodies.back().mesh.triangles.resize(10);  // the +z face's two triangles removed
  hollow.bodies.back().mesh.faceIds.resize(10);
  const ApproachRequest inSolid{&solid, ballOnly, s, Vec3(40, 0, 9), Vec3::UnitZ()};
  const auto r = verifier(0.2)->verify(inSolid, Termination{});
  EXPECT_EQ(r.status, ApproachStatus::InvalidGoal) << r.reason;
  EXPECT_NE(r.reason.find("probing pose"), std::string::npos) << r.reason;
  const ApproachRequest inClosed{&closed, ballOnly, s, Vec3(40, 0, 9), Vec3::UnitZ()};
  const auto c = verifier(0.2)->verify(inClosed, Termination{});
  EXPECT_EQ(c.status, ApproachStatus::InvalidGoal) << c.reason;
  EXPECT_NE(c.reason.find("probing pose"), std::string::npos) << c.reason;
  const ApproachRequest inHollow{&hollow, ballOnly, s, Vec3(40, 0, 9), Vec3::UnitZ()};
  const auto h = verifier(0.2)->verify(inHollow, Termination{});
  EXPECT_NE(h.status, ApproachStatus::InvalidGoal) << "an open mesh is only its surface";
  // The verifier says how it checks every body.
  const auto list = verifier()->obstacles(solid);
  ASSERT_EQ(list.size(), solid.bodies.size());
  EXPECT_EQ(list[0].model, "mesh BVH (12 triangles, closed: a solid)");  // the helper's boxes are bare meshes
  EXPECT_EQ(verifier()->obstacles(hollow).back().model, "mesh BVH (10 triangles, open: its surface)");
  EXPECT_EQ(list.back().body, "zone");
  EXPECT_EQ(list.back().role, "keep_out");
  EXPECT_EQ(list.back().model, "solid box");
  Scene fixture;
  fixture.bodies.push_back(keepOut("vice", Vec3(0, 0, 0), Vec3(1, 1, 1)));
  fixture.bodies[0].role = BodyRole::Fixture;
  EXPECT_EQ(verifier()->obstacles(fixture)[0].model, "solid box");  // boxes are exact solids whatever their role
  fixture.bodies[0].solid.kind = SolidPrimitive::Kind::Cylinder;
  EXPECT_EQ(verifier()->obstacles(fixture)[0].model, "mesh BVH (12 triangles, closed: a solid)");  // a round fixture: its facets
}

// Planned paths keep out of keep-out volumes: under the shelf with a zone beside the natural way
// down, every sample of the path clear of the zone's solid (ball, stylus and head).
TEST(OmplApproach, PlannedPathsStayOutOfKeepOutVolumes) {
  Scene scene = shelfScene();
  scene.bodies.push_back(keepOut("zone", Vec3(12, -60, 0), Vec3(60, -4, 45)));
  auto probe = head();
  const ProbeState s = state(Vec3::UnitX(), Vec3::UnitZ());
  ApproachRequest req{&scene, probe->geometry(s), s, Vec3(0, 0, 1), Vec3::UnitZ()};
  const Box3 zone(Vec3(12, -60, 0), Vec3(60, -4, 45));
  auto distanceToZone = [&](const Vec3& p) { return (p - p.cwiseMax(zone.min()).cwiseMin(zone.max())).norm(); };
  for (const std::string planner : {"RRTConnect", "RRT"}) {
    SCOPED_TRACE(planner);
    const auto r = verifier(5.0, planner)->verify(req, Termination{});
    expectClearPath(r, scene, s, 30, 1, 0.5, kHead);
    for (std::size_t i = 0; i + 1 < r.path.size(); ++i)
      for (int k = 0; k <= 50; ++k) {
        const Vec3 c = r.path[i] + (r.path[i + 1] - r.path[i]) * (k / 50.0);
        EXPECT_GT(distanceToZone(c), 1.0) << "ball in the zone at " << c.transpose();
        for (int j = 0; j <= 30; ++j)
          EXPECT_GT(distanceToZone(c + j * s.tipDirection), 0.5) << "stylus in the zone at " << c.transpose();
        EXPECT_GT(distanceToZone(c + 30 * s.tipDirection), kHead) << "joint in the zone";
      }
  }
}

TEST(OmplApproach, UnderTheShelfNeedsAPlannerAndEveryPlannerPathIsClear) {
  const Scene scene = shelfScene();
  auto probe = head();
  // A horizontal stylus pointing +x, the head rising beside the shelf.
  const ProbeState s = state(Vec3::UnitX(), Vec3::UnitZ());
  const Vec3 tip(0, 0, 1);  // on the floor, under the shelf; the joint at x = 30 is past it
  ApproachRequest req{&scene, probe->geometry(s), s, tip, Vec3::UnitZ()};
  for (const std::string planner : {"RRTConnect", "RRT", "KPIECE1"}) {
    SCOPED_TRACE(planner);
    const auto r = verifier(5.0, planner)->verify(req, Termination{});
    EXPECT_EQ(r.planner, planner);
    expectClearPath(r, scene, s, 30, 1, 0.5, kHead);
  }
}

// A request's path is its own: the same in a second verifier, and after other requests (each
// search seeded from the request, so the ranks of a distributed run agree with one process).
TEST(OmplApproach, ARequestGetsTheSamePathWhateverWasAskedBefore) {
  const Scene scene = shelfScene();
  auto probe = head();
  const ProbeState s = state(Vec3::UnitX(), Vec3::UnitZ());
  const ApproachRequest under{&scene, probe->geometry(s), s, Vec3(0, 0, 1), Vec3::UnitZ()};
  const ApproachRequest other{&scene, probe->geometry(s), s, Vec3(-5, 20, 1), Vec3::UnitZ()};
  ApproachRequest transit = under;
  transit.start = Vec3(0, -20, 3);
  transit.point = Vec3(-10, 25, 3);
  // Every request planned (no straight moves), simplified or not, under the given seed.
  auto planning = [](bool simplify, int seed) {
    return host().create<ApproachVerifier>(
        "approach", "ompl-approach",
        params("approach", "ompl-approach",
               {{"time_limit_s", 5.0}, {"direct", false}, {"simplify", simplify}, {"seed", seed}}));
  };
  auto first = planning(true, 1);
  const auto a = first->verify(under, Termination{});
  ASSERT_EQ(a.status, ApproachStatus::Verified) << a.reason;
  ASSERT_EQ(a.planner, "RRTConnect");
  const auto t = first->verify(transit, Termination{});
  ASSERT_EQ(t.status, ApproachStatus::Verified) << t.reason;
  ASSERT_EQ(t.planner, "RRTConnect");
  for (int round = 0; round < 3; ++round) {
    first->verify(other, Termination{});
    const auto again = first->verify(under, Termination{});
    EXPECT_EQ(again.path, a.path) << "round " << round;
    EXPECT_EQ(again.retract, a.retract);
    EXPECT_EQ(again.length, a.length);
    EXPECT_EQ(first->verify(transit, Termination{}).path, t.path) << "round " << round;
  }
  auto second = planning(true, 1);
  second->verify(transit, Termination{});
  EXPECT_EQ(second->verify(under, Termination{}).path, a.path);
  // Unsimplified, the planner's own waypoints repeat too; the seed is the stream's other half:
  // another seed, another search.
  auto raw = planning(false, 1);
  const auto r = raw->verify(under, Termination{});
  ASSERT_EQ(r.status, ApproachStatus::Verified) << r.reason;
  raw->verify(other, Termination{});
  EXPECT_EQ(raw->verify(under, Termination{}).path, r.path);
  EXPECT_NE(planning(false, 7)->verify(under, Termination{}).path, r.path);
}

TEST(OmplApproach, AnEnclosedGoalEndsWithinTheTimeLimit) {
  // A closed box around the tip: no way in.
  Scene scene = shelfScene();
  scene.bodies.push_back(box("wall-x0", Vec3(20, -20, 0), Vec3(25, 20, 25)));
  scene.bodies.push_back(box("wall-x1", Vec3(40, -20, 0), Vec3(45, 20, 25)));
  scene.bodies.push_back(box("wall-y0", Vec3(20, -20, 0), Vec3(45, -15, 25)));
  scene.bodies.push_back(box("wall-y1", Vec3(20, 15, 0), Vec3(45, 20, 25)));
  scene.bodies.push_back(box("lid", Vec3(20, -20, 25), Vec3(45, 20, 28)));
  auto probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight", {{"offset", 1.0}, {"far", 10.0}}));
  const ProbeState s = state(Vec3::UnitZ(), Vec3::UnitZ());
  ApproachRequest req{&scene, probe->geometry(s), s, Vec3(32, 0, 1), Vec3::UnitZ()};
  // Its own limit ends the search (a planner that ignored it would never end: the goal is enclosed).
  const auto r = verifier(0.3)->verify(req, Termination{});
  EXPECT_TRUE(r.status == ApproachStatus::Timeout || r.status == ApproachStatus::NoPath) << toString(r.status);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_TRUE(r.path.empty());
  // So does the job's termination, under a limit of an hour: it is asked while the planner
  // searches, and the verifier says it was stopped. (No clock is read: the condition counts.)
  auto asked = std::make_shared<std::atomic<int>>(0);
  const Termination afterAFewChecks([asked] { return ++*asked > 200; });
  try {
    verifier(3600.0)->verify(req, afterAFewChecks);
    ADD_FAILURE() << "the verifier did not stop";
  } catch (const InterruptedError& e) {
    EXPECT_NE(std::string(e.what()).find("stopped while planning an approach"), std::string::npos) << e.what();
  }
  EXPECT_GT(asked->load(), 200);
}

TEST(OmplApproach, AGoalInCollisionIsInvalid) {
  const Scene scene = shelfScene();
  auto probe = head();
  // Vertical stylus under the shelf: the head would be inside it.
  const ProbeState s = state(Vec3::UnitZ(), Vec3::UnitZ());
  ApproachRequest req{&scene, probe->geometry(s), s, Vec3(0, 0, 1), Vec3::UnitZ()};
  const auto r = verifier()->verify(req, Termination{});
  EXPECT_EQ(r.status, ApproachStatus::InvalidGoal);
  EXPECT_NE(r.reason.find("collides"), std::string::npos) << r.reason;
}

// A closed mesh is a solid: a probe wholly inside one meets no triangle, and still collides
// (docs/design.md §2, Solids). The box here is a mesh (no primitive), checked through its BVH.
TEST(OmplApproach, AProbeWhollyInsideAClosedMeshCollides) {
  Scene scene;
  scene.bodies.push_back(box("block", Vec3(-100, -100, -100), Vec3(100, 100, 100)));
  ASSERT_EQ(scene.bodies[0].solid.kind, SolidPrimitive::Kind::None);
  const std::vector<ProbePrimitive> probe = {{ProbePrimitive::Shape::Sphere, "ball", Vec3::Zero(), Vec3::Zero(), 1.0},
                                             {ProbePrimitive::Shape::Capsule, "stylus", Vec3::Zero(), Vec3(0, 0, 10), 0.5}};
  const ProbeState s = state(Vec3::UnitZ(), Vec3::UnitZ());
  ApproachRequest req{&scene, probe, s, Vec3(0, 0, 0), Vec3::UnitZ()};
  const auto r = verifier()->verify(req, Termination{});
  EXPECT_EQ(r.status, ApproachStatus::InvalidGoal) << r.reason;
  EXPECT_NE(r.reason.find("collides at the probing pose"), std::string::npos) << r.reason;
  // The same probe outside the block, above it, is free there.
  req.point = Vec3(0, 0, 150);
  EXPECT_EQ(verifier()->verify(req, Termination{}).status, ApproachStatus::Verified);
  const auto listed = verifier()->obstacles(scene);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_NE(listed[0].model.find("solid"), std::string::npos) << listed[0].model;
}

// A wall thinner than the collision-check step between a transit's ends: sampling the straight
// move every `resolution` of the scene (0.3 mm here) would step over it; the checks advance by
// the assembly's clearance, so the move is found to collide and the path goes over the wall.
TEST(OmplApproach, AWallThinnerThanTheCheckStepIsNotPassedThrough) {
  Scene scene;
  scene.bodies.push_back(box("floor", Vec3(-60, -60, -10), Vec3(60, 60, 0)));
  const Box3 wall(Vec3(0.1, -30, 0), Vec3(0.12, 30, 12));
  scene.bodies.push_back(box("wall", wall.min(), wall.max()));
  // A thin stylus, 10 long, over a small ball.
  const std::vector<ProbePrimitive> probe = {{ProbePrimitive::Shape::Sphere, "ball", Vec3::Zero(), Vec3::Zero(), 0.01},
                                             {ProbePrimitive::Shape::Capsule, "stylus", Vec3::Zero(), Vec3(0, 0, 10), 0.001}};
  const ProbeState s = state(Vec3::UnitZ(), Vec3::UnitZ());
  ApproachRequest req{&scene, probe, s, Vec3(10, 0, 5), Vec3::UnitZ()};
  req.start = Vec3(-10, 0, 5);
  const auto r = verifier(5.0)->verify(req, Termination{});
  ASSERT_EQ(r.status, ApproachStatus::Verified) << r.reason;
  EXPECT_NE(r.planner, "direct");
  ASSERT_GT(r.path.size(), 2u);
  // Our own sweep, 5 µm apart: the stylus (a vertical segment) never enters the wall's box.
  for (std::size_t i = 0; i + 1 < r.path.size(); ++i) {
    const Vec3 a = r.path[i], b = r.path[i + 1];
    const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.005)));
    for (int k = 0; k <= n; ++k) {
      const Vec3 c = a + (b - a) * (static_cast<double>(k) / n);
      const bool inside = c.x() > wall.min().x() - 0.001 && c.x() < wall.max().x() + 0.001 && std::abs(c.y()) < 30.001 &&
                          c.z() - 0.01 < wall.max().z() + 0.001;
      EXPECT_FALSE(inside) << "the probe crosses the wall at " << c.transpose() << " (segment " << i << ")";
      if (inside) return;
    }
  }
}

TEST(OmplApproach, StopsWhenAsked) {
  const Scene scene = shelfScene();
  auto probe = head();
  const ProbeState s = state(Vec3::UnitX(), Vec3::UnitZ());
  ApproachRequest req{&scene, probe->geometry(s), s, Vec3(0, 0, 1), Vec3::UnitZ()};
  const Termination stop([] { return true; });
  EXPECT_THROW(verifier(5.0)->verify(req, stop), InterruptedError);
}

// The inspection job with approach verification: the T-slot floor is accessible from above but
// the Ø6 ball cannot pass the 4 mm gap; verification rejects those setups and the plan
// backtracks to the slot's open end. Without a verifier the probing moves' own check (straight
// up the ram from the approach point) rejects the same setup and the plan backtracks likewise.
TEST(ApproachInTheJob, TSlotFloorIsAccessibleButNotApproachableFromAbove) {
  TempDir dir;
  const json plain = runToReport(sourceDir() / "configs/examples/tslot.yaml", dir.path() / "plain");
  EXPECT_EQ(plain["cover"]["size"], 2);
  EXPECT_TRUE(plain["approach"].is_null());
  ASSERT_GT(plain["probing"]["rejected"].get<int>(), 0);
  for (const auto& x : plain["probing"]["rejections"]) EXPECT_EQ(x["feature"], "slot-floor");
  // Counted per feature, and the first few of each listed.
  ASSERT_EQ(plain["probing"]["by_feature"].size(), 1u);
  EXPECT_EQ(plain["probing"]["by_feature"][0]["feature"], "slot-floor");
  EXPECT_EQ(plain["probing"]["by_feature"][0]["rejected"], plain["probing"]["rejected"]);
  EXPECT_EQ(plain["probing"]["rejections"].size(),
            std::min(plain["probing"]["rejected"].get<std::size_t>(), plain["probing"]["listed_per_feature"].get<std::size_t>()));
  const json r = runToReport(sourceDir() / "configs/examples/tslot-approach.yaml", dir.path() / "verified");
  EXPECT_EQ(r["cover"]["size"], 2);
  EXPECT_TRUE(r["cover"]["optimal"].get<bool>());
  // The probing moves' check refuses the setup from above first; the verifier checks the rest.
  EXPECT_GT(r["approach"]["rejected"].get<int>() + r["probing"]["rejected"].get<int>(), 0);
  for (const auto& x : r["approach"]["rejections"]) EXPECT_EQ(x["feature"], "slot-floor");
  for (const auto& x : r["probing"]["rejections"]) EXPECT_EQ(x["feature"], "slot-floor");
  // Every body of the scene is checked, fixtures included, none left out.
  ASSERT_EQ(r["approach"]["obstacles"].size(), r["scene"]["bodies"].size());
  for (std::size_t i = 0; i < r["scene"]["bodies"].size(); ++i)
    EXPECT_EQ(r["approach"]["obstacles"][i]["body"], r["scene"]["bodies"][i]["name"]);
  // Every PIP carries a verified path, checked here by a sweep of the probe's own solids (the
  // probe the config chooses, every primitive of its geometry) through the config's own scene:
  // its boxes read from the file by the test (yaml-cpp, not the program's scene reader), the
  // fixture and the keep-out volume included, closed boxes as solids.
  const YAML::Node config = YAML::LoadFile((sourceDir() / "configs/examples/tslot-approach.yaml").string());
  const Scene scene = [&] {
    Scene s;
    for (const auto& body : config["scene"]["bodies"]) {
      Body b;
      b.name = body["name"].as<std::string>();
      const auto lo = body["box"]["min"].as<std::vector<double>>(), hi = body["box"]["max"].as<std::vector<double>>();
      b.mesh = TriangleMesh::box(Vec3(lo[0], lo[1], lo[2]), Vec3(hi[0], hi[1], hi[2]));
      s.bodies.push_back(std::move(b));
    }
    return s;
  }();
  ASSERT_EQ(scene.bodies.size(), 9u);
  EXPECT_EQ(scene.bodies.back().name, "clamp-clearance");
  const ReferenceCaster ref(scene);
  // Accessible, not approachable: the state the probing moves' check refused for the floor
  // fails OMPL's verification too (two checks that share no code agree).
  {
    auto probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight", {{"offset", 3.0}}));
    const auto& refused = plain["probing"]["rejections"][0]["setup_direction"];
    const Vec3 d(refused[0], refused[1], refused[2]);
    const ProbeState s = state(d, d);
    ApproachRequest req{&scene, probe->geometry(s), s, Vec3(0, 0, 3), Vec3::UnitZ()};
    const auto out = verifier(0.5)->verify(req, Termination{});
    EXPECT_NE(out.status, ApproachStatus::Verified) << "the floor was approachable from the plain plan's setup";
  }
  // The probe as the config gives it: its ball (the offset) and stylus as the plugin models them.
  ASSERT_EQ(config["probe"]["plugin"].as<std::string>(), "straight");
  ParamValues probeParams = params("probe", "straight");
  for (const auto& kv : config["probe"]["params"]) probeParams.set(kv.first.as<std::string>(), kv.second.as<double>());
  auto configProbe = host().create<ProbeModel>("probe", "straight", probeParams);
  const double contact = config["approach"]["params"]["contact_tolerance"] ? config["approach"]["params"]["contact_tolerance"].as<double>() : 0.05;
  ASSERT_EQ(r["pips"].size(), 2u);
  for (const auto& pip : r["pips"]) {
    const auto& a = pip["approach"];
    ASSERT_EQ(a["status"], "verified") << a.dump();
    const Vec3 v(pip["tip_direction"][0], pip["tip_direction"][1], pip["tip_direction"][2]);
    std::vector<Vec3> path;
    for (const auto& p : a["path"]) path.emplace_back(p[0], p[1], p[2]);
    ASSERT_GE(path.size(), 3u);
    const Vec3 goal(pip["points"][0][0], pip["points"][0][1], pip["points"][0][2]);
    EXPECT_LT((path.back() - goal).norm(), 1e-9);
    ASSERT_EQ(a["retract"].size(), 2u);
    EXPECT_LT((Vec3(a["retract"][0][0], a["retract"][0][1], a["retract"][0][2]) - goal).norm(), 1e-9);
    const auto primitives = configProbe->geometry(state(v, v));
    ASSERT_FALSE(primitives.empty());
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      // The approach move onto the surface (the last segment) may overlap it by the documented
      // share of the ball radius (contact_tolerance); nothing else may touch anything.
      const bool last = i + 2 == path.size();
      const int n = std::max(2, static_cast<int>(std::ceil((path[i + 1] - path[i]).norm() / 0.1)));
      for (int k = 0; k <= n; ++k) {
        const Vec3 c = path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n);
        for (const auto& prim : primitives) {
          // The straight probe's solids lie on its axis (tip centre at the origin, +z to the ram).
          ASSERT_LT(prim.from.head<2>().norm() + prim.to.head<2>().norm(), 1e-12) << prim.part;
          if (prim.shape == ProbePrimitive::Shape::Sphere) {
            const double radius = prim.part == "ball" && last ? prim.radius * (1 - contact - 1e-3) : prim.radius;
            EXPECT_FALSE(ref.tubeBlocked(c + prim.from.z() * v, v, 0.0, 1e-9, radius)) << pip["feature"] << " " << prim.part << " at " << c.transpose();
          } else {
            const double t0 = std::max(prim.from.z(), 0.0), t1 = std::min(prim.to.z(), 4 * scene.bounds().diagonal().norm());
            EXPECT_FALSE(prim.radius > 0 ? ref.tubeBlocked(c, v, t0, t1, prim.radius) : ref.segmentBlocked(c, v, t0, t1))
                << pip["feature"] << " " << prim.part << " at " << c.transpose();
          }
        }
      }
    }
  }
}


// `vantage bench` with a `planners` list: the T-slot job's verifications repeated by each
// planner, written in OMPL's benchmark-log format. The log is read back here line by line
// against the format (counts, properties, one value per property per run, '.' closing each
// planner), and it must agree with the JSON summary and with the job's own report.
TEST(ApproachBench, EveryVerificationByEveryPlannerInOmplsLogFormat) {
  TempDir dir;
  std::string text = readText(sourceDir() / "configs/examples/tslot-approach.yaml");
  text += "bench: {planners: [RRTConnect, EST], runs: 2, time_limit_s: 0.3}\n";
  const auto file = dir.write("tslot-bench.yaml", text);
  app::RunOptions opt;
  opt.outputOverride = dir.path() / "out";
  PluginHost h;
  const auto result = app::runBench(file, h, NullProgress::instance(), opt);
  const json summary = readJson(result.report);
  const json job = readJson(summary["job_report"].get<std::string>());
  const std::size_t verifications = summary["verifications"];
  EXPECT_EQ(verifications, job["approach"]["calls"].get<std::size_t>());
  ASSERT_EQ(summary["results"].size(), 3u);

  std::istringstream log(readText(dir.path() / "out/approach-bench.log"));
  std::string line;
  auto next = [&] {
    EXPECT_TRUE(static_cast<bool>(std::getline(log, line))) << "the log ends early";
    return line;
  };
  auto count = [&](const std::string& suffix) {
    next();
    EXPECT_GE(line.size(), suffix.size());
    EXPECT_EQ(line.substr(line.size() - std::min(line.size(), suffix.size())), suffix) << line;
    return std::stoul(line);
  };
  EXPECT_EQ(next().rfind("Vantage version ", 0), 0u) << line;
  EXPECT_EQ(next().rfind("Experiment ", 0), 0u) << line;
  const auto props = count(" experiment properties");
  for (std::size_t i = 0; i < props; ++i) EXPECT_NE(next().find(" INTEGER = "), std::string::npos) << line;
  EXPECT_EQ(next().rfind("Running on ", 0), 0u) << line;
  EXPECT_EQ(next().rfind("Starting at ", 0), 0u) << line;
  for (int block = 0; block < 2; ++block) {
    EXPECT_EQ(next(), "<<<|");
    while (next() != "|>>>" && log) {}
  }
  EXPECT_EQ(count(" is the random seed"), 1u);
  EXPECT_NE(next().find(" seconds per run"), std::string::npos);
  EXPECT_NE(next().find(" MB per run"), std::string::npos);
  EXPECT_EQ(count(" runs per planner"), 2u);
  EXPECT_NE(next().find(" seconds spent to collect the data"), std::string::npos);
  EXPECT_EQ(count(" enum type"), 1u);
  EXPECT_EQ(next(), "status|verified|invalid-goal|invalid-start|no-path|timeout");
  ASSERT_EQ(count(" planners"), 3u);
  for (std::size_t p = 0; p < 3; ++p) {
    const std::string name = next();
    EXPECT_EQ(name, summary["results"][p]["name"]);
    const auto common = count(" common properties");
    for (std::size_t i = 0; i < common; ++i) EXPECT_NE(next().find(" = "), std::string::npos);
    const auto nprops = count(" properties for each run");
    std::vector<std::string> names;
    for (std::size_t i = 0; i < nprops; ++i) names.push_back(next());
    const auto solvedAt = std::find(names.begin(), names.end(), "solved BOOLEAN") - names.begin();
    const auto statusAt = std::find(names.begin(), names.end(), "status ENUM") - names.begin();
    const auto timeAt = std::find(names.begin(), names.end(), "time REAL") - names.begin();
    ASSERT_LT(static_cast<std::size_t>(std::max({solvedAt, statusAt, timeAt})), names.size());
    const auto runs = count(" runs");
    EXPECT_EQ(runs, p == 0 ? verifications : 2 * verifications) << name;
    std::size_t solved = 0;
    double seconds = 0;
    for (std::size_t r = 0; r < runs; ++r) {
      std::vector<std::string> values;
      std::string rest = next();
      for (std::size_t pos; (pos = rest.find("; ")) != std::string::npos; rest.erase(0, pos + 2))
        values.push_back(rest.substr(0, pos));
      ASSERT_EQ(values.size(), nprops) << line;
      EXPECT_TRUE(rest.empty()) << "after the last '; ': " << rest;
      const bool ok = values[static_cast<std::size_t>(solvedAt)] == "1";
      EXPECT_EQ(ok, values[static_cast<std::size_t>(statusAt)] == "0") << "solved and status disagree: " << line;
      solved += ok;
      seconds += std::stod(values[static_cast<std::size_t>(timeAt)]);
    }
    EXPECT_EQ(next(), ".");
    EXPECT_EQ(solved, summary["results"][p]["solved"].get<std::size_t>());
    EXPECT_NEAR(seconds / (p == 0 ? 1 : 2), summary["results"][p]["plan_seconds"].get<double>(), 1e-3);
  }
  EXPECT_FALSE(static_cast<bool>(std::getline(log, line))) << "trailing text: " << line;
}

TEST(ApproachBench, BadSectionsAreConfigErrors) {
  TempDir dir;
  const std::string base = readText(sourceDir() / "configs/examples/tslot-approach.yaml");
  auto expectError = [&](const std::string& text, const std::string& what) {
    const auto file = dir.write("bad.yaml", text);
    PluginHost h;
    try {
      app::runBench(file, h, NullProgress::instance(), app::RunOptions{});
      ADD_FAILURE() << "no error for " << what;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectError(base + "bench: {planners: [RRTConect]}\n", "RRTConect");
  expectError(base + "bench: {planners: []}\n", "at least one planner");
  expectError(base + "bench: {planners: [RRT], runz: 2}\n", "runz");
  std::string noApproach = base;
  noApproach.erase(noApproach.find("approach:      {plugin"), noApproach.find('\n', noApproach.find("approach:      {plugin")) -
                                                               noApproach.find("approach:      {plugin") + 1);
  expectError(noApproach + "bench: {planners: [RRT]}\n", "add an approach section");
}

}  // namespace
}  // namespace vantage::test

// Approach verification (`ompl-approach`): every returned path is checked by a sweep of our own —
// the probe assembly at dense samples of each segment keeps clear of the scene (reference caster
// distances) — and an impossible goal ends with a clear outcome within the time limit.
#include <chrono>
#include <cmath>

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
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = verifier(0.3)->verify(req, Termination{});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(r.status == ApproachStatus::Timeout || r.status == ApproachStatus::NoPath) << toString(r.status);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_TRUE(r.path.empty());
  EXPECT_LT(seconds, 0.3 + 1.5) << "the time limit was not respected";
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
// backtracks to the slot's open end. Without verification the plan has one setup.
TEST(ApproachInTheJob, TSlotFloorIsAccessibleButNotApproachableFromAbove) {
  TempDir dir;
  const json plain = runToReport(sourceDir() / "configs/examples/tslot.yaml", dir.path() / "plain");
  EXPECT_EQ(plain["cover"]["size"], 1);
  EXPECT_TRUE(plain["approach"].is_null());
  const json r = runToReport(sourceDir() / "configs/examples/tslot-approach.yaml", dir.path() / "verified");
  EXPECT_EQ(r["cover"]["size"], 2);
  EXPECT_TRUE(r["cover"]["optimal"].get<bool>());
  EXPECT_GT(r["approach"]["rejected"].get<int>(), 0);
  for (const auto& x : r["approach"]["rejections"]) EXPECT_EQ(x["feature"], "slot-floor");
  // Every PIP carries a verified path, checked here by a sweep of the ball and the stylus line.
  const Scene scene = [] {
    Scene s;
    auto add = [&](const char* n, Vec3 lo, Vec3 hi) {
      Body b;
      b.name = n;
      b.mesh = TriangleMesh::box(lo, hi);
      s.bodies.push_back(std::move(b));
    };
    add("base", {-40, -50, -20}, {40, 50, 0});
    add("wall-left", {-40, -50, 0}, {-6, 50, 10});
    add("wall-right", {6, -50, 0}, {40, 50, 10});
    add("lip-left", {-40, -50, 10}, {-2, 50, 14});
    add("lip-right", {2, -50, 10}, {40, 50, 14});
    add("end-closed", {-40, -52, 0}, {40, -50, 14});
    add("end-open", {-40, 50, 10}, {40, 52, 14});
    add("clamp", {-40, 30, 14}, {-10, 34, 40});
    return s;
  }();
  const ReferenceCaster ref(scene);
  // Accessible, not approachable: the plain plan's state for the floor fails verification.
  {
    auto probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight", {{"offset", 3.0}}));
    const auto& pip = plain["pips"][0]["feature"] == "slot-floor" ? plain["pips"][0] : plain["pips"][1];
    const ProbeState s = state(Vec3(pip["setup_direction"][0], pip["setup_direction"][1], pip["setup_direction"][2]),
                               Vec3(pip["setup_direction"][0], pip["setup_direction"][1], pip["setup_direction"][2]));
    ApproachRequest req{&scene, probe->geometry(s), s, Vec3(pip["points"][0][0], pip["points"][0][1], pip["points"][0][2]),
                        Vec3::UnitZ()};
    const auto out = verifier(0.5)->verify(req, Termination{});
    EXPECT_NE(out.status, ApproachStatus::Verified) << "the floor was approachable from the plain plan's setup";
  }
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
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const bool last = i + 2 == path.size();
      const int n = std::max(2, static_cast<int>(std::ceil((path[i + 1] - path[i]).norm() / 0.1)));
      for (int k = 0; k <= n; ++k) {
        const Vec3 c = path[i] + (path[i + 1] - path[i]) * (static_cast<double>(k) / n);
        EXPECT_FALSE(ref.tubeHits(c, v, 0.0, 1e-9, last ? 3.0 * (1 - 0.05 - 1e-3) : 3.0)) << pip["feature"] << " ball at " << c.transpose();
        EXPECT_FALSE(ref.segmentHits(c, v, 0.0, 1000.0)) << pip["feature"] << " stylus at " << c.transpose();
      }
    }
  }
}

}  // namespace
}  // namespace vantage::test

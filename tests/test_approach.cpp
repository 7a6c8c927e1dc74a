// Approach verification (`ompl-approach`): every returned path is checked by a sweep of our own —
// the probe assembly at dense samples of each segment keeps clear of the scene (reference caster
// distances) — and an impossible goal ends with a clear outcome within the time limit.
#include <chrono>
#include <cmath>

#include <gtest/gtest.h>

#include "support/Fixtures.h"
#include "support/Reference.h"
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
      const double ballR = last ? ball * (1 - 2e-3) : ball;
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

}  // namespace
}  // namespace vantage::test

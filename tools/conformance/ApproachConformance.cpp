// The approach suite: on the kit's cell (a plate, a wall standing on it, a bridge over it), an
// approach verifier lists every body it checks, verifies a free approach with a path that ends at
// the probing point and a retract that leaves the surface, and every path it calls verified is
// clear by the kit's own sweep (ball, stylus and head at dense samples of every segment, by
// distance to the cell's triangles, and never inside a body); a goal where the probe collides,
// or inside a solid, is not verified; a stop ends a planning call; a non-finite goal is refused;
// a transit (a request with a start) runs from its start to its point past the wall, clear,
// with no retract, and a colliding start is refused.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>

#include "Kit.h"
#include "support/Reference.h"
#include "vantage/Approach.h"
#include "vantage/Error.h"

namespace vantage::kit {
namespace {

// The probe assembly, in the probe frame (the tip direction along +z): a ball of radius 1, a
// stylus of radius 0.5 up to 30, a head of radius 4 from there to 120. Every primitive lies on
// the axis, so any frame that takes +z to the tip direction places it the same way.
constexpr double kBall = 1.0, kStylus = 0.5, kStylusEnd = 30.0, kHead = 4.0, kHeadEnd = 120.0;

std::vector<ProbePrimitive> assembly() {
  return {{ProbePrimitive::Shape::Sphere, "ball", Vec3::Zero(), Vec3::Zero(), kBall},
          {ProbePrimitive::Shape::Capsule, "stylus", Vec3(0, 0, kBall), Vec3(0, 0, kStylusEnd), kStylus},
          {ProbePrimitive::Shape::Capsule, "head", Vec3(0, 0, kStylusEnd), Vec3(0, 0, kHeadEnd), kHead}};
}

ProbeState along(const Vec3& tip) {
  ProbeState s;
  s.tipDirection = s.setupDirection = tip.normalized();
  return s;
}

class ApproachConformance : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<ApproachVerifier> verifier() { return make<ApproachVerifier>("approach", GetParam()); }

  ApproachRequest request(const Vec3& point, const Vec3& tip, const Vec3& normal = Vec3::UnitZ()) const {
    return ApproachRequest{&scene_, assembly(), along(tip), point, normal};
  }

  /// Whether the assembly with its ball centre at c, along `tip`, meets the cell (the ball may
  /// sink `ballSlack` into a surface, as it touches the part at the probing point).
  bool collides(const Vec3& c, const Vec3& tip, double ballSlack = 0.0) const {
    const Vec3 d = tip.normalized();
    return reference_.tubeHits(c, d, 0.0, 1e-9, kBall - ballSlack) || reference_.tubeHits(c, d, kBall, kStylusEnd, kStylus) ||
           reference_.tubeHits(c, d, kStylusEnd, kHeadEnd, kHead) || reference_.insideSolid(c) ||
           reference_.insideSolid(c + kStylusEnd * d);
  }

  /// The kit's sweep of a verified result: every sample of every path and retract segment clear
  /// (the ball may touch within 5% of its radius at the probing point), the path ending at the
  /// point, the retract starting there and leaving the surface, the stated length the path's.
  void expectClear(const ApproachResult& r, const ApproachRequest& q, const std::string& what) const {
    ASSERT_EQ(r.status, ApproachStatus::Verified) << what << ": " << r.reason;
    ASSERT_GE(r.path.size(), 2u) << what << ": a verified approach has a path from a start to the point";
    EXPECT_LT((r.path.back() - q.point).norm(), 1e-6) << what << ": the path does not end at the probing point";
    double length = 0;
    auto sweep = [&](const std::vector<Vec3>& points, bool endsAtPoint, const char* which) {
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        const Vec3 a = points[i], b = points[i + 1];
        const int n = std::max(2, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
        for (int k = 0; k <= n; ++k) {
          const double t = static_cast<double>(k) / n;
          const Vec3 c = a + (b - a) * t;
          const bool nearPoint = (c - q.point).norm() <= 0.1 * kBall + 1e-9;
          ASSERT_FALSE(collides(c, q.state.tipDirection, nearPoint ? 0.05 * kBall + 1e-3 : 1e-6))
              << what << ": the probe collides at " << c.transpose() << " (" << which << " segment " << i << ")";
        }
        if (endsAtPoint) length += (b - a).norm();
      }
    };
    sweep(r.path, true, "path");
    EXPECT_NEAR(r.length, length, 1e-6 * (1 + length)) << what << ": the stated length is not the path's";
    if (!r.retract.empty()) {
      EXPECT_LT((r.retract.front() - q.point).norm(), 1e-6) << what << ": the retract does not start at the point";
      EXPECT_GT((r.retract.back() - q.point).dot(q.normal), 0.0) << what << ": the retract does not leave the surface";
      sweep(r.retract, false, "retract");
    }
  }

  const Scene scene_ = cell();
  const test::ReferenceCaster reference_{scene_};
};

TEST_P(ApproachConformance, ListsEveryBodyItChecks) {
  const auto listed = verifier()->obstacles(scene_);
  ASSERT_EQ(listed.size(), scene_.bodies.size()) << "every body is checked: none may be left out";
  for (const auto& body : scene_.bodies) {
    const auto n = std::count_if(listed.begin(), listed.end(), [&](const ApproachObstacle& o) { return o.body == body.name; });
    EXPECT_EQ(n, 1) << "body '" << body.name << "' is listed " << n << " times";
  }
  for (const auto& o : listed) EXPECT_FALSE(o.model.empty()) << o.body << ": no model named";
}

TEST_P(ApproachConformance, AFreeApproachIsVerifiedAndClear) {
  // Straight down onto the plate, far from the wall and the bridge.
  const ApproachRequest q = request(Vec3(35, 0, kBall), Vec3::UnitZ());
  ASSERT_FALSE(collides(q.point, Vec3::UnitZ(), 0.05 * kBall)) << "the kit's own goal";
  const ApproachResult r = verifier()->verify(q, Termination{});
  expectClear(r, q, "onto the plate at (35, 0)");
  EXPECT_FALSE(r.retract.empty()) << "a verified approach says how the probe backs off the surface";
}

TEST_P(ApproachConformance, EveryVerifiedPathIsClearAndNoCollidingGoalIsVerified) {
  // Goals over the plate: beside the wall, under and beside the bridge, and tilted probes. Where
  // the probe collides at the goal itself (the kit's reference says so), nothing may be verified.
  int verified = 0, colliding = 0;
  for (const double x : {-40.0, -20.0, 0.0, 7.0, 30.0})
    for (const double y : {-30.0, 0.0, 30.0})
      for (const Vec3& tip : {Vec3(0, 0, 1), Vec3(-1, 0, 1), Vec3(0, 1, 2)}) {
        const ApproachRequest q = request(Vec3(x, y, kBall), tip);
        const std::string what = "goal (" + std::to_string(x) + ", " + std::to_string(y) + ") along (" +
                                 std::to_string(tip.x()) + ", " + std::to_string(tip.y()) + ", " + std::to_string(tip.z()) + ")";
        const ApproachResult r = verifier()->verify(q, Termination{});
        if (collides(q.point, tip, 0.05 * kBall + 1e-3)) {
          ++colliding;
          EXPECT_NE(r.status, ApproachStatus::Verified) << what << ": the probe collides there, yet verified";
          continue;
        }
        if (r.status == ApproachStatus::Verified) {
          ++verified;
          expectClear(r, q, what);
        }
      }
  EXPECT_GT(verified, 0) << "no goal of the cell was verified";
  EXPECT_GT(colliding, 0) << "the kit's goals should include colliding ones";
}

TEST_P(ApproachConformance, ATransitRunsFromItsStartToItsPointPastTheWall) {
  // The vertical probe 5 mm over the plate, from west of the wall to east of it: the straight
  // move would take the stylus through the wall, so the path goes over or round it (clear by
  // the kit's sweep).
  ApproachRequest q = request(Vec3(30, 0, kBall + 5), Vec3::UnitZ());
  q.start = Vec3(0, 0, kBall + 5);
  ASSERT_FALSE(collides(*q.start, Vec3::UnitZ()) || collides(q.point, Vec3::UnitZ())) << "the kit's own ends";
  ASSERT_TRUE(collides(Vec3(11, 0, kBall + 5), Vec3::UnitZ())) << "the straight move meets the wall";
  const ApproachResult r = verifier()->verify(q, Termination{});
  expectClear(r, q, "a transit over the wall");
  ASSERT_FALSE(r.path.empty());
  EXPECT_LT((r.path.front() - *q.start).norm(), 1e-6) << "the transit does not start at the request's start";
  EXPECT_TRUE(r.retract.empty()) << "a transit has no retract";
  EXPECT_GE(r.path.size(), 3u) << "the straight move meets the wall: the path goes over or round it";
  // A start where the probe collides (the ball in the wall) is refused as such.
  q.start = Vec3(11, 0, kBall + 5);
  EXPECT_EQ(verifier()->verify(q, Termination{}).status, ApproachStatus::InvalidStart);
}

TEST_P(ApproachConformance, AGoalInsideASolidIsInvalid) {
  // The ball inside the plate, the whole probe inside the wall: the triangles are far from the
  // ball, but the bodies are closed, so they are solids.
  for (const auto& [point, tip] : {std::pair{Vec3(0, 0, -5), Vec3(0, 1, 0)}, std::pair{Vec3(11, 0, 10), Vec3(0, 0, -1)}}) {
    const ApproachResult r = verifier()->verify(request(point, tip), Termination{});
    EXPECT_EQ(r.status, ApproachStatus::InvalidGoal) << "ball at " << point.transpose() << ": " << toString(r.status) << ", " << r.reason;
  }
}

TEST_P(ApproachConformance, AStopEndsAPlanningCall) {
  // A bent probe (ball and stylus, the tip 17 degrees up from -x, the ram along +z) with its
  // ball under the bridge: free at the goal and a few millimetres up the normal, but coming down
  // from above along the ram the stylus meets the bridge, so an answer needs planning. A stop
  // already requested ends the call, with InterruptedError or a result not verified, and the
  // verifier asked for it (no clock read: the condition counts its calls).
  ApproachRequest q = request(Vec3(-20, 0, kBall), Vec3(-1, 0, 0.3));
  q.probe.resize(2);  // no head: the ball and the stylus, on the tip's axis
  q.state.setupDirection = Vec3::UnitZ();
  const Vec3 tip = q.state.tipDirection;
  ASSERT_FALSE(reference_.tubeHits(q.point, tip, kBall, kStylusEnd, kStylus)) << "the kit's own goal";
  ASSERT_TRUE(reference_.tubeHits(q.point + 16 * Vec3::UnitZ(), tip, kBall, kStylusEnd, kStylus)) << "the kit's own goal";
  auto asked = std::make_shared<std::atomic<int>>(0);
  try {
    const ApproachResult r = verifier()->verify(q, Termination([asked] {
      ++*asked;
      return true;
    }));
    EXPECT_NE(r.status, ApproachStatus::Verified) << "verified although stopped before it began";
  } catch (const InterruptedError&) {
  }
  EXPECT_GE(asked->load(), 1) << "the verifier never asked its termination condition";
}

TEST_P(ApproachConformance, ANonFiniteGoalIsRefused) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const ApproachRequest& q : {request(Vec3(nan, 0, 1), Vec3::UnitZ()), request(Vec3(0, 0, 1), Vec3::UnitZ(), Vec3(0, nan, 1))}) {
    try {
      const ApproachResult r = verifier()->verify(q, Termination{});
      EXPECT_NE(r.status, ApproachStatus::Verified) << "a NaN goal was verified";
    } catch (const Error&) {
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Plugin, ApproachConformance, ::testing::ValuesIn(subjects("approach")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ApproachConformance);

}  // namespace
}  // namespace vantage::kit

// Setups a fixture can hold and points a CMM can probe (vantage/planning/Setups.h), on the
// planning library alone: resting poses of simple solids against hand-computed ones, the table
// and probing-angle rules (features they leave unmeasurable named with why, the rest planned),
// no face on the table measured, and every point's moves along its normal and up the ram.
#include <gtest/gtest.h>

#include <algorithm>

#include "support/Fixtures.h"
#include "support/Reference.h"
#include "vantage/Primitives.h"
#include "vantage/planning/Clearance.h"
#include "vantage/planning/Inspection.h"
#include "vantage/planning/Setups.h"
#include "vantage/planning/Steps.h"

using namespace vantage;
using namespace vantage::test;
namespace planning = vantage::planning;

namespace {

Scene boxScene(const Vec3& lo, const Vec3& hi) {
  Scene s;
  s.bodies.push_back(boxBody("part", BodyRole::Workpiece, lo, hi));
  return s;
}

/// A prism over the triangle (0, 0), (10, 0), (-20, 1), from z = 0 to 5: its centroid (-10/3, 1/3)
/// lies outside the edge from (0, 0) to (10, 0), so it cannot stand on the face y = 0.
Scene obtusePrism() {
  Body b;
  b.name = "prism";
  b.role = BodyRole::Workpiece;
  const std::vector<Vec3> v = {{0, 0, 0}, {10, 0, 0}, {-20, 1, 0}, {0, 0, 5}, {10, 0, 5}, {-20, 1, 5}};
  b.mesh.vertices = v;
  // Outward: the bottom cap seen from below, the top from above, the sides from outside.
  b.mesh.triangles = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3}, {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  b.mesh.faceIds = {0, 1, 2, 2, 3, 3, 4, 4};
  Scene s;
  s.bodies.push_back(std::move(b));
  return s;
}

const planning::RestingPose* poseUp(const std::vector<planning::RestingPose>& poses, const Vec3& up) {
  for (const auto& p : poses)
    if ((p.up - up.normalized()).norm() < 1e-9) return &p;
  return nullptr;
}

planning::InspectionProblem problemFor(const Scene& scene, std::vector<Feature> features, double offset = 0.0) {
  planning::InspectionProblem p;
  p.scene = std::make_shared<const Scene>(scene);
  p.features = std::move(features);
  p.probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight", {{"offset", offset}}));
  p.backend = host().create<AccessibilityBackend>("accessibility", "raster",
                                                  params("accessibility", "raster", {{"resolution", std::int64_t{16}}}));
  p.cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  p.solver = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  p.findBlockers = false;
  return p;
}

Feature faceFeature(const Scene& scene, const std::string& name, int face, int samples = 4) {
  Feature f;
  f.name = name;
  f.body = scene.bodies.front().name;
  f.face = face;
  FaceSamplingOptions o;
  o.samples = samples;
  o.inset = 0.05;
  f.points = sampleFace(scene.bodies.front().mesh, face, o);
  return f;
}

}  // namespace

TEST(RestingPoses, ABoxRestsOnEachOfItsSixFacesWithItsCentreOverTheMiddle) {
  const Scene s = boxScene(Vec3(0, 0, 0), Vec3(10, 20, 30));
  EXPECT_LT((planning::centreOfMass(s) - Vec3(5, 10, 15)).norm(), 1e-9);
  const auto poses = planning::restingPoses(s, 1.0);
  ASSERT_EQ(poses.size(), 6u);
  // Hand-computed: the support face's area and the centre's distance to its nearest edge.
  const struct {
    Vec3 up;
    double area, margin;
  } expected[] = {{Vec3::UnitZ(), 200, 5},  {-Vec3::UnitZ(), 200, 5}, {Vec3::UnitY(), 300, 5},
                  {-Vec3::UnitY(), 300, 5}, {Vec3::UnitX(), 600, 10}, {-Vec3::UnitX(), 600, 10}};
  for (const auto& e : expected) {
    const auto* p = poseUp(poses, e.up);
    ASSERT_NE(p, nullptr) << e.up.transpose();
    EXPECT_EQ(p->up, e.up) << "an axis pose is the axis exactly";
    EXPECT_NEAR(p->area, e.area, 1e-9);
    EXPECT_NEAR(p->comMargin, e.margin, 1e-9);
    EXPECT_TRUE(p->stable);
    EXPECT_EQ(p->support.size(), 4u);
  }
  // Largest margin first.
  EXPECT_NEAR(poses.front().comMargin, 10, 1e-9);
}

TEST(RestingPoses, APrismDoesNotStandOnAFaceItsCentreOfMassOverhangs) {
  const Scene s = obtusePrism();
  EXPECT_LT((planning::centreOfMass(s) - Vec3(-10.0 / 3, 1.0 / 3, 2.5)).norm(), 1e-9);
  const auto poses = planning::restingPoses(s, 0.05);
  ASSERT_EQ(poses.size(), 5u);
  // On y = 0 (up +y): the centre projects to x = -10/3, outside the edge [0, 10].
  const auto* overhang = poseUp(poses, Vec3::UnitY());
  ASSERT_NE(overhang, nullptr);
  EXPECT_NEAR(overhang->comMargin, -10.0 / 3, 1e-9);
  EXPECT_FALSE(overhang->stable);
  // On a cap: the centroid of a triangle lies a third of each altitude from its side; the
  // nearest side is the long one, whose altitude from (0, 0) is 10 / sqrt(901).
  for (const Vec3& up : std::vector<Vec3>{Vec3::UnitZ(), -Vec3::UnitZ()}) {
    const auto* cap = poseUp(poses, up);
    ASSERT_NE(cap, nullptr);
    EXPECT_NEAR(cap->comMargin, 10 / std::sqrt(901.0) / 3, 1e-9);
    EXPECT_TRUE(cap->stable);
  }
  // On the two other sides: the centre over the middle of the edge, 2.5 from the caps.
  std::size_t stable = 0;
  for (const auto& p : poses) stable += p.stable;
  EXPECT_EQ(stable, 4u);
  for (const auto& p : poses) {
    if (std::abs(p.up.z()) < 1e-9 && p.up != Vec3::UnitY()) {
      EXPECT_NEAR(p.comMargin, 2.5, 1e-9);
    }
  }
  // A larger margin leaves the caps out as well; setupDirections gives the stable ones only.
  planning::SetupOptions o;
  o.margin = 1.0;
  const auto d = planning::setupDirections(s, o);
  EXPECT_EQ(d.directions.size(), 2u);
  EXPECT_EQ(d.poses.size(), 5u);
  o.margin = 3.0;
  EXPECT_THROW(planning::setupDirections(s, o), planning::ProblemError);
}

TEST(RestingPoses, AnOpenBodyHasNoCentreOfMass) {
  Scene s = boxScene(Vec3(0, 0, 0), Vec3(1, 1, 1));
  s.bodies.front().diagnostics.openEdges = 4;
  try {
    planning::restingPoses(s, 0.0);
    FAIL() << "no error";
  } catch (const planning::ProblemError& e) {
    EXPECT_EQ(e.part(), "setups");
    EXPECT_NE(std::string(e.what()).find("'part' is not closed"), std::string::npos) << e.what();
  }
}

// No plan measures a face that rests on the table: a box's six faces, stable setups; each
// face is measured in a setup in which all its points lie above the table.
TEST(SetupRules, NoPlanMeasuresAFaceOnTheTable) {
  const Scene s = boxScene(Vec3(-20, -15, 0), Vec3(20, 15, 10));
  std::vector<Feature> faces;
  for (int f = 0; f < 6; ++f) faces.push_back(faceFeature(s, "face" + std::to_string(f), f));
  const auto plan = planning::planInspection(problemFor(s, faces, 1.0));
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete);
  EXPECT_EQ(plan.plan.pips.size(), 6u);
  EXPECT_TRUE(plan.plan.unmeasurable.empty());
  EXPECT_EQ(plan.plan.candidates.kind, "stable");
  for (const auto& pip : plan.plan.pips) {
    const Vec3 up = pip.setupDirection;
    double table = 1e30;
    for (const auto& v : s.bodies.front().mesh.vertices) table = std::min(table, v.dot(up));
    for (const auto& p : faces[pip.feature].points) EXPECT_GT(p.position.dot(up), table + 1e-6) << faces[pip.feature].name;
  }
}

// A thin plate's side faces lie within the ball's reach of the table in both its stable poses:
// they are named unmeasurable with the table as the reason, the top and bottom still planned;
// without the table they are measured.
TEST(SetupRules, FacesTheBallCannotReachAboveTheTableAreNamedAndTheRestPlanned) {
  const Scene s = boxScene(Vec3(-20, -20, 0), Vec3(20, 20, 2));
  std::vector<Feature> faces = {faceFeature(s, "side", 1), faceFeature(s, "top", 5), faceFeature(s, "bottom", 4)};
  planning::InspectionProblem p = problemFor(s, faces, 3.0);
  p.setups.margin = 1.5;  // only the two flat poses are stable
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.unmeasurable.size(), 1u);
  EXPECT_EQ(plan.plan.unmeasurable[0].feature, 0u);
  EXPECT_NE(plan.plan.unmeasurable[0].reason.find("below the table top"), std::string::npos) << plan.plan.unmeasurable[0].reason;
  EXPECT_EQ(plan.plan.pips.size(), 2u);
  EXPECT_EQ(plan.plan.cover.size, 2u);
  p.machine.table = false;
  const auto free = planning::planInspection(p);
  EXPECT_TRUE(free.plan.unmeasurable.empty());
  EXPECT_EQ(free.plan.pips.size(), 3u);
}

// The stylus at 60° to a face's normal: refused under max_probe_angle_deg 45, planned under 90
// with its probing angle reported.
TEST(SetupRules, TheProbingAngleIsLimitedAndReported) {
  const Scene s = boxScene(Vec3(-20, -20, -10), Vec3(20, 20, 0));
  const Vec3 tilted(std::sin(M_PI / 3), 0, std::cos(M_PI / 3));
  planning::InspectionProblem p = problemFor(s, {faceFeature(s, "top", 5)});
  p.setups.from = planning::SetupSource::List;
  p.setups.directions = {tilted};
  p.setups.maxProbeAngleDeg = 45;
  auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.unmeasurable.size(), 1u);
  EXPECT_NE(plan.plan.unmeasurable[0].reason.find("max_probe_angle_deg"), std::string::npos) << plan.plan.unmeasurable[0].reason;
  EXPECT_TRUE(plan.plan.pips.empty());
  p.setups.maxProbeAngleDeg = 90;
  plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.pips.size(), 1u);
  EXPECT_NEAR(plan.plan.pips[0].probeAngleDeg, 60.0, 1e-9);
  EXPECT_LT((plan.plan.pips[0].setupDirection - tilted).norm(), 1e-12) << "the listed direction exactly";
}

// Every point is probed along its normal: the nominal on the surface, the ball a radius out,
// the approach point 5 out along the normal and the clearance point up the ram above the part.
TEST(ProbingMoves, PointsAreProbedAlongTheirNormalsAndLeaveUpTheRam) {
  const Scene s = boxScene(Vec3(-20, -20, -10), Vec3(20, 20, 0));
  std::vector<Feature> faces = {faceFeature(s, "top", 5), faceFeature(s, "side", 1)};
  const auto plan = planning::planInspection(problemFor(s, faces, 2.0));
  ASSERT_EQ(plan.plan.pips.size(), 2u);
  for (const auto& pip : plan.plan.pips) {
    const Feature& f = faces[pip.feature];
    ASSERT_EQ(pip.probing.size(), f.points.size());
    for (std::size_t i = 0; i < f.points.size(); ++i) {
      const auto& m = pip.probing[i];
      ASSERT_TRUE(m.normal);
      EXPECT_LT((*m.normal - f.points[i].normal).norm(), 1e-12);
      EXPECT_LT((m.surface - f.points[i].position).norm(), 1e-9);
      EXPECT_LT((m.tip - (m.surface + 2.0 * *m.normal)).norm(), 1e-9);
      EXPECT_NEAR(m.approachDistance, 5.0, 1e-12);
      EXPECT_LT((m.approach - (m.tip + 5.0 * *m.normal)).norm(), 1e-9);
      // The clearance plane: 10 above the highest point of the part along the ram.
      double top = -1e30;
      for (const auto& v : s.bodies.front().mesh.vertices) top = std::max(top, v.dot(pip.setupDirection));
      EXPECT_NEAR(m.clear.dot(pip.setupDirection), top + 10.0, 1e-9);
      EXPECT_LT(((m.clear - m.approach) - (m.clear - m.approach).dot(pip.setupDirection) * pip.setupDirection).norm(), 1e-9);
      EXPECT_TRUE(m.verified) << m.collision;
    }
  }
}

// In a 6 mm slot the 5 mm approach along the normal of one wall would put a 1 mm ball into the
// other: it is halved to 2.5 mm, and the move is free by the reference (the solids' tube).
TEST(ProbingMoves, TheApproachIsShortenedWhereTheBallWouldHitTheOppositeWall) {
  Scene s;
  s.bodies.push_back(boxBody("base", BodyRole::Workpiece, Vec3(-20, -20, -10), Vec3(20, 20, 0)));
  s.bodies.push_back(boxBody("left", BodyRole::Workpiece, Vec3(-20, -20, 0), Vec3(-3, 20, 20)));
  s.bodies.push_back(boxBody("right", BodyRole::Workpiece, Vec3(3, -20, 0), Vec3(20, 20, 20)));
  Feature wall;
  wall.name = "wall";
  wall.points.push_back({Vec3(-3, 0, 10), Vec3::UnitX(), -1});
  planning::InspectionProblem p = problemFor(s, {wall}, 1.0);
  p.setups.from = planning::SetupSource::Axes;
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.pips.size(), 1u);
  const auto& m = plan.plan.pips[0].probing.at(0);
  EXPECT_NEAR(m.approachDistance, 2.5, 1e-12);
  EXPECT_TRUE(m.verified) << m.collision;
  const ReferenceCaster ref(s);
  const Vec3 d = (m.approach - m.tip).normalized();
  EXPECT_FALSE(ref.tubeHits(m.tip, d, 1e-6, (m.approach - m.tip).norm(), 1.0 - 1e-6));
  // The full 5 mm would not have been: the reference sees the ball meet the right wall.
  EXPECT_TRUE(ref.tubeHits(m.tip, d, 1e-6, 5.0, 1.0 - 1e-6));
}

// Among the chosen setups a feature is measured in the clearest (the setup direction farthest
// from its cone's boundary), then the one with the smallest probing angle: a point whose normal
// leans 35° off +X and 55° off +Z, near the top's east edge, is served by the +X setup (which the
// side needs) and the +Z setup (which the top needs) and goes to the clearer; the top points
// and the side to their own.
TEST(SetupRules, EachFeatureGoesToTheClearestChosenSetup) {
  const Scene s = boxScene(Vec3(-20, -20, -10), Vec3(20, 20, 0));
  auto point = [](const std::string& name, const Vec3& x, const Vec3& n) {
    Feature f;
    f.name = name;
    f.points.push_back({x, n.normalized(), -1});
    return f;
  };
  const double c = std::cos(35 * M_PI / 180), sn = std::sin(35 * M_PI / 180);
  std::vector<Feature> features = {point("top-a", {-10, 0, 0}, Vec3::UnitZ()), point("top-b", {10, 5, 0}, Vec3::UnitZ()),
                                   point("side", {20, 0, -5}, Vec3::UnitX()), point("lean", {19, 0, 0}, Vec3(c, 0, sn))};
  planning::InspectionProblem p = problemFor(s, features, 1.0);
  p.setups.from = planning::SetupSource::Axes;
  p.setups.maxProbeAngleDeg = 60.0;
  const auto plan = planning::planInspection(p);
  ASSERT_EQ(plan.plan.setups.size(), 2u);
  bool leanSeen = false;
  for (const auto& pip : plan.plan.pips) {
    const std::string& name = features[pip.feature].name;
    const planning::ConeClearance clearance(*plan.cones[pip.feature].gac);
    ASSERT_TRUE(pip.clearanceDeg.has_value());
    EXPECT_NEAR(*pip.clearanceDeg, clearance(pip.setupDirection) * 180 / M_PI, 1e-9) << name;
    std::size_t serving = 0;
    for (const auto& setup : plan.plan.setups) {
      if (std::find(setup.covers.begin(), setup.covers.end(), pip.feature) == setup.covers.end()) continue;
      ++serving;
      const double other = clearance(setup.direction) * 180 / M_PI;
      EXPECT_LE(other, *pip.clearanceDeg + 1e-9) << name << " from " << setup.direction.transpose();
      if (other >= *pip.clearanceDeg - 1e-9) {
        EXPECT_LE(pip.probeAngleDeg, planning::SetupRules::probeAngleDeg(setup.direction, features[pip.feature]) + 1e-9) << name;
      }
    }
    if (name == "lean") {
      leanSeen = true;
      EXPECT_EQ(serving, 2u) << "both setups serve the leaning point";
    } else {
      const Vec3 want = name == "side" ? Vec3::UnitX() : Vec3::UnitZ();
      EXPECT_LT((pip.setupDirection - want).norm(), 1e-9) << name;
    }
  }
  EXPECT_TRUE(leanSeen);
}

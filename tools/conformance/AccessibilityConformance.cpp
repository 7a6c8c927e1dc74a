// The accessibility suite: a backend (its defaults) on the kit's cell returns one cone per point in
// the representation it declares, on the pixel grid it declares; its cones agree with the
// brute-force caster (bodies as solids) away from the edges of the free region, for half-lines
// and, where declared, truncated and dilated segments; a pessimistic or exact backend's cones
// hold only free directions; another obstacle never adds a direction; a stop is honoured;
// non-finite points are refused.
#include <iostream>

#include "Kit.h"
#include "support/Reference.h"

namespace vantage::kit {
namespace {

constexpr double kEdge = 0.12;  ///< rad: wider than the pixels of discrete backends at their defaults

class AccessibilityConformance : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    backend = make<AccessibilityBackend>("accessibility", GetParam());
    caps = backend->capabilities();
    const std::string rep = caps.coneRepresentation.empty() ? "cubemap" : caps.coneRepresentation;
    if (!has("cone", rep)) GTEST_SKIP() << "the cone representation '" << rep << "' is not installed";
    cones = make<ConeRepresentation>("cone", rep);
  }

  std::vector<ConePtr> pointCones(const Scene& scene, const std::vector<Vec3>& points, const Segment& segment) {
    backend->setObstacles(ObstacleSet::all(scene));
    const AccessibilityQuery q{points, segment};
    return backend->pointCones(q, *cones, Termination(), NullProgress::instance());
  }

  // On the plate (in the open, by the wall, under the bridge), in free space, and below the plate.
  static std::vector<Vec3> points() {
    return {Vec3(30, 30, 0), Vec3(9, 0, 0.5), Vec3(-20, 0, 0), Vec3(-20, 5, 10), Vec3(0, 0, 40), Vec3(20, -20, -10)};
  }

  // Every direction within kEdge of a sampled one agrees with the caster; returns the count.
  std::size_t expectAgreement(const Segment& segment, const std::string& what) {
    const Scene scene = cell();
    const test::ReferenceCaster ref(scene);
    const auto ps = points();
    std::vector<ConePtr> cs;
    try {
      cs = pointCones(scene, ps, segment);
    } catch (const InterruptedError&) {
      throw;
    } catch (const Error& e) {
      // A clear refusal of what the backend cannot compute exactly is allowed; a wrong cone is not.
      std::cout << "[ refused  ] " << what << ": " << e.what() << "\n";
      refused = true;
      return 0;
    }
    EXPECT_EQ(cs.size(), ps.size()) << what;
    if (cs.size() != ps.size()) return 0;
    const double t1 = std::isinf(segment.far) ? 1e4 : segment.far;
    std::size_t checked = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      auto blocked = [&](const Vec3& d) {
        return segment.radius > 0 ? ref.tubeBlocked(ps[i], d, segment.near, t1, segment.radius)
                                  : ref.segmentBlocked(ps[i], d, segment.near, t1);
      };
      for (const Vec3& d : sphereDirections(600)) {
        const auto answer = clearly(blocked, d, kEdge);
        if (!answer) continue;
        ++checked;
        EXPECT_EQ(cs[i]->contains(d), !*answer) << what << ": point (" << ps[i].transpose() << "), direction (" << d.transpose()
                                                << "): " << (*answer ? "blocked" : "free") << " for every direction within "
                                                << kEdge << " rad, the cone says the opposite";
        if (::testing::Test::HasFailure()) return checked;
      }
    }
    return checked;
  }

  bool refused = false;  ///< the last expectAgreement() was refused with a clear error
  std::shared_ptr<AccessibilityBackend> backend;
  AccessibilityCapabilities caps;
  std::shared_ptr<ConeRepresentation> cones;
};

TEST_P(AccessibilityConformance, OneConePerPointInTheDeclaredRepresentation) {
  const auto ps = points();
  const auto cs = pointCones(cell(), ps, Segment{});
  ASSERT_EQ(cs.size(), ps.size());
  for (std::size_t i = 0; i < cs.size(); ++i) {
    ASSERT_TRUE(cs[i]) << "point " << i << " has no cone";
    if (!caps.coneRepresentation.empty()) {
      EXPECT_EQ(cs[i]->representation(), caps.coneRepresentation);
    }
    EXPECT_TRUE(std::isfinite(cs[i]->solidAngle()));
    EXPECT_GE(cs[i]->solidAngle(), 0.0);
    EXPECT_LE(cs[i]->solidAngle(), 4 * M_PI + 1e-9);
  }
  EXPECT_TRUE(std::find(caps.policies.begin(), caps.policies.end(), backend->policy()) != caps.policies.end())
      << "the configured policy " << toString(backend->policy()) << " is not among those declared";
}

// A backend that declares a pixel grid (capabilities().resolution, what the jobs plan candidate
// directions and memory on) computes cones on it: each cone is the same in the whole of every
// pixel of the 6 x N x N cube map (gnomonic on each face, docs/design.md §4), tried at four
// directions a pixel, and the kit's points give cones with free and blocked pixels both.
TEST_P(AccessibilityConformance, ConesLieOnTheDeclaredGrid) {
  if (caps.resolution <= 0) GTEST_SKIP() << "declares no pixel grid";
  const int n = caps.resolution;
  const auto ps = points();
  const auto cs = pointCones(cell(), ps, Segment{});
  ASSERT_EQ(cs.size(), ps.size());
  std::size_t mixed = 0, free = 0, blocked = 0;
  for (std::size_t i = 0; i < cs.size(); ++i)
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {1.0, -1.0})
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c) {
            int inside = 0;
            for (const auto& [dr, dc] : {std::pair{0.2, 0.2}, {0.2, 0.8}, {0.8, 0.2}, {0.8, 0.8}}) {
              Vec3 d = Vec3::Zero();
              d[axis] = sign;
              d[(axis + 1) % 3] = 2.0 * (c + dc) / n - 1.0;
              d[(axis + 2) % 3] = 2.0 * (r + dr) / n - 1.0;
              inside += cs[i]->contains(d.normalized()) ? 1 : 0;
            }
            if (inside == 0) ++blocked;
            else if (inside == 4) ++free;
            else if (++mixed <= 3)
              ADD_FAILURE() << "point (" << ps[i].transpose() << "): a pixel of the declared " << n << " x " << n
                            << " grid is partly in the cone (" << inside << " of 4 directions)";
          }
  EXPECT_EQ(mixed, 0u);
  EXPECT_GT(free, 0u);
  EXPECT_GT(blocked, 0u);
}

TEST_P(AccessibilityConformance, HalfLineConesAgreeWithTheCasterAwayFromEdges) {
  EXPECT_GT(expectAgreement(Segment{}, "half-line"), 1000u);
}

TEST_P(AccessibilityConformance, TruncatedSegmentsWhereDeclared) {
  if (!caps.truncated) GTEST_SKIP() << "does not declare truncated segments";
  // Under the bridge (15 mm above): a 10 mm segment passes where the half-line does not.
  for (const Segment& s : {Segment{0, 10, 0}, Segment{5, 40, 0}}) {
    const std::size_t checked = expectAgreement(s, "near " + std::to_string(s.near) + ", far " + std::to_string(s.far));
    if (!refused) {
      EXPECT_GT(checked, 1000u);
    }
  }
}

TEST_P(AccessibilityConformance, DilatedSegmentsWhereDeclared) {
  if (!caps.dilated) GTEST_SKIP() << "does not declare dilated segments";
  const std::size_t checked = expectAgreement(Segment{1, std::numeric_limits<double>::infinity(), 0.8}, "radius 0.8 from 1");
  if (!refused) {
    EXPECT_GT(checked, 500u);
  }
}

TEST_P(AccessibilityConformance, PessimisticAndExactConesHoldOnlyFreeDirections) {
  if (backend->policy() != SamplingPolicy::Pessimistic && backend->policy() != SamplingPolicy::Exact)
    GTEST_SKIP() << "policy " << toString(backend->policy());
  const Scene scene = cell();
  const test::ReferenceCaster ref(scene);
  const auto ps = points();
  const auto cs = pointCones(scene, ps, Segment{});
  ASSERT_EQ(cs.size(), ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (const Vec3& d : cs[i]->sample(300, 5))
      ASSERT_FALSE(ref.segmentBlocked(ps[i], d, 0, 1e4)) << "point " << i << ": the cone holds the blocked direction (" << d.transpose() << ")";
}

TEST_P(AccessibilityConformance, AnotherObstacleNeverAddsADirection) {
  const auto ps = points();
  const auto plate = pointCones(cell(false), ps, Segment{});
  const auto all = pointCones(cell(true), ps, Segment{});
  ASSERT_EQ(plate.size(), ps.size());
  ASSERT_EQ(all.size(), ps.size());
  for (std::size_t i = 0; i < ps.size(); ++i) EXPECT_TRUE(all[i]->isSubsetOf(*plate[i])) << "point " << i;
}

TEST_P(AccessibilityConformance, AStopIsHonoured) {
  backend->setObstacles(ObstacleSet::all(cell()));
  std::vector<Vec3> many(5000, Vec3(30, 30, 0));
  for (std::size_t k = 0; k < many.size(); ++k) many[k].x() += 1e-3 * static_cast<double>(k);
  const AccessibilityQuery q{many, Segment{}};
  EXPECT_THROW(backend->pointCones(q, *cones, Termination([] { return true; }), NullProgress::instance()), InterruptedError);
}

TEST_P(AccessibilityConformance, NonFinitePointsAreRefused) {
  backend->setObstacles(ObstacleSet::all(cell()));
  const std::vector<Vec3> bad = {Vec3(0, 0, std::nan(""))};
  const AccessibilityQuery q{bad, Segment{}};
  EXPECT_THROW(backend->pointCones(q, *cones, Termination(), NullProgress::instance()), Error);
}

INSTANTIATE_TEST_SUITE_P(Plugin, AccessibilityConformance, ::testing::ValuesIn(subjects("accessibility")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(AccessibilityConformance);

}  // namespace
}  // namespace vantage::kit

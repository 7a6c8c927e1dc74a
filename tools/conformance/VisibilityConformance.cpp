// The visibility suite: a backend's matrix against brute-force segment tests on the 2005 paper's
// kind of cell and on random cells (grazing lines aside), the range and incidence limits at their
// boundaries, a target on a face not hidden by it, a stop, non-finite input refused.
#include "Kit.h"
#include "support/VisibilityCells.h"
#include "support/VisibilityCompare.h"

namespace vantage::kit {
namespace {

using test::OwnedProblem;

class VisibilityConformance : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<VisibilityBackend> backend() { return make<VisibilityBackend>("visibility", GetParam()); }
  VisibilityMatrix compute(const VisibilityProblem& p) { return backend()->compute(p, Termination::never(), NullProgress::instance()); }
};

TEST_P(VisibilityConformance, PaperSceneMatchesBruteForce) {
  auto s = test::paperScene();
  const auto c = test::compareWithReference(GetParam(), *backend(), s.problem);
  // The scene is not trivial: many lines are blocked, many are free.
  EXPECT_GT(c.visible, c.pairs / 10);
  EXPECT_LT(c.visible, c.pairs * 9 / 10);
}

TEST_P(VisibilityConformance, RandomScenesMatchBruteForce) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    auto s = test::randomScene(seed);
    const auto c = test::compareWithReference(GetParam(), *backend(), s.problem);
    EXPECT_GT(c.visible, 0u);
    EXPECT_LT(c.visible, c.pairs);
  }
}

TEST_P(VisibilityConformance, RangeLimitsHoldAtTheirBoundaries) {
  OwnedProblem s;
  s.bind();
  s.problem.targets = {{"t", Vec3::Zero(), Vec3::Zero(), 180, ""}};
  s.problem.minRange = 100;
  s.problem.maxRange = 200;
  s.problem.positions = {Vec3(99.999, 0, 0), Vec3(100, 0, 0), Vec3(0, 150, 0), Vec3(0, 0, 200), Vec3(0, 0, 200.001)};
  const auto m = compute(s.problem);
  ASSERT_EQ(m.rows.size(), 5u);
  EXPECT_FALSE(m.rows[0].test(0));
  EXPECT_TRUE(m.rows[1].test(0));
  EXPECT_TRUE(m.rows[2].test(0));
  EXPECT_TRUE(m.rows[3].test(0));
  EXPECT_FALSE(m.rows[4].test(0));
}

TEST_P(VisibilityConformance, IncidenceLimitHoldsAtItsBoundary) {
  OwnedProblem s;
  s.bind();
  s.problem.targets = {{"t", Vec3::Zero(), Vec3::UnitZ(), 30, ""}};
  for (double deg : {0.0, 29.99, 30.01, 89.0, 120.0}) {
    const double a = deg * M_PI / 180;
    s.problem.positions.push_back(500 * Vec3(std::sin(a), 0, std::cos(a)));
  }
  const auto m = compute(s.problem);
  ASSERT_EQ(m.rows.size(), 5u);
  const bool expected[] = {true, true, false, false, false};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(m.rows[i].test(0), expected[i]) << "position " << i;
}

TEST_P(VisibilityConformance, TargetOnAFaceIsNotHiddenByThatFace) {
  OwnedProblem s;
  s.bodies.push_back(test::boxBody("block", Vec3::Zero(), 100));
  s.bind();
  s.problem.targets = {{"top", Vec3(10, 5, 50), Vec3::UnitZ(), 90, "block"}};
  s.problem.positions = {Vec3(0, 0, 500), Vec3(400, 0, 60), Vec3(0, 0, -500)};
  s.problem.clearance = 1e-3;
  const auto m = compute(s.problem);
  ASSERT_EQ(m.rows.size(), 3u);
  EXPECT_TRUE(m.rows[0].test(0));
  EXPECT_TRUE(m.rows[1].test(0));
  EXPECT_FALSE(m.rows[2].test(0));  // behind the target (and through the block)
}

TEST_P(VisibilityConformance, StopsWhenTerminated) {
  auto s = test::paperScene();
  EXPECT_THROW(backend()->compute(s.problem, Termination([] { return true; }), NullProgress::instance()), InterruptedError);
}

TEST_P(VisibilityConformance, RejectsNonFiniteInput) {
  auto s = test::paperScene();
  s.problem.targets[0].point.x() = std::nan("");
  EXPECT_THROW(compute(s.problem), InputError);
}

INSTANTIATE_TEST_SUITE_P(Plugin, VisibilityConformance, ::testing::ValuesIn(subjects("visibility")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(VisibilityConformance);

}  // namespace
}  // namespace vantage::kit

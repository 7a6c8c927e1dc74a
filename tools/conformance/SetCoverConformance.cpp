// The set-cover suite: on small random problems, a solver returns a cover (every column, rows in
// range, the cost it states), a lower bound no greater than the optimum found by enumeration, and
// that optimum whenever it says Optimal; weights and group charges where it declares them; side
// constraints where it declares them (and refused where it does not); an uncoverable column, or
// constraints no cover meets, is Infeasible; a stop is honoured.
#include <cmath>
#include <random>

#include "Kit.h"
#include "vantage/SetCover.h"

namespace vantage::kit {
namespace {

class SetCoverConformance : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<SetCoverSolver> solver() { return make<SetCoverSolver>("set-cover", GetParam()); }
};

SetCoverProblem randomProblem(std::mt19937& rng, std::size_t rows, std::size_t columns, double density) {
  std::bernoulli_distribution in(density);
  SetCoverProblem p;
  p.columns = columns;
  for (std::size_t r = 0; r < rows; ++r) {
    boost::dynamic_bitset<> row(columns);
    for (std::size_t c = 0; c < columns; ++c) row[c] = in(rng);
    p.rows.push_back(row);
  }
  // Every column in some row.
  for (std::size_t c = 0; c < columns; ++c) p.rows[rng() % rows][c] = true;
  return p;
}

/// The optimum by enumerating every subset of rows (rows <= 16), honouring side constraints.
double optimum(const SetCoverProblem& p) {
  double best = std::numeric_limits<double>::infinity();
  const std::size_t n = p.rows.size();
  for (std::uint32_t mask = 1; mask < (1u << n); ++mask) {
    std::vector<std::size_t> chosen;
    for (std::size_t r = 0; r < n; ++r)
      if (mask & (1u << r)) chosen.push_back(r);
    if (setcover::covers(p, chosen) && setcover::satisfies(p, chosen)) best = std::min(best, setcover::totalCost(p, chosen));
  }
  return best;
}

void expectSound(const SetCoverProblem& p, const SetCoverResult& r, double best, bool exact, const std::string& what) {
  ASSERT_TRUE(r.status == SetCoverStatus::Optimal || r.status == SetCoverStatus::Feasible)
      << what << ": status " << toString(r.status) << " (" << r.note << ")";
  for (auto row : r.chosen) ASSERT_LT(row, p.rows.size()) << what << ": a chosen row out of range";
  EXPECT_TRUE(setcover::covers(p, r.chosen)) << what << ": the chosen rows leave a column uncovered";
  EXPECT_TRUE(setcover::satisfies(p, r.chosen)) << what << ": the chosen rows break a side constraint";
  EXPECT_NEAR(r.cost, setcover::totalCost(p, r.chosen), 1e-9) << what << ": the stated cost is not the rows' cost";
  EXPECT_LE(r.lowerBound, best + 1e-9) << what << ": the lower bound " << r.lowerBound << " exceeds the optimum " << best;
  if (r.status == SetCoverStatus::Optimal) {
    EXPECT_NEAR(r.cost, best, 1e-9) << what << ": said Optimal with cost " << r.cost << ", the optimum is " << best;
  }
  if (exact) {
    EXPECT_EQ(r.status, SetCoverStatus::Optimal) << what << ": an exact solver that was not stopped";
  }
}

TEST_P(SetCoverConformance, CoversAreSoundAndOptimalWhenSaidSo) {
  auto s = solver();
  const bool exact = s->capabilities().exact;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const SetCoverProblem p = randomProblem(rng, 6 + rng() % 9, 4 + rng() % 10, 0.15 + 0.2 * (trial % 3));
    const SetCoverResult r = s->solve(p, Termination());
    expectSound(p, r, optimum(p), exact, "trial " + std::to_string(trial));
    if (HasFatalFailure() || HasNonfatalFailure()) return;
  }
}

TEST_P(SetCoverConformance, WeightsAndGroupChargesAreHonouredWhereDeclared) {
  auto s = solver();
  const auto caps = s->capabilities();
  if (!caps.weighted && !caps.grouped) GTEST_SKIP() << "declares neither weights nor group charges";
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> cost(0.5, 4.0);
  for (int trial = 0; trial < 30; ++trial) {
    SetCoverProblem p = randomProblem(rng, 6 + rng() % 8, 4 + rng() % 8, 0.3);
    if (caps.weighted)
      for (std::size_t r = 0; r < p.rows.size(); ++r) p.costs.push_back(cost(rng));
    if (caps.grouped && trial % 2 == 1) {
      for (std::size_t r = 0; r < p.rows.size(); ++r) p.groups.push_back(r % 3);
      p.groupCosts = {cost(rng), cost(rng), cost(rng)};
    }
    expectSound(p, s->solve(p, Termination()), optimum(p), caps.exact, "trial " + std::to_string(trial));
    if (HasFatalFailure() || HasNonfatalFailure()) return;
  }
}

// Side constraints of the kinds the planners write: a column covered at least twice, "row a only
// with row b or c" (x_b + x_c - x_a >= 0), "not both a and b" (-x_a - x_b >= -1).
TEST_P(SetCoverConformance, SideConstraintsAreHonouredWhereDeclared) {
  auto s = solver();
  const auto caps = s->capabilities();
  std::mt19937 rng(13);
  SetCoverProblem p = randomProblem(rng, 10, 6, 0.35);
  p.constraints.push_back({{{0, 1.0}, {1, 1.0}}, 1.0});
  if (!caps.constrained) {
    EXPECT_THROW(s->solve(p, Termination()), PluginError) << "side constraints given to a solver that declares none";
    GTEST_SKIP() << "declares no side constraints";
  }
  std::size_t feasible = 0;
  for (int trial = 0; trial < 40; ++trial) {
    p = randomProblem(rng, 6 + rng() % 9, 4 + rng() % 8, 0.3);
    const std::size_t n = p.rows.size();
    SideConstraint twice{{}, 2.0};
    for (std::size_t r = 0; r < n; ++r)
      if (p.rows[r].test(0)) twice.terms.push_back({r, 1.0});
    if (trial % 3 == 0) p.constraints.push_back(twice);
    const std::size_t a = rng() % n, b = (a + 1 + rng() % (n - 1)) % n, c = (b + 1) % n == a ? (b + 2) % n : (b + 1) % n;
    p.constraints.push_back({{{b, 1.0}, {c, 1.0}, {a, -1.0}}, 0.0});
    if (trial % 2 == 1) p.constraints.push_back({{{a, -1.0}, {b, -1.0}}, -1.0});
    const double best = optimum(p);
    const SetCoverResult r = s->solve(p, Termination());
    const std::string what = "trial " + std::to_string(trial);
    if (!std::isfinite(best)) {
      EXPECT_EQ(r.status, SetCoverStatus::Infeasible) << what << ": no cover meets the constraints, the solver says "
                                                      << toString(r.status) << " (" << r.note << ")";
      continue;
    }
    ++feasible;
    expectSound(p, r, best, caps.exact, what);
    if (HasFatalFailure() || HasNonfatalFailure()) return;
  }
  EXPECT_GT(feasible, 20u);
}

TEST_P(SetCoverConformance, AnUncoverableColumnIsInfeasible) {
  SetCoverProblem p;
  p.columns = 3;
  for (const char* bits : {"011", "001"}) p.rows.emplace_back(std::string(bits));  // column 2 in no row
  const SetCoverResult r = solver()->solve(p, Termination());
  EXPECT_EQ(r.status, SetCoverStatus::Infeasible) << toString(r.status) << " (" << r.note << ")";
}

TEST_P(SetCoverConformance, AStopIsHonoured) {
  std::mt19937 rng(3);
  const SetCoverProblem p = randomProblem(rng, 200, 120, 0.05);
  // Stopped before it began: InterruptedError, no cover (Stopped), or a cover that is one.
  try {
    const SetCoverResult r = solver()->solve(p, Termination([] { return true; }));
    if (r.status != SetCoverStatus::Stopped) {
      EXPECT_TRUE(setcover::covers(p, r.chosen)) << toString(r.status);
    }
  } catch (const InterruptedError&) {
  }
}

INSTANTIATE_TEST_SUITE_P(Plugin, SetCoverConformance, ::testing::ValuesIn(subjects("set-cover")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(SetCoverConformance);

}  // namespace
}  // namespace vantage::kit

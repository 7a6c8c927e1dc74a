// Tracker uncertainty (vantage/planning/Uncertainty.h, docs/calibration.md "Uncertainty"): the
// error model against values computed by hand; the Monte Carlo estimate of a network against
// linear propagation (a Jacobian by central differences of the same simulated measurement,
// covariance J Jᵀ of standard normal noise); one station's Monte Carlo against its model; and the
// objective's second level on a cell built in code against enumeration of every network of as
// few stations.
#include <gtest/gtest.h>

#include <cmath>

#include "support/Fixtures.h"
#include "vantage/Primitives.h"
#include "vantage/planning/Calibration.h"
#include "vantage/planning/Uncertainty.h"

using namespace vantage;
using namespace vantage::test;
namespace planning = vantage::planning;

namespace {

MeasurementTarget point(const std::string& name, const Vec3& p, const Vec3& normal = Vec3::Zero()) {
  MeasurementTarget t;
  t.name = name;
  t.point = p;
  t.normal = normal;
  return t;
}

/// Per target: 2 sqrt(trace(J Jᵀ)), J the target's rows of the Jacobian of measure() at zero noise.
std::vector<double> linearUncertainty(const planning::NetworkSimulation& net) {
  const std::size_t n = net.noiseSize();
  std::vector<double> zero(n, 0.0), out(net.targets.size(), 0.0);
  const double h = 1e-3;  // in standard deviations: the measurement is nearly linear in them
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<double> plus = zero, minus = zero;
    plus[k] = h;
    minus[k] = -h;
    const auto a = net.measure(plus), b = net.measure(minus);
    for (std::size_t j = 0; j < out.size(); ++j) out[j] += ((a[j] - b[j]) / (2 * h)).squaredNorm();
  }
  for (auto& v : out) v = 2 * std::sqrt(v);
  return out;
}

}  // namespace

TEST(Uncertainty, TheErrorModelGivesTheValuesWorkedByHand) {
  planning::TrackerErrorModel m;  // 10 µm + 1 µm/m, 6 µrad, penalty 1 (millimetres)
  // 1 m away, head-on: along (0.010 + 0.001) / 2 = 0.0055 mm, across 6e-6 * 1000 / 2 = 0.003 mm.
  const auto head = planning::beamSigma(m, Vec3::Zero(), point("t", Vec3(1000, 0, 0), Vec3(-1, 0, 0)));
  EXPECT_NEAR(head.along, 0.0055, 1e-12);
  EXPECT_NEAR(head.across, 0.003, 1e-12);
  EXPECT_NEAR(planning::pointUncertainty(m, Vec3::Zero(), point("t", Vec3(1000, 0, 0), Vec3(-1, 0, 0))),
              2 * std::sqrt(0.0055 * 0.0055 + 2 * 0.003 * 0.003), 1e-12);
  // At 60° incidence the range error grows by 1 + (1 - cos 60°) = 1.5.
  const Vec3 tilted(-0.5, std::sqrt(3.0) / 2, 0);
  EXPECT_NEAR(planning::beamSigma(m, Vec3::Zero(), point("t", Vec3(1000, 0, 0), tilted)).along, 0.0055 * 1.5, 1e-12);
  // No normal: no penalty. 10 m away: along (0.010 + 0.010) / 2, across 0.03.
  const auto far = planning::beamSigma(m, Vec3::Zero(), point("t", Vec3(0, 0, 10000)));
  EXPECT_NEAR(far.along, 0.010, 1e-12);
  EXPECT_NEAR(far.across, 0.030, 1e-12);
  // A station 10 m away at 60° is worse than one 2 m away head-on.
  const auto target = point("t", Vec3::Zero(), Vec3::UnitZ());
  EXPECT_GT(planning::pointUncertainty(m, Vec3(8660.25, 0, 5000), target), 4 * planning::pointUncertainty(m, Vec3(0, 0, 2000), target));
}

// Two stations 4 m apart, tied by four floor nests; each measures one target. The Monte Carlo
// estimate agrees with linear propagation within its sampling error, the registered station's
// target is worse than the root's, and the root's is its own measurement alone.
TEST(Uncertainty, MonteCarloAgreesWithLinearPropagationOnASmallNetwork) {
  planning::TrackerErrorModel m;
  const std::vector<Vec3> positions = {Vec3(-2000, 0, 1500), Vec3(2000, 0, 1500)};
  const std::vector<MeasurementTarget> targets = {point("a", Vec3(-1500, 500, 200)), point("b", Vec3(1800, -400, 300))};
  std::vector<MeasurementTarget> nests;
  for (const Vec3& p : {Vec3(-1000, -1000, 0), Vec3(1000, -1000, 0), Vec3(1000, 1000, 0), Vec3(-1000, 1200, 0)})
    nests.push_back(point("n" + std::to_string(nests.size()), p, Vec3::UnitZ()));
  boost::dynamic_bitset<> all(4);
  all.set();
  planning::StationLink link{0, 1, {0, 1, 2, 3}};
  const auto net = planning::networkSimulation(m, positions, {0, 1}, targets, {0, 1}, nests, {all, all}, {link});
  EXPECT_EQ(net.noiseSize(), 2 * 4 * 3 + 2 * 3u);
  // Without noise, the targets where they are.
  const auto exact = net.measure(std::vector<double>(net.noiseSize(), 0.0));
  for (std::size_t j = 0; j < 2; ++j) EXPECT_LT((exact[j] - targets[j].point).norm(), 1e-9);
  const auto linear = linearUncertainty(net);
  const auto mc = planning::monteCarloUncertainty(net, 20000, 7);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_NEAR(mc[j], linear[j], 0.03 * linear[j]) << "target " << j << ": Monte Carlo " << mc[j] << ", linear " << linear[j];
  }
  // The root (most links: the first, both have one) measures "a" alone; "b" carries the registration.
  EXPECT_EQ(net.parent, (std::vector<int>{-1, 0}));
  EXPECT_NEAR(linear[0], planning::pointUncertainty(m, positions[0], targets[0]), 1e-6);
  EXPECT_GT(linear[1], 1.2 * planning::pointUncertainty(m, positions[1], targets[1]));
  // The same numbers from the same seed.
  EXPECT_EQ(planning::monteCarloUncertainty(net, 500, 3), planning::monteCarloUncertainty(net, 500, 3));
  // One station: the Monte Carlo estimate is the model's value.
  const auto one = planning::networkSimulation(m, positions, {0}, {targets[0]}, {0}, nests, {all, all}, {});
  EXPECT_NEAR(planning::monteCarloUncertainty(one, 20000, 5)[0], planning::pointUncertainty(m, positions[0], targets[0]),
              0.03 * planning::pointUncertainty(m, positions[0], targets[0]));
}

namespace {

// Targets on the floor of an open cell facing +x and -x (no position sees both), five nests
// around, positions on a lattice above.
planning::CalibrationProblem openCell() {
  planning::CalibrationProblem p;
  auto scene = std::make_shared<Scene>();
  scene->bodies.push_back(boxBody("post", BodyRole::Obstacle, Vec3(-5, -5, 0), Vec3(5, 5, 40)));
  p.scene = scene;
  p.targets = {point("west", Vec3(-30, 0, 2), -Vec3::UnitX()), point("east", Vec3(30, 0, 2), Vec3::UnitX())};
  p.targets[0].acceptanceDeg = p.targets[1].acceptanceDeg = 80;
  for (const Vec3& q : {Vec3(-60, -60, 0), Vec3(60, -60, 0), Vec3(60, 60, 0), Vec3(-60, 60, 0), Vec3(0, 0, 60)})
    p.registration.references.push_back(point("n" + std::to_string(p.registration.references.size()), q));
  p.registration.sharedPoints = 3;
  p.space.kind = ObservationSpace::Kind::Box;
  p.space.box = Box3(Vec3(-100, -100, 5), Vec3(100, 100, 45));
  p.discretization.spacing = 20.0;
  p.uncertainty.samples = 200;
  p.backend = host().create<VisibilityBackend>("visibility", "embree-rays", params("visibility", "embree-rays"));
  p.solver = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  return p;
}

}  // namespace

// The second level: among networks of as few stations, the smallest worst target uncertainty
// (each target from its best station), which enumeration of every such network confirms.
TEST(Uncertainty, TheWorstTargetIsTheSmallestAnyNetworkOfAsFewStationsAchieves) {
  planning::CalibrationProblem problem = openCell();
  const planning::CalibrationPlan first = planning::planCalibration(problem);
  ASSERT_EQ(first.status, planning::PlanStatus::Complete) << first.stopReason;
  ASSERT_TRUE(first.cover.connected);
  EXPECT_FALSE(first.uncertainty.minimized);
  problem.uncertainty.minimize = true;
  const planning::CalibrationPlan plan = planning::planCalibration(problem);
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete) << plan.stopReason;
  const auto& level = plan.uncertainty;
  ASSERT_TRUE(level.minimized);
  EXPECT_TRUE(level.proven) << level.note;
  EXPECT_TRUE(plan.cover.connected);
  const std::size_t K = plan.cover.stations.size();
  ASSERT_EQ(K, first.cover.stations.size());
  ASSERT_EQ(K, 2u);
  EXPECT_LT(level.worst, first.uncertainty.worst);  // the first level alone chose worse
  std::cout << "worst target uncertainty: " << first.uncertainty.worst << " first, " << level.worst << " minimised, " << level.note << "\n";
  // Every target from its best chosen station, and the worst of them as reported.
  double worst = 0;
  for (std::size_t j = 0; j < 2; ++j) {
    double best = std::numeric_limits<double>::infinity();
    for (auto s : plan.cover.stations)
      if (plan.matrix.rows[s].test(j)) best = std::min(best, planning::pointUncertainty(problem.uncertainty.model, plan.positions[s], problem.targets[j]));
    EXPECT_NEAR(level.targets[j], best, 1e-12);
    worst = std::max(worst, best);
  }
  EXPECT_NEAR(level.worst, worst, 1e-12);
  // Enumeration: every pair of positions that covers both targets and links (three shared nests
  // off one line), its worst target from its best station; none is better.
  std::vector<Vec3> nests;
  for (const auto& r : plan.references) nests.push_back(r.point);
  double optimum = std::numeric_limits<double>::infinity();
  const std::size_t n = plan.positions.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const auto& ra = plan.matrix.rows[a];
      const auto& rb = plan.matrix.rows[b];
      if ((ra | rb).count() < 2) continue;
      const auto shared = plan.referenceMatrix.rows[a] & plan.referenceMatrix.rows[b];
      std::vector<Vec3> pts;
      for (std::size_t k = 0; k < nests.size(); ++k)
        if (shared.test(k)) pts.push_back(nests[k]);
      // Off one line: some point far from the line through two others (the nests are spread).
      bool off = false;
      for (std::size_t i = 0; i < pts.size() && !off; ++i)
        for (std::size_t j = i + 1; j < pts.size() && !off; ++j)
          for (const auto& q : pts)
            if ((q - pts[i]).cross((pts[j] - pts[i]).normalized()).norm() >= plan.cover.minOffset) off = true;
      if (pts.size() < 3 || !off) continue;
      double w = 0;
      for (std::size_t j = 0; j < 2; ++j) {
        double best = std::numeric_limits<double>::infinity();
        for (auto s : {a, b})
          if (plan.matrix.rows[s].test(j)) best = std::min(best, planning::pointUncertainty(problem.uncertainty.model, plan.positions[s], problem.targets[j]));
        w = std::max(w, best);
      }
      optimum = std::min(optimum, w);
    }
  EXPECT_NEAR(level.worst, optimum, 1e-12);
  // The network's uncertainty: both targets, no better than each from its station alone.
  ASSERT_EQ(level.network.size(), 2u);
  for (std::size_t j = 0; j < 2; ++j) EXPECT_GT(level.network[j], 0.8 * level.targets[j]);
}

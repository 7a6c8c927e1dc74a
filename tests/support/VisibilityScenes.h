#pragma once
// Scenes for the visibility tests: the cells built in code (support/VisibilityCells.h) and the
// AS1 assembly.
#include <random>
#include <string>
#include <vector>

#include "support/Fixtures.h"
#include "support/VisibilityCells.h"
#include "vantage/Visibility.h"

namespace vantage::test {

/// Targets sampled on the AS1 surface (area-weighted, facing out), OPs in a ball above it.
inline OwnedProblem as1Scene(std::size_t targets, double spacing) {
  OwnedProblem s;
  s.bodies.push_back(loadBody("occt_as1_assembly.stl", "as1", BodyRole::Obstacle));
  s.bind();
  const auto& m = s.bodies[0].mesh;
  std::vector<double> cum;
  double total = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) cum.push_back(total += m.area(t));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t k = 0; k < targets; ++k) {
    const auto tri = static_cast<std::size_t>(std::lower_bound(cum.begin(), cum.end(), u(rng) * total) - cum.begin());
    double a = u(rng), b = u(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    MeasurementTarget t;
    t.name = "mt" + std::to_string(k);
    t.point = m.vertex(tri, 0) + a * (m.vertex(tri, 1) - m.vertex(tri, 0)) + b * (m.vertex(tri, 2) - m.vertex(tri, 0));
    t.normal = m.areaNormal(tri).normalized();
    t.acceptanceDeg = 80;
    t.body = "as1";
    s.problem.targets.push_back(t);
  }
  s.problem.positions = ballLattice(Vec3(90, 75, 400), 250, spacing);
  s.problem.clearance = 1e-3;
  return s;
}

}  // namespace vantage::test

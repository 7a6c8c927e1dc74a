#pragma once
// A visibility backend's matrix against the brute-force reference (support/VisibilityReference.h):
// a disagreement is allowed only for a grazing sight line, within the backend's declared
// tolerance of an obstacle edge; any other is a test failure naming the pair. Shared by the
// conformance kit (tools/conformance) and the tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <string>

#include "support/VisibilityReference.h"
#include "vantage/Termination.h"

namespace vantage::test {

struct Comparison {
  std::size_t pairs = 0, visible = 0, mismatches = 0, grazing = 0;
  double worstGraze = 0;
};

inline Comparison compareWithReference(const std::string& name, VisibilityBackend& backend, const VisibilityProblem& pr) {
  const VisibilityMatrix m = backend.compute(pr, Termination::never(), NullProgress::instance());
  EXPECT_EQ(m.rows.size(), pr.positions.size()) << name << ": one row per position";
  EXPECT_EQ(m.targets, pr.targets.size()) << name << ": one column per target";
  Comparison c;
  if (m.rows.size() != pr.positions.size()) return c;
  const double tol = std::max(backend.capabilities().tolerance, 1e-7) * visibility::sceneSize(pr);
  for (std::size_t i = 0; i < pr.positions.size(); ++i) {
    if (m.rows[i].size() != pr.targets.size()) {
      ADD_FAILURE() << name << ": row " << i << " has " << m.rows[i].size() << " bits for " << pr.targets.size() << " targets";
      return c;
    }
    for (std::size_t j = 0; j < pr.targets.size(); ++j) {
      ++c.pairs;
      const bool ref = refVisible(pr, i, j);
      c.visible += ref;
      if (m.rows[i].test(j) == ref) continue;
      ++c.mismatches;
      const double g = grazeDistance(pr, i, j);
      c.worstGraze = std::max(c.worstGraze, g);
      if (g <= tol) ++c.grazing;
      else
        ADD_FAILURE() << name << ": position " << i << " target " << j << " backend says "
                      << (m.rows[i].test(j) ? "visible" : "blocked") << ", reference "
                      << (ref ? "visible" : "blocked") << "; the line passes " << g << " from an edge (tolerance " << tol << ")";
    }
  }
  std::cout << "[" << name << "] " << c.pairs << " pairs, " << c.visible << " visible, " << c.mismatches
            << " disagreements, all grazing within " << c.worstGraze << "\n";
  return c;
}

}  // namespace vantage::test

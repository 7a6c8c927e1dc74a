// The visibility backends on AS1, against the brute-force reference and each other. The
// conformance suite every visibility plugin passes (the paper's cell, random cells, the range and
// incidence limits, stops, bad input) is the conformance kit's (tools/conformance), which ctest
// runs on every built-in plugin (ConformanceKit.*).
#include <gtest/gtest.h>

#include <iostream>

#include "support/Fixtures.h"
#include "support/VisibilityCompare.h"
#include "support/VisibilityScenes.h"

using namespace vantage;
using namespace vantage::test;

namespace {

const char* kBackends[] = {"fcl-rays", "sst", "embree-rays"};

std::shared_ptr<VisibilityBackend> backend(const std::string& name) {
  return host().create<VisibilityBackend>("visibility", name, params("visibility", name));
}

class VisibilityConformance : public ::testing::TestWithParam<const char*> {};

TEST_P(VisibilityConformance, As1MatchesBruteForce) {
  auto s = as1Scene(24, 50.0);
  const auto c = compareWithReference(GetParam(), *backend(GetParam()), s.problem);
  EXPECT_GT(c.visible, c.pairs / 20);
  EXPECT_LE(c.mismatches, c.pairs / 1000 + 1);
}

INSTANTIATE_TEST_SUITE_P(Backends, VisibilityConformance, ::testing::ValuesIn(kBackends),
                         [](const auto& param) {
                           std::string n = param.param;
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(VisibilityBackends, AgreeWithEachOtherOnTheSameScene) {
  auto s = as1Scene(16, 40.0);
  std::vector<VisibilityMatrix> m;
  for (const char* name : kBackends) m.push_back(backend(name)->compute(s.problem, Termination::never(), NullProgress::instance()));
  std::size_t differ = 0, total = 0;
  for (std::size_t b = 1; b < m.size(); ++b)
    for (std::size_t i = 0; i < m[0].rows.size(); ++i) {
      differ += (m[0].rows[i] ^ m[b].rows[i]).count();
      total += m[0].targets;
    }
  std::cout << "pairwise disagreements with fcl-rays: " << differ << " of " << total << "\n";
  EXPECT_LE(differ, total / 1000 + 2);
}

}  // namespace

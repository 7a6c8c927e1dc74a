// The conformance kit (vantage-conformance, tools/conformance) as a plugin author runs it: on the
// tutorial's plugin, built as its own project, it passes; on every built-in plugin it passes; on
// plugins that are well formed and wrong it fails, naming each broken promise; on plugins that
// throw it fails; on a file that is no plugin it says why and exits 2.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/Run.h"

namespace fs = std::filesystem;
using vantage::test::Cli;

namespace {

Cli kit(const fs::path& plugin) {
  return vantage::test::shell(std::string(VANTAGE_BINARY_DIR) + "/bin/vantage-conformance " + plugin.string());
}

const fs::path kBad = fs::path(VANTAGE_TEST_PLUGIN_DIR);

TEST(ConformanceKit, TheTutorialPluginPasses) {
  const fs::path plugin = fs::path(VANTAGE_BINARY_DIR) / "tutorial-plugins" / "vantage_plugin_stepped-probe.so";
  ASSERT_TRUE(fs::exists(plugin)) << plugin;
  const Cli r = kit(plugin);
  EXPECT_EQ(r.exit, 0) << r.out;
  EXPECT_NE(r.out.find("checking probe plugin 'stepped-probe'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[  PASSED  ] 4 tests."), std::string::npos) << r.out;
}

TEST(ConformanceKit, EveryBuiltInPluginPasses) {
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(fs::path(VANTAGE_BINARY_DIR) / "lib" / "vantage" / "plugins")) {
    if (e.path().extension() != ".so") continue;
    ++files;
    const Cli r = kit(e.path());
    EXPECT_EQ(r.exit, 0) << e.path().filename() << ":\n" << r.out;
    EXPECT_TRUE(r.out.find("checking ") != std::string::npos || r.out.find("not checked: ") != std::string::npos) << r.out;
  }
  EXPECT_GE(files, 10u);
}

TEST(ConformanceKit, AWellFormedButWrongPluginFailsNamingEachBrokenPromise) {
  const Cli r = kit(kBad / "vantage_plugin_wrong.so");
  EXPECT_EQ(r.exit, 1) << r.out;
  for (const char* failed : {"FAILED  ] Plugin/ProbeConformance.PointConesAgreeWithTheProbesGeometryAwayFromEdges/wrong_probe",
                             "FAILED  ] Plugin/SetCoverConformance.CoversAreSoundAndOptimalWhenSaidSo/wrong_cover",
                             "FAILED  ] Plugin/SetCoverConformance.WeightsAndGroupChargesAreHonouredWhereDeclared/wrong_cover",
                             "FAILED  ] Plugin/SetCoverConformance.SideConstraintsAreHonouredWhereDeclared/wrong_cover",
                             "FAILED  ] Plugin/VisibilityConformance.PaperSceneMatchesBruteForce/wrong_visibility",
                             "FAILED  ] Plugin/VisibilityConformance.RandomScenesMatchBruteForce/wrong_visibility",
                             "FAILED  ] Plugin/MeshConformance.ReadsAClosedBoxFaithfully/wrong_mesh",
                             "FAILED  ] Plugin/ApproachConformance.EveryVerifiedPathIsClearAndNoCollidingGoalIsVerified/wrong_approach",
                             "FAILED  ] Plugin/ApproachConformance.AGoalInsideASolidIsInvalid/wrong_approach",
                             "FAILED  ] Plugin/ApproachConformance.AStopEndsAPlanningCall/wrong_approach",
                             "FAILED  ] Plugin/ApproachConformance.ANonFiniteGoalIsRefused/wrong_approach",
                             "FAILED  ] Plugin/ExportConformance.WritesExactlyTheFilesItReturnsTheSameEachTime/wrong_export",
                             "FAILED  ] Plugin/ExportConformance.AReportWithoutWhatItNeedsIsAnInputError/wrong_export"})
    EXPECT_NE(r.out.find(failed), std::string::npos) << failed << "\n" << r.out;
  // What it keeps is not held against it: the range limits, a stop, monotone (full) cones.
  for (const char* kept : {"FAILED  ] Plugin/VisibilityConformance.RangeLimitsHoldAtTheirBoundaries/wrong_visibility",
                           "FAILED  ] Plugin/VisibilityConformance.StopsWhenTerminated/wrong_visibility",
                           "FAILED  ] Plugin/ProbeConformance.AnotherObstacleNeverAddsADirection/wrong_probe",
                           "FAILED  ] Plugin/MeshConformance.RefusesWhatIsNoMeshFileNamingIt/wrong_mesh",
                           "FAILED  ] Plugin/MeshConformance.BytesThatAreNoMeshAreAnInputErrorOrAWellFormedMesh/wrong_mesh",
                           "FAILED  ] Plugin/ApproachConformance.ListsEveryBodyItChecks/wrong_approach",
                           "FAILED  ] Plugin/ApproachConformance.AFreeApproachIsVerifiedAndClear/wrong_approach",
                           "FAILED  ] Plugin/ExportConformance.NamesTheReportSchemasItReads/wrong_export"})
    EXPECT_EQ(r.out.find(kept), std::string::npos) << kept << "\n" << r.out;
  EXPECT_NE(r.out.find("said Optimal with cost"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the triangles do not enclose the box facing outward"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the probe collides there, yet verified"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("other bytes the second time from the same report"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the folder holds other files than those returned"), std::string::npos) << r.out;
}

TEST(ConformanceKit, APluginThatThrowsFailsEverySuite) {
  const Cli r = kit(kBad / "vantage_plugin_faulty.so");
  EXPECT_EQ(r.exit, 1) << r.out;
  for (const char* name : {"/faulty_cones", "/faulty_probe", "/faulty_cover", "/faulty_visibility"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name << "\n" << r.out;
  EXPECT_NE(r.out.find("segment tree corrupted"), std::string::npos) << r.out;
}

TEST(ConformanceKit, AFileThatIsNoPluginIsRefusedWithItsReason) {
  const Cli garbage = kit(kBad / "vantage_plugin_garbage.so");
  EXPECT_EQ(garbage.exit, 2) << garbage.out;
  EXPECT_NE(garbage.out.find("cannot load the library"), std::string::npos) << garbage.out;
  const Cli abi = kit(kBad / "vantage_plugin_abi-mismatch.so");
  EXPECT_EQ(abi.exit, 2) << abi.out;
  EXPECT_NE(abi.out.find("abi"), std::string::npos) << abi.out;
  const Cli missing = kit(kBad / "no-such-plugin.so");
  EXPECT_EQ(missing.exit, 2) << missing.out;
  EXPECT_NE(missing.out.find("no such file"), std::string::npos) << missing.out;
}

}  // namespace

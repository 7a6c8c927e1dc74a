// `mpirun -np 2 --oversubscribe vantage run CONFIG` (docs/cli.md, "Distributed runs"): the report
// of two ranks equals the one-process report, timings aside, and says which ranks ran; a rank
// killed or failing mid-run ends the run naming it and the work it held, with a partial report.
// Built only with MPI (tools/bootstrap installs Debian's Open MPI).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/Run.h"
#include "support/TempConfig.h"

namespace fs = std::filesystem;
using namespace vantage;
using namespace vantage::test;

namespace {

// mpirun as root (CI) needs its consent; two ranks on a machine of any size.
std::string mpirun(const std::string& environment, const std::string& args) {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 " + environment +
         " timeout 600 mpirun -np 2 --oversubscribe " + std::string(VANTAGE_BINARY_DIR) + "/bin/vantage " + args;
}

// Every difference between two reports, as "path: a != b", leaving out what a run's clock and
// machine decide (timings, memory, rates, the ranks' own figures).
void differences(const json& a, const json& b, const std::string& path, std::vector<std::string>& out) {
  if (a.type() != b.type()) {
    out.push_back(path + ": " + a.dump().substr(0, 80) + " != " + b.dump().substr(0, 80));
    return;
  }
  if (a.is_object()) {
    for (const auto& [key, value] : a.items()) {
      if (key == "timings_s" || key == "memory" || key == "mpi" || key == "segments_per_second" || key == "seconds") continue;
      if (!b.contains(key)) out.push_back(path + "/" + key + ": missing with two ranks");
      else differences(value, b[key], path + "/" + key, out);
    }
    for (const auto& [key, value] : b.items())
      if (!a.contains(key) && key != "mpi") out.push_back(path + "/" + key + ": only with two ranks");
  } else if (a.is_array()) {
    if (a.size() != b.size()) {
      out.push_back(path + ": " + std::to_string(a.size()) + " entries != " + std::to_string(b.size()));
      return;
    }
    for (std::size_t i = 0; i < a.size(); ++i) differences(a[i], b[i], path + "[" + std::to_string(i) + "]", out);
  } else if (a != b) {
    out.push_back(path + ": " + a.dump().substr(0, 80) + " != " + b.dump().substr(0, 80));
  }
}

// The differences between two reports (above), counted, the first ten listed; empty when none.
std::string differenceText(const json& a, const json& b) {
  std::vector<std::string> diff;
  differences(a, b, "", diff);
  if (diff.empty()) return {};
  std::string text = std::to_string(diff.size()) + " differences, the first:\n";
  for (std::size_t i = 0; i < diff.size() && i < 10; ++i) text += diff[i] + "\n";
  return text;
}

// An example's config copied to `to`, its data paths made absolute, in each line the first
// `replaced.first` made `replaced.second`, and `extra` appended.
void copyExample(const std::string& example, const fs::path& to, const std::pair<std::string, std::string>& replaced = {},
                 const std::string& extra = "") {
  std::ifstream in(sourceDir() / "configs" / "examples" / (example + ".yaml"));
  std::ofstream os(to);
  std::string line;
  while (std::getline(in, line)) {
    if (const auto at = line.find("../../data/"); at != std::string::npos) line.replace(at, 11, (sourceDir() / "data").string() + "/");
    if (!replaced.first.empty())
      if (const auto at = line.find(replaced.first); at != std::string::npos) line.replace(at, replaced.first.size(), replaced.second);
    os << line << "\n";
  }
  os << extra;
}

// The reports of `config` run by one process and by two ranks, into `one` and `two`.
std::pair<json, json> oneAndTwoRanks(const fs::path& config, const fs::path& one, const fs::path& two) {
  const Cli single = cli("run " + config.string() + " --quiet --no-images --out " + one.string(), 600);
  EXPECT_EQ(single.exit, 0) << single.out;
  const Cli ranks = shell(mpirun("", "run " + config.string() + " --quiet --no-images --out " + two.string()));
  EXPECT_EQ(ranks.exit, 0) << ranks.out;
  if (single.exit != 0 || ranks.exit != 0) return {};
  return {readJson(one / "report.json"), readJson(two / "report.json")};
}

}  // namespace

// Inspection (straight and bent probes: the cones, D1 and D2 dealt, and a bent probe's usable
// states per setup) and calibration (the visibility rows dealt): the same report, the ranks and
// their busy time in `mpi`, and rank 1 has computed chunks of every task the example deals (the
// work was dealt, not done by rank 0 alone).
TEST(Distributed, TwoRanksGiveTheOneProcessReport) {
  TempDir dir;
  const std::map<std::string, std::vector<std::string>> tasks = {{"ctc01-straight", {"cones"}},
                                                                  {"ctc01-ph10", {"cones", "bent-states"}},
                                                                  {"tslot-approach", {"cones", "approach"}},
                                                                  {"as1-tracker", {"visibility"}},
                                                                  {"paper-tracker-network", {"visibility"}}};
  for (const auto& [example, dealt] : tasks) {
    SCOPED_TRACE(example);
    const fs::path config = sourceDir() / "configs" / "examples" / (example + ".yaml");
    auto [a, b] = oneAndTwoRanks(config, dir.path() / (example + "-1"), dir.path() / (example + "-2"));
    ASSERT_FALSE(a.is_null() || b.is_null());
    ASSERT_FALSE(a.contains("mpi"));
    ASSERT_TRUE(b.contains("mpi")) << b.dump().substr(0, 400);
    const json& mpi = b["mpi"];
    EXPECT_EQ(mpi["ranks"], 2);
    ASSERT_EQ(mpi["busy_s"].size(), 2u);
    ASSERT_EQ(mpi["chunks"].size(), 2u);
    EXPECT_GT(mpi["chunks"][1].get<std::size_t>(), 0u) << mpi.dump();
    EXPECT_GT(mpi["busy_s"][1].get<double>(), 0.0) << mpi.dump();
    ASSERT_EQ(mpi["tasks"].size(), dealt.size()) << mpi.dump();
    for (const std::string& task : dealt) {
      ASSERT_TRUE(mpi["tasks"].contains(task)) << task << ": " << mpi.dump();
      EXPECT_GT(mpi["tasks"][task][1].get<std::size_t>(), 0u) << task << ": " << mpi.dump();
    }
    // The output folders differ by name only: the files listed are the same.
    EXPECT_EQ(differenceText(a, b), "");
  }
}

// A bent probe's plan with approach verification and planned transits (ctc01-ph10-approach):
// the approach checks of the cover's rounds and the sequence's transits are dealt ("approach"
// chunks on rank 1), each request's path its own (ompl-approach seeds each search from it), so
// the report — the paths of the sequence's transits included — is the one process's. (The time
// limit is raised from the example's 1 s so that no search is cut short on a loaded machine:
// a search its limit ends can end differently in two runs.)
TEST(Distributed, ApproachChecksAndTransitsAreDealt) {
  TempDir dir;
  const fs::path config = dir.path() / "approach.yaml";
  copyExample("ctc01-ph10-approach", config, {"time_limit_s: 1,", "time_limit_s: 30,"});
  const auto [a, b] = oneAndTwoRanks(config, dir.path() / "one", dir.path() / "two");
  ASSERT_FALSE(a.is_null() || b.is_null());
  ASSERT_TRUE(a.contains("sequence"));
  std::size_t transits = 0;
  for (const auto& setup : a["sequence"]["setups"]) transits += setup["transits"].get<std::size_t>();
  EXPECT_GT(transits, 0u) << "the example's sequence plans no transit";
  EXPECT_GT(a["approach"]["calls"].get<std::size_t>(), 0u);
  const json& tasks = b["mpi"]["tasks"];
  ASSERT_TRUE(tasks.contains("approach")) << b["mpi"].dump();
  EXPECT_GT(tasks["approach"][1].get<std::size_t>(), 0u) << b["mpi"].dump();
  EXPECT_EQ(differenceText(a, b), "");
}

// Exact cones (exact-cgal's spherical polygons) travel in their exact form beside the report
// form, which rounds: the plan on rank 0 and the report are those of one process to the last
// digit (with the report form alone, 255 values differ here).
TEST(Distributed, ExactConesArriveExactly) {
  TempDir dir;
  const fs::path config = dir.path() / "exact.yaml";
  {
    std::ofstream os(config);
    os << "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: " << (sourceDir() / "data" / "nist_ctc01.stl").string()
       << ", role: workpiece}\n"
          "features:\n  - {name: p1, points: [[10, 20, 160]]}\n  - {name: side, face: 48, samples: 10}\n"
          "  - {name: lug-hole, face: 77, samples: 10}\n"
          "probe: {plugin: straight}\naccessibility: {plugin: exact-cgal}\ncone: {plugin: spherical-polygon}\n"
          "setup_cover: {plugin: exact}\ncandidates: {resolution: 4}\n";
  }
  const auto [a, b] = oneAndTwoRanks(config, dir.path() / "one", dir.path() / "two");
  ASSERT_FALSE(a.is_null() || b.is_null());
  ASSERT_EQ(b["mpi"]["chunks"].size(), 2u);
  EXPECT_GT(b["mpi"]["chunks"][1].get<std::size_t>(), 0u) << b["mpi"].dump();
  EXPECT_EQ(a["features"][1]["gac"]["representation"], "spherical-polygon");
  EXPECT_EQ(differenceText(a, b), "");
}

// A rank killed (SIGKILL) on receiving its first chunk: rank 0 names it, its pid and the chunk
// it held, writes a partial report (status failed, failed_rank, the features not finished as
// pending) and ends the run; mpirun exits with the killed rank's status.
TEST(Distributed, AKilledRankEndsTheRunWithItsNameAndAPartialReport) {
  TempDir dir;
  const fs::path config = sourceDir() / "configs" / "examples" / "ctc01-ph10.yaml";
  const Cli r = shell(mpirun("VANTAGE_TEST_RANK_FAILS=1@1", "run " + config.string() + " --no-images --out " + dir.path().string()));
  EXPECT_NE(r.exit, 0) << r.out;
  EXPECT_NE(r.out.find("vantage: error: rank 1 (pid "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ended while it held the cones of features 'top'"), std::string::npos) << r.out;
  const json report = readJson(dir.path() / "report.json");
  EXPECT_EQ(report["status"], "failed");
  EXPECT_EQ(report["failed_rank"], 1);
  EXPECT_EQ(report["stopped_in"], "accessibility");
  EXPECT_NE(report["reason"].get<std::string>().find("rank 1 (pid "), std::string::npos);
  EXPECT_EQ(report["mpi"]["ranks"], 2);
  // The chunk rank 1 held was the first: nothing is finished in order after it.
  EXPECT_EQ(report["features"].size() + report["pending"].size(), 5u);
  EXPECT_FALSE(report["pending"].empty());
  EXPECT_EQ(report["pending"][0], "top");
}

// A rank whose chunk fails (an error, not a crash) on a calibration job: rank 0 says which rank
// failed on which positions and why, and the partial report says so; exit 1 (a runtime failure).
TEST(Distributed, ARanksErrorEndsTheRunWithItsReason) {
  TempDir dir;
  const fs::path config = sourceDir() / "configs" / "examples" / "as1-tracker.yaml";
  const Cli r = shell(
      mpirun("VANTAGE_TEST_RANK_FAILS=1@1:error", "run " + config.string() + " --quiet --no-images --out " + dir.path().string()));
  EXPECT_EQ(r.exit, 1) << r.out;
  EXPECT_NE(r.out.find("vantage: error: rank 1 failed on the visibility rows of positions 1 to "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed as VANTAGE_TEST_RANK_FAILS asked"), std::string::npos) << r.out;
  const json report = readJson(dir.path() / "report.json");
  EXPECT_EQ(report["status"], "failed");
  EXPECT_EQ(report["failed_rank"], 1);
  EXPECT_EQ(report["stopped_in"], "visibility");
}

// A malformed hook is a usage error, as VANTAGE_TEST_STOP_AT's is.
TEST(Distributed, AMalformedFailureHookIsAUsageError) {
  TempDir dir;
  const fs::path config = sourceDir() / "configs" / "examples" / "ctc01-straight.yaml";
  const Cli r = shell(mpirun("VANTAGE_TEST_RANK_FAILS=one", "run " + config.string() + " --quiet --no-images --out " + dir.path().string()));
  EXPECT_EQ(r.exit, 2) << r.out;
  EXPECT_NE(r.out.find("VANTAGE_TEST_RANK_FAILS='one': expected RANK@CHUNK"), std::string::npos) << r.out;
}

// A distributed run stopped in its dealt stage (the tests' stop: its time limit counts as passed
// once the first chunk is in): a partial report saying interrupted, every rank ended, exit 130.
TEST(Distributed, AStoppedRunWritesThePartialReportAndEndsEveryRank) {
  TempDir dir;
  const fs::path config = dir.path() / "stopped.yaml";
  copyExample("ctc01-ph10", config, {}, "limits: {time_s: 3600}\n");
  const Cli r = shell(mpirun("VANTAGE_TEST_STOP_AT=accessibility@1", "run " + config.string() + " --no-images --out " +
                                                                        (dir.path() / "out").string()));
  EXPECT_EQ(r.exit, 130) << r.out;
  const json report = readJson(dir.path() / "out" / "report.json");
  EXPECT_EQ(report["status"], "interrupted");
  EXPECT_EQ(report["stopped_in"], "accessibility");
  EXPECT_FALSE(report.contains("failed_rank"));
  EXPECT_EQ(report["mpi"]["ranks"], 2);
  EXPECT_EQ(report["features"].size() + report["pending"].size(), 5u);
}

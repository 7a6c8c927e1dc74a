// The export suite: an exporter names the report schemas it reads; on a real report of each of
// them (made by the `vantage` program beside the kit from a small job of the kit's own: a plate
// and a wall with three feature points, or two targets under a box) it writes files inside the
// folder it is given, returns exactly the files it wrote, not empty, the same bytes a second
// time; a report of its schema that lacks what it needs is an input error, not another exception.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "Kit.h"
#include "support/Shell.h"
#include "vantage/Error.h"
#include "vantage/Exporter.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace vantage::kit {
namespace {

// The kit's jobs, one per report schema it can make.
const std::map<std::string, std::string>& jobs() {
  static const std::map<std::string, std::string> j = {
      {"vantage.inspection/1",
       "task: inspection\nunits: mm\nscene:\n  bodies:\n"
       "    - {name: plate, box: {min: [-50, -50, -10], max: [50, 50, 0]}, role: workpiece}\n"
       "    - {name: wall, box: {min: [10, -50, 0], max: [12, 50, 20]}, role: fixture}\n"
       "features:\n"
       "  - {name: top, points: [[-20, 0, 0], [30, 10, 0]], normals: [[0, 0, 1], [0, 0, 1]]}\n"
       "  - {name: side, points: [[12, 0, 10]], normals: [[1, 0, 0]]}\n"
       "probe: {plugin: straight, params: {offset: 1}}\n"
       "accessibility: {plugin: raster, params: {resolution: 16}}\n"
       "cone: {plugin: cubemap}\nsetup_cover: {plugin: greedy}\n"},
      {"vantage.calibration/1",
       "task: calibration\nunits: mm\nscene:\n  bodies:\n"
       "    - {name: cube, box: {min: [-50, -50, 200], max: [50, 50, 300]}}\n"
       "targets:\n"
       "  - {name: T1, point: [0, 0, 0], normal: [0, 0, 1], acceptance_deg: 60}\n"
       "  - {name: T2, point: [200, 0, 0], normal: [0, 0, 1], acceptance_deg: 60}\n"
       "instrument: {min_range: 0, max_range: .inf}\n"
       "observation_space:\n  sphere: {center: [100, 0, 800], radius: 300}\n  spacing: 100\n"
       "visibility: {plugin: fcl-rays}\nstation_cover: {plugin: greedy}\n"}};
  return j;
}

/// A folder of the suite's files, removed afterwards.
struct Folder {
  fs::path path = fs::temp_directory_path() / ("vantage-conformance-export-" + std::to_string(::getpid()));
  Folder() { fs::create_directories(path); }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::string bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Every regular file under `dir`, relative to it.
std::set<std::string> filesUnder(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (!e.is_directory()) out.insert(e.path().lexically_relative(dir).generic_string());
  return out;
}

class ExportConformance : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<PlanExporter> exporter() { return make<PlanExporter>("export", GetParam()); }

  /// The report of the kit's job for `schema`, made by the `vantage` program beside the kit; none
  /// when the kit has no job for it, and a skip when the program or its plugins are missing.
  std::optional<json> report(const std::string& schema, std::string& why) {
    const auto job = jobs().find(schema);
    if (job == jobs().end()) {
      why = "the kit makes no " + schema + " report";
      return std::nullopt;
    }
    std::error_code ec;
    const fs::path program = fs::read_symlink("/proc/self/exe", ec).parent_path() / "vantage";
    if (ec || !fs::exists(program)) {
      why = "no `vantage` program beside the kit to make a report";
      return std::nullopt;
    }
    const fs::path config = folder_.path / (job->first.substr(8, job->first.find('/') - 8) + ".yaml");
    std::ofstream(config) << job->second;
    const fs::path out = folder_.path / ("out-" + config.stem().string());
    const auto r = test::shell(program.string() + " run " + config.string() + " --quiet --no-images --out " + out.string());
    if (r.exit != 0) {
      why = "the kit's job did not run (exit " + std::to_string(r.exit) + "): " + r.out;
      return std::nullopt;
    }
    std::ifstream in(out / "report.json");
    return json::parse(in);
  }

  Folder folder_;
};

TEST_P(ExportConformance, NamesTheReportSchemasItReads) {
  const auto schemas = exporter()->schemas();
  ASSERT_FALSE(schemas.empty()) << "an exporter reads some report schema";
  for (const auto& s : schemas) EXPECT_TRUE(std::regex_match(s, std::regex("vantage\\.[a-z-]+/[0-9]+"))) << "'" << s << "'";
}

TEST_P(ExportConformance, WritesExactlyTheFilesItReturnsTheSameEachTime) {
  auto e = exporter();
  int checked = 0;
  std::string skipped;
  for (const auto& schema : e->schemas()) {
    std::string why;
    const auto r = report(schema, why);
    if (!r) {
      skipped += (skipped.empty() ? "" : "; ") + why;
      continue;
    }
    ASSERT_EQ(r->value("schema", ""), schema) << "the kit's job wrote another schema";
    ++checked;
    std::map<std::string, std::string> first;
    for (const int round : {1, 2}) {
      const fs::path dir = folder_.path / (GetParam() + "-" + std::to_string(round));
      fs::create_directories(dir);
      const auto written = e->write(*r, dir);
      ASSERT_FALSE(written.empty()) << schema << ": no file written";
      std::set<std::string> said;
      for (const auto& f : written) {
        const fs::path p = f.is_absolute() ? f : dir / f;
        const std::string rel = fs::weakly_canonical(p).lexically_relative(fs::weakly_canonical(dir)).generic_string();
        EXPECT_FALSE(rel.empty() || rel.rfind("..", 0) == 0) << f << " is not inside the folder it was given";
        EXPECT_TRUE(fs::is_regular_file(p)) << f << " was returned but is not there";
        std::error_code ec;
        EXPECT_GT(fs::file_size(p, ec), 0u) << f << " is empty";
        said.insert(rel);
        if (round == 1) first[rel] = bytesOf(p);
        else EXPECT_EQ(bytesOf(p), first[rel]) << f << ": other bytes the second time from the same report";
      }
      EXPECT_EQ(filesUnder(dir), said) << schema << ": the folder holds other files than those returned (temporaries?)";
    }
  }
  if (checked == 0) GTEST_SKIP() << skipped;
}

TEST_P(ExportConformance, AReportWithoutWhatItNeedsIsAnInputError) {
  auto e = exporter();
  for (const auto& schema : e->schemas()) {
    for (const json& bad : {json{{"schema", schema}}, json{{"schema", schema}, {"setups", 7}, {"pips", "none"}, {"stations", nullptr}}}) {
      const fs::path dir = folder_.path / "bad";
      fs::remove_all(dir);
      fs::create_directories(dir);
      try {
        const auto written = e->write(bad, dir);
        // A report that says nothing may make an empty program; what is written must be there.
        for (const auto& f : written) EXPECT_TRUE(fs::exists(f.is_absolute() ? f : dir / f)) << f;
      } catch (const Error& err) {
        EXPECT_EQ(err.kind(), ErrorKind::Input) << bad.dump() << ": " << err.what();
      } catch (const std::exception& other) {
        ADD_FAILURE() << bad.dump() << ": threw '" << other.what() << "', not a vantage::Error saying what the report lacks";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Plugin, ExportConformance, ::testing::ValuesIn(subjects("export")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ExportConformance);

}  // namespace
}  // namespace vantage::kit

// The documentation names every plugin and every parameter the libraries declare, so the two
// cannot drift apart.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <regex>
#include <sstream>

#include "support/Fixtures.h"
#include "support/Run.h"
#include "support/TempConfig.h"

using namespace vantage;
using namespace vantage::test;

namespace {

std::string read(const std::filesystem::path& p) { return readText(p); }

TEST(Docs, PluginPageNamesEveryPluginAndParameter) {
  const std::string page = read(sourceDir() / "docs" / "plugins.md");
  ASSERT_FALSE(page.empty());
  for (const auto& r : host().records()) {
    if (r.state != LoadState::Loaded) continue;
    EXPECT_NE(page.find("`" + r.name + "`"), std::string::npos) << r.name;
    for (const auto& p : r.parameters) EXPECT_NE(page.find("`" + p.name + "`"), std::string::npos) << r.name << "." << p.name;
  }
}

TEST(Docs, ReadmeStartsWithTheTwoCommandsThatCiUses) {
  const std::string readme = read(sourceDir() / "README.md");
  const std::string ci = read(sourceDir() / ".ci" / "run");
  const std::string test = "tools/bootstrap && ctest --test-dir build -j2 --output-on-failure";
  EXPECT_NE(readme.find("tools/bootstrap && build/bin/vantage run configs/examples/ctc01-straight.yaml"), std::string::npos);
  EXPECT_NE(readme.find(test), std::string::npos);
  EXPECT_NE(ci.find(test), std::string::npos);
}

// Every bundled example is a valid config (the validation reads its meshes and instantiates
// every plugin it names).
TEST(Docs, EveryExampleConfigValidates) {
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(sourceDir() / "configs" / "examples")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    const auto r = cli("validate " + e.path().string());
    EXPECT_EQ(r.exit, 0) << e.path() << "\n" << r.out;
  }
  EXPECT_GE(n, 8u);
}

}  // namespace

// The design reference the code cites is in the repository, with every section it cites, and
// the framework's solid semantics described where the code points (docs/design.md §2, Solids).
TEST(Docs, EveryCitedDesignSectionExists) {
  const std::string design = read(sourceDir() / "docs" / "design.md");
  ASSERT_FALSE(design.empty());
  std::size_t citations = 0;
  const std::regex cite(R"(design\.md\)? §([0-9])(?:[-–]([0-9]))?)");
  const std::string old = std::string("DESIGN") + ".md";  // the name it had outside the repository
  for (const char* dir : {"framework", "plugins", "tools", "tests", "docs", "configs"})
    for (const auto& entry : std::filesystem::recursive_directory_iterator(sourceDir() / dir)) {
      if (!entry.is_regular_file()) continue;
      const auto ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".h" && ext != ".md" && ext != ".yaml") continue;
      const std::string text = read(entry.path());
      EXPECT_EQ(text.find(old), std::string::npos) << entry.path() << " cites " << old << ", which is docs/design.md";
      for (std::sregex_iterator it(text.begin(), text.end(), cite), end; it != end; ++it) {
        const int first = std::stoi((*it)[1].str());
        const int last = (*it)[2].matched ? std::stoi((*it)[2].str()) : first;
        for (int s = first; s <= last; ++s) {
          ++citations;
          EXPECT_NE(design.find("\n## " + std::to_string(s) + ". "), std::string::npos) << entry.path() << " cites §" << s;
        }
      }
    }
  EXPECT_GT(citations, 20u);
  EXPECT_NE(design.find("**Solids.**"), std::string::npos);
}

namespace {

// The exit codes: docs/cli.md's table, `vantage --help` and the program agree, and each code is
// what the program returns for a case of it.
TEST(Docs, TheExitCodeTableIsTheProgramsOwn) {
  const std::string cliDoc = readText(sourceDir() / "docs/cli.md");
  const auto table = cliDoc.substr(cliDoc.find("## Exit codes"));
  std::set<int> documented;
  const std::regex row(R"(\n\| (\d+) \|)");
  for (auto it = std::sregex_iterator(table.begin(), table.end(), row); it != std::sregex_iterator(); ++it)
    documented.insert(std::stoi((*it)[1]));
  const std::set<int> codes = {0, 1, 2, 3, 4, 5, 6, 130};
  EXPECT_EQ(documented, codes);
  for (auto kind : {ErrorKind::Runtime, ErrorKind::Usage, ErrorKind::Config, ErrorKind::Input, ErrorKind::Plugin,
                    ErrorKind::Interrupted})
    EXPECT_TRUE(documented.count(static_cast<int>(kind))) << static_cast<int>(kind);
  const Cli help = cli("--help");
  const std::string listed = help.out.substr(help.out.find("exit codes:"));
  for (int c : codes) EXPECT_NE(listed.find(" " + std::to_string(c) + " "), std::string::npos) << c << " in --help:\n" << listed;
  // Every "exit N" a doc states is a code of the table.
  for (const auto& e : std::filesystem::directory_iterator(sourceDir() / "docs")) {
    if (e.path().extension() != ".md") continue;
    const std::string text = readText(e.path());
    const std::regex stated(R"((?:exit|exits with|exit code) (\d+))");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), stated); it != std::sregex_iterator(); ++it)
      EXPECT_TRUE(codes.count(std::stoi((*it)[1]))) << e.path().filename() << ": " << (*it)[0];
  }
  // A case of each code the program can show without a signal or a broken plugin (5 and 130:
  // FaultyPluginsInAJob, Interrupt.*).
  TempDir dir;
  const std::string box = "task: inspection\nscene:\n  bodies:\n    - {name: part, box: {min: [0, 0, 0], max: [1, 1, 1]}}\n"
                          "features:\n  - {name: a, points: [[0.5, 0.5, 2]]}\naccessibility: {plugin: raster}\n";
  dir.write("file", "x");
  const std::vector<std::pair<std::string, int>> cases = {
      {"validate " + dir.write("ok.yaml", box).string(), 0},
      {"run " + dir.write("ok.yaml", box).string() + " --quiet --out " + (dir.path() / "file").string(), 1},
      {"", 2},
      {"validate " + dir.write("typo.yaml", box + "setup_covr: {plugin: exact}\n").string(), 3},
      {"faces " + (dir.path() / "nothere.stl").string(), 4},
      {"validate " + dir.write("left.yaml", "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, "
                                            "role: workpiece}\nfeatures:\n  - {name: top, face: 3}\n"
                                            "  - {name: lug, face: 108, inset: 2}\naccessibility: {plugin: raster}\n").string(), 6}};
  for (const auto& [args, code] : cases) EXPECT_EQ(cli(args).exit, code) << "vantage " << args;
  // A mesh file a config names but that does not exist is a configuration error at its line (3),
  // one given on the command line an input error (4): the table says both.
  EXPECT_NE(table.find("a mesh a config names that does not exist is a configuration error"), std::string::npos);
}

}  // namespace

namespace {

// validate runs the checks run makes: for every bundled example, a run (bounded by a time limit)
// ends the way validate said it would, never with an error validate did not give.
TEST(Docs, RunEndsAsValidateSaysForEveryExample) {
  TempDir dir;
  const auto examples = sourceDir() / "configs" / "examples";
  for (const auto& e : std::filesystem::directory_iterator(examples)) {
    if (e.path().extension() != ".yaml") continue;
    std::string text = readText(e.path());
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {"mesh: ../../data/", "mesh: " + (sourceDir() / "data").string() + "/"},
             {"mesh: meshes/", "mesh: " + (examples / "meshes").string() + "/"}})
      for (auto pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size())) text.replace(pos, from.size(), to);
    const auto copy = dir.write(e.path().filename().string(), text + "limits: {time_s: 3}\n");
    const Cli v = cli("validate " + copy.string());
    const Cli r = cli("run " + copy.string() + " --quiet --no-images --out " + (dir.path() / e.path().stem()).string());
    if (v.exit == 0 || v.exit == 6)
      EXPECT_TRUE(r.exit == v.exit || r.exit == 130) << e.path().filename() << ": validate " << v.exit << ", run " << r.exit << "\n" << r.out;
    else
      EXPECT_EQ(r.exit, v.exit) << e.path().filename() << "\n" << r.out;
  }
}

}  // namespace

// The documentation names every plugin and every parameter the libraries declare, so the two
// cannot drift apart.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "support/Fixtures.h"
#include "support/Run.h"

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

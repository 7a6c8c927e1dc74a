// vantage-conformance PLUGIN.so [GoogleTest options]: runs the conformance suites of every kind
// the plugin file provides on each of its plugins (docs/plugins.md, "Conformance"). Exit codes:
// 0 every suite passed, 1 a test failed, 2 the file could not be loaded or gave no plugin, or the
// command line is wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <set>

#include "Kit.h"

namespace fs = std::filesystem;

namespace {

// The kinds this kit has suites for.
const std::set<std::string> kSuites = {"accessibility", "approach", "cone", "export", "mesh", "probe", "set-cover", "visibility"};

int usage() {
  std::cerr << "usage: vantage-conformance PLUGIN.so [GoogleTest options, e.g. --gtest_filter=...]\n"
               "Runs the conformance suites of the kinds the plugin file provides (accessibility, approach,\n"
               "cone, export, mesh, probe, set-cover, visibility) on each of its plugins, with their\n"
               "default parameters.\n"
               "Exit codes: 0 every suite passed, 1 a test failed, 2 the file gave no plugin to check.\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string file;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      usage();
      return 0;
    }
    if (a.rfind("--gtest", 0) != 0 && file.empty()) file = a;
  }
  if (file.empty()) return usage();
  if (!fs::is_regular_file(file)) {
    std::cerr << "vantage-conformance: " << file << ": no such file\n";
    return 2;
  }
  using vantage::kit::host;
  // The file first, so that its plugins are the ones checked even where an installed plugin has
  // the same name; then the installed plugins, the references of some suites.
  host().loadFile(file);
  const fs::path canonical = fs::weakly_canonical(file);
  std::size_t mine = 0;
  for (const auto& r : host().records()) {
    if (r.file != canonical) continue;
    if (r.state != vantage::LoadState::Loaded) {
      std::cerr << "vantage-conformance: " << file << ": " << vantage::toString(r.state) << ": " << r.message << "\n";
      return 2;
    }
    ++mine;
    if (kSuites.count(r.kind)) {
      vantage::kit::addSubject(r.kind, r.name);
      std::cout << "checking " << r.kind << " plugin '" << r.name << "' " << r.version << "\n";
    } else {
      std::cout << "not checked: " << r.kind << " plugin '" << r.name << "' (this kit has no " << r.kind
                << " suite yet; docs/plugins.md, Conformance)\n";
    }
  }
  if (mine == 0) {
    std::cerr << "vantage-conformance: " << file << ": the library provides no plugin\n";
    return 2;
  }
  host().discover();
  ::testing::InitGoogleTest(&argc, argv);
  // The file name is not a GoogleTest option; InitGoogleTest leaves it in argv.
  return RUN_ALL_TESTS() == 0 ? 0 : 1;
}

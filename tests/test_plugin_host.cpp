// The plugin host: discovery, load states that say why, refusal of unknown names with the list
// of available ones, and objects that keep their library alive.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>

#include "support/Fixtures.h"
#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/Accessibility.h"
#include "vantage/Approach.h"
#include "vantage/Exporter.h"
#include "vantage/MeshLoader.h"
#include "vantage/Probe.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"

using namespace vantage;
using namespace vantage::test;

namespace {

const PluginRecord* record(const PluginHost& h, const std::string& name) {
  for (const auto& r : h.records())
    if (r.name == name || r.file.filename() == "vantage_plugin_" + name + ".so") return &r;
  return nullptr;
}

TEST(PluginHost, FindsEveryProjectPluginWithoutEnvironment) {
  PluginHost h;
  h.discover();
  for (const auto& [kind, name] : std::vector<std::pair<std::string, std::string>>{
           {"mesh", "mesh-assimp"}, {"cone", "cubemap"}, {"accessibility", "discrete-gl"}, {"probe", "straight"},
           {"set-cover", "exact"}, {"set-cover", "greedy"}, {"set-cover", "exhaustive"}}) {
    const auto names = h.available(kind);
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << kind << "/" << name;
  }
  for (const auto& r : h.records()) EXPECT_EQ(r.state, LoadState::Loaded) << r.file << ": " << r.message;
}

TEST(PluginHost, UnknownNameListsTheAvailableOnes) {
  try {
    host().factory("set-cover", "exakt");
    FAIL() << "expected PluginError";
  } catch (const PluginError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("exakt"), std::string::npos) << m;
    EXPECT_NE(m.find("exact"), std::string::npos) << m;
    EXPECT_NE(m.find("greedy"), std::string::npos) << m;
    EXPECT_NE(m.find("exhaustive"), std::string::npos) << m;
  }
}

class BadPlugins : public ::testing::Test {
 protected:
  void SetUp() override {
    h.addSearchPath(VANTAGE_TEST_PLUGIN_DIR);
    h.discover();
  }
  PluginHost h;
};

TEST_F(BadPlugins, EachFailureHasItsOwnStateAndReason) {
  struct Expect {
    const char* name;
    LoadState state;
    const char* says;
  };
  for (const auto& e : std::vector<Expect>{{"abi-mismatch", LoadState::AbiMismatch, "ABI"},
                                           {"not-a-plugin", LoadState::NotAPlugin, "vantage_plugin_abi"},
                                           {"garbage", LoadState::NotLoadable, "cannot load"},
                                           {"old-cone", LoadState::InterfaceMismatch, "vantage.ConeRepresentation/0"},
                                           {"beam", LoadState::InterfaceMismatch, "unknown plugin kind"},
                                           {"manifest-throws", LoadState::ManifestError, "manifest exploded"},
                                           {"no-build-record", LoadState::AbiMismatch, "no vantage_plugin_build record"},
                                           {"eigen-aligned", LoadState::AbiMismatch, "EIGEN_MAX_STATIC_ALIGN_BYTES) 32 bytes"},
                                           {"old-strings", LoadState::AbiMismatch, "(_GLIBCXX_USE_CXX11_ABI) 0 in the library, 1 here"}}) {
    const PluginRecord* r = record(h, e.name);
    ASSERT_NE(r, nullptr) << e.name;
    EXPECT_EQ(r->state, e.state) << e.name << ": " << r->message;
    EXPECT_NE(r->message.find(e.says), std::string::npos) << e.name << ": " << r->message;
  }
}

TEST_F(BadPlugins, AMisbuiltLibraryIsRefusedNamingTheTypesThatDiffer) {
  // Built with EIGEN_MAX_STATIC_ALIGN_BYTES=32 (what -mavx does to Eigen): an Isometry3 is
  // 32-byte aligned there, so every type holding one lies differently.
  const PluginRecord* eigen = record(h, "eigen-aligned");
  ASSERT_NE(eigen, nullptr);
  for (const char* says : {"Isometry3 (128 bytes, 32-aligned in the library, 128 bytes, 16-aligned here)", "SolidPrimitive",
                           "rebuild the plugin", "the library was built by"})
    EXPECT_NE(eigen->message.find(says), std::string::npos) << says << " in: " << eigen->message;
  // The pre-C++11 std::string is one pointer: every type holding a string is smaller there.
  const PluginRecord* strings = record(h, "old-strings");
  ASSERT_NE(strings, nullptr);
  EXPECT_NE(strings->message.find("std::string (8 bytes, 8-aligned in the library, 32 bytes, 8-aligned here)"), std::string::npos)
      << strings->message;
  // Neither library's factory was registered.
  EXPECT_THROW(h.factory("cone", "misbuilt-cone"), PluginError);
}

TEST_F(BadPlugins, DuplicateNameKeepsTheFirstAndSaysSo) {
  // The project's plugin folder comes first in the search path, so the real cubemap wins.
  bool sawDuplicate = false;
  for (const auto& r : h.records())
    if (r.name == "cubemap" && r.state == LoadState::Duplicate) {
      sawDuplicate = true;
      EXPECT_NE(r.message.find("already loaded"), std::string::npos);
    }
  EXPECT_TRUE(sawDuplicate);
  EXPECT_EQ(h.factory("cone", "cubemap").version, "1.0.0");
}

TEST_F(BadPlugins, ThrowingFactoryBecomesAPluginErrorNamingThePlugin) {
  try {
    h.create<ConeRepresentation>("cone", "throwing-cone", {});
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("throwing-cone"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no licence found"), std::string::npos);
  }
}

TEST_F(BadPlugins, ANameThatFailedToLoadIsExplained) {
  try {
    h.factory("cone", "old-cone");
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("interface-mismatch"), std::string::npos) << e.what();
  }
}

TEST(PluginHost, WrongInterfaceIsRefused) {
  EXPECT_THROW(host().create<SetCoverSolver>("cone", "cubemap", {}), PluginError);
}

// factoryOf<Interface> takes the kind and the interface id from the interface, and they are the
// pair the host expects; every loaded factory's kind and id agree the same way.
TEST(PluginHost, FactoriesTakeTheirKindAndInterfaceFromTheInterface) {
  struct Solver final : SetCoverSolver {
    SetCoverCapabilities capabilities() const override { return {}; }
    SetCoverResult solve(const SetCoverProblem&, const Termination&) override { return {}; }
  };
  const PluginFactory f = factoryOf<SetCoverSolver>("mine", "0.1.0", "a test solver", {}, [](const ParamValues&) { return new Solver(); });
  EXPECT_EQ(f.kind, "set-cover");
  EXPECT_EQ(f.interfaceId, SetCoverSolver::kInterfaceId);
  EXPECT_EQ(f.name, "mine");
  std::unique_ptr<Plugin> made(f.create({}));
  EXPECT_NE(dynamic_cast<SetCoverSolver*>(made.get()), nullptr);
  for (const auto& [kind, id] : std::vector<std::pair<std::string, std::string>>{
           {MeshLoader::kKind, MeshLoader::kInterfaceId}, {ConeRepresentation::kKind, ConeRepresentation::kInterfaceId},
           {AccessibilityBackend::kKind, AccessibilityBackend::kInterfaceId}, {ProbeModel::kKind, ProbeModel::kInterfaceId},
           {VisibilityBackend::kKind, VisibilityBackend::kInterfaceId}, {SetCoverSolver::kKind, SetCoverSolver::kInterfaceId},
           {ApproachVerifier::kKind, ApproachVerifier::kInterfaceId}, {PlanExporter::kKind, PlanExporter::kInterfaceId}})
    EXPECT_EQ(interfaceIdForKind(kind), id) << kind;
  for (const auto& r : host().records()) {
    if (r.state != LoadState::Loaded) continue;
    EXPECT_EQ(interfaceIdForKind(r.kind), r.interfaceId) << r.name;
  }
}

TEST(PluginHost, ParametersAreCheckedAtCreation) {
  ParamValues p;
  p.set("resolution", std::int64_t{0});
  EXPECT_THROW(host().create<ConeRepresentation>("cone", "cubemap", p), PluginError);
  ParamValues q;
  q.set("no_such_parameter", 1.0);
  EXPECT_THROW(host().create<ConeRepresentation>("cone", "cubemap", q), PluginError);
}

TEST(PluginHost, ObjectsOutliveTheHostThatLoadedThem) {
  ConePtr cone;
  {
    PluginHost local;
    local.discover();
    auto rep = local.create<ConeRepresentation>("cone", "cubemap", {});
    cone = rep->full();
  }  // host and representation gone; the library must still be mapped
  EXPECT_TRUE(cone->isFull());
  EXPECT_NEAR(cone->complement()->solidAngle(), 0.0, 1e-12);
  EXPECT_NEAR(cone->solidAngle(), 4 * M_PI, 1e-9);
}

// The trust model (docs/plugins.md, "Trust"): a config names folders, and the libraries in them
// run as they load; the constructor library leaves a mark when its code runs.
class Trust : public ::testing::Test {
 protected:
  void SetUp() override {
    mark = dir.path() / "constructor-ran";
    ::setenv("VANTAGE_TEST_CONSTRUCTOR_MARK", mark.c_str(), 1);
    config = dir.write("c.yaml", std::string("task: inspection\nplugin_path: [") + VANTAGE_TEST_CONSTRUCTOR_DIR +
                                     "]\nscene:\n  bodies:\n    - {name: part, box: {min: [0, 0, 0], max: [1, 1, 1]}}\n"
                                     "features:\n  - {name: p, points: [[0.5, 0.5, 2]]}\nprobe: {plugin: straight}\n"
                                     "accessibility: {plugin: discrete-gl, params: {resolution: 8}}\noutput: {images: false}\n");
  }
  void TearDown() override { ::unsetenv("VANTAGE_TEST_CONSTRUCTOR_MARK"); }
  bool ran() const { return std::filesystem::exists(mark); }
  /// A copy of the constructor library in a folder of the test's, with these modes.
  std::filesystem::path copyInto(const std::string& folder, mode_t folderMode, mode_t fileMode) const {
    const auto d = dir.path() / folder;
    std::filesystem::create_directories(d);
    const auto f = d / "vantage_plugin_constructor.so";
    std::filesystem::copy_file(std::filesystem::path(VANTAGE_TEST_CONSTRUCTOR_DIR) / "vantage_plugin_constructor.so", f);
    EXPECT_EQ(::chmod(f.c_str(), fileMode), 0);
    EXPECT_EQ(::chmod(d.c_str(), folderMode), 0);
    return d;
  }
  TempDir dir;
  std::filesystem::path mark, config;
};

TEST_F(Trust, AConfigsPluginFolderRunsNoCodeUnlessTheUserAllowsIt) {
  for (const std::string cmd : {"validate ", "run ", "bench "}) {
    const Cli r = cli(cmd + config.string() + " --quiet" + (cmd == "validate " ? "" : " --out " + (dir.path() / "out").string()));
    EXPECT_EQ(r.exit, 3) << cmd << r.out;
    EXPECT_NE(r.out.find("c.yaml:2"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("is not trusted"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--allow-config-plugins"), std::string::npos) << r.out;
    EXPECT_FALSE(ran()) << cmd << "loaded the config's library";
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "out" / "report.json"));
  const Cli allowed = cli("validate " + config.string() + " --allow-config-plugins");
  EXPECT_EQ(allowed.exit, 0) << allowed.out;
  EXPECT_TRUE(ran()) << "--allow-config-plugins loads the folder";
}

TEST_F(Trust, AFolderTheUserTrustsNeedsNoOptIn) {
  const Cli flag = cli("validate " + config.string() + " --plugin-path " + VANTAGE_TEST_CONSTRUCTOR_DIR);
  EXPECT_EQ(flag.exit, 0) << flag.out;
  EXPECT_TRUE(ran());
  std::filesystem::remove(mark);
  // The user's list, one folder a line.
  ::setenv("XDG_CONFIG_HOME", (dir.path() / "xdg").c_str(), 1);
  std::filesystem::create_directories(dir.path() / "xdg/vantage");
  dir.write("xdg/vantage/plugin-path", std::string("# trusted by me\n") + VANTAGE_TEST_CONSTRUCTOR_DIR + "\n");
  const Cli listed = cli("validate " + config.string());
  ::unsetenv("XDG_CONFIG_HOME");
  EXPECT_EQ(listed.exit, 0) << listed.out;
  EXPECT_TRUE(ran());
}

TEST_F(Trust, LibrariesOthersCanReplaceAreNotOpened) {
  struct Case {
    const char* folder;
    mode_t folderMode, fileMode;
    bool loads;
  };
  for (const auto& c : std::vector<Case>{{"file-o+w", 0755, 0757, false},
                                         {"folder-o+w", 0777, 0755, false},
                                         {"folder-sticky", 01777, 0755, true},
                                         {"plain", 0755, 0755, true}}) {
    std::filesystem::remove(mark);
    const auto folder = copyInto(c.folder, c.folderMode, c.fileMode);
    PluginHost h;
    h.addSearchPath(folder);
    h.discover();
    const PluginRecord* r = record(h, "constructor");
    ASSERT_NE(r, nullptr) << c.folder;
    EXPECT_EQ(ran(), c.loads) << c.folder;
    if (c.loads) {
      EXPECT_EQ(r->state, LoadState::NotAPlugin) << c.folder << ": " << r->message;
    } else {
      EXPECT_EQ(r->state, LoadState::Untrusted) << c.folder;
      EXPECT_NE(r->message.find("writable by other users"), std::string::npos) << r->message;
      EXPECT_NE(r->message.find("chmod o-w"), std::string::npos) << r->message;
    }
    ::chmod(folder.c_str(), 0755);
  }
  // `vantage plugins` says why.
  std::filesystem::remove(mark);
  copyInto("listed", 0777, 0755);
  const Cli r = cli("plugins --plugin-path " + (dir.path() / "listed").string());
  ::chmod((dir.path() / "listed").c_str(), 0755);
  EXPECT_NE(r.out.find("untrusted"), std::string::npos) << r.out;
  EXPECT_FALSE(ran());
}

}  // namespace

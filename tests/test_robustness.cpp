// Robustness (docs/robustness.md): the bad-input catalogue, each case with the exact outcome
// expected (a clear error naming the problem and its exit code, or a documented, warned-about
// result); resource limits; whole-report determinism across runs and thread counts; plugins
// that misbehave at run time, caught at the host's boundary.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <map>
#include <thread>

#include "support/Run.h"
#include "support/Subdivide.h"
#include "support/TempConfig.h"
#include "vantage/Guard.h"
#include "vantage/planning/Limits.h"

using namespace vantage;
using namespace vantage::test;

namespace {

// A 10 mm cube as OBJ: the mesh the catalogue's configs start from, alone or damaged.
const char* kCubeVertices = "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\nv 0 10 10\n";
const char* kCubeFaces =
    "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

/// A bundled example's text with its relative mesh paths made absolute (data/ as @DATA@, the
/// examples' own meshes/ as their full path), to be written elsewhere with one value changed.
std::string exampleText(const std::string& name) {
  std::string text = readText(sourceDir() / "configs/examples" / name);
  for (auto pos = text.find("../../data"); pos != std::string::npos; pos = text.find("../../data")) text.replace(pos, 10, "@DATA@");
  const std::string meshes = (sourceDir() / "configs/examples/meshes/").string();
  for (auto pos = text.find("mesh: meshes/"); pos != std::string::npos; pos = text.find("mesh: meshes/", pos + meshes.size()))
    text.replace(pos + 6, 7, meshes);
  return text;
}

std::string binaryStl(std::uint32_t claimed, std::size_t triangles) {
  std::string s(80, ' ');
  s.append(reinterpret_cast<const char*>(&claimed), 4);
  s.append(triangles * 50, '\0');
  return s;
}

// The config of every case: @MESH@ is the case's mesh, @EXTRA@ extra top-level keys,
// @ACC@ the accessibility section, @FEATURES@ the feature list.
const char* kConfig =
    "task: inspection\n"
    "@EXTRA@"
    "scene:\n"
    "  bodies:\n"
    "    - {name: part, mesh: @MESH@, role: workpiece}\n"
    "features:\n"
    "@FEATURES@"
    "accessibility: @ACC@\n"
    "output: {dir: out, images: false}\n";

struct Case {
  std::string name;
  std::map<std::string, std::string> files;  ///< written next to the config
  std::string mesh = "cube.obj";
  std::string extra;
  std::string accessibility = "{plugin: raster, params: {resolution: 16}}";
  std::string features = "  - {name: top, points: [[5, 5, 10]], normals: [[0, 0, 1]]}\n";
  int exit = 0;                        ///< documented exit code (docs/cli.md)
  std::vector<std::string> says;       ///< in the output (error or warning)
  std::vector<std::string> reportSays; ///< in the report's warnings or the body's diagnostics
};

std::string fill(std::string text, const Case& c) {
  auto put = [&](const std::string& key, const std::string& value) {
    const auto at = text.find(key);
    text.replace(at, key.size(), value);
  };
  put("@EXTRA@", c.extra);
  put("@MESH@", c.mesh);
  put("@FEATURES@", c.features);
  put("@ACC@", c.accessibility);
  return text;
}

// Each case names, with designated initializers, only the fields that differ from the defaults.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
std::vector<Case> catalogue() {
  const std::string cube = std::string(kCubeVertices) + kCubeFaces;
  std::vector<Case> cases;
  auto add = [&](Case c) {
    if (c.files.empty() && c.mesh == "cube.obj") c.files["cube.obj"] = cube;
    if (!c.files.count("cube.obj")) c.files["cube.obj"] = cube;
    cases.push_back(std::move(c));
  };
  // Meshes.
  add({.name = "empty file", .files = {{"empty.stl", ""}}, .mesh = "empty.stl", .exit = 4, .says = {"empty.stl", "the file is empty"}});
  add({.name = "truncated binary STL", .files = {{"cut.stl", binaryStl(1000, 2)}}, .mesh = "cut.stl", .exit = 4,
       .says = {"cut.stl", "cannot read the mesh"}});
  add({.name = "NaN coordinate", .files = {{"nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"}},
       .mesh = "nan.obj", .exit = 4, .says = {"nan.obj", "NaN or infinite coordinate"}});
  add({.name = "infinite coordinate", .files = {{"inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"}},
       .mesh = "inf.obj", .exit = 4, .says = {"inf.obj", "NaN or infinite coordinate"}});
  add({.name = "zero-area and duplicate triangles",
       .files = {{"dup.obj", std::string(kCubeVertices) + kCubeFaces + "f 1 3 2\nf 1 1 2\nf 1 2 2\n"}}, .mesh = "dup.obj",
       .says = {"2 degenerate triangles removed", "1 duplicate triangles removed"},
       .reportSays = {"2 degenerate triangles removed", "1 duplicate triangles removed"}});
  add({.name = "open mesh", .files = {{"open.obj", std::string(kCubeVertices) + "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\n"}},
       .mesh = "open.obj", .says = {"open edges: the mesh is not closed"}, .reportSays = {"4 open edges: the mesh is not closed"}});
  add({.name = "non-manifold mesh", .files = {{"fin.obj", std::string(kCubeVertices) + "v 5 20 10\n" + kCubeFaces + "f 7 8 9\nf 7 9 8\n"}},
       .mesh = "fin.obj", .says = {"non-manifold"}, .reportSays = {"non-manifold"}});
  add({.name = "missing mesh file", .mesh = "nowhere.stl", .exit = 3, .says = {"nowhere.stl", "file not found"}});
  // assimp logs this and clamps the index to the last vertex; the loader refuses it.
  add({.name = "an OFF face index past the vertex list",
       .files = {{"index.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 9\n"}},
       .mesh = "index.off", .exit = 4, .says = {"index.off", "a face refers to a vertex past the vertex list"}});
  // Found by the PLY fuzzer: assimp's reader loops forever on this header; the reader is stopped.
  add({.name = "a file the reader loops on",
       .files = {{"loops.ply", readText(sourceDir() / "tests/fuzz/regressions/ply-reader-loops.ply")}}, .mesh = "loops.ply",
       .exit = 4, .says = {"loops.ply", "did not finish within 10 s"}});
  add({.name = "mesh of an unknown format", .files = {{"part.xyz", "1 2 3\n"}}, .mesh = "part.xyz", .exit = 4,
       .says = {"part.xyz", "No suitable reader"}});
  // Features and the probe.
  add({.name = "a point inside the solid", .features = "  - {name: buried, points: [[5, 5, 5]], normals: [[0, 0, 1]]}\n",
       .says = {"feature 'buried' point 0 lies inside body 'part'"}, .reportSays = {"lies inside body 'part'"}});
  add({.name = "a face that does not exist", .features = "  - {name: f, face: 99, samples: 2}\n", .exit = 3, .says = {"features[0]", "99"}});
  add({.name = "a NaN point", .features = "  - {name: top, points: [[5, .nan, 10]]}\n", .exit = 3,
       .says = {"features[0].points[0][1]", "NaN is not a valid value"}});
  add({.name = "resolution 0", .accessibility = "{plugin: raster, params: {resolution: 0}}", .exit = 3,
       .says = {"accessibility.params.resolution", "out of range"}});
  add({.name = "resolution 10^6", .accessibility = "{plugin: raster, params: {resolution: 1000000}}", .exit = 3,
       .says = {"accessibility.params.resolution", "out of range"}});
  add({.name = "a probe longer than the world", .extra = "probe: {plugin: straight, params: {far: 1e9}}\n",
       .says = {"reaches beyond twice the scene's extent", "half-line"}, .reportSays = {"half-line"}});
  add({.name = "a negative radius", .extra = "probe: {plugin: straight, params: {radius: -1}}\n", .exit = 3,
       .says = {"probe.params.radius", "out of range"}});
  add({.name = "units mismatch (a mesh in metres, the config in mm)",
       .files = {{"metres.obj", "v 0 0 0\nv 0.01 0 0\nv 0.01 0.01 0\nv 0 0.01 0\nv 0 0 0.01\nv 0.01 0 0.01\nv 0.01 0.01 0.01\nv 0 0.01 0.01\n" +
                                  std::string(kCubeFaces)}},
       .mesh = "metres.obj", .says = {"outside the scene", "check the units"}, .reportSays = {"check the units"}});
  // The config itself.
  add({.name = "a misspelt key", .extra = "setup_covr: {plugin: exact}\n", .exit = 3, .says = {"setup_covr", "setup_cover"}});
  add({.name = "an unknown plugin", .accessibility = "{plugin: rastr}", .exit = 3, .says = {"accessibility.plugin", "did you mean 'raster'"}});
  // Limits.
  add({.name = "more memory than allowed", .extra = "limits: {memory_mb: 64}\n", .exit = 1,
       .says = {"would need about", "limits.memory_mb allows (64 MiB)"}});
  add({.name = "a job beyond the machine's memory", .accessibility = "{plugin: raster, params: {resolution: 1024}}",
       .features = [] {
         std::string f;
         for (int i = 0; i < 500; ++i) f += "  - {name: f" + std::to_string(i) + ", face: 5, samples: 1000}\n";
         return f;
       }(),
       .exit = 1, .says = {"would need about", "cones", "this machine has available"}});
  add({.name = "a time limit", .extra = "limits: {time_s: 0.001}\n",
       .features = "  - {name: top, face: 5, samples: 400}\n", .exit = 130, .says = {"the time limit (limits.time_s = 0.001 s) was reached"}});
  return cases;
}
#pragma GCC diagnostic pop

TEST(BadInput, EveryCaseOfTheCatalogueHasItsDocumentedOutcome) {
  for (const Case& c : catalogue()) {
    SCOPED_TRACE(c.name);
    TempDir dir;
    for (const auto& [file, bytes] : c.files) dir.write(file, bytes);
    const auto config = dir.write("case.yaml", fill(kConfig, c));
    // A case that hangs is killed after 5 minutes (exit 124) and fails instead of stalling the suite.
    const Cli r = cli("run " + config.string() + " --out " + (dir.path() / "out").string() + " --no-images", 300);
    EXPECT_EQ(r.exit, c.exit) << r.out;
    for (const auto& s : c.says) EXPECT_NE(r.out.find(s), std::string::npos) << "expected '" << s << "' in:\n" << r.out;
    if (c.exit == 0) {
      const json report = readJson(dir.path() / "out" / "report.json");
      std::string notes = report["warnings"].dump() + report["scene"]["bodies"].dump();
      for (const auto& s : c.reportSays) EXPECT_NE(notes.find(s), std::string::npos) << "expected '" << s << "' in the report";
    }
    if (c.exit != 0) {
      EXPECT_EQ(r.out.find("internal error"), std::string::npos) << r.out;
    }
  }
}

// The memory estimate is of the right size: above the measured peak for a job dominated by its
// cones and candidates, and not absurdly above it.
TEST(Limits, TheMemoryEstimateBoundsTheMeasuredPeak) {
  TempDir dir;
  Case c;
  c.accessibility = "{plugin: raster, params: {resolution: 512}}";
  c.features = "  - {name: top, face: 5, samples: 100}\n  - {name: side, face: 1, samples: 100}\n";
  dir.write("cube.obj", std::string(kCubeVertices) + kCubeFaces);
  const json r = runToReport(dir.write("case.yaml", fill(kConfig, c)), dir.path() / "out");
  const double estimate = r["memory"]["estimate"]["total_mb"], peak = r["memory"]["peak_mb"];
  RecordProperty("estimate_mb", std::to_string(estimate));
  RecordProperty("peak_mb", std::to_string(peak));
  EXPECT_GT(r["memory"]["estimate"]["parts_mb"]["cones"].get<double>(), 5.0);
  // The test process holds more than a job (the suite's own data): the bound is loose below.
  // AddressSanitizer's shadow memory and quarantine add to the peak: no lower bound there.
  EXPECT_LT(estimate, 4 * peak);
  if (!kSanitized) {
    EXPECT_GT(estimate, 0.5 * peak);
  }
}

// The same config gives the same report, apart from timings and memory use, on every run and
// with one thread or two (the bundled example, with each multi-threaded backend).
TEST(Determinism, SameReportOnEveryRunAndWithOneOrTwoThreads) {
  TempDir dir;
  const std::string example = readText(sourceDir() / "configs/examples/ctc01-straight.yaml");
  for (const char* backend : {"raster", "embree"}) {
    std::vector<json> reports;
    for (int threads : {1, 2, 2}) {
      std::string text = example;
      const auto at = text.find("accessibility:");
      text.replace(at, text.find('\n', at) - at,
                   "accessibility: {plugin: " + std::string(backend) + ", params: {resolution: 32, threads: " +
                       std::to_string(threads) + "}}");
      const auto mesh = text.find("../../data/");
      if (mesh != std::string::npos) text.replace(mesh, 11, "@DATA@/");
      json r = runToReport(dir.write("t.yaml", text), dir.path() / ("out" + std::to_string(reports.size())));
      for (const char* volatileKey : {"timings_s", "memory", "config", "config_file"}) r.erase(volatileKey);
      r["plugins"]["accessibility"]["params"].erase("threads");
      reports.push_back(r);
    }
    EXPECT_EQ(reports[1], reports[2]) << backend << ": two runs with two threads differ";
    EXPECT_EQ(reports[0], reports[1]) << backend << ": one thread and two threads differ";
  }
}

// Stops the job (the process-wide interrupt, as Ctrl-C or a time limit does) once a third of the
// cones stage is done, whatever the machine's speed.
class InterruptPartWay final : public ProgressReporter {
 public:
  void begin(const std::string& stage, std::size_t total) override {
    cones_ = stage.rfind("cones", 0) == 0;
    total_ = total;
  }
  void advance(std::size_t done) override {
    if (cones_ && 3 * done >= total_) Termination::interrupt();
  }
  void end() override {}
  void message(const std::string&) override {}

 private:
  std::atomic<bool> cones_{false};
  std::atomic<std::size_t> total_{0};
};

TEST(Interrupt, AStoppedJobWritesTheFeaturesItFinished) {
  // Many small features on CTC-01; the job is stopped part of the way through the accessibility
  // stage, which runs in chunks of features: the partial report holds the finished ones, each
  // with the cones of a complete run, and names the rest as pending.
  TempDir dir;
  std::string features;
  for (int i = 0; i < 24; ++i) features += "  - {name: f" + std::to_string(i) + ", face: 3, samples: 150}\n";
  const std::string base = "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}\n"
                           "features:\n" + features + "accessibility: {plugin: raster, params: {resolution: 128}}\n"
                           "output: {images: false}\n";
  const auto config = dir.write("job.yaml", base);
  const json full = runToReport(config, dir.path() / "full");
  app::RunOptions opt;
  opt.outputOverride = dir.path() / "limited";
  opt.images = false;
  InterruptPartWay progress;
  try {
    app::runConfig(config, host(), progress, opt);
    ADD_FAILURE() << "the job was not stopped";
  } catch (const InterruptedError& e) {
    EXPECT_NE(std::string(e.what()).find("features finished are in"), std::string::npos) << e.what();
  }
  Termination::clearInterrupt();
  const json part = readJson(dir.path() / "limited/report.json");
  EXPECT_EQ(part.at("status"), "interrupted");
  EXPECT_EQ(part.at("stopped_in"), "accessibility");
  EXPECT_EQ(part.at("features").size() + part.at("pending").size(), 24u);
  EXPECT_GT(part.at("features").size(), 0u);
  EXPECT_GT(part.at("pending").size(), 0u);
  for (std::size_t i = 0; i < part["features"].size(); ++i) {
    EXPECT_EQ(part["features"][i].at("name"), full["features"][i].at("name"));
    EXPECT_EQ(part["features"][i].at("gac"), full["features"][i].at("gac")) << part["features"][i]["name"];
    EXPECT_EQ(part["features"][i].at("wgac"), full["features"][i].at("wgac"));
  }
  if (!part["pending"].empty()) {
    EXPECT_EQ(part["pending"][0], full["features"][part["features"].size()].at("name"));
  }
}

TEST(Interrupt, AStopDuringApproachPlanningKeepsEveryFeaturesCones) {
  // Ctrl-C (the process-wide interrupt) while the first approach path is verified: the cones are
  // all done, so the partial report has every feature and none pending.
  TempDir dir;
  app::RunOptions opt;
  opt.outputOverride = dir.path() / "out";
  opt.images = false;
  opt.approachObserver = [](const app::ApproachEvent&) { Termination::interrupt(); };
  const auto config = sourceDir() / "configs/examples/tslot-approach.yaml";
  try {
    app::runConfig(config, host(), NullProgress::instance(), opt);
    ADD_FAILURE() << "the job was not stopped";
  } catch (const InterruptedError& e) {
    EXPECT_NE(std::string(e.what()).find("features finished are in"), std::string::npos) << e.what();
  }
  Termination::clearInterrupt();
  const json part = readJson(dir.path() / "out/report.json");
  EXPECT_EQ(part.at("status"), "interrupted");
  EXPECT_EQ(part.at("stopped_in"), "planning");
  EXPECT_TRUE(part.at("pending").empty());
  const json full = runToReport(config, dir.path() / "full");
  ASSERT_EQ(part.at("features").size(), full.at("features").size());
  for (std::size_t i = 0; i < full["features"].size(); ++i) EXPECT_EQ(part["features"][i].at("gac"), full["features"][i].at("gac"));
}

// Plugins that load and then misbehave: every fault becomes a PluginError naming the plugin.
class FaultyPlugins : public ::testing::Test {
 protected:
  void SetUp() override {
    h.addSearchPath(VANTAGE_TEST_PLUGIN_DIR);
    h.discover();
  }
  template <class I>
  std::shared_ptr<I> make(const std::string& kind, const std::string& name, const std::string& fault) {
    ParamValues p = ParamValues::defaults(h.factory(kind, name).parameters);
    p.set("fault", fault);
    return guarded(h.create<I>(kind, name, p));
  }
  static void expectPluginError(const std::function<void()>& f, const std::string& plugin, const std::string& says) {
    try {
      f();
      ADD_FAILURE() << "no error; expected one naming " << plugin;
    } catch (const PluginError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + plugin + "'"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  }
  PluginHost h;
};

TEST_F(FaultyPlugins, AccessibilityBackendFaultsAreCaughtAtTheBoundary) {
  auto rep = h.create<ConeRepresentation>("cone", "cubemap", ParamValues::defaults(h.factory("cone", "cubemap").parameters));
  const std::vector<Vec3> points = {Vec3(0, 0, 1), Vec3(0, 0, 2)};
  const std::vector<std::pair<std::string, std::string>> faults = {
      {"throw", "failed: segment tree corrupted"},
      {"throw-int", "not a std::exception"},
      {"wrong-count", "returned 1 cones for 2 queries"},
      {"null", "no cone (null) for query 1"},
      {"nan", "solid angle of nan sr for query 0"}};
  for (const auto& [fault, says] : faults) {
    auto b = make<AccessibilityBackend>("accessibility", "faulty-cones", fault);
    EXPECT_EQ(b->pluginName(), "faulty-cones");
    expectPluginError([&] { b->pointCones({points, Segment{}}, *rep, Termination(), NullProgress::instance()); }, "faulty-cones",
                      says);
  }
  auto b = make<AccessibilityBackend>("accessibility", "faulty-cones", "throw-on-obstacles");
  expectPluginError([&] { b->setObstacles(ObstacleSet{}); }, "faulty-cones", "_M_range_check");
  auto fine = make<AccessibilityBackend>("accessibility", "faulty-cones", "none");
  EXPECT_EQ(fine->pointCones({points, Segment{}}, *rep, Termination(), NullProgress::instance()).size(), 2u);
}

TEST_F(FaultyPlugins, SetCoverAndVisibilityFaultsAreCaughtAtTheBoundary) {
  SetCoverProblem problem;
  problem.columns = 2;
  problem.rows = {boost::dynamic_bitset<>(2, 3ul)};
  for (const auto& [fault, says] : std::vector<std::pair<std::string, std::string>>{
           {"throw", "failed: matrix not positive definite"}, {"out-of-range", "chose row 4 of a problem with 1 rows"},
           {"uncovered", "leaves column 0 uncovered"}, {"nan-cost", "cost of nan"}}) {
    auto s = make<SetCoverSolver>("set-cover", "faulty-cover", fault);
    expectPluginError([&] { s->solve(problem, Termination()); }, "faulty-cover", says);
  }
  VisibilityProblem vp;
  vp.targets.resize(2);
  vp.positions = {Vec3(0, 0, 1), Vec3(0, 0, 2)};
  for (const auto& [fault, says] : std::vector<std::pair<std::string, std::string>>{
           {"throw", "failed: BVH build failed"}, {"wrong-shape", "a matrix of 1 x 2 for 2 positions and 2 targets"},
           {"short-row", "row 0 of 3 targets, expected 2"}}) {
    auto v = make<VisibilityBackend>("visibility", "faulty-visibility", fault);
    expectPluginError([&] { v->compute(vp, Termination(), NullProgress::instance()); }, "faulty-visibility", says);
  }
}

TEST_F(FaultyPlugins, ProbeResultsAreCheckedAtTheBoundary) {
  auto rep = h.create<ConeRepresentation>("cone", "cubemap", ParamValues::defaults(h.factory("cone", "cubemap").parameters));
  auto backend = make<AccessibilityBackend>("accessibility", "faulty-cones", "none");
  const Scene scene;
  Termination stop;
  ProbeContext ctx{scene, *backend, *rep, stop, NullProgress::instance()};
  std::vector<Feature> features(2);
  features[0].name = "first";
  features[1].name = "second";
  for (const auto& [fault, says] : std::vector<std::pair<std::string, std::string>>{
           {"wrong-count", "returned 1 results for 2 features"},
           {"no-gac", "(feature 'first') returned no cone (null) for query 0"},
           {"points-without-cones", "(feature 'first') returned 0 point cones for 1 points"}}) {
    ParamValues p = ParamValues::defaults(h.factory("probe", "faulty-probe").parameters);
    p.set("fault", fault);
    auto probe = h.create<ProbeModel>("probe", "faulty-probe", p);
    expectPluginError([&] { analyseChecked(*probe, ctx, features); }, "faulty-probe", says);
  }
}

// End to end: a job whose backend misbehaves stops with exit code 5 and the plugin's name.
TEST(FaultyPluginsInAJob, ExitCodeFiveNamingThePlugin) {
  TempDir dir;
  Case c;
  c.extra = std::string("plugin_path: [") + VANTAGE_TEST_PLUGIN_DIR + "]\n";
  c.accessibility = "{plugin: faulty-cones, params: {fault: wrong-count}}";
  dir.write("cube.obj", std::string(kCubeVertices) + kCubeFaces);
  const Cli r = cli("run " + dir.write("case.yaml", fill(kConfig, c)).string() + " --allow-config-plugins --out " +
                    (dir.path() / "out").string());
  EXPECT_EQ(r.exit, 5) << r.out;
  EXPECT_NE(r.out.find("accessibility backend 'faulty-cones' returned 0 cones for 1 queries"), std::string::npos) << r.out;
}

}  // namespace

namespace {

// Big input: FTC-10 (18,030 triangles) subdivided three times, 1,153,920 triangles, as a binary
// STL, loaded and planned at N = 64 by the `vantage` program; its load time and peak memory are
// recorded (docs/robustness.md has the figures of this machine).
TEST(BigInput, AMillionTriangleMeshLoadsAndRunsAtN64) {
  if (kSanitized) GTEST_SKIP() << "a timing-scale job: not under the sanitizers";
  TempDir dir;
  TriangleMesh mesh = loadScene("nist_ftc10.stl").bodies[0].mesh;
  for (int k = 0; k < 3; ++k) mesh = subdivide(mesh);
  ASSERT_GE(mesh.triangleCount(), 1000000u);
  writeBinaryStl(dir.path() / "big.stl", mesh);
  mesh = TriangleMesh();
  Case c;
  c.mesh = "big.stl";
  c.accessibility = "{plugin: embree, params: {resolution: 64}}";
  c.features = "  - {name: a, face: 0, samples: 4, inset: 0}\n  - {name: b, face: 10, samples: 4, inset: 0}\n"
               "  - {name: c, face: 40, samples: 4, inset: 0}\n";
  const auto config = dir.write("big.yaml", fill(kConfig, c));
  const Cli r = cli("run " + config.string() + " --out " + (dir.path() / "out").string() + " --no-images", 600);
  ASSERT_EQ(r.exit, 0) << r.out;
  const json report = readJson(dir.path() / "out" / "report.json");
  EXPECT_GE(report["scene"]["triangles"].get<std::size_t>(), 1000000u);
  EXPECT_EQ(report["features"].size(), 3u);
  const double peak = report["memory"]["peak_mb"];
  RecordProperty("triangles", std::to_string(report["scene"]["triangles"].get<std::size_t>()));
  RecordProperty("load_s", std::to_string(report["timings_s"]["load"].get<double>()));
  RecordProperty("accessibility_s", std::to_string(report["timings_s"]["accessibility"].get<double>()));
  RecordProperty("total_s", std::to_string(report["timings_s"]["total"].get<double>()));
  RecordProperty("peak_mb", std::to_string(peak));
  RecordProperty("estimate_mb", std::to_string(report["memory"]["estimate"]["total_mb"].get<double>()));
  std::printf("1M triangles: load %.1f s, accessibility %.1f s, total %.1f s, peak %.0f MiB (estimate %.0f MiB)\n",
              report["timings_s"]["load"].get<double>(), report["timings_s"]["accessibility"].get<double>(),
              report["timings_s"]["total"].get<double>(), peak, report["memory"]["estimate"]["total_mb"].get<double>());
  EXPECT_LT(peak, 8192.0) << "a million triangles should fit well within this machine's memory";
}

}  // namespace

// Configs and meshes are read from regular files only: a FIFO would block the reader (its
// watchdog never fired: it waited for the writer before starting), /dev/zero would feed it
// without end, a folder is no file. Each is refused at once, naming the path.
TEST(BadInput, FifosDevicesAndFoldersAreRefusedAtOnce) {
  TempDir dir;
  const auto fifo = dir.path() / "part.stl";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto config = dir.write("c.yaml", "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: part.stl}\n"
                                          "features:\n  - {name: a, points: [[0, 0, 500]]}\naccessibility: {plugin: raster}\n");
  const auto mesh = cli("validate " + config.string(), 20);
  EXPECT_EQ(mesh.exit, 4) << mesh.out;
  EXPECT_NE(mesh.out.find("part.stl: is not a regular file"), std::string::npos) << mesh.out;
  const auto faces = cli("faces " + fifo.string(), 20);
  EXPECT_EQ(faces.exit, 4) << faces.out;
  const auto fifoConfig = dir.path() / "c2.yaml";
  ASSERT_EQ(::mkfifo(fifoConfig.c_str(), 0600), 0);
  for (const std::string& path : {fifoConfig.string(), std::string("/dev/zero"), dir.path().string()}) {
    const auto r = cli("validate " + path, 20);
    EXPECT_EQ(r.exit, 3) << path << "\n" << r.out;
    EXPECT_TRUE(r.out.find("is not a regular file") != std::string::npos || r.out.find("is a folder") != std::string::npos)
        << path << "\n" << r.out;
  }
}

namespace {

// A point 1e20 mm away aborted inside Embree (exit 134); far-off coordinates are refused at their
// line before any backend sees them, in validate as in run.
TEST(BadInput, FarOffCoordinatesAreRefusedBeforeAnyBackend) {
  TempDir dir;
  const std::string body = "scene:\n  bodies:\n    - {name: part, box: {min: [0, 0, 0], max: [10, 10, 10]}}\n";
  struct Far {
    std::string name, text, at;
  };
  for (const auto& c : std::vector<Far>{
           {"point", "task: inspection\n" + body + "features:\n  - {name: a, points: [[1e20, 0, 5]]}\naccessibility: {plugin: embree}\n",
            "p.yaml:6"},
           {"body", "task: inspection\nscene:\n  bodies:\n    - {name: part, box: {min: [0, 0, 0], max: [10, 10, 10]}, "
                    "transform: {translation: [0, 0, 1e20]}}\nfeatures:\n  - {name: a, points: [[5, 5, 11]]}\n"
                    "accessibility: {plugin: embree}\n",
            "body.yaml:4"},
           {"target", "task: calibration\n" + body + "targets:\n  - {name: t, point: [0, -1e21, 0]}\n"
                      "observation_space: {sphere: {center: [0, 0, 0], radius: 100}, spacing: 50}\n",
            "target.yaml:6"}}) {
    const auto config = dir.write(c.name == "point" ? "p.yaml" : c.name + ".yaml", c.text);
    for (const std::string cmd : {"validate ", "run "}) {
      const auto r = cli(cmd + config.string() + " --quiet" + (cmd == "run " ? " --out " + (dir.path() / "out").string() : ""), 60);
      EXPECT_EQ(r.exit, 3) << c.name << " " << cmd << r.out;
      EXPECT_NE(r.out.find(c.at), std::string::npos) << r.out;
      EXPECT_NE(r.out.find("1e7 mm"), std::string::npos) << r.out;
    }
  }
}

}  // namespace

namespace {

// The largest resident set of any child this process has waited for (the `vantage` runs of cli()
// and the shells around them), in MiB.
double childrenPeakMiB() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// One 100,000-point anchor aliased by 1,000 features (1.5 MB of file, 10^8 points expanded) is
// refused while the file is read, not after gigabytes (the 10^8 points alone are 2.4 GB as
// doubles): the refusing run's peak memory is that of the file's own tree. Nesting too deep is
// named as such. (The time it takes is not asserted: under a loaded CI machine it varies five-fold.)
TEST(BadInput, AliasAmplificationIsRefusedWhileParsing) {
  TempDir dir;
  std::string pts, feats;
  for (int i = 0; i < 100000; ++i) pts += (i ? ", [" : "[") + std::to_string(i % 10) + ", 1, 2]";
  for (int i = 0; i < 1000; ++i) feats += "  - {name: f" + std::to_string(i) + ", points: *big}\n";
  const auto config = dir.write("alias.yaml", "task: inspection\nanchors: &big [" + pts + "]\nscene:\n  bodies:\n"
                                              "    - {name: part, box: {min: [0, 0, 0], max: [1, 1, 1]}}\nfeatures:\n" +
                                                  feats + "accessibility: {plugin: raster}\n");
  const Cli r = cli("validate " + config.string(), 120);
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("with its aliases (*name) expanded, has more than 5 million values"), std::string::npos) << r.out;
  const double peak = childrenPeakMiB();
  RecordProperty("peak_mib", std::to_string(peak));
  EXPECT_LT(peak, kSanitized ? 1536.0 : 512.0);  // measured: 244 MiB (yaml-cpp's tree of the file)
  const auto deep = dir.write("deep.yaml", "task: inspection\nx: " + std::string(3000, '[') + std::string(3000, ']') + "\n");
  const Cli d = cli("validate " + deep.string());
  EXPECT_EQ(d.exit, 3) << d.out;
  EXPECT_NE(d.out.find("nested deeper than"), std::string::npos) << d.out;
  EXPECT_EQ(d.out.find("bad file"), std::string::npos) << d.out;
}

// A stray flow indicator at the top level (",", ", E{"; fuzz_config found the second) is a
// config error at its line. yaml-cpp 0.7's LoadAll appends empty documents for it without end
// (22 GB within seconds before the fix), so each run here is held to 2 GiB: by the address space
// in a plain build, by the sanitizers' own RSS limit in a sanitized one (they reserve terabytes of
// address space). An empty second document after `---` is harmless and accepted.
TEST(BadInput, AStrayFlowIndicatorIsAnErrorNotAnEndlessParse) {
  TempDir dir;
  const std::string bounded = kSanitized ? "ASAN_OPTIONS=$ASAN_OPTIONS:hard_rss_limit_mb=2048 "
                                         : "ulimit -v 2097152; ";
  for (const std::string& text : {std::string(","), std::string(", E{\x01" "CAD face"), std::string("task: inspection\n,\n")}) {
    const auto config = dir.write("stray.yaml", text);
    const Cli r = shell(bounded + "timeout 60 " + std::string(VANTAGE_BINARY_DIR) + "/bin/vantage validate " + config.string());
    EXPECT_EQ(r.exit, 3) << text << ": " << r.out;
    EXPECT_NE(r.out.find(config.string() + ":"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("out of memory"), std::string::npos) << r.out;
  }
  const auto trailing = dir.write("trailing.yaml", "task: inspection\n---\n");
  const Cli t = cli("validate " + trailing.string(), 60);
  EXPECT_EQ(t.out.find("second YAML document"), std::string::npos) << t.out;
}

// limits.time_s holds in every long stage, and SIGTERM stops a run. No clock is raced: each job is
// stopped in the middle of a stage (VANTAGE_TEST_STOP_AT, docs/robustness.md) — its time limit (an
// hour) counts as passed from there, or, without one, it waits there for the signal — and must
// stop at that stage's next check, with the stage's own message: a stage that did not check would
// run on to its end and be stopped in a later stage, with another message, or not at all (exit 0).
// (That the limit itself is read from the clock: Limits.TheJobsTerminationFollowsTheClock.)
TEST(Limits, TheTimeLimitHoldsInEveryLongStage) {
  TempDir dir;
  std::string features;
  for (int i = 0; i < 20; ++i) features += "  - {name: f" + std::to_string(i) + ", face: 3, samples: 20}\n";
  const std::string sampling = "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}\n"
                               "features:\n" + features + "accessibility: {plugin: raster, params: {resolution: 16}}\n"
                               "output: {images: false}\n";
  std::string lattice = exampleText("window-tracker.yaml");
  lattice.replace(lattice.find("spacing: auto"), 13, "spacing: 1.2");  // 19,381 positions
  struct Stage {
    std::string name, text, at, says;
  };
  for (const auto& c : std::vector<Stage>{
           {"sampling", sampling, "features@5", "stopped while sampling the features (6 of 20 done)"},
           {"states", exampleText("ctc01-ph10.yaml"), "probe states per setup@2", "stopped while listing probe states"},
           {"lattice", lattice, "positions outside the obstacles@4096", "stopped while placing the lattice's positions"}}) {
    SCOPED_TRACE(c.name);
    const auto config = dir.write(c.name + ".yaml", c.text + "limits: {time_s: 3600}\n");
    const Cli r = cliWith("VANTAGE_TEST_STOP_AT='" + c.at + "'", "run " + config.string() + " --no-images --out " +
                                                                    (dir.path() / c.name).string(), 300);
    EXPECT_EQ(r.exit, 130) << r.out;
    EXPECT_NE(r.out.find("vantage: stopping at '" + c.at.substr(0, c.at.find('@')) + "' (" + c.at.substr(c.at.find('@') + 1) +
                         " items done): the time limit counts as passed"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("the time limit (limits.time_s = 3600 s) was reached: " + c.says), std::string::npos) << r.out;
  }
  // SIGTERM in the middle of sampling, sent once the job says it waits there: exit 130, stopped at
  // the next feature, and not blamed on a time limit (the job has none).
  const auto config = dir.write("term.yaml", sampling);
  const std::string err = (dir.path() / "term.err").string();
  const Cli r = shell("timeout 120 bash -c 'VANTAGE_TEST_STOP_AT=features@3 " + std::string(VANTAGE_BINARY_DIR) + "/bin/vantage run " +
                      config.string() + " --out " + (dir.path() / "term").string() + " 2> " + err + " & pid=$!; " +
                      "until grep -q \"waiting to be interrupted\" " + err + " || ! kill -0 $pid; do sleep 0.05; done; kill -TERM $pid; wait $pid; " +
                      "echo exit=$?; cat " + err + "'");
  EXPECT_NE(r.out.find("exit=130"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stopped while sampling the features (4 of 20 done)"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("time limit"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "term/report.json"));
  // A stage that is not there is no stop: the job runs to its end.
  const Cli whole = cliWith("VANTAGE_TEST_STOP_AT='no such stage'", "run " + config.string() + " --quiet --out " +
                                                                        (dir.path() / "whole").string(), 300);
  EXPECT_EQ(whole.exit, 0) << whole.out;
  const Cli bad = cliWith("VANTAGE_TEST_STOP_AT=features@x", "run " + config.string() + " --quiet --out " +
                                                                 (dir.path() / "bad").string(), 300);
  EXPECT_EQ(bad.exit, 2) << bad.out;
  EXPECT_NE(bad.out.find("expected STAGE or STAGE@ITEMS"), std::string::npos) << bad.out;
}

// The job's termination condition reads the clock: once the limit is behind it, it fires (a sleep
// lasts at least as long as asked, so no race); with time to spare, or no limit, it does not.
TEST(Limits, TheJobsTerminationFollowsTheClock) {
  planning::ResourceLimits limits;
  limits.timeSeconds = 0.001;
  const Termination soon = planning::jobTermination(limits);
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_TRUE(soon());
  limits.timeSeconds = 3600;
  EXPECT_FALSE(planning::jobTermination(limits)());
  limits.timeSeconds = 0;
  EXPECT_FALSE(planning::jobTermination(limits)());
}

// An articulating head at 0.1 degree steps would need tens of gigabytes of states: refused with the
// estimate before the stage starts, not killed by the system a minute later.
TEST(Limits, AHeadLatticeTooFineIsRefusedWithItsEstimate) {
  TempDir dir;
  std::string head = exampleText("ctc01-ph10.yaml");
  head.replace(head.find("step_deg: 7.5"), 13, "step_deg: 0.1");
  const auto config = dir.write("fine.yaml", head + "limits: {memory_mb: 4000}\n");
  const Cli r = cli("run " + config.string() + " --quiet --no-images --out " + (dir.path() / "out").string(), 300);
  EXPECT_EQ(r.exit, 1) << r.out;
  EXPECT_NE(r.out.find("probe states x setups"), std::string::npos) << r.out;
}

}  // namespace

namespace {

// An OBJ's mtllib names another file (/etc/shadow in the attack; here a FIFO, which blocks whoever
// opens it): the reader opens only the mesh file itself, so the load neither waits on it nor
// echoes any of its content.
TEST(BadInput, AMeshReadsNoOtherFileItNames) {
  TempDir dir;
  const auto fifo = dir.path() / "trap.mtl";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  dir.write("secret.mtl", "newmtl x\nKd SECRET-LINE-42 not a colour\n");
  for (const std::string& lib : {std::string("trap.mtl"), std::string("secret.mtl"), std::string("/etc/passwd")}) {
    const auto obj = dir.write("m.obj", "mtllib " + lib + "\nusemtl x\n" + kCubeVertices + kCubeFaces);
    // A reader that opened the FIFO would wait on it until its allowance ran out (exit 4).
    const Cli r = cli("faces " + obj.string(), 60);
    EXPECT_EQ(r.exit, 0) << lib << ": " << r.out;
    EXPECT_EQ(r.out.find("SECRET"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("root:"), std::string::npos) << r.out;
  }
}

}  // namespace

namespace {

// A 10 km slab 5 mm below a point: epsilon x the scene's extent (14 mm) swallows it, and the job
// says so with the numbers instead of reporting a cone of nearly 4 pi in silence.
TEST(BadInput, AnEpsilonThatSwallowsRealGeometryIsWarnedAbout) {
  TempDir dir;
  const auto config = dir.write("eps.yaml", "task: inspection\nscene:\n  bodies:\n"
                                            "    - {name: slab, box: {min: [-5e6, -5e6, -10], max: [5e6, 5e6, -5]}}\n"
                                            "features:\n  - {name: p, points: [[0, 0, 0]]}\n"
                                            "accessibility: {plugin: raster, params: {resolution: 16}}\noutput: {images: false}\n");
  const json report = runToReport(config, dir.path() / "out");
  bool warned = false;
  for (const auto& w : report.at("warnings"))
    warned = warned || (w.get<std::string>().find("ignores geometry within 14.14 mm of each point") != std::string::npos);
  EXPECT_TRUE(warned) << report["warnings"];
  // With a smaller epsilon the slab is seen: a hemisphere.
  const auto fixed = dir.write("eps2.yaml", "task: inspection\nscene:\n  bodies:\n"
                                            "    - {name: slab, box: {min: [-5e6, -5e6, -10], max: [5e6, 5e6, -5]}}\n"
                                            "features:\n  - {name: p, points: [[0, 0, 0]]}\n"
                                            "accessibility: {plugin: raster, params: {resolution: 16, epsilon: 1e-9}}\n"
                                            "output: {images: false}\n");
  const json seen = runToReport(fixed, dir.path() / "out2");
  EXPECT_NEAR(seen["features"][0].at("solid_angle_sr").get<double>(), 2 * M_PI, 0.3);
  EXPECT_TRUE(seen.at("warnings").empty()) << seen["warnings"];
}

}  // namespace

namespace {

// One face too small for the inset no longer stops the job: it is left out, named with its reason,
// the rest is planned, and the run (and validate) exit with 6, partial success.
TEST(PartialSuccess, FacesThatCannotBeSampledAreLeftOutAndNamed) {
  TempDir dir;
  const auto config = dir.write("af.yaml", "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}\n"
                                           "features:\n  - {all_faces: true, samples: 2, inset: 2}\n  - {name: lug, face: 108, inset: 2}\n"
                                           "accessibility: {plugin: raster, params: {resolution: 16}}\noutput: {images: false}\n");
  const Cli v = cli("validate " + config.string());
  EXPECT_EQ(v.exit, 6) << v.out;
  EXPECT_NE(v.out.find("feature 'face108' (af.yaml:6) is left out: face 108: no point lies at least 2"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("feature 'lug' (af.yaml:7) is left out"), std::string::npos) << v.out;
  const Cli r = cli("run " + config.string() + " --quiet --out " + (dir.path() / "out").string());
  EXPECT_EQ(r.exit, 6) << r.out;
  EXPECT_NE(r.out.find("left out: 19 features"), std::string::npos) << r.out;
  const json report = readJson(dir.path() / "out/report.json");
  ASSERT_EQ(report.at("left_out").size(), 19u);
  EXPECT_EQ(report["left_out"].back().at("name"), "lug");
  EXPECT_NE(report["left_out"].back().at("reason").get<std::string>().find("lower 'inset'"), std::string::npos);
  const auto faces = loadScene("nist_ctc01.stl").bodies[0].mesh.faceCount();
  EXPECT_EQ(report.at("features").size() + report["left_out"].size(), faces + 1);
  EXPECT_GT(report.at("setups").size(), 0u);
  // Nothing left to plan is an error, not a partial success.
  const auto none = dir.write("none.yaml", "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}\n"
                                           "features:\n  - {name: lug, face: 108, inset: 2}\naccessibility: {plugin: raster}\n");
  const Cli n = cli("validate " + none.string());
  EXPECT_EQ(n.exit, 3) << n.out;
  EXPECT_NE(n.out.find("no feature can be sampled"), std::string::npos) << n.out;
}

}  // namespace

namespace {

// `vantage faces` says the part's size and box, and what a size suggests of the file's unit.
TEST(Faces, SizeAndAUnitHint) {
  TempDir dir;
  const Cli ctc = cli("faces " + (dataDir() / "nist_ctc01.stl").string());
  EXPECT_EQ(ctc.exit, 0) << ctc.out;
  EXPECT_NE(ctc.out.find("size 800 x 450 x 150 mm, from [-400, -225, -100] to [400, 225, 50] (the file carries no unit"),
            std::string::npos) << ctc.out;
  EXPECT_EQ(ctc.out.find("note:"), std::string::npos) << ctc.out;
  // Each face as a program measures it: the lug bores Ø35, the top a plane, a fillet a quarter turn.
  std::map<std::string, std::string> geometry;
  std::istringstream rows(ctc.out);
  for (std::string line; std::getline(rows, line);) {
    std::istringstream words(line);
    std::string id;
    words >> id;
    if (id == "77" || id == "3" || id == "7") geometry[id] = line;
  }
  EXPECT_NE(geometry["77"].find("bore D35.000 360deg"), std::string::npos) << geometry["77"];
  EXPECT_NE(geometry["3"].find("plane"), std::string::npos) << geometry["3"];
  EXPECT_NE(geometry["7"].find("bore D20.000 90deg"), std::string::npos) << geometry["7"];
  std::string metres = "v 0 0 0\nv 0.1 0 0\nv 0.1 0.1 0\nv 0 0.1 0\nv 0 0 0.1\nv 0.1 0 0.1\nv 0.1 0.1 0.1\nv 0 0.1 0.1\n";
  const Cli m = cli("faces " + dir.write("m.obj", metres + kCubeFaces).string());
  EXPECT_NE(m.out.find("if the file is in metres, give its body `units: m`"), std::string::npos) << m.out;
  const Cli in = cli("faces " + dir.write("in.obj", std::string(kCubeVertices) + kCubeFaces).string());
  EXPECT_NE(in.out.find("if the file is in inches, give its body `units: in`"), std::string::npos) << in.out;
}

}  // namespace

namespace {

// Messages that name the cause: a spacing far below the lattice cap gives its estimate as a number
// (it printed -9223372036854775808 positions), and a reader out of time with a very fine
// tessellation is blamed on the setting, not only on the file.
TEST(Messages, NameTheCauseInPlainNumbersAndWords) {
  TempDir dir;
  std::string tracker = exampleText("window-tracker.yaml");
  tracker.replace(tracker.find("spacing: auto"), 13, "spacing: 1e-9");
  const json report = runToReport(dir.write("w.yaml", tracker), dir.path() / "w");
  bool said = false;
  for (const auto& w : report.at("warnings")) {
    const std::string s = w.get<std::string>();
    EXPECT_EQ(s.find("-9223372036854775808"), std::string::npos) << s;
    said = said || s.find("spacing 1e-09 would need about 6.4e+31 positions") != std::string::npos;
  }
  EXPECT_TRUE(said) << report["warnings"];

  const auto fine = dir.write("fine.yaml", "task: inspection\nloader: {plugin: mesh-occt, params: {linear_deflection: 1e-6, "
                                           "angular_deflection_deg: 0.1}}\nscene:\n  bodies:\n"
                                           "    - {name: part, mesh: @DATA@/nist_ctc01.stp, role: workpiece}\n"
                                           "features:\n  - {name: top, face: 3}\naccessibility: {plugin: raster}\n");
  // The reader is out of time at once (VANTAGE_TEST_READER_SECONDS=0, docs/robustness.md): no
  // race with the clock of a machine that might tessellate this fast.
  const Cli r = cliWith("VANTAGE_TEST_READER_SECONDS=0", "validate " + fine.string(), 120);
  EXPECT_EQ(r.exit, 4) << r.out;
  EXPECT_NE(r.out.find("did not finish within 0 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the loader's tessellation is very fine (linear_deflection 1e-06 relative"), std::string::npos) << r.out;
  // At the loader's usual settings the same file out of time is not blamed on them.
  std::string usual = readText(fine);
  const std::string fineParams = "linear_deflection: 1e-6, angular_deflection_deg: 0.1";
  usual.replace(usual.find(fineParams), fineParams.size(), "linear_deflection: 0.01");
  const Cli u = cliWith("VANTAGE_TEST_READER_SECONDS=0", "validate " + dir.write("usual.yaml", usual).string(), 120);
  EXPECT_EQ(u.exit, 4) << u.out;
  EXPECT_NE(u.out.find("did not finish within 0 s"), std::string::npos) << u.out;
  EXPECT_EQ(u.out.find("very fine"), std::string::npos) << u.out;
  // Within its allowance the usual tessellation reads (the hook is what made the reader late).
  EXPECT_EQ(cli("validate " + dir.path().string() + "/usual.yaml", 120).exit, 0);
}

}  // namespace

namespace {

// A report does not repeat an alias-expanded config of many megabytes (a stopped run wrote 434 MB):
// the echo names the file instead.
TEST(Limits, AHugeExpandedConfigIsNotEchoedInTheReport) {
  std::string pts;
  for (int i = 0; i < 100000; ++i) pts += (i ? ", [" : "[") + std::to_string(i) + ".5, 1.5, 2.5]";
  std::string text = "task: inspection\nanchors: &big [" + pts + "]\nfeatures:\n";
  for (int i = 0; i < 6; ++i) text += "  - {name: f" + std::to_string(i) + ", points: *big}\n";
  const ConfigNode root = ConfigNode::loadString(text, "big.yaml");
  const json echo = app::configEcho(root);
  ASSERT_TRUE(echo.contains("omitted")) << echo.dump().substr(0, 200);
  EXPECT_NE(echo["omitted"].get<std::string>().find("big.yaml"), std::string::npos);
  const json small = app::configEcho(ConfigNode::loadString("task: inspection\nfeatures: [{name: a, points: [[1, 2, 3]]}]\n", "s.yaml"));
  EXPECT_EQ(small.at("features")[0].at("name"), "a");
}

}  // namespace

// `vantage bench`: every listed backend at every resolution, results with the promised fields,
// agreement with the reference, and the errors of a bad bench section.
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "support/Fixtures.h"
#include "support/Run.h"
#include "support/TempConfig.h"
#include "vantage/Visibility.h"

using namespace vantage;
using namespace vantage::test;

namespace {

std::string benchConfig(const std::string& bench) {
  return "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}\n"
         "features:\n  - {name: top, face: 3, samples: 2}\n  - {name: side, face: 48, samples: 2}\n"
         "accessibility: {plugin: embree}\n" + bench;
}

json bench(const std::filesystem::path& config, const std::filesystem::path& out) {
  app::RunOptions opt;
  opt.outputOverride = out;
  PluginHost h;
  auto r = app::runBench(config, h, NullProgress::instance(), opt);
  EXPECT_EQ(r.report, out / "bench.json");
  return readJson(r.report);
}

// The fraction of pixels (directions through their centres) where two backends' cones of the
// points differ, worked out here from cones the test computes itself.
double mismatch(const std::string& a, const std::string& b, const std::vector<Vec3>& points, int n) {
  const Scene scene = loadScene("nist_ctc01.stl");
  auto cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  std::vector<std::vector<ConePtr>> of;
  for (const auto& name : {a, b}) {
    auto backend = host().create<AccessibilityBackend>("accessibility", name,
                                                       params("accessibility", name, {{"resolution", std::int64_t{n}}}));
    backend->setObstacles(ObstacleSet::all(scene));
    of.push_back(backend->pointCones(AccessibilityQuery{points, Segment{}}, *cones, Termination(), NullProgress::instance()));
  }
  std::size_t differ = 0, total = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int face = 0; face < cubemap::kFaces; ++face)
      for (int row = 0; row < n; ++row)
        for (int col = 0; col < n; ++col, ++total) {
          const Vec3 d = cubemap::pixelCenter(face, row, col, n);
          differ += of[0][i]->contains(d) != of[1][i]->contains(d) ? 1 : 0;
        }
  return static_cast<double>(differ) / static_cast<double>(total);
}

TEST(Bench, EveryBackendAtEveryResolutionAgainstTheReference) {
  TempDir dir;
  // Points given as such, so that the test computes the same cones itself.
  const std::vector<Vec3> points = {Vec3(0, 0, 60), Vec3(-405, 0, -25), Vec3(0, 0, -105), Vec3(10, 20, 160)};
  std::string features = "features:\n  - {name: a, points: [";
  for (std::size_t i = 0; i < points.size(); ++i)
    features += (i ? ", [" : "[") + std::to_string(points[i].x()) + ", " + std::to_string(points[i].y()) + ", " +
                std::to_string(points[i].z()) + "]";
  features += "]}\n";
  const auto file = dir.write("b.yaml", "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}\n" +
                                            features + "accessibility: {plugin: embree}\nbench:\n"
                                            "  backends: [{plugin: discrete-gl}, {plugin: raster}, {plugin: embree}]\n"
                                            "  resolutions: [16, 24]\n  runs: 2\n  warmup: 0\n  reference: embree\n");
  const json r = bench(file, dir.path() / "out");
  ASSERT_EQ(r["results"].size(), 6u);
  for (const auto& e : r["results"]) {
    for (const char* k : {"backend", "mesh", "triangles", "resolution", "policy", "us_per_point", "us_per_feature",
                          "directions_per_second", "peak_rss_mb", "mismatch_vs_reference", "contained_vs_reference"})
      EXPECT_TRUE(e.contains(k)) << k;
    EXPECT_EQ(e["points"], 4);
    EXPECT_EQ(e["seconds"].size(), 2u);
    EXPECT_GT(e["us_per_point"].get<double>(), 0.0);
    if (e["backend"] == "embree") continue;  // the reference itself
    // The bench's figure is the one worked out here from the backends' own cones; two
    // centre-sampling backends agree except on grazing pixels.
    const double expected = mismatch(e["backend"].get<std::string>(), "embree", points, e["resolution"].get<int>());
    EXPECT_NEAR(e["mismatch_vs_reference"].get<double>(), expected, 1e-12) << e["backend"] << " N=" << e["resolution"];
    EXPECT_LT(e["mismatch_vs_reference"].get<double>(), 0.01);
  }
  EXPECT_EQ(r["results"][0]["backend"], "embree");  // the reference runs first
  EXPECT_EQ(r["results"][0]["resolution"], 16);
  EXPECT_EQ(r["results"][3]["resolution"], 24);
  std::ifstream csv(dir.path() / "out" / "bench.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 7);
}

TEST(Bench, BadSectionsAreConfigErrors) {
  TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"bench:\n  backends: [{plugin: embree}]\n  reference: discrete-gl\n", "reference must be one of"},
      {"bench:\n  backends: [{plugin: embre}]\n", "embree"},
      {"bench:\n  backends: []\n", "at least one backend"},
      {"bench:\n  backends: [{plugin: embree}]\n  resolutions: [4]\n", "8"},
      {"bench:\n  backends: [{plugin: embree}]\n  rusn: 3\n", "runs"},
      {"probe: {plugin: straight, params: {near: 1}}\nbench:\n  backends: [{plugin: embree}]\n  faces: true\n", "half-line"},
  };
  for (const auto& [text, expect] : cases) {
    try {
      bench(dir.write("bad.yaml", benchConfig(text)), dir.path() / "out");
      ADD_FAILURE() << "no error for " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
  auto noBench = cli("bench " + dir.write("nob.yaml", benchConfig("")).string() + " --quiet");
  EXPECT_EQ(noBench.exit, 3) << noBench.out;
  EXPECT_NE(noBench.out.find("bench"), std::string::npos) << noBench.out;
}

// With `faces: true`, a backend that computes cones of whole faces is also timed per face; the
// others report none. Exact face cones of the lever's faces 9 and 0 against raster's points.
TEST(Bench, FaceConesAreTimedPerFace) {
  TempDir dir;
  const auto file = dir.write(
      "f.yaml",
      "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: @DATA@/gmsh_lever.stl, role: workpiece}\n"
      "features:\n  - {name: top, face: 9, samples: 2}\n  - {name: side, face: 0, samples: 2}\n"
      "accessibility: {plugin: raster}\n"
      "bench:\n  backends: [{plugin: exact-cgal}, {plugin: raster}]\n  resolutions: [16]\n  runs: 1\n  warmup: 0\n"
      "  faces: true\n");
  const json r = bench(file, dir.path() / "out");
  ASSERT_EQ(r["results"].size(), 2u);
  const json& exact = r["results"][0];
  ASSERT_EQ(exact["backend"], "exact-cgal");
  ASSERT_TRUE(exact["face_cones"].is_object());
  EXPECT_EQ(exact["face_cones"]["faces"], 2);
  EXPECT_EQ(exact["face_cones"]["names"], json::array({"top", "side"}));
  ASSERT_EQ(exact["face_cones"]["seconds"].size(), 2u);
  for (const auto& s : exact["face_cones"]["seconds"]) EXPECT_GT(s.get<double>(), 0.0);
  EXPECT_LE(exact["face_cones"]["s_per_face_median"].get<double>(), exact["face_cones"]["total_s"].get<double>());
  EXPECT_TRUE(r["results"][1]["face_cones"].is_null()) << "raster computes cones of points only";
  // The raster cones of the points agree with the exact ones but for grazing pixels.
  EXPECT_LT(r["results"][1]["mismatch_vs_reference"].get<double>(), 0.02);
}

// ---------------------------------------------------------------------------------------------
// The other kinds: visibility backends and set-cover solvers on a calibration config, mesh
// loaders, suites; each row checked against a direct run.

// Box corners off the lattice (spacing 100) and the targets' round coordinates, so that no line
// of sight grazes an edge, where backends may decide either way (framework Visibility.h).
const std::string kCell =
    "task: calibration\nscene:\n  bodies:\n"
    "    - {name: b1, box: {min: [-213.3, -207.1, 341.7], max: [-91.9, -88.3, 458.9]}}\n"
    "    - {name: b2, box: {min: [93.1, -211.7, 437.3], max: [208.9, -91.3, 561.1]}}\n"
    "    - {name: b3, box: {min: [-108.7, -112.9, 703.3], max: [111.1, 109.3, 917.7]}}\n"
    "targets:\n"
    "  - {name: t1, point: [0, 0, 0], normal: [0, 0, 1], acceptance_deg: 70}\n"
    "  - {name: t2, point: [300, 0, 0], normal: [0, 0, 1], acceptance_deg: 70}\n"
    "  - {name: t3, point: [-200, 150, 0], normal: [-1, 0, 2], acceptance_deg: 25}\n"  // seen from -x only
    "  - {name: t4, point: [150, -250, 0], normal: [1, 0, 2], acceptance_deg: 25}\n"   // from +x only: two stations

    "  - {name: t5, point: [0, 300, 50]}\n"
    "instrument: {min_range: 0, max_range: .inf, clearance: 0.01, elevation_deg: [-90, 90]}\n"
    "observation_space: {sphere: {center: [0, 0, 1500], radius: 500}, spacing: 100}\n"
    "visibility: {plugin: fcl-rays}\n";

TEST(Bench, VisibilityBackendsAndSolversAgreeWithDirectRuns) {
  TempDir dir;
  const auto file = dir.write("cell.yaml", kCell + "station_cover: {plugin: exact}\n"
                                                   "bench:\n  visibility: [{plugin: embree-rays}, {plugin: fcl-rays}, {plugin: sst}]\n"
                                                   "  reference: fcl-rays\n  solvers: [{plugin: greedy}, {plugin: exhaustive}, {plugin: exact}]\n"
                                                   "  runs: 2\n  warmup: 0\n");
  const json b = bench(file, dir.path() / "out");
  ASSERT_EQ(b["results"].size(), 6u);
  // The plan's positions, as a direct run places them, and the matrices worked out here from
  // the backends themselves on those positions.
  const json run = runToReport(file, dir.path() / "run");
  const json& ops = run.at("observation_positions");
  ASSERT_GT(ops.size(), 50u);
  Scene scene;
  const std::vector<std::pair<Vec3, Vec3>> boxes = {{Vec3(-213.3, -207.1, 341.7), Vec3(-91.9, -88.3, 458.9)},
                                                    {Vec3(93.1, -211.7, 437.3), Vec3(208.9, -91.3, 561.1)},
                                                    {Vec3(-108.7, -112.9, 703.3), Vec3(111.1, 109.3, 917.7)}};
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    Body body;
    body.name = "b" + std::to_string(k + 1);
    body.mesh = TriangleMesh::box(boxes[k].first, boxes[k].second);
    scene.bodies.push_back(std::move(body));
  }
  VisibilityProblem vis;
  vis.obstacles = ObstacleSet::all(scene);
  for (const auto& t : run.at("targets")) {
    MeasurementTarget m;
    m.name = t.at("name").get<std::string>();
    m.point = Vec3(t["point"][0].get<double>(), t["point"][1].get<double>(), t["point"][2].get<double>());
    if (!t["normal"].is_null()) {
      m.normal = Vec3(t["normal"][0].get<double>(), t["normal"][1].get<double>(), t["normal"][2].get<double>());
      m.acceptanceDeg = t.at("acceptance_deg").get<double>();
    }
    vis.targets.push_back(m);
  }
  for (const auto& p : ops) vis.positions.push_back(Vec3(p[0].get<double>(), p[1].get<double>(), p[2].get<double>()));
  vis.clearance = 0.01;
  std::map<std::string, VisibilityMatrix> matrices;
  for (const char* name : {"fcl-rays", "embree-rays", "sst"})
    matrices[name] = host().create<VisibilityBackend>("visibility", name, params("visibility", name))->compute(vis, Termination(), NullProgress::instance());
  EXPECT_EQ(b["results"][0]["plugin"], "fcl-rays");  // the reference first
  for (const auto& row : b["results"]) {
    if (row["kind"] != "visibility") continue;
    const VisibilityMatrix& m = matrices.at(row["plugin"].get<std::string>());
    EXPECT_EQ(row["positions"], ops.size());
    EXPECT_EQ(row["targets"], vis.targets.size());
    EXPECT_EQ(row["segments"], m.segmentsTested) << row["plugin"];
    EXPECT_EQ(row["seconds"].size(), 2u);
    EXPECT_NEAR(row["speed"].get<double>(), static_cast<double>(m.segmentsTested) / row["median_s"].get<double>(), 1e-6 * row["speed"].get<double>());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < m.rows.size(); ++i) differ += (m.rows[i] ^ matrices.at("fcl-rays").rows[i]).count();
    EXPECT_EQ(row["differing_pairs"], differ) << row["plugin"];
    EXPECT_DOUBLE_EQ(row["mismatch_vs_reference"].get<double>(), static_cast<double>(differ) / static_cast<double>(ops.size() * vis.targets.size()));
    for (std::size_t j = 0; j < vis.targets.size(); ++j) {
      std::size_t seen = 0;
      for (const auto& r : m.rows) seen += r.test(j);
      EXPECT_EQ(row["seen_from"][j], seen) << row["plugin"] << " " << vis.targets[j].name;
      // With no elevation limits, the direct run sees each target from as many positions (the
      // boxes' edges lie off the lattice's lines of sight: no grazing line decides it).
      EXPECT_EQ(run["targets"][j]["seen_from"], seen) << vis.targets[j].name;
    }
  }
  // Each solver's cover is the one a direct run with that solver plans.
  std::size_t solvers = 0;
  for (const auto& row : b["results"]) {
    if (row["kind"] != "set-cover") continue;
    ++solvers;
    const std::string name = row["plugin"].get<std::string>();
    const auto one = dir.write(name + ".yaml", kCell + "station_cover: {plugin: " + name + "}\n");
    const json direct = runToReport(one, dir.path() / ("run-" + name));
    EXPECT_EQ(row["cover_size"], direct["stations"].size()) << name;
    EXPECT_EQ(row["cover_size"], direct["cover"]["size"]) << name;
    EXPECT_DOUBLE_EQ(row["lower_bound"].get<double>(), direct["cover"]["lower_bound"].get<double>()) << name;
    EXPECT_EQ(row["status"], direct["cover"]["status"]) << name;
    EXPECT_EQ(row["rows"], ops.size());
    const double gap = (row["cover_size"].get<double>() - row["lower_bound"].get<double>()) / row["cover_size"].get<double>();
    EXPECT_DOUBLE_EQ(row["gap"].get<double>(), std::max(0.0, gap));
    EXPECT_EQ(row["proven"], row["status"] == "optimal");
  }
  EXPECT_EQ(solvers, 3u);
  EXPECT_EQ(b["results"][3]["cover_size"], 2) << "t3 and t4 are seen from opposite sides";
  // bench.csv: a header and a line a row; bench.html with a plot a kind and the mismatch bars.
  std::ifstream csv(dir.path() / "out" / "bench.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 7);
  const std::string html = readText(dir.path() / "out" / "bench.html");
  EXPECT_NE(html.find("<section id=\"visibility\">"), std::string::npos);
  EXPECT_NE(html.find("<section id=\"set-cover\">"), std::string::npos);
  EXPECT_NE(html.find("dataset.plots = '3'"), std::string::npos);
  const std::string speed = readText(dir.path() / "out" / "speed-visibility.svg");
  std::size_t points = 0;
  for (auto at = speed.find("class=\"point\""); at != std::string::npos; at = speed.find("class=\"point\"", at + 1)) ++points;
  EXPECT_EQ(points, 3u);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "mismatch.svg"));
}

TEST(Bench, LoadersReadEveryMeshFileAsADirectRunDoes) {
  TempDir dir;
  const auto file = dir.write("l.yaml", benchConfig("bench: {loaders: [{plugin: mesh-assimp}], runs: 2, warmup: 0}\n"));
  const json b = bench(file, dir.path() / "out");
  ASSERT_EQ(b["results"].size(), 1u);
  const json& row = b["results"][0];
  EXPECT_EQ(row["kind"], "loader");
  EXPECT_EQ(row["plugin"], "mesh-assimp");
  EXPECT_EQ(row["seconds"].size(), 2u);
  const json direct = runToReport(file, dir.path() / "run");
  EXPECT_EQ(row["triangles"], direct["scene"]["triangles"]);
  EXPECT_GT(row["faces"].get<int>(), 50);
  EXPECT_TRUE(row["closed"].get<bool>());
  EXPECT_NEAR(row["speed"].get<double>(), row["triangles"].get<double>() / row["median_s"].get<double>(), 1e-6 * row["speed"].get<double>());
  // A scene of boxes alone has no file to load.
  try {
    bench(dir.write("none.yaml", kCell + "bench: {loaders: [{plugin: mesh-assimp}]}\n"), dir.path() / "none");
    ADD_FAILURE() << "no error for a scene without mesh files";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no mesh file"), std::string::npos) << e.what();
  }
}

TEST(Bench, ASuiteRunsEveryConfigAndSumsThemUp) {
  TempDir dir;
  const auto cell = dir.write("cell.yaml", kCell + "bench: {visibility: [{plugin: fcl-rays}, {plugin: embree-rays}], runs: 1, warmup: 0}\n");
  const auto load = dir.write("load.yaml", benchConfig("bench: {loaders: [{plugin: mesh-assimp}], runs: 1, warmup: 0}\n"));
  const auto suite = dir.write("suite.yaml", "bench:\n  suite: [cell.yaml, load.yaml]\n");
  const json b = bench(suite, dir.path() / "out");
  EXPECT_EQ(b["schema"], "vantage.bench-suite/1");
  ASSERT_EQ(b["suite"].size(), 2u);
  ASSERT_EQ(b["results"].size(), 3u);
  for (const char* stem : {"cell", "load"}) {
    const json one = readJson(dir.path() / "out" / stem / "bench.json");
    std::size_t rows = 0;
    for (const auto& r : b["results"]) rows += r["config"] == stem;
    EXPECT_EQ(rows, one["results"].size()) << stem;
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / stem / "bench.html")) << stem;
  }
  const std::string html = readText(dir.path() / "out" / "bench.html");
  EXPECT_NE(html.find("<section id=\"visibility\">"), std::string::npos);
  EXPECT_NE(html.find("<section id=\"loader\">"), std::string::npos);
  EXPECT_NE(html.find("cell: visibility embree-rays"), std::string::npos) << "the mismatch bars name the config";
  // A suite names each config once; a config that does not exist is an error at its line.
  for (const auto& [text, expect] : std::vector<std::pair<std::string, std::string>>{
           {"bench:\n  suite: [cell.yaml, cell.yaml]\n", "two configs of the suite are named 'cell'"},
           {"bench:\n  suite: [nothere.yaml]\n", "nothere.yaml"},
           {"bench:\n  suite: []\n", "at least one config"},
           {"bench:\n  suite: [bad.yaml]\n", "may not be listed in a suite"}}) {
    try {
      bench(dir.write("bad.yaml", text), dir.path() / "bad");
      ADD_FAILURE() << "no error for " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
}

TEST(Bench, BadCalibrationSectionsAreConfigErrors) {
  TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"bench: {visibility: [{plugin: fcl-rays}], reference: sst}\n", "reference must be one of"},
      {"bench: {visibility: []}\n", "at least one plugin"},
      {"bench: {visibility: [{plugin: fcl-ray}]}\n", "fcl-rays"},
      {"bench: {solvers: [{plugin: greedy}], backends: [{plugin: embree}]}\n", "backends"},
  };
  for (const auto& [text, expect] : cases) {
    try {
      bench(dir.write("bad.yaml", kCell + text), dir.path() / "out");
      ADD_FAILURE() << "no error for " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
  // Visibility backends are benched on a calibration config.
  try {
    bench(dir.write("insp.yaml", benchConfig("bench: {visibility: [{plugin: sst}]}\n")), dir.path() / "out");
    ADD_FAILURE() << "no error for a visibility bench on an inspection config";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration"), std::string::npos) << e.what();
  }
}

}  // namespace

// The body-in-white scene of docs/BENCHMARKS.md ("Distributed runs") is what its generator
// writes, and a valid job of at least a million triangles and 2,000 points.
TEST(Bench, TheBodyInWhiteSceneIsItsGeneratorsAndValid) {
  const auto dir = sourceDir() / "benchmarks" / "biw";
  const Cli generated = shell("python3 " + (dir / "make_scene.py").string());
  ASSERT_EQ(generated.exit, 0) << generated.out;
  EXPECT_EQ(generated.out, readText(dir / "biw.yaml")) << "run python3 make_scene.py > biw.yaml in benchmarks/biw";
  const Cli valid = cli("validate " + (dir / "biw.yaml").string() + " --quiet", 300);
  ASSERT_EQ(valid.exit, 0) << valid.out;
  EXPECT_NE(valid.out.find("valid (83 bodies, 424 features, 2120 points)"), std::string::npos) << valid.out;
  app::RunOptions options;
  options.validateOnly = true;
  const auto root = app::openConfig(dir / "biw.yaml", host(), false);
  const auto job = app::readInspection(root, host(), NullProgress::instance(), options);
  EXPECT_GE(job.problem.scene->triangleCount(), 1000000u);
}

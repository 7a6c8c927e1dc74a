// `vantage bench`: every listed backend at every resolution, results with the promised fields,
// agreement with the reference, and the errors of a bad bench section.
#include <gtest/gtest.h>

#include "support/Fixtures.h"
#include "support/Run.h"
#include "support/TempConfig.h"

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

}  // namespace

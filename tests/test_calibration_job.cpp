// The calibration job end to end: the paper's example and AS1 against the brute-force
// reference, all backends giving the same report matrix, the paper's sampling theorem,
// resampling, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "support/Run.h"
#include "support/TempConfig.h"
#include "support/VisibilityReference.h"
#include "vantage/ObservationSpace.h"
#include "vantage/planning/Network.h"
#include "vantage/planning/Uncertainty.h"

using namespace vantage;
using namespace vantage::test;

namespace {

std::filesystem::path example(const std::string& name) { return sourceDir() / "configs" / "examples" / name; }

/// Rebuilds the problem a report describes (scene from its config, positions and targets from
/// the report) so the brute force can check the report's matrix.
struct ReportProblem {
  app::SceneSetup setup;
  VisibilityProblem problem;
};
ReportProblem fromReport(const std::filesystem::path& config, const json& r) {
  ReportProblem rp;
  ConfigNode root = ConfigNode::loadFile(config);
  rp.setup = app::loadScene(root, host(), 1.0, NullProgress::instance());
  rp.problem.obstacles = ObstacleSet::all(rp.setup.scene);
  for (const auto& t : r["targets"]) {
    MeasurementTarget mt;
    mt.name = t["name"];
    for (int k = 0; k < 3; ++k) mt.point[k] = t["point"][k];
    if (!t["normal"].is_null())
      for (int k = 0; k < 3; ++k) mt.normal[k] = t["normal"][k];
    mt.acceptanceDeg = t["acceptance_deg"];
    rp.problem.targets.push_back(mt);
  }
  for (const auto& p : r["observation_positions"]) rp.problem.positions.emplace_back(p[0], p[1], p[2]);
  const auto& in = r["instrument"];
  rp.problem.minRange = in["min_range"];
  rp.problem.maxRange = in["max_range"].is_string() ? std::numeric_limits<double>::infinity() : in["max_range"].get<double>();
  rp.problem.clearance = in["clearance"];
  return rp;
}

void expectMatrixMatchesBruteForce(const std::filesystem::path& config, const json& r) {
  auto rp = fromReport(config, r);
  const auto& rows = r["visibility"]["rows"];
  ASSERT_EQ(rows.size(), rp.problem.positions.size());
  std::size_t ones = 0, mismatches = 0;
  // Under the sanitizers, a random eighth of the pairs of a big matrix (every row's length is
  // still checked).
  std::mt19937 rng(11);
  const bool sample = kSanitized && rows.size() * rp.problem.targets.size() > 20000;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string row = rows[i];
    ASSERT_EQ(row.size(), rp.problem.targets.size());
    for (std::size_t j = 0; j < row.size(); ++j) {
      if (sample && rng() % 8 != 0) continue;
      const bool ref = refVisible(rp.problem, i, j);
      ones += ref;
      if ((row[j] == '1') != ref) {
        ++mismatches;
        EXPECT_LT(grazeDistance(rp.problem, i, j), 1e-5 * visibility::sceneSize(rp.problem)) << "position " << i << " target " << j;
      }
    }
  }
  EXPECT_GT(ones, 0u);
  std::cout << config.filename() << ": " << rows.size() << " positions, " << ones << " visible pairs, " << mismatches
            << " grazing disagreements\n";
}

/// The report's cover checked by the test's own code: its stations see every target some row
/// sees, and (the claim "optimal") no smaller set of rows does, by enumerating every set of
/// size - 1 (for covers of up to three stations) over the rows of the report's matrix.
void expectCoverMinimalByEnumeration(const json& r) {
  std::vector<std::string> rows;
  for (const auto& row : r["visibility"]["rows"]) rows.push_back(row);
  ASSERT_FALSE(rows.empty());
  const std::size_t t = rows[0].size();
  std::vector<std::uint64_t> bits;  // up to 64 targets
  ASSERT_LE(t, 64u);
  std::uint64_t seen = 0;
  for (const auto& row : rows) {
    std::uint64_t b = 0;
    for (std::size_t j = 0; j < t; ++j)
      if (row[j] == '1') b |= std::uint64_t{1} << j;
    bits.push_back(b);
    seen |= b;
  }
  std::uint64_t chosen = 0;
  for (const auto& s : r["cover"]["stations"]) chosen |= bits.at(s.get<std::size_t>());
  EXPECT_EQ(chosen, seen) << "the stations do not see every seen target";
  const std::size_t size = r["cover"]["stations"].size();
  ASSERT_LE(size, 3u) << "enumeration written for covers of up to three stations";
  // Distinct rows suffice for the enumeration.
  std::vector<std::uint64_t> distinct(bits.begin(), bits.end());
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  bool smaller = false;
  if (size == 1) smaller = seen == 0;
  for (std::size_t a = 0; a < distinct.size() && !smaller; ++a) {
    if (size == 2) smaller = distinct[a] == seen;
    for (std::size_t b = a + 1; b < distinct.size() && size == 3 && !smaller; ++b) smaller = (distinct[a] | distinct[b]) == seen;
  }
  EXPECT_FALSE(smaller) << size << " stations where " << size - 1 << " positions see every seen target";
  if (r["cover"]["optimal"].get<bool>()) {
    EXPECT_EQ(r["cover"]["lower_bound"].get<double>(), static_cast<double>(size));
  }
}

TEST(CalibrationJob, PaperExampleReproducedAndCheckedAgainstBruteForce) {
  TempDir dir;
  const json r = runToReport(example("paper-tracker.yaml"), dir.path() / "out");
  EXPECT_EQ(r["schema"], "vantage.calibration/1");
  EXPECT_EQ(r["targets"].size(), 2u);
  EXPECT_EQ(r["scene"]["bodies"].size(), 8u);
  EXPECT_GT(r["observation_space"]["delta_min"].get<double>(), 0.0);
  EXPECT_TRUE(r["cover"]["optimal"].get<bool>());
  EXPECT_GE(r["cover"]["size"].get<int>(), 1);
  EXPECT_TRUE(r["unseen"].empty());
  // Table of visibility codes: every OP counted once, index = number of ones.
  std::size_t counted = 0;
  for (const auto& c : r["visibility"]["codes"]) {
    counted += c["positions"].get<std::size_t>();
    const std::string code = c["code"];
    EXPECT_EQ(static_cast<std::size_t>(std::count(code.begin(), code.end(), '1')), c["index"].get<std::size_t>());
  }
  EXPECT_EQ(counted, r["observation_positions"].size());
  // Every chosen station sees the targets assigned to it.
  for (const auto& s : r["stations"]) {
    const std::string row = r["visibility"]["rows"][s["position"].get<std::size_t>()];
    for (const auto& name : s["targets"])
      for (std::size_t j = 0; j < r["targets"].size(); ++j)
        if (r["targets"][j]["name"] == name) {
          EXPECT_EQ(row[j], '1');
        }
  }
  expectMatrixMatchesBruteForce(example("paper-tracker.yaml"), r);
  expectCoverMinimalByEnumeration(r);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "top.png"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "out" / "targets" / "MT1.png"));
}

TEST(CalibrationJob, As1ExampleCheckedAgainstBruteForce) {
  TempDir dir;
  const json r = runToReport(example("as1-tracker.yaml"), dir.path() / "out");
  EXPECT_GT(r["scene"]["bodies"].size(), 1u);  // split into its bodies
  EXPECT_EQ(r["unseen"].size(), 0u);
  EXPECT_GE(r["cover"]["size"].get<int>(), 2);
  expectMatrixMatchesBruteForce(example("as1-tracker.yaml"), r);
  expectCoverMinimalByEnumeration(r);
}

std::string withBackend(const std::filesystem::path& config, const std::string& backend) {
  std::string text = readText(config);
  const auto at = text.find("visibility:");
  const auto end = text.find('\n', at);
  text.replace(at, end - at, "visibility: {plugin: " + backend + "}");
  const std::string mesh = "../../data/";
  if (auto m = text.find(mesh); m != std::string::npos) text.replace(m, mesh.size(), "@DATA@/");
  return text;
}

TEST(CalibrationJob, EveryBackendGivesTheSameReport) {
  TempDir dir;
  for (const char* config : {"paper-tracker.yaml", "as1-tracker.yaml"}) {
    std::vector<json> reports;
    for (const char* b : {"fcl-rays", "sst", "embree-rays"}) {
      const auto file = dir.write(std::string(b) + "-" + config, withBackend(example(config), b));
      reports.push_back(runToReport(file, dir.path() / b));
      EXPECT_EQ(reports.back()["plugins"]["visibility"]["name"], b);
    }
    // Same positions; entries may differ only for grazing lines of sight.
    auto rp = fromReport(example(config), reports[0]);
    std::size_t differ = 0, total = 0;
    for (std::size_t b = 1; b < reports.size(); ++b) {
      ASSERT_EQ(reports[b]["observation_positions"], reports[0]["observation_positions"]);
      for (std::size_t i = 0; i < rp.problem.positions.size(); ++i) {
        const std::string r0 = reports[0]["visibility"]["rows"][i], rb = reports[b]["visibility"]["rows"][i];
        for (std::size_t j = 0; j < r0.size(); ++j) {
          ++total;
          if (r0[j] == rb[j]) continue;
          ++differ;
          EXPECT_LT(grazeDistance(rp.problem, i, j), 1e-5 * visibility::sceneSize(rp.problem)) << config << " position " << i;
        }
      }
    }
    std::cout << config << ": backends differ on " << differ << " of " << total << " entries, all grazing\n";
    EXPECT_LE(differ, total / 200);
  }
}

TEST(SamplingTheorem, LatticeAtTheBoundHitsEveryTriangleOfMinimalHeight) {
  std::mt19937 rng(2005);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t tried = 0;
  for (int k = 0; k < 20000; ++k) {
    // A random triangle, scaled so that its smallest height is exactly h = 1.
    Eigen::Vector2d p[3];
    for (auto& q : p) q = Eigen::Vector2d(u(rng), u(rng)) * 10;
    const double area2 = std::abs((p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x());
    const double longest = std::max({(p[1] - p[0]).norm(), (p[2] - p[1]).norm(), (p[0] - p[2]).norm()});
    if (area2 < 1e-6) continue;
    const double hmin = area2 / longest;
    for (auto& q : p) q /= hmin;
    ++tried;
    // A lattice of spacing D = (2√2 − √6)·h with a random offset must put a point inside.
    const double d = kSamplingFactor;
    const Eigen::Vector2d offset(u(rng) * d, u(rng) * d);
    Eigen::AlignedBox2d box;
    for (auto& q : p) box.extend(q);
    bool hit = false;
    for (double x = std::floor((box.min().x() - offset.x()) / d) * d + offset.x(); x <= box.max().x() && !hit; x += d)
      for (double y = std::floor((box.min().y() - offset.y()) / d) * d + offset.y(); y <= box.max().y() && !hit; y += d) {
        const Eigen::Vector2d s(x, y);
        auto side = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
          return (b - a).x() * (s - a).y() - (b - a).y() * (s - a).x();
        };
        const double e0 = side(p[0], p[1]), e1 = side(p[1], p[2]), e2 = side(p[2], p[0]);
        hit = (e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0);
      }
    ASSERT_TRUE(hit) << "triangle (" << p[0].transpose() << "), (" << p[1].transpose() << "), (" << p[2].transpose() << ")";
  }
  EXPECT_GT(tried, 19000u);
}

TEST(SamplingTheorem, ALatticeThreeTimesCoarserMissesAThinTriangle) {
  // The bound is not vacuous: at 3x the spacing, a flat triangle of height 1 fits between two
  // lattice rows, so no lattice point lies in it.
  const double d = 3 * kSamplingFactor;
  const double y0 = 0.05, y1 = y0 + 1.0;  // the triangle spans these heights
  ASSERT_GT(d, y1);
  for (int j = -5; j <= 5; ++j) EXPECT_FALSE(j * d >= y0 && j * d <= y1) << "row " << j;
}

TEST(Resampling, HalvingTheSpacingKeepsEveryEarlierPoint) {
  ObservationSpace os;
  os.kind = ObservationSpace::Kind::Sphere;
  os.center = Vec3(1, 2, 3);
  os.radius = 10;
  for (double h : {8.0, 4.0, 2.0}) {
    const auto coarse = latticePoints(os, h), fine = latticePoints(os, h / 2);
    for (const auto& p : coarse)
      EXPECT_TRUE(std::any_of(fine.begin(), fine.end(), [&](const Vec3& q) { return (p - q).norm() < 1e-9; }));
    EXPECT_GT(fine.size(), coarse.size());
  }
  os.kind = ObservationSpace::Kind::Box;
  os.box = Box3(Vec3(0, 0, 0), Vec3(10, 4, 2));
  const auto coarse = latticePoints(os, 2), fine = latticePoints(os, 1);
  for (const auto& p : coarse)
    EXPECT_TRUE(std::any_of(fine.begin(), fine.end(), [&](const Vec3& q) { return (p - q).norm() < 1e-9; }));
}

TEST(Resampling, JobRefinesUntilEveryTargetIsSeenAndKeepsEarlierPositions) {
  TempDir dir;
  // A target deep in a slot between two walls: only a fine lattice finds the narrow window.
  const auto file = dir.write("slot.yaml", R"(task: calibration
scene:
  bodies:
    - {name: west, box: {min: [-100, -100, 0], max: [-2, 100, 200]}}
    - {name: east, box: {min: [2, -100, 0], max: [100, 100, 200]}}
targets:
  - {name: deep, point: [0, 0, 0], normal: [0, 0, 1], acceptance_deg: 90}
  - {name: open, point: [300, 0, 0]}
observation_space:
  box: {min: [-190, -200, 400], max: [210, 200, 400]}
  spacing: 2
  resample: true
  initial_spacing: 64
visibility: {plugin: sst}
output: {images: false}
)");
  const json r = runToReport(file, dir.path() / "out");
  const auto& rounds = r["observation_space"]["rounds"];
  ASSERT_GE(rounds.size(), 2u);
  std::size_t previous = 0;
  for (const auto& round : rounds) {
    EXPECT_GE(round["positions"].get<std::size_t>(), previous);
    previous = round["positions"];
  }
  EXPECT_EQ(rounds.back()["targets_seen"], 2);
  EXPECT_LT(rounds.back()["spacing"].get<double>(), 64.0);
  EXPECT_GT(rounds.back()["spacing"].get<double>(), 2.0 - 1e-9);
  EXPECT_TRUE(r["unseen"].empty());
  // The first round's positions come first, unchanged.
  ObservationSpace os;
  os.kind = ObservationSpace::Kind::Box;
  os.box = Box3(Vec3(-190, -200, 400), Vec3(210, 200, 400));
  const auto first = latticePoints(os, 64);
  for (std::size_t k = 0; k < first.size(); ++k)
    for (int a = 0; a < 3; ++a) EXPECT_DOUBLE_EQ(r["observation_positions"][k][a].get<double>(), first[k][a]);
}

std::string cell(const std::string& targets, const std::string& os) {
  return "task: calibration\nscene:\n  bodies:\n    - {name: crate, box: {min: [0, 0, 0], max: [100, 50, 80]}}\n"
         "targets:\n" + targets + "observation_space:\n" + os + "output: {images: false}\n";
}

TEST(CalibrationBadInput, TargetInsideAnObstacleIsReportedAndExplained) {
  TempDir dir;
  const json r = runToReport(dir.write("c.yaml", cell("  - {name: buried, point: [50, 25, 40]}\n  - {name: free, point: [200, 0, 0]}\n",
                                                      "  sphere: {center: [50, 25, 500], radius: 100}\n  spacing: 50\n")),
                             dir.path() / "out");
  ASSERT_EQ(r["unseen"].size(), 1u);
  EXPECT_EQ(r["unseen"][0]["name"], "buried");
  EXPECT_NE(r["unseen"][0]["reason"].get<std::string>().find("inside body 'crate'"), std::string::npos);
  EXPECT_EQ(r["targets"][0]["inside"], "crate");
  EXPECT_EQ(r["cover"]["size"], 1);
}

TEST(CalibrationBadInput, BlockedTargetNamesItsBlocker) {
  TempDir dir;
  const json r = runToReport(dir.write("c.yaml", cell("  - {name: under, point: [50, 25, -10], normal: [0, 0, 1], acceptance_deg: 20}\n",
                                                      "  sphere: {center: [50, 25, 500], radius: 60}\n  spacing: 30\n")),
                             dir.path() / "out");
  ASSERT_EQ(r["unseen"].size(), 1u);
  EXPECT_EQ(r["unseen"][0]["reason"], "every line of sight is blocked");
  ASSERT_EQ(r["unseen"][0]["blocked_by"].size(), 1u);
  EXPECT_EQ(r["unseen"][0]["blocked_by"][0]["body"], "crate");
  // The page says so too.
  const std::string html = readText(dir.path() / "out" / "report.html");
  EXPECT_NE(html.find("Unseen targets"), std::string::npos);
  EXPECT_NE(html.find("every line of sight is blocked"), std::string::npos);
  EXPECT_NE(html.find("crate ("), std::string::npos);
}

TEST(CalibrationBadInput, ObservationSpaceCrossingAnObstacleLosesTheInsidePositions) {
  TempDir dir;
  const json r = runToReport(dir.write("c.yaml", cell("  - {name: t, point: [300, 0, 0]}\n",
                                                      "  box: {min: [-50, -50, -50], max: [150, 100, 130]}\n  spacing: 20\n")),
                             dir.path() / "out");
  const auto removed = r["observation_space"]["removed_inside"]["crate"].get<std::size_t>();
  EXPECT_GT(removed, 0u);
  for (const auto& p : r["observation_positions"]) {
    const bool in = p[0] > 0 && p[0] < 100 && p[1] > 0 && p[1] < 50 && p[2] > 0 && p[2] < 80;
    EXPECT_FALSE(in) << p;
  }
}

// A keep-out volume keeps instruments out but does not block lines of sight: the target under
// the crate is seen through it once the crate is only a keep-out zone.
TEST(CalibrationJob, AKeepOutVolumeKeepsStationsOutButLetsSightThrough) {
  TempDir dir;
  std::string text = cell("  - {name: under, point: [50, 25, -10], normal: [0, 0, 1], acceptance_deg: 20}\n",
                          "  box: {min: [-50, -50, 60], max: [150, 100, 200]}\n  spacing: 20\n");
  text.replace(text.find("max: [100, 50, 80]}}"), 20, "max: [100, 50, 80]}, role: keep_out}");
  const json r = runToReport(dir.write("c.yaml", text), dir.path() / "out");
  EXPECT_TRUE(r["unseen"].empty()) << r["unseen"].dump();
  EXPECT_GT(r["observation_space"]["removed_inside"]["crate"].get<std::size_t>(), 0u);
  for (const auto& p : r["observation_positions"]) {
    const bool in = p[0] > 0 && p[0] < 100 && p[1] > 0 && p[1] < 50 && p[2] > 0 && p[2] < 80;
    EXPECT_FALSE(in) << p;
  }
}

TEST(CalibrationBadInput, ClearErrors) {
  TempDir dir;
  struct Case {
    std::string targets, os, expect;
  } cases[] = {
      {"  - {name: t, point: [0, 0, .nan]}\n", "  sphere: {center: [0, 0, 500], radius: 100}\n  spacing: 50\n", "NaN"},
      {"  - {name: t, point: [0, 0, 200]}\n", "  sphere: {center: [0, 0, 500], radius: 0}\n  spacing: 50\n", "radius must be greater than 0"},
      {"  - {name: t, point: [0, 0, 200]}\n", "  points: []\n", "observation space is empty"},
      {"  - {name: t, point: [0, 0, 200]}\n", "  sphere: {center: [0, 0, 500], radius: 10}\n", "spacing"},
      {"  - {name: t, point: [0, 0, 200]}\n", "  sphere: {center: [0, 0, 500], radius: 10}\n  spacing: -1\n", "greater than 0"},
      {"  - {name: t, point: [0, 0, 200], acceptance_deg: 30}\n", "  points: [[0, 0, 500]]\n", "needs the target's 'normal'"},
      {"  - {name: t, point: [0, 0, 200], body: nope}\n", "  points: [[0, 0, 500]]\n", "no body named 'nope'"},
      {"  - {name: t, point: [0, 0, 200]}\n", "  points: [[0, 0, 500]]\n  spacng: 3\n", "spacing"},
      // Registration: reference points need it, it needs points, k of at least 3, names apart.
      {"  - {name: t, point: [0, 0, 200]}\nreferences:\n  - {name: r, point: [0, 0, 0]}\n", "  points: [[0, 0, 500]]\n",
       "need a 'registration' section"},
      {"  - {name: t, point: [0, 0, 200]}\nregistration: {shared_points: 4}\n", "  points: [[0, 0, 500]]\n",
       "registration needs reference points"},
      {"  - {name: t, point: [0, 0, 200]}\nreferences:\n  - {name: r, point: [0, 0, 0]}\nregistration: {shared_points: 2}\n",
       "  points: [[0, 0, 500]]\n", "at least 3"},
      {"  - {name: t, point: [0, 0, 200]}\nreferences:\n  - {name: t, point: [0, 0, 0]}\nregistration: {}\n",
       "  points: [[0, 0, 500]]\n", "duplicate name 't'"},
      {"  - {name: t, point: [0, 0, 200]}\nreferences:\n  - {name: r, point: [0, 0, 0]}\nregistration: {shared_point: 3}\n",
       "  points: [[0, 0, 500]]\n", "shared_point"},
      {"  - {name: t, point: [0, 0, 200]}\nregistration: {targets_as_references: true, redundancy: 0}\n",
       "  points: [[0, 0, 500]]\n", "redundancy"},
      {"  - {name: t, point: [0, 0, 200]}\nuncertainty: {rang_um: 3}\n", "  points: [[0, 0, 500]]\n", "rang_um"},
      // Where a tracker can stand, and its limits.
      {"  - {name: t, point: [0, 0, 200]}\n", "  floor: {polygon: [[0, 0], [100, 100], [100, 0], [0, 100]], heights: [1, 2]}\n  spacing: 50\n",
       "not a simple polygon"},
      {"  - {name: t, point: [0, 0, 200]}\n", "  floor: {box: {min: [0, 0], max: [100, 100]}, heights: [2, 1]}\n  spacing: 50\n",
       "min <= max"},
      {"  - {name: t, point: [0, 0, 200]}\n", "  floor: {box: {min: [0, 0], max: [100, 100]}}\n  spacing: 50\n", "heights"},
      {"  - {name: t, point: [0, 0, 200]}\ninstrument: {elevation_deg: [10, 5]}\n", "  points: [[0, 0, 500]]\n", "min < max"},
      {"  - {name: t, point: [0, 0, 200]}\nuncertainty: {range_um: -1}\n", "  points: [[0, 0, 500]]\n", "range_um"},
  };
  for (const auto& c : cases) {
    const auto file = dir.write("bad.yaml", cell(c.targets, c.os));
    try {
      runToReport(file, dir.path() / "out");
      ADD_FAILURE() << "no error for: " << c.targets << c.os;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml:"), std::string::npos) << e.what();
    }
  }
  // Every position inside the obstacle: an input error that says so.
  const auto inside = dir.write("inside.yaml", cell("  - {name: t, point: [300, 0, 0]}\n", "  points: [[50, 25, 40], [10, 10, 10]]\n"));
  try {
    runToReport(inside, dir.path() / "out");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no observation position is left"), std::string::npos) << e.what();
  }
}

// The eight-cube scene with its targets tilted apart: two stations forced, which share too few
// floor nests, so a third links them. Every reference point a station is said to see, brute
// force sees too; each link's points are seen by both its stations, at least four, off one
// line; the links join all stations; no pair of positions forms a network (by enumeration over
// the report's rows), and without registration two stations suffice, with a warning.
TEST(CalibrationJob, TheNetworkExampleLinksItsStationsThroughSharedNests) {
  TempDir dir;
  const json r = runToReport(example("paper-tracker-network.yaml"), dir.path() / "out");
  const json& reg = r["cover"]["registration"];
  ASSERT_TRUE(reg["required"].get<bool>()) << reg.dump();
  EXPECT_TRUE(reg["connected"].get<bool>()) << r["cover"].dump();
  ASSERT_EQ(r["cover"]["size"], 3) << r["cover"].dump();
  EXPECT_TRUE(r["cover"]["optimal"].get<bool>()) << r["cover"].dump();
  ASSERT_GE(reg["links"].size(), 2u) << reg.dump();
  std::vector<std::set<std::size_t>> joined;  // the stations each link joins, merged
  for (const auto& l : reg["links"]) {
    std::set<std::size_t> both = {l["stations"][0].get<std::size_t>(), l["stations"][1].get<std::size_t>()};
    for (auto it = joined.begin(); it != joined.end();)
      if (std::any_of(it->begin(), it->end(), [&](std::size_t s) { return both.count(s) > 0; })) {
        both.insert(it->begin(), it->end());
        it = joined.erase(it);
      } else {
        ++it;
      }
    joined.push_back(both);
  }
  ASSERT_EQ(joined.size(), 1u);
  EXPECT_EQ(joined[0].size(), 3u);
  // The reference points each station sees, against brute force.
  auto rp = fromReport(example("paper-tracker-network.yaml"), r);
  VisibilityProblem refs = rp.problem;
  refs.targets.clear();
  std::map<std::string, std::size_t> index;
  for (const auto& p : reg["references"]) {
    MeasurementTarget mt;
    mt.name = p["name"];
    for (int k = 0; k < 3; ++k) mt.point[k] = p["point"][k];
    for (int k = 0; k < 3; ++k) mt.normal[k] = p["normal"][k];
    mt.acceptanceDeg = p["acceptance_deg"];
    index[mt.name] = refs.targets.size();
    refs.targets.push_back(mt);
  }
  ASSERT_EQ(refs.targets.size(), 6u);
  std::vector<std::set<std::string>> said;
  for (const auto& s : r["stations"]) {
    const std::size_t i = s["position"];
    said.emplace_back();
    for (const auto& n : s["references"]) said.back().insert(n.get<std::string>());
    for (const auto& [name, k] : index)
      if (said.back().count(name) != static_cast<std::size_t>(refVisible(refs, i, k))) {
        EXPECT_LT(grazeDistance(refs, i, k), 1e-5 * visibility::sceneSize(refs)) << "station " << i << " reference " << name;
      }
  }
  for (const auto& l : reg["links"]) {
    EXPECT_GE(l["shared"].size(), 4u);
    std::vector<Vec3> points;
    for (const auto& n : l["shared"]) {
      for (const auto& end : l["stations"])
        EXPECT_TRUE(said[end.get<std::size_t>()].count(n.get<std::string>())) << n << " is shared but not seen from station " << end;
      points.push_back(refs.targets[index.at(n.get<std::string>())].point);
    }
    EXPECT_TRUE(planning::offOneLine(points, reg["min_offset"].get<double>()));
  }
  // Two stations are forced (no position sees both targets), and no two positions form a network:
  // a position that sees MT1 and one that sees MT2 never share four nests off one line.
  const auto& rows = r["visibility"]["rows"];
  const auto& refRows = r["visibility"]["reference_rows"];
  ASSERT_EQ(refRows.size(), rows.size());
  std::vector<std::size_t> one, two;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string row = rows[i];
    EXPECT_NE(row, "11");
    if (row[0] == '1') one.push_back(i);
    if (row[1] == '1') two.push_back(i);
  }
  ASSERT_FALSE(one.empty());
  ASSERT_FALSE(two.empty());
  std::size_t pairs = 0;
  for (auto a : one)
    for (auto b : two) {
      const std::string ra = refRows[a], rb = refRows[b];
      std::vector<Vec3> shared;
      for (std::size_t k = 0; k < ra.size(); ++k)
        if (ra[k] == '1' && rb[k] == '1') shared.push_back(refs.targets[k].point);
      // Four or more floor nests are never on one line here: the count decides.
      ++pairs;
      ASSERT_LT(shared.size(), 4u) << "positions " << a << " and " << b << " would form a network of two";
    }
  EXPECT_GT(pairs, 0u);
  // Without registration: two stations, and the warning that nothing ties them.
  std::string text = readText(example("paper-tracker-network.yaml"));
  text.replace(text.find("registration: {shared_points: 4}"), 32, "");
  text.replace(text.find("references:"), 11, "unused_references:");
  text = text.substr(0, text.find("unused_references:")) + text.substr(text.find("instrument:"));
  const auto plainFile = dir.write("plain.yaml", text);
  const json plain = runToReport(plainFile, dir.path() / "plain");
  EXPECT_EQ(plain["cover"]["size"], 2);
  ASSERT_EQ(plain["warnings"].size(), 1u) << plain["warnings"].dump();
  EXPECT_NE(plain["warnings"][0].get<std::string>().find("2 stations and no registration asked for"), std::string::npos);
  // The targets name their station (in `stations`) and its position, and their uncertainty from
  // it is the default model's (10 µm + 1 µm/m, 6 µrad, mm), worse in the network's frame.
  for (std::size_t j = 0; j < r["targets"].size(); ++j) {
    const json& t = r["targets"][j];
    ASSERT_TRUE(t["station"].is_number()) << t.dump();
    const json& station = r["stations"][t["station"].get<std::size_t>()];
    EXPECT_EQ(t["position"], station["position"]);
    const Vec3 at(station["point"][0], station["point"][1], station["point"][2]);
    EXPECT_NEAR(t["uncertainty"].get<double>(), planning::pointUncertainty({}, at, rp.problem.targets[j]), 1e-12);
    EXPECT_GT(t["network_uncertainty"].get<double>(), t["uncertainty"].get<double>());
  }
  EXPECT_EQ(r["uncertainty"]["samples"], 2000);
  EXPECT_FALSE(r["uncertainty"]["minimized"].get<bool>());
  // The page shows the network.
  const std::string html = readText(dir.path() / "out" / "report.html");
  EXPECT_NE(html.find("form one network"), std::string::npos);
  EXPECT_NE(html.find("reference points"), std::string::npos);
}

// AS1 on a table in a cell, as a crew would plan it: every station stands on the floor region at
// a tripod height, its body (a 350 mm cylinder from the floor to the head) clear of every body by
// the test's own segment-triangle distances, its targets within the head's elevation limits and
// seen by brute force; the stations form one network; the uncertainty level is minimised with
// a proof, and each station-alone uncertainty is the model's.
TEST(CalibrationJob, TheAs1CellExampleStandsTheTrackerOnTheFloorClearOfEverything) {
  TempDir dir;
  const json r = runToReport(example("as1-cell-tracker.yaml"), dir.path() / "out");
  const auto rp = fromReport(example("as1-cell-tracker.yaml"), r);
  const json& os = r["observation_space"];
  ASSERT_EQ(os["kind"], "floor");
  EXPECT_GT(os["removed_by_tracker_body"].size(), 0u);
  EXPECT_EQ(r["instrument"]["body_radius"], 350.0);
  EXPECT_EQ(r["unseen"].size(), 0u);
  ASSERT_GE(r["stations"].size(), 2u);
  EXPECT_TRUE(r["cover"]["registration"]["connected"].get<bool>());
  EXPECT_TRUE(r["uncertainty"]["minimized"].get<bool>());
  EXPECT_TRUE(r["uncertainty"]["proven"].get<bool>()) << r["uncertainty"].dump();
  // The positions: on the floor box, the head 1.0 to 1.8 m above the floor at z = -754.
  for (const auto& p : r["observation_positions"]) {
    EXPECT_GE(p[0].get<double>(), -1300 - 1e-9);
    EXPECT_LE(p[0].get<double>(), 1500 + 1e-9);
    EXPECT_GE(p[1].get<double>(), -1200 - 1e-9);
    EXPECT_LE(p[1].get<double>(), 1350 + 1e-9);
    EXPECT_GE(p[2].get<double>(), -754 + 1000 - 1e-9);
    EXPECT_LE(p[2].get<double>(), -754 + 1800 + 1e-9);
  }
  std::size_t checked = 0;
  for (const auto& s : r["stations"]) {
    const Vec3 head(s["point"][0], s["point"][1], s["point"][2]), foot(head.x(), head.y(), -754);
    double nearest = std::numeric_limits<double>::infinity();
    std::string by;
    for (const Body* b : rp.problem.obstacles.bodies) {
      const auto& m = b->mesh;
      for (std::size_t t = 0; t < m.triangles.size(); ++t) {
        const Vec3 p = m.vertex(t, 0), q = m.vertex(t, 1), w = m.vertex(t, 2);
        const double d = refHit(foot, head, p, q, w) ? 0.0
                                                     : std::min({segmentSegmentDistance(foot, head, p, q), segmentSegmentDistance(foot, head, q, w),
                                                                 segmentSegmentDistance(foot, head, w, p), pointTriangleDistance(foot, p, q, w),
                                                                 pointTriangleDistance(head, p, q, w)});
        if (d < nearest) {
          nearest = d;
          by = b->name;
        }
      }
    }
    EXPECT_GE(nearest, 350.0 - 1e-6) << "the tracker's body at " << head.transpose() << " comes within " << nearest << " of " << by;
    // Its targets: within the head's elevation limits, and seen by brute force.
    const std::size_t i = s["position"];
    for (const auto& name : s["targets"]) {
      std::size_t j = 0;
      while (rp.problem.targets[j].name != name.get<std::string>()) ++j;
      const Vec3 d = rp.problem.targets[j].point - head;
      const double elevation = std::asin(d.z() / d.norm()) * 180 / M_PI;
      EXPECT_GE(elevation, -60 - 1e-9);
      EXPECT_LE(elevation, 77 + 1e-9);
      EXPECT_TRUE(refVisible(rp.problem, i, j)) << name;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 8u);
  for (const auto& t : r["targets"]) {
    const json& station = r["stations"][t["station"].get<std::size_t>()];
    const Vec3 at(station["point"][0], station["point"][1], station["point"][2]);
    MeasurementTarget mt;
    mt.point = Vec3(t["point"][0], t["point"][1], t["point"][2]);
    mt.normal = Vec3(t["normal"][0], t["normal"][1], t["normal"][2]);
    EXPECT_NEAR(t["uncertainty"].get<double>(), planning::pointUncertainty({}, at, mt), 1e-12);
  }
  // The page shows it.
  EXPECT_NE(readText(dir.path() / "out" / "report.html").find("U (k = 2), network"), std::string::npos);
}

TEST(CalibrationCli, RunsAndValidates) {
  TempDir dir;
  auto v = cli("validate " + example("paper-tracker.yaml").string());
  EXPECT_EQ(v.exit, 0) << v.out;
  EXPECT_NE(v.out.find("2 targets"), std::string::npos) << v.out;
  auto r = cli("run " + example("paper-tracker.yaml").string() + " --quiet --no-images --out " + (dir.path() / "o").string());
  EXPECT_EQ(r.exit, 0) << r.out;
  EXPECT_NE(r.out.find("stations:"), std::string::npos) << r.out;
  auto bad = cli("validate " + dir.write("b.yaml", cell("  - {name: t, point: [0, 0, 200]}\n", "  points: []\n")).string());
  EXPECT_EQ(bad.exit, 3) << bad.out;
}

}  // namespace

namespace {

TEST(InlinePrimitives, SphereAndCylinderAreClosedAndOutward) {
  const auto s = TriangleMesh::sphere(Vec3(1, 2, 3), 10, 48);
  const auto c = TriangleMesh::cylinder(Vec3(0, 0, 0), Vec3(0, 0, 50), 5, 48);
  for (const auto* m : {&s, &c}) {
    MeshDiagnostics d;
    analyseEdges(*m, d);
    EXPECT_TRUE(d.closed());
    EXPECT_EQ(d.inconsistentEdges, 0u);
  }
  // Inscribed polyhedra: a little less than the solids' volumes, and close to them.
  const double vs = 4.0 / 3.0 * M_PI * 1000, vc = M_PI * 25 * 50;
  EXPECT_LT(signedVolume(s), vs);
  EXPECT_GT(signedVolume(s), 0.98 * vs);
  EXPECT_LT(signedVolume(c), vc);
  EXPECT_GT(signedVolume(c), 0.99 * vc);
}

TEST(InlinePrimitives, BlockLinesOfSightInAJob) {
  TempDir dir;
  const json r = runToReport(dir.write("p.yaml", R"(task: calibration
scene:
  bodies:
    - {name: ball, sphere: {center: [0, 0, 100], radius: 20}}
    - {name: post, cylinder: {from: [200, 0, 0], to: [200, 0, 200], radius: 10}}
targets:
  - {name: t, point: [0, 0, 0]}
observation_space:
  points: [[0, 0, 300], [100, 0, 300], [400, 0, 0], [0, 400, 0]]
output: {images: false}
)"),
                             dir.path() / "out");
  const auto& rows = r["visibility"]["rows"];
  EXPECT_EQ(rows[0], "0");  // straight through the ball
  EXPECT_EQ(rows[1], "1");
  EXPECT_EQ(rows[2], "0");  // through the post
  EXPECT_EQ(rows[3], "1");
  EXPECT_EQ(r["scene"]["bodies"][0]["source"], "sphere");
}

}  // namespace

namespace {

TEST(CalibrationJob, SameReportWithOneOrTwoThreads) {
  TempDir dir;
  for (const char* backend : {"embree-rays", "sst", "fcl-rays"}) {
    std::vector<json> rows;
    for (int threads : {1, 2}) {
      std::string text = withBackend(example("as1-tracker.yaml"), backend);
      text.replace(text.find("{plugin: " + std::string(backend) + "}"), std::string("{plugin: ").size() + std::strlen(backend) + 1,
                   "{plugin: " + std::string(backend) + ", params: {threads: " + std::to_string(threads) + "}}");
      const json r = runToReport(dir.write("t.yaml", text), dir.path() / ("out" + std::to_string(threads)));
      EXPECT_EQ(r["plugins"]["visibility"]["params"]["threads"], threads);
      rows.push_back(r["visibility"]["rows"]);
      rows.push_back(r["cover"]["stations"]);
    }
    EXPECT_EQ(rows[0], rows[2]) << backend;
    EXPECT_EQ(rows[1], rows[3]) << backend;
  }
}

}  // namespace

// δ_min as the paper means it: the target below sees the observation space only through a
// 1.6 mm window in one plate (one closed body). The window is a hole of that body's image, so
// δ_min is the window's: its image (the part seen through both the near and the far face of the
// plate) is a rectangle, triangulated by one diagonal, whose smallest height is computed here by
// hand. At the resulting bound the target is seen; at a lattice of 5 mm (an eighth of the space,
// what a gap between two bodies alone gave) it is not.
TEST(ImageGaps, AWindowThroughOneBodyIsAGapAndItsTargetIsSeen) {
  TempDir dir;
  const json r = runToReport(example("window-tracker.yaml"), dir.path() / "out");
  const auto& os = r["observation_space"];
  EXPECT_EQ(os["delta_min_at"]["kind"], "enclosed");
  EXPECT_EQ(os["delta_min_at"]["bodies"], json::array({"plate"}));
  EXPECT_TRUE(os["bound_met"].get<bool>());
  // Screen coordinates on the near plane d = 1000 - 20 of a point (x, y, z): d (x, y) / z.
  const double d = 980, lo = 8.2, hi = 9.8, ylo = 1.2, yhi = 2.8, z0 = 500, z1 = 505;
  const double w = hi * d / z1 - lo * d / z0, h = yhi * d / z1 - ylo * d / z0;
  EXPECT_NEAR(os["delta_min"].get<double>(), w * h / std::hypot(w, h), 1e-6);
  EXPECT_TRUE(r["unseen"].empty());
  ASSERT_EQ(r["stations"].size(), 1u);
  std::string text = readText(example("window-tracker.yaml"));
  text.replace(text.find("meshes/"), 7, (example("meshes") / "").string());
  text.replace(text.find("spacing: auto"), 13, "spacing: 5");
  const json coarse = runToReport(dir.write("coarse.yaml", text), dir.path() / "coarse");
  EXPECT_EQ(coarse["unseen"].size(), 1u) << "the 5 mm lattice was meant to step over the window";
}

// A hole that several images close around: four boxes framing a window; no two of them are
// apart (each touches its neighbours), so only the enclosed gap bounds the spacing.
TEST(ImageGaps, AHoleEnclosedBySeveralImagesIsAGap) {
  TempDir dir;
  const json r = runToReport(dir.write("frame.yaml", R"(task: calibration
units: mm
scene:
  bodies:
    - {name: left, box: {min: [-100, -100, 500], max: [8.2, 100, 505]}}
    - {name: right, box: {min: [9.8, -100, 500], max: [100, 100, 505]}}
    - {name: front, box: {min: [8.2, -100, 500], max: [9.8, 1.2, 505]}}
    - {name: back, box: {min: [8.2, 2.8, 500], max: [9.8, 100, 505]}}
targets:
  - {name: MT1, point: [0, 0, 0], normal: [0, 0, 1], acceptance_deg: 60}
observation_space:
  sphere: {center: [0, 0, 1000], radius: 20}
  spacing: auto
  max_positions: 200000
visibility:    {plugin: embree-rays}
station_cover: {plugin: exact}
)"),
                             dir.path() / "out");
  const auto& os = r["observation_space"];
  EXPECT_EQ(os["delta_min_at"]["kind"], "enclosed");
  EXPECT_EQ(os["delta_min_at"]["bodies"].size(), 4u);
  EXPECT_TRUE(os["bound_met"].get<bool>());
  EXPECT_TRUE(r["unseen"].empty());
}

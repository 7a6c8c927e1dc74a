// The inspection job end to end: the bundled example, its report against an independent
// decoding of the serialized cones and brute-force ray casting, inaccessible features with their
// blockers, determinism, and the CLI's exit codes.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>

#include "Job.h"
#include "vantage/Primitives.h"
#include "support/Reference.h"
#include "support/Run.h"
#include "support/TempConfig.h"

using namespace vantage;
using namespace vantage::test;
using nlohmann::json;

namespace {

// docs/design.md §4 decoded here without the framework: base64, then bit k = bit k%8 of byte k/8,
// face-major, row, column; direction -> pixel by the contract's face formulas.
struct DecodedCone {
  int n = 0;
  std::vector<std::uint8_t> bytes;
  bool bit(std::size_t k) const { return (bytes[k / 8] >> (k % 8)) & 1; }
  bool contains(const Vec3& d) const {
    const double ax = std::abs(d.x()), ay = std::abs(d.y()), az = std::abs(d.z());
    int face;
    double sc, tc;
    if (ax >= ay && ax >= az) {
      face = d.x() > 0 ? 0 : 1;
      sc = (face == 0 ? -d.z() : d.z()) / ax;
      tc = -d.y() / ax;
    } else if (ay >= az) {
      face = d.y() > 0 ? 2 : 3;
      sc = d.x() / ay;
      tc = (face == 2 ? d.z() : -d.z()) / ay;
    } else {
      face = d.z() > 0 ? 4 : 5;
      sc = (face == 4 ? d.x() : -d.x()) / az;
      tc = -d.y() / az;
    }
    const int col = std::clamp(static_cast<int>((sc + 1) / 2 * n), 0, n - 1);
    const int row = std::clamp(static_cast<int>((tc + 1) / 2 * n), 0, n - 1);
    return bit((static_cast<std::size_t>(face) * n + row) * n + col);
  }
  std::size_t count() const {
    std::size_t c = 0;
    for (std::size_t k = 0; k < 6u * n * n; ++k) c += bit(k);
    return c;
  }
};

DecodedCone decode(const json& j) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  DecodedCone c;
  EXPECT_EQ(j.at("representation"), "cubemap");
  c.n = j.at("resolution").get<int>();
  const std::string s = j.at("bits").get<std::string>();
  std::uint32_t acc = 0;
  int bits = 0;
  for (char ch : s) {
    if (ch == '=') break;
    acc = (acc << 6) | static_cast<std::uint32_t>(alphabet.find(ch));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      c.bytes.push_back(static_cast<std::uint8_t>(acc >> bits));
    }
  }
  EXPECT_EQ(c.bytes.size(), (6u * c.n * c.n + 7) / 8);
  return c;
}

// Degrees from d to the nearest point of a blocked pixel's outline, 0 inside one: every blocked
// pixel's four edges sampled at 16 points each (the reference's own cube-map directions).
double sampledClearanceDeg(const DecodedCone& cone, const Vec3& d) {
  if (!cone.contains(d)) return 0.0;
  const int n = cone.n;
  double best = M_PI;
  for (int face = 0; face < 6; ++face)
    for (int row = 0; row < n; ++row)
      for (int col = 0; col < n; ++col) {
        if (cone.bit((static_cast<std::size_t>(face) * n + row) * n + col)) continue;
        for (int i = 0; i <= 16; ++i) {
          const double t = i / 16.0;
          for (const auto& [s, u] : {std::pair{col + t, double(row)}, std::pair{col + t, row + 1.0}, std::pair{double(col), row + t},
                                     std::pair{col + 1.0, row + t}})
            best = std::min(best, std::acos(std::clamp(d.dot(test::faceDirection(face, s / n, u / n)), -1.0, 1.0)));
        }
      }
  return best * 180 / M_PI;
}

TEST(InspectionJob, BundledExampleReportHoldsEverythingTheSchemaPromises) {
  TempDir dir;
  const json r = runToReport(sourceDir() / "configs/examples/ctc01-straight.yaml", dir.path());
  for (const char* key : {"schema", "config", "plugins", "timings_s", "features", "setups", "cover", "scene", "candidates"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_EQ(r["schema"], "vantage.inspection/1");
  EXPECT_EQ(r["config"]["accessibility"]["plugin"], "discrete-gl");
  EXPECT_EQ(r["plugins"]["accessibility"]["name"], "discrete-gl");
  EXPECT_FALSE(r["plugins"]["accessibility"]["version"].get<std::string>().empty());
  EXPECT_EQ(r["scene"]["bodies"][0]["triangles"], 3838);
  ASSERT_EQ(r["features"].size(), 5u);
  for (const auto& f : r["features"]) {
    for (const char* key : {"name", "points", "gac", "wgac", "solid_angle_sr", "accessible"}) EXPECT_TRUE(f.contains(key)) << key;
    const auto gac = decode(f["gac"]);
    EXPECT_EQ(f["accessible"].get<bool>(), gac.count() > 0);
    EXPECT_TRUE(std::filesystem::exists(dir.path() / f["image"].get<std::string>()));
  }
  EXPECT_EQ(r["features"][1]["points"].size(), 5u);
  // The lug bore: points all round a cylinder share no direction (the axis grazes the wall).
  EXPECT_EQ(r["features"][4]["name"], "lug-hole");
  EXPECT_FALSE(r["features"][4]["accessible"].get<bool>());
  EXPECT_EQ(r["inaccessible"][0]["blocked_by"][0], "part");
  EXPECT_EQ(r["cover"]["size"], r["setups"].size());
  EXPECT_TRUE(r["cover"]["optimal"].get<bool>());
  EXPECT_EQ(r["cover"]["lower_bound"].get<double>(), r["cover"]["size"].get<double>());
  // The claim of optimality checked here, not taken from the solver: no fewer of the candidate
  // setup directions (the stable poses' up directions the report lists) serve every measured
  // feature, even counting a direction as serving a feature as soon as the half-line from each
  // of its points is free by the reference caster (its own reading of the part, bodies as
  // solids): the plan's rules (the table, the probing angle, the volume) only take coverage away.
  {
    const Scene part = readScene(dataDir() / "nist_ctc01.stl");
    const ReferenceCaster ref(part);
    const double t0 = 1e-6 * part.bounds().diagonal().norm(), t1 = 10 * part.bounds().diagonal().norm();
    std::vector<Vec3> candidates;
    for (const auto& pose : r["setups_from"]["poses"])
      if (pose["stable"].get<bool>()) candidates.emplace_back(pose["up"][0], pose["up"][1], pose["up"][2]);
    ASSERT_EQ(candidates.size(), r["candidates"]["directions"].get<std::size_t>());
    std::vector<unsigned> serves(candidates.size(), 0u);  // bit f: the direction serves measured feature f
    unsigned measured = 0;
    for (std::size_t f = 0; f < r["features"].size(); ++f) {
      if (r["features"][f]["setup"].is_null()) continue;
      measured |= 1u << f;
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        bool free = true;
        for (const auto& p : r["features"][f]["points"])
          free = free && !ref.segmentBlocked(Vec3(p[0], p[1], p[2]), candidates[c], t0, t1);
        if (free) serves[c] |= 1u << f;
      }
    }
    std::size_t fewest = candidates.size() + 1;
    for (unsigned subset = 1; subset < (1u << candidates.size()); ++subset) {
      unsigned got = 0;
      for (std::size_t c = 0; c < candidates.size(); ++c)
        if (subset & (1u << c)) got |= serves[c];
      if ((got & measured) == measured) fewest = std::min<std::size_t>(fewest, static_cast<std::size_t>(__builtin_popcount(subset)));
    }
    EXPECT_EQ(fewest, r["cover"]["size"].get<std::size_t>()) << "the fewest candidate directions that serve the measured features";
  }
  // Each straight PIP's margins are its feature's in the setup; its clearance is the setup
  // direction's angle to the nearest blocked pixel of the feature's cone, sampled here along
  // every blocked pixel's edges from the report's bits; the plan's is the smallest, the cover's
  // last level.
  ASSERT_FALSE(r["pips"].empty());
  double least = 180.0;
  for (const auto& pip : r["pips"]) {
    const json* feature = nullptr;
    for (const auto& f : r["features"])
      if (f["name"] == pip["feature"]) feature = &f;
    ASSERT_TRUE(feature);
    EXPECT_EQ(pip.at("margin_deg"), feature->at("margin_deg")) << pip["feature"];
    EXPECT_EQ(pip.at("clearance_mm"), feature->at("clearance_mm")) << pip["feature"];
    const DecodedCone gac = decode(feature->at("gac"));
    const Vec3 up(pip["setup_direction"][0].get<double>(), pip["setup_direction"][1].get<double>(), pip["setup_direction"][2].get<double>());
    const double sampled = sampledClearanceDeg(gac, up.normalized());
    const double clearance = pip.at("clearance_deg").get<double>();
    EXPECT_LE(clearance, sampled + 1e-9) << pip["feature"];
    EXPECT_GT(clearance, sampled - 0.15) << pip["feature"];
    least = std::min(least, clearance);
  }
  const json& levels = r["cover"]["levels"];
  ASSERT_EQ(levels.size(), 2u) << r["cover"].dump();
  EXPECT_EQ(levels[0]["level"], "setups");
  EXPECT_EQ(levels[0]["value"], r["cover"]["size"]);
  EXPECT_EQ(levels[1]["level"], "clearance_deg");
  EXPECT_NEAR(levels[1]["value"].get<double>(), least, 1e-9);
  EXPECT_NEAR(r["cover"]["clearance_deg"].get<double>(), least, 1e-9);
  for (const auto& l : levels) EXPECT_TRUE(l["proven"].get<bool>()) << l.dump();
}

const char* kPlan = R"(task: inspection
scene:
  bodies:
    - {name: part, mesh: @DATA@/nist_ctc01.stl, role: workpiece}
    - {name: clamp, box: {min: [-60, -10, -80], max: [-40, 10, -60]}, role: fixture}
features:
@FEATURES@
accessibility: {plugin: discrete-gl, params: {resolution: 24, policy: pessimistic}}
setup_cover:   {plugin: exact}
output:        {images: false}
)";

std::string planWith(const std::string& features) {
  std::string s = kPlan;
  s.replace(s.find("@FEATURES@"), 10, features);
  return s;
}

TEST(InspectionJob, EverySetupDirectionIsFreeForEveryPointItServes) {
  TempDir dir;
  std::string faces;
  for (int f : {0, 3, 7, 12, 20, 33, 41}) faces += "  - {name: face" + std::to_string(f) + ", face: " + std::to_string(f) + ", samples: 3}\n";
  const json r = runToReport(dir.write("plan.yaml", planWith(faces)), dir.path() / "out");
  // The scene rebuilt here, to cast rays against with the reference caster.
  Scene scene = loadScene("nist_ctc01.stl");
  Body clamp;
  clamp.name = "clamp";
  clamp.mesh.vertices = {{-60, -10, -80}, {-40, -10, -80}, {-60, 10, -80}, {-40, 10, -80},
                         {-60, -10, -60}, {-40, -10, -60}, {-60, 10, -60}, {-40, 10, -60}};
  const int q[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& quad : q) {
    clamp.mesh.triangles.emplace_back(quad[0], quad[1], quad[2]);
    clamp.mesh.triangles.emplace_back(quad[0], quad[2], quad[3]);
  }
  scene.bodies.push_back(clamp);
  ReferenceCaster ref(scene);
  const double diag = scene.bounds().diagonal().norm();
  std::map<std::string, json> byName;
  for (const auto& f : r["features"]) byName[f["name"]] = f;
  std::set<std::string> served;
  for (const auto& s : r["setups"]) {
    const Vec3 d(s["direction"][0], s["direction"][1], s["direction"][2]);
    EXPECT_NEAR(d.norm(), 1.0, 1e-9);
    for (const auto& name : s["features"]) {
      EXPECT_TRUE(served.insert(name).second) << name << " assigned twice";
      // (Not "the direction's pixel is in the GAC": directions are judged by themselves, and an
      // exactly free one may lie in a pixel that centre or pessimistic sampling blocks.)
      const auto& f = byName.at(name);
      for (const auto& p : f["points"]) {
        const Vec3 o(p[0], p[1], p[2]);
        EXPECT_FALSE(ref.segmentBlocked(o, d, 1e-6 * diag, 10 * diag)) << name << ": the setup direction is blocked";
      }
    }
  }
  for (const auto& f : r["features"])
    if (f["accessible"].get<bool>()) {
      EXPECT_TRUE(served.count(f["name"])) << f["name"] << " has no setup";
    }
  // Never worse than greedy on the same candidates.
  TempDir other;
  std::string text = planWith(faces);
  text.replace(text.find("plugin: exact"), 13, "plugin: greedy");
  const json g = runToReport(other.write("plan.yaml", text), other.path() / "out");
  EXPECT_LE(r["cover"]["size"].get<int>(), g["cover"]["size"].get<int>());
  EXPECT_LE(g["cover"]["lower_bound"].get<double>(), r["cover"]["size"].get<double>());
}

TEST(InspectionJob, InaccessibleFeatureNamesItsBlockers) {
  TempDir dir;
  const json r = runToReport(dir.write("plan.yaml", planWith("  - {name: buried, points: [[-50, 0, -70]]}\n"
                                                            "  - {name: free, points: [[0, 0, 500]]}\n")),
                             dir.path() / "out");
  ASSERT_EQ(r["inaccessible"].size(), 1u);
  EXPECT_EQ(r["inaccessible"][0]["feature"], "buried");
  const auto& blockers = r["features"][0]["blocked_by"];
  bool clampFound = false;
  for (const auto& b : blockers)
    if (b["body"] == "clamp") {
      clampFound = true;
      EXPECT_FALSE(b["alone_leaves_accessible"].get<bool>());
      EXPECT_NEAR(b["blocked_solid_angle_sr"].get<double>(), 4 * M_PI, 1e-6);
    }
  EXPECT_TRUE(clampFound) << blockers.dump();
  EXPECT_TRUE(r["features"][1]["accessible"].get<bool>());
  EXPECT_TRUE(r["features"][0]["setup"].is_null());
  EXPECT_EQ(r["setups"].size(), 1u);
}

TEST(InspectionJob, ExplicitCandidateDirections) {
  TempDir dir;
  std::string text = planWith("  - {name: top, face: 3, samples: 4}\n  - {name: bottom, face: 68, samples: 4}\n");
  text += "candidates: {directions: [[1, 0, 0], [0, 0, 1], [0, 0, -1], [0, 1, 0]]}\n";
  const json r = runToReport(dir.write("plan.yaml", text), dir.path() / "out");
  EXPECT_EQ(r["candidates"]["kind"], "list");
  // The top face is served from straight above and the underside from straight below; no
  // single listed direction serves both.
  ASSERT_EQ(r["setups"].size(), 2u);
  std::set<std::string> seen;
  for (const auto& s : r["setups"]) {
    const double z = s["direction"][2].get<double>();
    EXPECT_NEAR(std::abs(z), 1.0, 1e-12);
    seen.insert(s["features"][0].get<std::string>() + (z > 0 ? "+z" : "-z"));
  }
  EXPECT_EQ(seen, (std::set<std::string>{"top+z", "bottom-z"}));
}

// Candidate directions are judged by the exact test of the direction, not by their pixel, and
// the six axes are candidates: CTC-01's top face is served from exactly +z, where the pixel
// representatives of the cube map (N = 24: +z on a pixel corner) lie degrees off the axis.
TEST(InspectionJob, AnAxisAlignedSetupIsFoundExactly) {
  TempDir dir;
  // Any direction (the cube map's candidates); stable setups use the resting poses exactly.
  const json r = runToReport(dir.write("plan.yaml", planWith("  - {name: top, face: 3, samples: 5}\n") + "setups: {from: any}\n"),
                             dir.path() / "out");
  EXPECT_EQ(r["candidates"]["axes"], 6);
  ASSERT_EQ(r["setups"].size(), 1u);
  const auto& d = r["setups"][0]["direction"];
  EXPECT_EQ(d[0].get<double>(), 0.0);
  EXPECT_EQ(d[1].get<double>(), 0.0);
  EXPECT_EQ(d[2].get<double>(), 1.0);
  // +z's pixel centres are off the axis: no pixel representative would have given it.
  const int n = r["features"][0]["gac"]["resolution"].get<int>();
  EXPECT_EQ(n % 2, 0);
}

TEST(InspectionJob, SameConfigSameReport) {
  TempDir dir;
  const auto config = dir.write("plan.yaml", planWith("  - {name: a, face: 12, samples: 4}\n  - {name: b, face: 3, samples: 2}\n"));
  json a = runToReport(config, dir.path() / "a"), b = runToReport(config, dir.path() / "b");
  for (const char* volatileKey : {"timings_s", "memory"}) {
    a.erase(volatileKey);
    b.erase(volatileKey);
  }
  EXPECT_EQ(a, b);
}

// The sequence section reaches the planner: the method, and neighbour lists for a setup above
// all_pairs_up_to (the solver says so); a bad value or a misspelt key is a config error naming it.
TEST(InspectionJob, TheSequenceSectionChoosesTheMethodAndItsLimits) {
  TempDir dir;
  const std::string plan = planWith("  - {name: top, face: 3, samples: 40}\n");
  const json optimised = runToReport(dir.write("o.yaml", plan + "sequence: {all_pairs_up_to: 0, neighbours: 4}\n"), dir.path() / "o");
  const json inOrder = runToReport(dir.write("f.yaml", plan + "sequence: {method: feature_order}\n"), dir.path() / "f");
  ASSERT_EQ(optimised["sequence"]["setups"].size(), 1u);
  const json& s = optimised["sequence"]["setups"][0];
  EXPECT_EQ(s["points"], 40);
  EXPECT_EQ(s["solver"], "nearest-neighbour+2-opt+or-opt (4 nearest)");
  EXPECT_EQ(optimised["sequence"]["method"], "optimised");
  EXPECT_EQ(inOrder["sequence"]["method"], "feature_order");
  EXPECT_EQ(inOrder["sequence"]["setups"][0]["solver"], "feature-order");
  EXPECT_LE(optimised["cycle_time_s"]["total"].get<double>(), inOrder["cycle_time_s"]["total"].get<double>() + 1e-9);
  for (const auto& [section, key] : {std::pair{"sequence: {neighbours: -1}", "neighbours"}, {"sequence: {neigbours: 4}", "neigbours"},
                                     {"sequence: {method: fastest}", "fastest"}}) {
    const auto v = cli("validate " + dir.write("bad.yaml", plan + section + "\n").string());
    EXPECT_EQ(v.exit, 3) << section << ": " << v.out;
    EXPECT_NE(v.out.find(key), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("bad.yaml:"), std::string::npos) << v.out;
  }
}

// The measuring volume is a rule: on a machine with 600 mm of Z travel, CTC-01 standing on its
// end (800 high, 810 with the clearance plane) is no setup, so the -X end face that only that
// setup serves is unmeasurable, named with the sizes, and the run exits 6; on the default (large)
// machine it is measured.
TEST(InspectionJob, ASetupThePartDoesNotFitIsNoSetup) {
  TempDir dir;
  std::string text = readText(sourceDir() / "configs/examples/ctc01-straight.yaml");
  text.replace(text.find("../../data/"), 11, (sourceDir() / "data").string() + "/");
  const auto small = cli("run " + dir.write("small.yaml", text + "machine: {volume: [700, 1000, 600]}\n").string() + " --out " +
                         (dir.path() / "small").string());
  EXPECT_EQ(small.exit, 6) << small.out;
  const json r = json::parse(readText(dir.path() / "small/report.json"));
  bool named = false;
  for (const auto& f : r.at("inaccessible"))
    if (f.at("feature") == "side") {
      named = true;
      const std::string why = f.at("reason");
      EXPECT_NE(why.find("800 high, 810 with the clearance plane) does not fit the measuring volume 700 x 1000 x 600 (machine.volume)"),
                std::string::npos)
          << why;
    }
  EXPECT_TRUE(named) << r.at("inaccessible").dump();
  for (const auto& s : r.at("setups")) EXPECT_GT(s.at("direction")[2].get<double>() * s.at("direction")[2].get<double>(), 0.99);
  const json large = runToReport(dir.write("large.yaml", text), dir.path() / "large");
  bool measured = false;
  for (const auto& f : large.at("features")) measured = measured || (f.at("name") == "side" && !f.at("setup").is_null());
  EXPECT_TRUE(measured);
}

TEST(Cli, ExitCodesAreTheDocumentedOnes) {
  TempDir dir;
  EXPECT_EQ(cli("--version").exit, 0);
  EXPECT_EQ(cli("").exit, 2);
  EXPECT_EQ(cli("frobnicate").exit, 2);
  auto plugins = cli("plugins");
  EXPECT_EQ(plugins.exit, 0);
  EXPECT_NE(plugins.out.find("discrete-gl"), std::string::npos) << plugins.out;
  EXPECT_NE(plugins.out.find("loaded"), std::string::npos);
  auto missing = cli("validate " + (dir.path() / "nope.yaml").string());
  EXPECT_EQ(missing.exit, 3) << missing.out;
  std::string bad = planWith("  - {name: a, face: 12, samples: 4}\n");
  bad.replace(bad.find("resolution: 24"), 14, "resolution: 2000");
  auto badRun = cli("validate " + dir.write("bad.yaml", bad).string());
  EXPECT_EQ(badRun.exit, 3) << badRun.out;
  EXPECT_NE(badRun.out.find("bad.yaml:9"), std::string::npos) << badRun.out;
  dir.write("broken.stl", "solid nothing\nendsolid\n");
  std::string withBroken = planWith("  - {name: a, points: [[0, 0, 500]]}\n");
  const std::string part = "@DATA@/nist_ctc01.stl";  // TempDir::write substitutes @DATA@
  withBroken.replace(withBroken.find(part), part.size(), "broken.stl");
  auto input = cli("validate " + dir.write("broken.yaml", withBroken).string());
  EXPECT_EQ(input.exit, 4) << input.out;
  auto ok = cli("run " + dir.write("ok.yaml", planWith("  - {name: a, points: [[0, 0, 500]]}\n")).string() + " --quiet --out " +
                (dir.path() / "o").string());
  EXPECT_EQ(ok.exit, 0) << ok.out;
  EXPECT_NE(ok.out.find("report.json"), std::string::npos) << ok.out;
}

// validate refuses what run would: a dilated probe on a backend that cannot dilate is a config
// error of the accessibility section, before any work, naming the backends that declare it.
TEST(Cli, ValidateRefusesABackendThatLacksWhatTheProbeNeedsAndNamesOnesThatHaveIt) {
  TempDir dir;
  std::string text = planWith("  - {name: a, points: [[0, 0, 500]]}\n");
  text += "probe: {plugin: straight, params: {near: 2, far: 60, radius: 1}}\n";
  const std::string ok = text;
  // exact-cgal's default policy, exact, has no exact dilated cones (its bounds have); every cube-map
  // backend has both.
  text.replace(text.find("{plugin: discrete-gl, params: {resolution: 24, policy: pessimistic}}"), 68,
               "{plugin: exact-cgal}\ncone: {plugin: spherical-polygon}");
  const auto config = dir.write("dilated.yaml", text);
  for (const std::string& args : {"validate " + config.string(), "run " + config.string() + " --quiet --out " + (dir.path() / "o").string()}) {
    const auto r = cli(args);
    const std::string& cmd = args;
    EXPECT_EQ(r.exit, 3) << cmd << r.out;
    EXPECT_NE(r.out.find("'exact-cgal' cannot compute dilated cones"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("backends that can: discrete-gl, embree, exact-cgal (policy pessimistic or optimistic), raster"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("dilated.yaml:"), std::string::npos) << r.out;
  }
  EXPECT_EQ(cli("validate " + dir.write("ok.yaml", ok).string()).exit, 0);
  // exact-cgal's bounds dilate.
  text.replace(text.find("{plugin: exact-cgal}"), 20, "{plugin: exact-cgal, params: {policy: pessimistic}}");
  const auto bounded = cli("validate " + dir.write("bounded.yaml", text).string());
  EXPECT_EQ(bounded.exit, 0) << bounded.out;
}

}  // namespace

namespace {

// A point at the bottom of a 4 x 4 mm channel 60 mm deep can be probed only within
// atan(2 / 60) = 1.9° of the channel's axis: one pixel at N = 32 (2.8°) off the setup is blocked,
// so the feature is marginal — a grid of another resolution may judge it otherwise. A point
// above the open floor beside the channel has room to spare.
TEST(InspectionJob, AFeatureThatAPixelOffItsSetupLosesIsMarginal) {
  TempDir dir;
  const auto config = dir.write("channel.yaml", R"(task: inspection
scene:
  bodies:
    - {name: floor, box: {min: [-50, -50, -5], max: [50, 50, 0]}, role: workpiece}
    - {name: west, box: {min: [-12, -10, 0], max: [-2, 10, 60]}, role: fixture}
    - {name: east, box: {min: [2, -10, 0], max: [12, 10, 60]}, role: fixture}
    - {name: south, box: {min: [-2, -10, 0], max: [2, -2, 60]}, role: fixture}
    - {name: north, box: {min: [-2, 2, 0], max: [2, 10, 60]}, role: fixture}
features:
  - {name: channel, points: [[0, 0, 0.5]]}
  - {name: open, points: [[35, 35, 0.5]]}
accessibility: {plugin: raster, params: {resolution: 32}}
setup_cover: {plugin: exact}
output: {images: false}
)");
  const json r = runToReport(config, dir.path() / "out");
  std::map<std::string, json> byName;
  for (const auto& f : r["features"]) byName[f["name"]] = f;
  ASSERT_TRUE(byName["channel"]["planned"].get<bool>()) << byName["channel"].dump();
  EXPECT_TRUE(byName["channel"]["marginal"].get<bool>());
  EXPECT_LT(byName["channel"]["margin_deg"].get<double>(), 1.9);
  // The probe's segment starts at the tip, 0.5 mm above the floor; the walls are 2 mm off it.
  EXPECT_NEAR(byName["channel"]["clearance_mm"].get<double>(), 0.5, 1e-3);
  ASSERT_TRUE(byName["open"]["planned"].get<bool>());
  EXPECT_FALSE(byName["open"]["marginal"].get<bool>());
  EXPECT_GE(byName["open"]["margin_deg"].get<double>(), 2.8);
}

}  // namespace

// The same plan through the CLI (YAML in, report.json out) and through the planning library
// (the problem built in code): the same cones, setups and PIPs.
TEST(InspectionJob, TheCliAndThePlanningLibraryMakeTheSamePlan) {
  TempDir dir;
  const json r = runToReport(dir.write("plan.yaml", planWith("  - {name: top, points: [[10, 10, 50.5], [-20, 5, 50.5]]}\n"
                                                            "  - {name: buried, points: [[-50, 0, -70]]}\n"
                                                            "  - {name: side, points: [[0, 0, 500]]}\n")),
                             dir.path() / "out");
  planning::InspectionProblem problem;
  auto scene = std::make_shared<Scene>(loadScene("nist_ctc01.stl"));
  scene->bodies.push_back(boxBody("clamp", BodyRole::Fixture, Vec3(-60, -10, -80), Vec3(-40, 10, -60)));
  problem.scene = scene;
  auto point = [](const char* name, std::vector<Vec3> points) {
    Feature f;
    f.name = name;
    for (const auto& p : points) f.points.push_back({p, Vec3::Zero(), -1});
    return f;
  };
  problem.features = {point("top", {Vec3(10, 10, 50.5), Vec3(-20, 5, 50.5)}), point("buried", {Vec3(-50, 0, -70)}),
                      point("side", {Vec3(0, 0, 500)})};
  problem.probe = host().create<ProbeModel>("probe", "straight", params("probe", "straight"));
  problem.backend = host().create<AccessibilityBackend>(
      "accessibility", "discrete-gl", params("accessibility", "discrete-gl", {{"resolution", std::int64_t{24}}, {"policy", std::string("pessimistic")}}));
  problem.cones = host().create<ConeRepresentation>("cone", "cubemap", params("cone", "cubemap"));
  problem.solver = host().create<SetCoverSolver>("set-cover", "exact", params("set-cover", "exact"));
  const planning::InspectionPlan plan = planning::planInspection(problem);
  ASSERT_EQ(plan.status, planning::PlanStatus::Complete);
  ASSERT_EQ(r["features"].size(), plan.cones.size());
  for (std::size_t f = 0; f < plan.cones.size(); ++f) {
    EXPECT_EQ(r["features"][f]["gac"], plan.cones[f].gac->serialize()) << f;
    EXPECT_EQ(r["features"][f]["setup"].is_null(), plan.plan.assigned[f] < 0) << f;
  }
  ASSERT_EQ(r["setups"].size(), plan.plan.setups.size());
  for (std::size_t s = 0; s < plan.plan.setups.size(); ++s)
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r["setups"][s]["direction"][i].get<double>(), plan.plan.setups[s].direction[i]);
  ASSERT_EQ(r["pips"].size(), plan.plan.pips.size());
  EXPECT_EQ(r["cover"]["size"].get<std::size_t>(), plan.plan.cover.size);
  EXPECT_EQ(r["inaccessible"].size(), plan.blockers.size());
  // Not a vacuous agreement: two features planned, the one inside the clamp not.
  EXPECT_EQ(plan.plan.pips.size(), 2u);
  EXPECT_EQ(plan.blockers.size(), 1u);
  EXPECT_EQ(plan.blockers.count(1), 1u);
}

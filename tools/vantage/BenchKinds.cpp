// `vantage bench` for the plugin kinds beyond accessibility backends (docs/cli.md, bench):
//   bench: {visibility: [...], solvers: [...], reference, runs, warmup}  on a calibration config:
//     each visibility backend computes the matrix of the plan's observation positions (segments
//     per second, mismatch against the reference backend); each set-cover solver covers the
//     targets with stations (seconds, cover size, lower bound, proven gap);
//   bench: {loaders: [...], runs, warmup}  on any config: each mesh loader reads every mesh file
//     of the scene (seconds, triangles, faces);
//   bench: {suite: [configs...]}: every listed config's own bench, one folder each, and one
//     summary of them all.
// Every bench writes bench.json, bench.csv and bench.html, with SVG plots of speed against
// problem size and of mismatch (writeBenchSummary).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "BenchTiming.h"
#include "Job.h"
#include "vantage/Error.h"
#include "vantage/Files.h"
#include "vantage/MeshLoader.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"
#include "vantage/planning/Calibration.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace vantage::app {
namespace {

struct Choice {
  PluginChoice choice;
  ConfigNode node;
};

std::vector<Choice> readList(const ConfigNode& list, const std::string& kind, PluginHost& host, const std::string& example) {
  list.expectSequence();
  if (list.size() == 0) list.fail("list at least one plugin, e.g. " + example);
  std::vector<Choice> out;
  for (std::size_t i = 0; i < list.size(); ++i) out.push_back({parsePluginChoice(list.at(i), kind, host), list.at(i)});
  return out;
}

double median(const std::vector<double>& sorted) { return sorted[sorted.size() / 2]; }

std::string csvCell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return v.dump();
}

/// The columns every kind's rows share, in bench.csv.
const std::vector<std::string> kCommonColumns = {"kind", "plugin", "label", "size", "size_unit", "median_s", "speed", "speed_unit",
                                                 "mismatch_vs_reference"};

std::string commonCsv(const json& results) {
  std::ostringstream csv;
  for (std::size_t k = 0; k < kCommonColumns.size(); ++k) csv << (k ? "," : "") << kCommonColumns[k];
  csv << "\n";
  for (const auto& r : results) {
    for (std::size_t k = 0; k < kCommonColumns.size(); ++k) csv << (k ? "," : "") << csvCell(r.value(kCommonColumns[k], json()));
    csv << "\n";
  }
  return csv.str();
}

void finish(OutputFolder& folder, const ConfigNode& root, const json& results) {
  json out = reportHeader("vantage.bench/1", root);
  out["results"] = results;
  writeJson(folder.file("bench.json"), out);
  writeFileAtomically(folder.file("bench.csv"), commonCsv(results));
  writeBenchSummary(folder, out);
}

// --- loaders --------------------------------------------------------------------------------

json loaderRows(const ConfigNode& root, const ConfigNode& bench, PluginHost& host, ProgressReporter& progress, const BenchTiming& t,
                const Termination& stop) {
  const auto loaders = readList(bench["loaders"], "mesh", host, "[{plugin: mesh-assimp}, {plugin: mesh-occt}]");
  std::vector<fs::path> files;
  const ConfigNode bodies = root.require("scene").require("bodies");
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (bodies.at(i)["mesh"].defined()) files.push_back(bodies.at(i)["mesh"].asPath(true));
  if (files.empty()) bench["loaders"].fail("the scene has no mesh file to load (only boxes, spheres or cylinders)");
  json rows = json::array();
  std::cout << std::left << std::setw(16) << "loader" << std::setw(36) << "file" << std::right << std::setw(12) << "s"
            << std::setw(12) << "triangles" << std::setw(8) << "faces" << std::setw(16) << "Mtriangles/s" << "\n";
  for (const auto& c : loaders) {
    auto loader = createChosen<MeshLoader>(host, c.choice, c.node);
    for (const auto& file : files) {
      if (stop()) throw InterruptedError("stopped while timing the mesh loaders");
      const std::string label = c.choice.name + " " + file.filename().string();
      LoadedMesh loaded;
      json row = {{"kind", "loader"}, {"plugin", c.choice.name}, {"version", loader->pluginVersion()}, {"file", file.string()},
                  {"label", c.choice.name}, {"size_unit", "triangles"}, {"speed_unit", "triangles/s"}, {"mismatch_vs_reference", nullptr}};
      try {
        const auto seconds = timedRuns(t, label, progress, [&] { loaded = loader->load(file); });
        const double m = median(seconds);
        const auto triangles = loaded.mesh.triangleCount();
        row.update({{"seconds", seconds}, {"median_s", m}, {"size", triangles}, {"triangles", triangles},
                    {"vertices", loaded.mesh.vertices.size()}, {"faces", loaded.mesh.faceCount()}, {"parts", loaded.parts.size()},
                    {"closed", loaded.diagnostics.closed()}, {"speed", static_cast<double>(triangles) / std::max(m, 1e-12)}});
        std::cout << std::left << std::setw(16) << c.choice.name << std::setw(36) << file.filename().string() << std::right
                  << std::setw(12) << std::setprecision(4) << m << std::setw(12) << triangles << std::setw(8)
                  << loaded.mesh.faceCount() << std::setw(16) << std::setprecision(3) << triangles / std::max(m, 1e-12) / 1e6 << "\n";
      } catch (const InputError& e) {
        // A loader that cannot read a format says so in its row; the others are still timed.
        row.update({{"error", e.what()}, {"median_s", nullptr}, {"size", nullptr}, {"speed", nullptr}});
        std::cout << std::left << std::setw(16) << c.choice.name << std::setw(36) << file.filename().string() << "  cannot read it\n";
      }
      rows.push_back(std::move(row));
    }
  }
  return rows;
}

}  // namespace

// --- calibration: visibility backends and set-cover solvers -----------------------------------

RunResult runCalibrationBench(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  ConfigNode bench = root.require("bench");
  bench.allowOnly({"visibility", "solvers", "loaders", "reference", "runs", "warmup"});
  const BenchTiming t = readBenchTiming(bench);
  std::vector<Choice> backends, solvers;
  if (bench["visibility"].defined())
    backends = readList(bench["visibility"], "visibility", host, "[{plugin: fcl-rays}, {plugin: sst}, {plugin: embree-rays}]");
  if (bench["solvers"].defined()) solvers = readList(bench["solvers"], "set-cover", host, "[{plugin: greedy}, {plugin: exact}]");
  std::string reference = backends.empty() ? std::string() : backends.front().choice.name;
  if (bench["reference"].defined()) {
    reference = bench["reference"].asString();
    if (std::none_of(backends.begin(), backends.end(), [&](const Choice& c) { return c.choice.name == reference; }))
      bench["reference"].fail("the reference must be one of the listed visibility backends");
  }
  CalibrationJob job = readCalibration(root, host, progress, options);
  if (options.validateOnly) return {{}, {{"task", "bench"}, {"targets", job.problem.targets.size()}}};
  OutputFolder folder(job.outDir);  // checked and locked before the work
  json results = json::array();
  if (bench["loaders"].defined()) results = loaderRows(root, bench, host, progress, t, job.stop);

  // The positions the plan would test: its lattice (or list), as `vantage run` places them.
  progress.message("placing the observation positions as the plan does (visibility: " + job.problem.backend->pluginName() + ")");
  const planning::CalibrationPlan plan = planning::planCalibration(job.problem, job.stop, progress);
  VisibilityProblem vis = planning::visibilityProblem(job.problem);
  vis.positions = plan.positions;
  const std::size_t pairs = vis.positions.size() * vis.targets.size();

  if (!backends.empty()) {
    std::cout << std::left << std::setw(24) << "visibility" << std::right << std::setw(10) << "positions" << std::setw(9) << "targets"
              << std::setw(12) << "segments" << std::setw(12) << "median s" << std::setw(14) << "Msegments/s" << std::setw(12)
              << "mismatch" << "\n";
    std::stable_partition(backends.begin(), backends.end(), [&](const Choice& c) { return c.choice.name == reference; });
    std::vector<boost::dynamic_bitset<>> referenceRows;
    for (const auto& c : backends) {
      auto backend = createChosen<VisibilityBackend>(host, c.choice, c.node);
      VisibilityMatrix m;
      const auto seconds = timedRuns(t, c.choice.name, progress, [&] { m = backend->compute(vis, job.stop, NullProgress::instance()); });
      const double med = median(seconds);
      if (referenceRows.empty()) referenceRows = m.rows;
      std::size_t differ = 0;
      for (std::size_t i = 0; i < m.rows.size(); ++i) differ += (m.rows[i] ^ referenceRows[i]).count();
      std::vector<std::size_t> seenFrom(vis.targets.size(), 0);
      for (const auto& row : m.rows)
        for (std::size_t j = 0; j < vis.targets.size(); ++j) seenFrom[j] += row.test(j);
      const double mismatch = pairs ? static_cast<double>(differ) / static_cast<double>(pairs) : 0.0;
      const double speed = static_cast<double>(m.segmentsTested) / std::max(med, 1e-12);
      std::cout << std::left << std::setw(24) << c.choice.name << std::right << std::setw(10) << vis.positions.size() << std::setw(9)
                << vis.targets.size() << std::setw(12) << m.segmentsTested << std::setw(12) << std::setprecision(4) << med
                << std::setw(14) << std::setprecision(3) << speed / 1e6 << std::setw(12) << std::setprecision(5) << mismatch << "\n";
      results.push_back({{"kind", "visibility"}, {"plugin", c.choice.name}, {"version", backend->pluginVersion()},
                         {"label", c.choice.name}, {"positions", vis.positions.size()}, {"targets", vis.targets.size()},
                         {"segments", m.segmentsTested}, {"size", m.segmentsTested}, {"size_unit", "segments"},
                         {"runs", t.runs}, {"warmup", t.warmup}, {"seconds", seconds}, {"median_s", med},
                         {"speed", speed}, {"speed_unit", "segments/s"}, {"reference", reference},
                         {"differing_pairs", differ}, {"mismatch_vs_reference", mismatch}, {"seen_from", seenFrom}});
    }
  }

  if (!solvers.empty()) {
    std::cout << std::left << std::setw(24) << "set cover" << std::right << std::setw(10) << "rows" << std::setw(9) << "targets"
              << std::setw(12) << "stations" << std::setw(12) << "lower bound" << std::setw(10) << "gap" << std::setw(12)
              << "median s" << "  status\n";
    for (const auto& c : solvers) {
      auto solver = createChosen<SetCoverSolver, false>(host, c.choice, c.node);
      planning::StationCover cover;
      const auto seconds =
          timedRuns(t, c.choice.name, progress, [&] { cover = planning::coverStations(plan.matrix, *solver, job.stop, NullProgress::instance()); });
      const double med = median(seconds);
      const auto size = cover.stations.size();
      const double gap = size ? std::max(0.0, (static_cast<double>(size) - cover.lowerBound) / static_cast<double>(size)) : 0.0;
      std::cout << std::left << std::setw(24) << c.choice.name << std::right << std::setw(10) << plan.matrix.rows.size() << std::setw(9)
                << plan.matrix.targets << std::setw(12) << size << std::setw(12) << cover.lowerBound << std::setw(10)
                << std::setprecision(3) << gap << std::setw(12) << std::setprecision(4) << med << "  " << toString(cover.status) << "\n";
      json stations = json::array();
      for (auto s : cover.stations) stations.push_back(s);
      results.push_back({{"kind", "set-cover"}, {"plugin", c.choice.name}, {"version", solver->pluginVersion()}, {"label", c.choice.name},
                         {"rows", plan.matrix.rows.size()}, {"candidates", cover.candidates}, {"columns", plan.matrix.targets},
                         {"size", plan.matrix.rows.size() * plan.matrix.targets}, {"size_unit", "rows x targets"},
                         {"runs", t.runs}, {"warmup", t.warmup}, {"seconds", seconds}, {"median_s", med},
                         {"speed", 1.0 / std::max(med, 1e-12)}, {"speed_unit", "solves/s"}, {"mismatch_vs_reference", nullptr},
                         {"cover_size", size}, {"stations", stations}, {"lower_bound", cover.lowerBound}, {"gap", gap},
                         {"status", toString(cover.status)}, {"proven", cover.status == SetCoverStatus::Optimal}, {"note", cover.note}});
    }
  }
  std::cout.unsetf(std::ios::floatfield);
  finish(folder, root, results);
  RunResult rr;
  rr.report = job.outDir / "bench.json";
  rr.summary = {{"task", "bench"}, {"results", results.size()}};
  return rr;
}

RunResult runLoaderBench(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  ConfigNode bench = root.require("bench");
  bench.allowOnly({"loaders", "runs", "warmup"});
  const BenchTiming t = readBenchTiming(bench);
  bool images = false;
  const fs::path outDir = outputDir(root, options, images);
  if (options.validateOnly) return {{}, {{"task", "bench"}}};
  OutputFolder folder(outDir);
  const json results = loaderRows(root, bench, host, progress, t, Termination());
  finish(folder, root, results);
  RunResult rr;
  rr.report = outDir / "bench.json";
  rr.summary = {{"task", "bench"}, {"results", results.size()}};
  return rr;
}

RunResult runBenchSuite(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  // One level: a suite that lists a suite (itself, say) would never end.
  static thread_local int depth = 0;
  if (depth > 0) root.fail("a bench suite may not be listed in a suite");
  struct Level {
    Level() { ++depth; }
    ~Level() { --depth; }
    Level(const Level&) = delete;
    Level& operator=(const Level&) = delete;
  } level;
  root.allowOnly({"bench", "output"});
  ConfigNode bench = root.require("bench");
  bench.allowOnly({"suite"});
  ConfigNode list = bench.require("suite");
  list.expectSequence();
  if (list.size() == 0) list.fail("list at least one config whose bench section to run");
  std::vector<fs::path> configs;
  std::set<std::string> stems;
  for (std::size_t i = 0; i < list.size(); ++i) {
    configs.push_back(list.at(i).asPath(true));
    if (!stems.insert(configs.back().stem().string()).second) list.at(i).fail("two configs of the suite are named '" + configs.back().stem().string() + "': each gets a folder of that name");
  }
  bool images = false;
  const fs::path outDir = outputDir(root, options, images);
  if (options.validateOnly) {
    for (const auto& c : configs) runConfig(c, host, progress, options);
    return {{}, {{"task", "bench"}, {"configs", configs.size()}}};
  }
  OutputFolder folder(outDir);
  json suite = json::array(), all = json::array();
  for (std::size_t i = 0; i < configs.size(); ++i) {
    RunOptions one = options;
    one.outputOverride = outDir / configs[i].stem();
    progress.message("suite " + std::to_string(i + 1) + "/" + std::to_string(configs.size()) + ": " + configs[i].string());
    const RunResult r = runBench(configs[i], host, progress, one);
    std::ifstream in(r.report);
    json result = json::parse(in);
    if (!result.contains("results")) list.at(i).fail("this config's bench writes no results table (an approach-planner bench?): not for a suite");
    for (auto row : result["results"]) {
      row["config"] = configs[i].stem().string();
      all.push_back(std::move(row));
    }
    suite.push_back({{"config", configs[i].string()}, {"folder", configs[i].stem().string()}, {"results", result["results"].size()}});
  }
  json out = reportHeader("vantage.bench-suite/1", root);
  out["suite"] = suite;
  out["results"] = all;
  writeJson(folder.file("bench.json"), out);
  writeFileAtomically(folder.file("bench.csv"), commonCsv(all));
  writeBenchSummary(folder, out);
  RunResult rr;
  rr.report = outDir / "bench.json";
  rr.summary = {{"task", "bench"}, {"results", all.size()}};
  return rr;
}

}  // namespace vantage::app

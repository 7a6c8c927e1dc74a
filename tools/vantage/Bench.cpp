// `vantage bench CONFIG`: the inspection job's cones computed by every backend a `bench` section
// lists, at every resolution it lists, several timed runs after a warm-up; time per point and
// per feature, directions per second, peak memory, and agreement with a reference backend.
// Writes bench.json, bench.csv and bench.html with its plots (BenchSummary.cpp). The other kinds'
// benches (visibility, set cover, loaders, suites) are in BenchKinds.cpp.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "BenchTiming.h"
#include "Job.h"
#include "vantage/Files.h"
#include "vantage/Accessibility.h"
#include "vantage/Cone.h"
#include "vantage/Probe.h"

namespace fs = std::filesystem;

namespace vantage::app {
namespace {

using Clock = std::chrono::steady_clock;

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

struct Entry {
  PluginChoice choice;
  ConfigNode node;
  std::string label;
};

}  // namespace

RunResult runBench(const fs::path& configFile, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  ConfigNode root = openConfig(configFile, host, options.allowConfigPlugins);
  if (root["bench"].defined() && root["bench"].isMap()) {
    const ConfigNode b = root["bench"];
    if (b["suite"].defined()) return runBenchSuite(root, host, progress, options);
    if (b["planners"].defined()) return runApproachBench(root, host, progress, options);
    if (b["visibility"].defined() || b["solvers"].defined()) {
      root.require("task").asChoice({"calibration"});
      return runCalibrationBench(root, host, progress, options);
    }
    if (b["loaders"].defined() && !b["backends"].defined()) return runLoaderBench(root, host, progress, options);
  }
  root.require("task").asChoice({"inspection"});
  root.allowOnly({"task", "units", "scene", "features", "probe", "accessibility", "cone", "setup_cover", "candidates",
                  "output", "loader", "plugin_path", "blockers", "bench"});
  ConfigNode bench = root.require("bench");
  bench.expectMap();
  bench.allowOnly({"backends", "resolutions", "runs", "warmup", "reference", "faces"});
  ConfigNode list = bench.require("backends");
  list.expectSequence();
  if (list.size() == 0) list.fail("list at least one backend, e.g. [{plugin: discrete-gl}, {plugin: embree}]");
  std::vector<Entry> entries;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Entry e{parsePluginChoice(list.at(i), "accessibility", host), list.at(i), {}};
    e.label = e.choice.name;
    if (e.choice.params.has("policy") && e.choice.params.getString("policy") != "center")
      e.label += "/" + e.choice.params.getString("policy");
    entries.push_back(std::move(e));
  }
  std::vector<int> resolutions;
  if (bench["resolutions"].defined()) {
    ConfigNode rs = bench["resolutions"];
    rs.expectSequence();
    for (std::size_t i = 0; i < rs.size(); ++i) resolutions.push_back(static_cast<int>(rs.at(i).asInt(8, 1024)));
    if (resolutions.empty()) rs.fail("list at least one resolution");
  } else {
    resolutions.push_back(32);
  }
  const BenchTiming timing = readBenchTiming(bench);
  const int runs = timing.runs, warmup = timing.warmup;
  std::string reference = entries.front().choice.name;
  if (bench["reference"].defined()) {
    reference = bench["reference"].asString();
    if (std::none_of(entries.begin(), entries.end(), [&](const Entry& e) { return e.choice.name == reference; }))
      bench["reference"].fail("the reference must be one of the listed backends");
  }
  bool images = false;
  const fs::path outDir = outputDir(root, options, images);
  OutputFolder folder(outDir);  // checked and locked before the work

  const double unitMm = root["units"].defined() ? unitToMillimetres(root["units"]) : 1.0;
  SceneSetup setup = loadScene(root, host, unitMm, progress);
  const Scene& scene = setup.scene;
  const std::vector<Feature> features = loadFeatures(root, scene);
  const PluginChoice probeChoice = parsePluginChoice(root["probe"], "probe", host, "straight");
  auto probe = createChosen<ProbeModel>(host, probeChoice, root["probe"]);
  // The cone representation each backend declares (the config's `cone` for one that declares none).
  const PluginChoice coneChoice = parsePluginChoice(root["cone"], "cone", host, "cubemap");
  auto cones = createChosen<ConeRepresentation>(host, coneChoice, root["cone"]);
  const Segment segment = probe->segment();
  std::vector<Vec3> points;
  const double offset = probeChoice.params.has("offset") ? probeChoice.params.getDouble("offset") : 0.0;
  for (const auto& f : features)
    for (const auto& sp : f.points) points.push_back(sp.position + offset * sp.normal);
  // With `faces: true`, backends that compute cones of whole faces are also timed on every face
  // feature, one face per call (each face's seconds: the median over the runs).
  const bool timeFaces = bench["faces"].defined() && bench["faces"].asBool();
  std::vector<FaceRegion> regions;
  if (timeFaces) {
    if (!segment.isHalfLine()) bench["faces"].fail("face cones are computed for half-line probes only (near 0, far .inf, radius 0)");
    for (const auto& f : features) {
      if (f.face < 0) continue;
      FaceRegion region;
      std::string why;
      if (tipCentreRegion(scene, f, offset, region, why)) regions.push_back(std::move(region));
    }
    if (regions.empty()) bench["faces"].fail("no feature is a planar face of a body (features: {all_faces: ...} or {face: N})");
  }
  if (options.validateOnly) return {{}, {{"bodies", scene.bodies.size()}, {"features", features.size()}, {"points", points.size()}}};

  nlohmann::json results = nlohmann::json::array();
  std::ostringstream csv;
  csv << "backend,policy,mesh,triangles,resolution,points,features,runs,us_per_point,us_per_feature,directions_per_second,"
         "peak_rss_mb,mismatch_vs_reference,contained_vs_reference\n";
  std::cout << std::left << std::setw(26) << "backend" << std::setw(6) << "N" << std::right << std::setw(14) << "us/point"
            << std::setw(14) << "us/feature" << std::setw(16) << "Mdirections/s" << std::setw(11) << "peak MB" << std::setw(12)
            << "mismatch" << std::setw(12) << "contained" << (timeFaces ? "   s/face (median, p90, faces)" : "") << "\n";
  const std::string mesh = scene.bodies.front().source;
  for (int n : resolutions) {
    // The reference first, so every other backend is compared with it.
    std::vector<const Entry*> order;
    for (const auto& e : entries)
      if (e.choice.name == reference) order.push_back(&e);
    for (const auto& e : entries)
      if (e.choice.name != reference) order.push_back(&e);
    std::vector<CubeBitmap> refBits;
    for (const Entry* e : order) {
      PluginChoice c = e->choice;
      if (c.params.has("resolution")) c.params.set("resolution", std::int64_t{n});
      auto backend = createChosen<AccessibilityBackend>(host, c, e->node);
      backend->setObstacles(ObstacleSet::all(scene));
      // Each backend's cones in the representation it declares (an exact backend's are compared
      // rasterized at this resolution).
      const std::string repName = backend->capabilities().coneRepresentation;
      std::shared_ptr<ConeRepresentation> rep = cones;
      if (!repName.empty() && repName != cones->pluginName())
        rep = host.create<ConeRepresentation>("cone", repName, ParamValues::defaults(host.factory("cone", repName).parameters));
      AccessibilityQuery q{points, segment};
      std::vector<ConePtr> last;
      const std::vector<double> times = timedRuns(timing, e->label + " N=" + std::to_string(n), progress,
                                                  [&] { last = backend->pointCones(q, *rep, Termination(), NullProgress::instance()); });
      const double median = times[times.size() / 2];
      const double usPoint = 1e6 * median / static_cast<double>(points.size());
      const double usFeature = 1e6 * median / static_cast<double>(features.size());
      const double dirsPerSecond = 6.0 * n * n * static_cast<double>(points.size()) / median;
      std::vector<CubeBitmap> bits;
      for (const auto& cone : last) bits.push_back(cone->rasterize(n));
      const bool isReference = refBits.empty();
      if (isReference) refBits = bits;
      // Agreement: the fraction of pixels that differ from the reference; and for a safe policy
      // the fraction of its decided pixels on the reference's side (pessimistic free pixels the
      // reference also finds free, optimistic blocked pixels the reference also finds blocked).
      std::size_t differ = 0, total = 0, inside = 0, decided = 0;
      const std::string policy = toString(backend->policy());
      for (std::size_t i = 0; i < bits.size(); ++i) {
        const CubeBitmap x = bits[i] & ~refBits[i], y = refBits[i] & ~bits[i];
        differ += x.count() + y.count();
        total += bits[i].size();
        if (policy == "optimistic") {
          decided += (~bits[i]).count();
          inside += (~bits[i] & ~refBits[i]).count();
        } else {
          decided += bits[i].count();
          inside += (bits[i] & refBits[i]).count();
        }
      }
      const double mismatch = total ? static_cast<double>(differ) / static_cast<double>(total) : 0.0;
      const double contained = decided ? static_cast<double>(inside) / static_cast<double>(decided) : 1.0;
      nlohmann::json faceTimes = nullptr;
      std::string faceColumn;
      if (timeFaces && backend->capabilities().faces) {
        std::vector<std::vector<double>> perFace(regions.size());
        // No warm-up: a face cone keeps nothing from one call to the next.
        for (int r = 0; r < runs; ++r) {
          for (std::size_t i = 0; i < regions.size(); ++i) {
            const auto t = Clock::now();
            const auto got = backend->faceCones(FaceQuery{std::span<const FaceRegion>(&regions[i], 1), segment}, *rep,
                                              Termination(), NullProgress::instance());
            if (got.size() != 1 || !got[0]) throw PluginError(e->label + ": no cone for face '" + regions[i].name + "'");
            perFace[i].push_back(std::chrono::duration<double>(Clock::now() - t).count());
          }
          progress.message(e->label + " face cones, run " + std::to_string(r + 1) + "/" + std::to_string(runs));
        }
        std::vector<double> medians;
        nlohmann::json names = nlohmann::json::array();
        for (std::size_t i = 0; i < regions.size(); ++i) {
          std::sort(perFace[i].begin(), perFace[i].end());
          medians.push_back(perFace[i][perFace[i].size() / 2]);
          names.push_back(regions[i].name);
        }
        std::vector<double> sorted = medians;
        std::sort(sorted.begin(), sorted.end());
        double sum = 0;
        for (double v : medians) sum += v;
        const double med = sorted[sorted.size() / 2], p90 = sorted[std::min(sorted.size() - 1, sorted.size() * 9 / 10)];
        faceTimes = {{"faces", regions.size()}, {"names", names}, {"seconds", medians}, {"s_per_face_median", med},
                     {"s_per_face_p90", p90}, {"s_per_face_mean", sum / static_cast<double>(regions.size())},
                     {"total_s", sum}};
        std::ostringstream col;
        col << std::setprecision(3) << "   " << med << ", " << p90 << ", " << regions.size();
        faceColumn = col.str();
      }
      const double rss = peakRssMb();
      std::cout << std::left << std::setw(26) << e->label << std::setw(6) << n << std::right << std::fixed << std::setprecision(1)
                << std::setw(14) << usPoint << std::setw(14) << usFeature << std::setw(16) << std::setprecision(2)
                << dirsPerSecond / 1e6 << std::setw(11) << std::setprecision(0) << rss << std::setw(12) << std::setprecision(5)
                << mismatch << std::setw(12) << contained << faceColumn << "\n";
      std::cout.unsetf(std::ios::floatfield);
      results.push_back({{"backend", backend->pluginName()},
                         {"version", backend->pluginVersion()},
                         {"policy", policy},
                         {"mesh", mesh},
                         {"triangles", scene.triangleCount()},
                         {"resolution", n},
                         {"points", points.size()},
                         {"features", features.size()},
                         {"runs", runs},
                         {"warmup", warmup},
                         {"seconds", times},
                         {"us_per_point", usPoint},
                         {"us_per_feature", usFeature},
                         {"directions_per_second", dirsPerSecond},
                         {"peak_rss_mb", rss},
                         {"reference", reference},
                         {"mismatch_vs_reference", mismatch},
                         {"contained_vs_reference", contained},
                         {"face_cones", faceTimes},
                         // The columns every kind's rows share (bench.html's plots).
                         {"kind", "accessibility"},
                         {"label", e->label},
                         {"size", 6.0 * n * n * static_cast<double>(points.size())},
                         {"size_unit", "directions (6 N^2 x points)"},
                         {"median_s", median},
                         {"speed", dirsPerSecond},
                         {"speed_unit", "directions/s"}});
      csv << backend->pluginName() << "," << policy << "," << mesh << "," << scene.triangleCount() << "," << n << ","
          << points.size() << "," << features.size() << "," << runs << "," << usPoint << "," << usFeature << "," << dirsPerSecond
          << "," << rss << "," << mismatch << "," << contained << "\n";
    }
  }
  nlohmann::json out = reportHeader("vantage.bench/1", root);
  out["note"] = "peak_rss_mb is the process's peak resident memory so far (it never decreases)";
  out["results"] = results;
  writeJson(folder.file("bench.json"), out);
  writeFileAtomically(folder.file("bench.csv"), csv.str());
  writeBenchSummary(folder, out);
  RunResult rr;
  rr.report = outDir / "bench.json";
  rr.summary = {{"task", "bench"}, {"results", results.size()}};
  return rr;
}

}  // namespace vantage::app

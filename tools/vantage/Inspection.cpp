// The inspection job (task: inspection): accessibility cones of every feature for the configured
// probe and backend, candidate setup directions, and the fewest setups that cover every
// accessible feature.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "ApproachCheck.h"
#include "BentPlanning.h"
#include "Job.h"
#include "Limits.h"
#include "vantage/Accessibility.h"
#include "vantage/Approach.h"
#include "vantage/Cone.h"
#include "vantage/Probe.h"
#include "vantage/ProbeCheck.h"
#include "vantage/SetCover.h"
#include "vantage/Visibility.h"

namespace fs = std::filesystem;

namespace vantage::app {
namespace {

/// Progress of a stage run in chunks: each chunk's own begin / advance / end map into one bar
/// over the whole stage, named as the first chunk names its stage.
class ChunkedProgress final : public ProgressReporter {
 public:
  ChunkedProgress(ProgressReporter& inner, std::string fallback, std::size_t total)
      : inner_(inner), name_(std::move(fallback)), total_(total) {}
  ~ChunkedProgress() override {
    if (started_) inner_.end();
  }
  ChunkedProgress(const ChunkedProgress&) = delete;
  ChunkedProgress& operator=(const ChunkedProgress&) = delete;
  /// The next chunk holds `size` of the stage's units of work.
  void chunk(std::size_t size) {
    offset_ += size_;
    size_ = size;
    chunkTotal_ = 0;
  }
  void begin(const std::string& stage, std::size_t total) override {
    if (!started_) inner_.begin(stage.empty() ? name_ : stage, total_);
    started_ = true;
    chunkTotal_ = total;
  }
  void advance(std::size_t done) override {
    if (!started_ || chunkTotal_ == 0) return;
    const std::size_t at = offset_ + std::min(done, chunkTotal_) * size_ / chunkTotal_;
    if (at > shown_) inner_.advance(shown_ = at);
  }
  void end() override { advance(chunkTotal_); }
  void message(const std::string& text) override { inner_.message(text); }

 private:
  ProgressReporter& inner_;
  std::string name_;
  std::size_t total_, offset_ = 0, size_ = 0, chunkTotal_ = 0, shown_ = 0;
  bool started_ = false;
};

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Directions drawn from a cone that no candidate pixel centre falls in.
constexpr std::size_t kSamplesPerThinCone = 8;

struct Candidates {
  std::vector<Vec3> directions;  ///< one per distinct, non-dominated coverage pattern
  SetCoverProblem problem;
  nlohmann::json report;
};

// Rows of the cover problem: candidate directions; columns: accessible features.
// With keepDominated (approach verification on), rows contained in others stay: a verification
// failure may take the larger row away from a feature.
// A direction's row (the features it serves) is `rowOf(direction)` — the exact test of that
// direction — not the pixel it falls in; the cones only propose directions. The six axis
// directions come first (an axis often lies on a pixel corner, and a fixture holds a part square).
Candidates buildCandidates(const ConfigNode& root, const std::vector<ConePtr>& gacs, int defaultResolution,
                           bool keepDominated, const std::function<boost::dynamic_bitset<>(const Vec3&)>& rowOf) {
  Candidates out;
  out.problem.columns = gacs.size();
  ConfigNode node = root["candidates"];
  std::vector<Vec3> raw;
  std::vector<boost::dynamic_bitset<>> rows;
  if (node.defined() && node.isMap() && node["directions"].defined()) {
    node.allowOnly({"directions"});
    raw = node["directions"].asVec3List();
    if (raw.empty()) node["directions"].fail("at least one direction is needed");
    for (std::size_t i = 0; i < raw.size(); ++i) {
      if (raw[i].norm() < 1e-12) node["directions"].at(i).fail("a direction may not be the zero vector");
      raw[i].normalize();
      rows.push_back(rowOf(raw[i]));
    }
    out.report = {{"kind", "list"}, {"directions", raw.size()}};
  } else {
    int n = defaultResolution;
    if (node.defined()) {
      node.allowOnly({"resolution"});
      n = static_cast<int>(node.require("resolution").asInt(1, 1024));
    }
    // Group cube-map pixels by the set of features they cover; the representative of a group
    // is its pixel closest to the group's mean direction. With keepDominated, a group is also
    // split into its connected regions within each cube face: a direction that fails
    // verification then takes only its own region away.
    std::vector<CubeBitmap> bits;
    for (const auto& g : gacs) bits.push_back(g->rasterize(n));
    std::map<boost::dynamic_bitset<>, std::size_t> index;
    std::vector<std::vector<Vec3>> members;
    const std::size_t total = static_cast<std::size_t>(6) * n * n;
    std::vector<boost::dynamic_bitset<>> sigs(total, boost::dynamic_bitset<>(gacs.size()));
    std::vector<bool> covered(total, false);
    for (std::size_t k = 0; k < total; ++k) {
      for (std::size_t f = 0; f < gacs.size(); ++f) sigs[k][f] = bits[f].test(k);
      covered[k] = sigs[k].any();
    }
    for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)}) {
      raw.push_back(axis);
      rows.push_back(rowOf(axis));
      members.emplace_back();  // (no pixels: not a group)
    }
    const std::size_t axes = raw.size();
    std::vector<bool> labelled(total, false);
    for (int face = 0; face < 6; ++face)
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
          const std::size_t k = cubemap::bitIndex(face, r, c, n);
          if (!covered[k] || labelled[k]) continue;
          std::size_t group;
          if (keepDominated) {
            group = rows.size();
            rows.push_back(sigs[k]);
            members.emplace_back();
            // Flood fill of the face-local region with this signature.
            std::vector<std::pair<int, int>> todo{{r, c}};
            labelled[k] = true;
            while (!todo.empty()) {
              const auto [rr, cc] = todo.back();
              todo.pop_back();
              members[group].push_back(cubemap::pixelCenter(face, rr, cc, n));
              const std::pair<int, int> next[4] = {{rr - 1, cc}, {rr + 1, cc}, {rr, cc - 1}, {rr, cc + 1}};
              for (const auto& [nr, nc] : next) {
                if (nr < 0 || nr >= n || nc < 0 || nc >= n) continue;
                const std::size_t q = cubemap::bitIndex(face, nr, nc, n);
                if (labelled[q] || !covered[q] || sigs[q] != sigs[k]) continue;
                labelled[q] = true;
                todo.emplace_back(nr, nc);
              }
            }
            continue;
          }
          auto [it, inserted] = index.emplace(sigs[k], rows.size());
          if (inserted) {
            rows.push_back(sigs[k]);
            members.emplace_back();
          }
          group = it->second;
          members[group].push_back(cubemap::pixelCenter(face, r, c, n));
        }
    for (std::size_t g = axes; g < members.size(); ++g) {
      const auto& m = members[g];
      Vec3 mean = Vec3::Zero();
      for (const auto& d : m) mean += d;
      Vec3 best = m.front();
      if (mean.norm() > 1e-12) {
        mean.normalize();
        for (const auto& d : m)
          if (d.dot(mean) > best.dot(mean)) best = d;
      }
      raw.push_back(best);
      rows[g] = rowOf(best);  // the representative's own row, by the exact test
    }
    out.report = {{"kind", "cubemap"}, {"resolution", n}, {"directions", total}, {"axes", axes}};
    // A cone thinner than a candidate pixel may contain no pixel centre (exact cones of faces
    // often do). Such a feature gets directions sampled from its own cone, tested against every
    // cone, so that the cover stays feasible whenever each accessible feature has some direction.
    boost::dynamic_bitset<> reached(gacs.size());
    for (const auto& row : rows) reached |= row;
    std::size_t sampled = 0;
    for (std::size_t f = 0; f < gacs.size(); ++f) {
      if (reached.test(f) || gacs[f]->isEmpty()) continue;
      for (const Vec3& d : gacs[f]->sample(kSamplesPerThinCone, f)) {
        boost::dynamic_bitset<> row = rowOf(d);
        if (!row.any()) continue;
        reached |= row;
        rows.push_back(std::move(row));
        raw.push_back(d);
        ++sampled;
      }
    }
    out.report["from_cones"] = sampled;
  }
  out.report["distinct"] = rows.size();
  SetCoverProblem all;
  all.columns = gacs.size();
  all.rows = rows;
  std::vector<std::size_t> kept;
  if (keepDominated) {
    for (std::size_t k = 0; k < all.rows.size(); ++k)
      if (all.rows[k].any()) kept.push_back(k);
  } else {
    kept = setcover::nonDominatedRows(all);
  }
  for (auto k : kept) {
    out.problem.rows.push_back(rows[k]);
    out.directions.push_back(raw[k]);
  }
  out.report["non_dominated"] = kept.size();
  return out;
}

/// Input that is valid but almost surely not what the user meant, said before any work: a
/// feature point inside a closed body (no probe reaches it), a point far outside the scene (a
/// units mix-up, typically a config in one unit and a mesh in another), a probe segment that
/// reaches far beyond the scene (it then acts as a half-line).
std::vector<std::string> inputWarnings(const Scene& scene, const std::vector<Feature>& features, const Segment& segment,
                                       const std::string& units, double epsilon) {
  std::vector<std::string> out;
  const Box3 box = scene.bounds();
  if (box.isEmpty()) return out;
  const double size = box.diagonal().norm();
  auto mm = [](double v) {
    std::ostringstream ss;
    ss << std::setprecision(4) << v << " mm";
    return ss.str();
  };
  // Points sampled on a face lie on the surface by construction; only explicit points are
  // tested against the solids (a winding number over every triangle: not for each of
  // thousands of sampled points).
  for (const auto& f : features)
    for (std::size_t i = 0; i < f.points.size() && f.face < 0; ++i) {
      const Vec3& p = f.points[i].position;
      const std::string which = "feature '" + f.name + "' point " + std::to_string(i);
      const double away = box.exteriorDistance(p);
      if (away > size) {
        out.push_back(which + " is " + mm(away) + " outside the scene, whose extent is " + mm(size) +
                      ": check the units (the config's are " + units + "; a body's mesh may set its own with `units`)");
        continue;
      }
      for (const auto& b : scene.bodies)
        if (b.diagnostics.closed() && b.mesh.bounds().contains(p) && visibility::inside(b.mesh, p, 1e-6 * size)) {
          out.push_back(which + " lies inside body '" + b.name + "': no probe reaches it (its cone is empty)");
          break;
        }
    }
  // Backends ignore geometry within epsilon x the scene's diagonal of a point (the paper's shrink,
  // so that the point's own face does not block it); a huge scene makes that a real distance.
  if (epsilon > 0 && epsilon * size > 0.1)
    out.push_back("the backend ignores geometry within " + mm(epsilon * size) + " of each point (epsilon " +
                  [&] {
                    std::ostringstream ss;
                    ss << epsilon;
                    return ss.str();
                  }() +
                  " x the scene's extent, " + mm(size) + "): a surface that close to a feature point is not seen; "
                  "lower the backend's epsilon or leave far-off bodies out of the scene");
  if (std::isfinite(segment.far) && segment.far > 2 * size)
    out.push_back("the probe's far end (" + mm(segment.far) + ") reaches beyond twice the scene's extent (" + mm(size) +
                  "): its cones are those of a half-line (far: .inf), which some backends compute faster");
  return out;
}

/// The inspection job's peak memory, estimated from what it will hold at once (docs/config.md,
/// `limits`): the meshes with the backend's acceleration structures, one cone per point and
/// two per feature, the candidate directions' coverage rows, and the report's copies.
MemoryEstimate inspectionMemory(const Scene& scene, const std::vector<Feature>& features, const std::string& backend,
                                const std::string& cones, int n, int candidateN, bool bent) {
  MemoryEstimate e;
  // Per triangle: loading (the reader's triangles, the welding grid and the edge map of the
  // segmentation: ~500 B at its peak, measured on a 1.15M-triangle STL), then the welded mesh
  // and a backend's structures over it (BVHs and vertex buffers, ~200 B; CGAL's exact
  // triangles and trees, ~2 KB).
  const double perTriangle = backend == "exact-cgal" ? 2048.0 : 512.0;
  e.add("meshes", perTriangle * static_cast<double>(scene.triangleCount()));
  std::size_t points = 0;
  for (const auto& f : features) points += f.points.size();
  const double nn = static_cast<double>(n) * n;
  // Each thread's buffers over the 6N^2 pixels: rays or depths (16 B a pixel); discrete-gl
  // renders batches of points into layered framebuffers (64 B a pixel).
  const double threads = std::max(1u, std::thread::hardware_concurrency());
  if (backend != "exact-cgal") e.add("backend buffers", 6 * nn * (backend == "discrete-gl" ? 64.0 : 16.0 * threads));
  // A cube-map cone is 6N^2 bits; an exact cone's arrangement, some tens of KB.
  const double cone = cones == "cubemap" ? 6 * nn / 8 + 128 : 64.0 * 1024;
  const double fCount = static_cast<double>(features.size());
  e.add("cones", (bent ? 2.0 : 1.0) * cone * (static_cast<double>(points) + 2 * fCount));
  // The report: two serialized cones per feature (base64, 4/3), and the cube-map copies.
  e.add("report", fCount * 2 * (cones == "cubemap" ? cone * 4 / 3 : 2 * cone));
  const double cn = 6.0 * candidateN * candidateN;
  // Candidates: every feature's cone at the candidate resolution, one signature per pixel.
  e.add("candidates", fCount * cn / 8 + cn * (fCount / 8 + 48));
  return e;
}

}  // namespace

RunResult runInspection(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  const auto t0 = Clock::now();
  root.allowOnly({"task", "units", "scene", "features", "probe", "accessibility", "cone", "setup_cover", "candidates",
                  "output", "loader", "plugin_path", "blockers", "bench", "approach", "limits", "exports"});
  const ResourceLimits limits = loadLimits(root);
  // The time limit counts from the start of the job: loading and sampling are part of it.
  const Termination stop = jobTermination(limits);
  const double unitMm = root["units"].defined() ? unitToMillimetres(root["units"]) : 1.0;
  const std::string units = root["units"].defined() ? root["units"].asString() : "mm";

  // Plugins first: a typo in a plugin name fails before any mesh is read.
  const PluginChoice probeChoice = parsePluginChoice(root["probe"], "probe", host, "straight");
  const PluginChoice accChoice = parsePluginChoice(root.require("accessibility"), "accessibility", host);
  const PluginChoice coneChoice = parsePluginChoice(root["cone"], "cone", host, "cubemap");
  const PluginChoice coverChoice = parsePluginChoice(root["setup_cover"], "set-cover", host, "exact");
  bool images = options.images;
  const fs::path outDir = outputDir(root, options, images);
  const bool findBlockers = root["blockers"].defined() ? root["blockers"].asBool() : true;

  SceneSetup setup = loadScene(root, host, unitMm, progress);
  const Scene& scene = setup.scene;
  // A feature whose face cannot be sampled is left out, named with its reason; the rest is planned.
  std::vector<LeftOut> leftOut;
  std::vector<Feature> features = loadFeatures(root, scene, stop, progress, &leftOut);
  nlohmann::json leftOutReport = nlohmann::json::array();
  for (const auto& l : leftOut) {
    progress.message("feature '" + l.name + "' (" + root.source().file.filename().string() + ":" + std::to_string(l.line) +
                     ") is left out: " + l.reason);
    leftOutReport.push_back({{"name", l.name}, {"reason", l.reason}, {"line", l.line}});
  }
  if (root["candidates"].defined() && !root["candidates"].isMap())
    root["candidates"].fail("expected a map: {resolution: N} or {directions: [[x, y, z], ...]}");
  // Instantiating plugins validates cross-parameter constraints (e.g. far > near).
  auto probe = createChosen<ProbeModel>(host, probeChoice, root["probe"]);
  auto backend = createChosen<AccessibilityBackend>(host, accChoice, root["accessibility"]);
  auto cones = createChosen<ConeRepresentation>(host, coneChoice, root["cone"]);
  auto solver = createChosen<SetCoverSolver>(host, coverChoice, root["setup_cover"]);
  std::shared_ptr<ApproachVerifier> approachVerifier;
  if (root["approach"].defined()) {
    const PluginChoice approachChoice = parsePluginChoice(root["approach"], "approach", host);
    approachVerifier = createChosen<ApproachVerifier>(host, approachChoice, root["approach"]);
  }
  const auto exporters = loadExporters(root, host, "vantage.inspection/1");
  if (probe->bent() && !solver->capabilities().grouped)
    root["setup_cover"].fail("set-cover solver '" + solver->pluginName() +
                             "' cannot honour the setup charges (group charges) of a bent-probe plan; use exact or greedy");
  const auto caps = backend->capabilities();
  if (!caps.coneRepresentation.empty() && caps.coneRepresentation != cones->pluginName())
    root["cone"].fail("backend '" + backend->pluginName() + "' produces " + caps.coneRepresentation +
                      " cones; set cone: {plugin: " + caps.coneRepresentation + "}");
  // What the probe needs of the backend, checked here so that validate refuses what run would,
  // naming the backends that can (by what they declare, not by name).
  {
    const Segment seg = probe->segment();
    const bool needTruncated = seg.near > 0 || std::isfinite(seg.far), needDilated = seg.radius > 0;
    if ((needTruncated && !caps.truncated) || (needDilated && !caps.dilated)) {
      std::string need = needTruncated && needDilated ? "truncated and dilated" : needTruncated ? "truncated" : "dilated";
      std::string able;
      for (const auto& name : host.available("accessibility")) {
        AccessibilityCapabilities c;
        try {
          c = host.create<AccessibilityBackend>("accessibility", name,
                                                ParamValues::defaults(host.factory("accessibility", name).parameters))
                  ->capabilities();
        } catch (const std::exception&) {
          continue;  // a backend that cannot start here offers nothing
        }
        if ((!needTruncated || c.truncated) && (!needDilated || c.dilated)) able += (able.empty() ? "" : ", ") + name;
      }
      auto num = [](double v) {
        std::ostringstream ss;
        ss << v;
        return ss.str();
      };
      root["accessibility"].fail("backend '" + backend->pluginName() + "' cannot compute " + need + " cones, which probe '" +
                                 probe->pluginName() + "' needs (near " + num(seg.near) + ", far " + num(seg.far) +
                                 ", radius " + num(seg.radius) + "); " +
                                 (able.empty() ? std::string("no installed backend can") : "backends that can: " + able));
    }
  }
  const double epsilon = accChoice.params.has("epsilon") ? accChoice.params.getDouble("epsilon") : 0.0;
  std::vector<std::string> warnings = inputWarnings(scene, features, probe->segment(), units, epsilon);
  for (const auto& w : warnings) progress.message(w);
  int defaultN = 64;
  if (accChoice.params.has("resolution")) defaultN = static_cast<int>(accChoice.params.getInt("resolution"));
  int candidateN = defaultN;
  if (root["candidates"].defined() && root["candidates"]["resolution"].defined())
    candidateN = static_cast<int>(root["candidates"]["resolution"].asInt(1, 1024));
  const MemoryEstimate memory = inspectionMemory(scene, features, backend->pluginName(), cones->pluginName(), defaultN,
                                                 candidateN, probe->bent());
  checkMemory(limits, memory);
  const auto t1 = Clock::now();
  if (options.validateOnly) {
    checkOutputFolder(outDir);
    std::size_t points = 0;
    for (const auto& f : features) points += f.points.size();
    return {{}, {{"features", features.size()}, {"points", points}, {"bodies", scene.bodies.size()}, {"left_out", leftOut.size()}}};
  }
  // The folder is taken (and checked, and locked) before the work, not after it.
  OutputFolder out(outDir);

  // Accessibility, in chunks of features so that a job stopped by Ctrl-C or its time limit
  // keeps the cones it finished: they are written to a partial report before it exits.
  backend->setObstacles(ObstacleSet::all(scene));
  std::vector<FeatureAccessibility> results;
  auto writePartial = [&](const std::string& stage, const InterruptedError& e) {
    nlohmann::json done = nlohmann::json::array(), pending = nlohmann::json::array();
    for (std::size_t f = 0; f < features.size(); ++f) {
      if (f >= results.size()) {
        pending.push_back(features[f].name);
        continue;
      }
      nlohmann::json pts = nlohmann::json::array();
      for (const auto& p : results[f].points) pts.push_back(toJson(p));
      nlohmann::json j = {{"name", features[f].name},
                          {"points", pts},
                          {"gac", results[f].gac->serialize()},
                          {"wgac", results[f].wgac->serialize()},
                          {"solid_angle_sr", results[f].gac->solidAngle()},
                          {"wgac_solid_angle_sr", results[f].wgac->solidAngle()},
                          {"accessible", !results[f].gac->isEmpty()}};
      if (features[f].face >= 0) {
        j["body"] = features[f].body;
        j["face"] = features[f].face;
      }
      done.push_back(std::move(j));
    }
    const fs::path file = out.file("report.json");
    const nlohmann::json earlier = out.replacedByPartial();
    writeJson(file, {{"schema", "vantage.inspection/1"},
                     {"vantage_version", VANTAGE_VERSION},
                     {"task", "inspection"},
                     {"status", "interrupted"},
                     {"stopped_in", stage},
                     {"reason", e.what()},
                     {"config_file", root.source().file.string()},
                     {"config", configEcho(root)},
                     {"units", units},
                     {"scene", {{"bodies", setup.bodyReports}, {"triangles", scene.triangleCount()}}},
                     {"features", done},
                     {"pending", pending},
                     {"timings_s", {{"load", seconds(t0, t1)}, {"total", seconds(t0, Clock::now())}}},
                     {"memory", memory.report()},
                     {"earlier_run", earlier},
                     {"files", out.files()}});
    throw InterruptedError(std::string(e.what()) + "; the " + std::to_string(done.size()) + " of " +
                           std::to_string(features.size()) + " features finished are in " + file.string());
  };
  {
    std::size_t totalPoints = 0;
    for (const auto& f : features) totalPoints += f.points.size();
    ChunkedProgress chunked(progress, "accessibility", totalPoints);
    ProbeContext ctx{scene, *backend, *cones, stop, chunked};
    const std::size_t chunkPoints = std::max<std::size_t>(256, (totalPoints + 15) / 16);
    try {
      for (std::size_t first = 0; first < features.size();) {
        std::size_t last = first, points = 0;
        while (last < features.size() && (last == first || points + features[last].points.size() <= chunkPoints))
          points += features[last++].points.size();
        chunked.chunk(points);
        auto part = analyseChecked(*probe, ctx, std::span<const Feature>(features).subspan(first, last - first));
        for (auto& r : part) results.push_back(std::move(r));
        first = last;
      }
    } catch (const InterruptedError& e) {
      writePartial("accessibility", e);
    }
  }
  ProbeContext ctx{scene, *backend, *cones, stop, progress};
  const auto t2 = Clock::now();

  // Blockers of inaccessible features: which bodies, alone, remove directions.
  std::map<std::size_t, nlohmann::json> blockers;
  std::vector<std::size_t> accessible;
  for (std::size_t f = 0; f < features.size(); ++f) {
    if (!results[f].gac->isEmpty()) accessible.push_back(f);
    else blockers[f] = nlohmann::json::array();
  }
  if (findBlockers && !blockers.empty() && scene.bodies.size() >= 1) {
    std::vector<Feature> blocked;
    for (const auto& [f, j] : blockers) blocked.push_back(features[f]);
    for (const auto& body : scene.bodies) {
      ObstacleSet one;
      one.bodies.push_back(&body);
      backend->setObstacles(one);
      std::vector<FeatureAccessibility> alone;
      try {
        alone = analyseChecked(*probe, ctx, blocked);
      } catch (const InterruptedError& e) {
        writePartial("blockers", e);
      }
      std::size_t i = 0;
      for (auto& [f, list] : blockers) {
        const double sr = 4 * M_PI - alone[i].gac->solidAngle();
        if (!alone[i].gac->isFull())
          list.push_back({{"body", body.name}, {"role", toString(body.role)}, {"blocked_solid_angle_sr", sr},
                          {"alone_leaves_accessible", !alone[i].gac->isEmpty()}});
        ++i;
      }
    }
    backend->setObstacles(ObstacleSet::all(scene));
  }
  const auto t3 = Clock::now();

  // The exact test of probe directions against the whole scene, made once when first needed:
  // by the candidate rows of a straight probe's plan and by the margins of the report.
  std::optional<ProbeCheck> exactCheck;
  auto exactTest = [&]() -> const ProbeCheck& {
    if (!exactCheck) exactCheck.emplace(ObstacleSet::all(scene));
    return *exactCheck;
  };

  // Setup planning over accessible features.
  // The plan, of either kind of probe (planBent's result, or filled below for a straight probe).
  BentPlan plan;
  plan.assigned.assign(features.size(), -1);
  plan.setupOf.assign(features.size(), Vec3::Zero());
  plan.setups = nlohmann::json::array();
  plan.pips = nlohmann::json::array();
  plan.timings = nlohmann::json::object();
  nlohmann::json approachReport = nullptr;
  std::unique_ptr<ApproachCheck> approach;
  if (approachVerifier)
    approach = std::make_unique<ApproachCheck>(approachVerifier, scene, *probe, features, results, stop,
                                               options.approachObserver);
  // Planning (and approach verification): a stop here keeps every feature's cones.
  try {
    if (probe->bent()) {
      plan = planBent(root, *probe, ctx, features, results, *solver, approach.get());
      for (const auto& w : plan.warnings) {
        warnings.push_back(w);
        progress.message(w);
      }
      if (approach)
        approachReport = {{"rejected", plan.cover["approach_rejected"]}, {"calls", approach->calls()}, {"seconds", approach->seconds()}};
    } else {
      std::vector<ConePtr> gacs;
      for (auto f : accessible) gacs.push_back(results[f].gac);
      // Directions are judged by the exact test of the probe's geometry at every point of the
      // feature (exact cones answer for themselves): docs/design.md §2, Solids, for what blocks.
      const ProbeCheck& exact = exactTest();
      auto rowOf = [&](const Vec3& d) {
        ProbeState st;
        st.setupDirection = st.tipDirection = d;
        const auto geometry = probe->geometry(st);
        boost::dynamic_bitset<> row(accessible.size());
        for (std::size_t c = 0; c < accessible.size(); ++c) {
          const FeatureAccessibility& r = results[accessible[c]];
          row[c] = r.gac->representation() != "cubemap"
                       ? r.gac->contains(d)
                       : std::all_of(r.points.begin(), r.points.end(), [&](const Vec3& p) { return exact.free(geometry, p, d); });
        }
        return row;
      };
      Candidates cand = buildCandidates(root, gacs, defaultN, approach != nullptr, rowOf);
      SetCoverResult cover;
      // Columns still in play (indices into `accessible`): approach failures can take a feature's
      // last candidate away.
      std::vector<std::size_t> active(accessible.size());
      for (std::size_t c = 0; c < active.size(); ++c) active[c] = c;
      std::vector<std::size_t> order;
      std::size_t rounds = 0, approachRejected = 0;
      nlohmann::json approachRejections = nlohmann::json::array();
      while (!active.empty()) {
        ++rounds;
        SetCoverProblem problem;
        problem.columns = active.size();
        for (const auto& row : cand.problem.rows) {
          boost::dynamic_bitset<> r(active.size());
          for (std::size_t i = 0; i < active.size(); ++i) r[i] = row.test(active[i]);
          problem.rows.push_back(std::move(r));
        }
        progress.begin("set cover (" + solver->pluginName() + ")", 1);
        cover = solver->solve(problem, stop);
        progress.end();
        if (cover.status == SetCoverStatus::Infeasible) {
          warnings.push_back("candidate directions do not cover every accessible feature: " + cover.note);
          progress.message(warnings.back());
        }
        // Each feature to the first chosen setup (largest first) that covers it.
        order = cover.chosen;
        std::stable_sort(order.begin(), order.end(),
                         [&](auto a, auto b) { return problem.rows[a].count() > problem.rows[b].count(); });
        if (!approach) break;
        bool changed = false;
        std::vector<bool> done(accessible.size(), false);
        for (std::size_t s = 0; s < order.size(); ++s)
          for (auto c : active) {
            if (done[c] || !cand.problem.rows[order[s]].test(c)) continue;
            done[c] = true;
            ProbeState st;
            st.setupDirection = st.tipDirection = cand.directions[order[s]];
            if (const auto why = approach->failure(accessible[c], st)) {
              cand.problem.rows[order[s]].reset(c);
              ++approachRejected;
              approachRejections.push_back({{"feature", features[accessible[c]].name},
                                            {"setup_direction", toJson(cand.directions[order[s]])},
                                            {"reason", *why}});
              changed = true;
            }
          }
        if (!changed) break;
        std::vector<std::size_t> next;
        for (auto c : active) {
          bool any = false;
          for (const auto& row : cand.problem.rows) any = any || row.test(c);
          if (any) {
            next.push_back(c);
          } else {
            plan.unapproachable.push_back(accessible[c]);
            warnings.push_back("feature '" + features[accessible[c]].name +
                               "': accessible, but no candidate setup gives a verified approach");
            progress.message(warnings.back());
          }
        }
        active = next;
      }
      if (accessible.empty()) {
        cover.status = SetCoverStatus::Optimal;
        cover.note = "no accessible feature";
      }

      std::vector<bool> inPlay(accessible.size(), false);
      for (auto c : active) inPlay[c] = true;
      for (std::size_t s = 0; s < order.size(); ++s) {
        const auto& row = cand.problem.rows[order[s]];
        const Vec3 v2 = cand.directions[order[s]];
        nlohmann::json names = nlohmann::json::array(), coversAll = nlohmann::json::array();
        for (std::size_t c = 0; c < row.size(); ++c) {
          if (!row.test(c) || !inPlay[c]) continue;
          const std::size_t f = accessible[c];
          coversAll.push_back(features[f].name);
          if (plan.assigned[f] < 0) {
            plan.assigned[f] = static_cast<int>(s);
            plan.setupOf[f] = v2;
            names.push_back(features[f].name);
            nlohmann::json pts = nlohmann::json::array();
            for (const auto& p : results[f].points) pts.push_back(toJson(p));
            const Segment seg = probe->segment();
            nlohmann::json pip = {{"feature", features[f].name},
                                  {"setup", s},
                                  {"setup_direction", toJson(v2)},
                                  {"head_angles", nullptr},
                                  {"tip_direction", toJson(v2)},
                                  {"tip_length", std::isfinite(seg.far) ? nlohmann::json(seg.far) : nlohmann::json(nullptr)},
                                  {"points", pts}};
            if (approach) {
              ProbeState st;
              st.setupDirection = st.tipDirection = v2;
              pip["approach"] = approach->report(f, st);
            }
            plan.pips.push_back(std::move(pip));
          }
        }
        plan.setups.push_back({{"direction", toJson(v2)}, {"features", names}, {"covers", coversAll}});
      }
      if (approach) {
        approachReport = {{"rounds", rounds},
                          {"rejected", approachRejected},
                          {"rejections", approachRejections},
                          {"calls", approach->calls()},
                          {"seconds", approach->seconds()}};
      }
      plan.candidates = cand.report;
      plan.setupCount = cover.chosen.size();
      plan.optimal = cover.optimal();
      plan.lowerBound = cover.lowerBound;
      plan.cover = {{"solver", solver->pluginName()},
                    {"size", cover.chosen.size()},
                    {"cost", cover.cost},
                    {"lower_bound", cover.lowerBound},
                    {"optimal", cover.optimal()},
                    {"status", toString(cover.status)},
                    {"note", cover.note}};
    }
  } catch (const InterruptedError& e) {
    writePartial("planning", e);
  }
  const auto t4 = Clock::now();

  // Report.
  nlohmann::json featureReports = nlohmann::json::array();
  nlohmann::json inaccessible = nlohmann::json::array();
  const int rasterN = root["output"].defined() && root["output"]["raster_resolution"].defined()
                          ? static_cast<int>(root["output"]["raster_resolution"].asInt(1, 1024))
                          : 64;
  for (std::size_t f = 0; f < features.size(); ++f) {
    const auto& fe = features[f];
    const auto& res = results[f];
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : res.points) pts.push_back(toJson(p));
    nlohmann::json j = {{"name", fe.name},
                        {"points", pts},
                        {"gac", res.gac->serialize()},
                        {"wgac", res.wgac->serialize()},
                        {"solid_angle_sr", res.gac->solidAngle()},
                        {"wgac_solid_angle_sr", res.wgac->solidAngle()},
                        {"accessible", !res.gac->isEmpty()},
                        {"planned", plan.assigned[f] >= 0},
                        {"setup", plan.assigned[f] >= 0 ? nlohmann::json(plan.assigned[f]) : nlohmann::json(nullptr)}};
    if (res.gac->representation() != "cubemap") {
      // Exact cones also as a centre-sampled cube map (docs/design.md §4), for tools that read bits.
      const int n = rasterN;
      j["gac_cubemap"] = {{"representation", "cubemap"}, {"resolution", n}, {"bits", res.gac->rasterize(n).toBase64()}};
    }
    if (fe.face >= 0) {
      j["body"] = fe.body;
      j["face"] = fe.face;
    }
    if (!res.extra.empty()) j["probe"] = res.extra;
    if (blockers.count(f)) {
      j["blocked_by"] = blockers[f];
      nlohmann::json names = nlohmann::json::array();
      for (const auto& b : blockers[f]) names.push_back(b["body"]);
      std::string reason = res.wgac->isEmpty() ? "no point of the feature is accessible from any direction"
                                                : "each direction is blocked for at least one point of the feature";
      inaccessible.push_back({{"feature", fe.name}, {"blocked_by", names}, {"reason", reason}});
    }
    if (std::find(plan.unapproachable.begin(), plan.unapproachable.end(), f) != plan.unapproachable.end())
      inaccessible.push_back({{"feature", fe.name},
                              {"blocked_by", nlohmann::json::array()},
                              {"reason", "accessible, but no candidate state gave a verified approach path"},
                              {"approachable", false}});
    else if (std::find(plan.unplanned.begin(), plan.unplanned.end(), f) != plan.unplanned.end())
      inaccessible.push_back({{"feature", fe.name},
                              {"blocked_by", nlohmann::json::array()},
                              {"reason", "D2 is not empty, but no candidate setup and tip orientation passed the ram "
                                         "depth test and the exact collision check"}});
    if (images) {
      std::vector<Vec3> marks;
      if (plan.assigned[f] >= 0) marks.push_back(plan.setupOf[f]);
      const int n = defaultN;
      const fs::path png = out.file("cones/" + fileStem(fe.name) + "_gac.png");
      const CubeBitmap bits = res.gac->rasterize(n);
      writeCubeCrossPng(png, bits, marks);
      j["image"] = fs::relative(png, outDir).string();
      const fs::path map = out.file("cones/" + fileStem(fe.name) + "_map.png");
      const fs::path sphere = out.file("cones/" + fileStem(fe.name) + "_sphere.png");
      writeConeMapPng(map, bits, marks);
      writeConeSpherePng(sphere, bits, marks);
      j["map_image"] = fs::relative(map, outDir).string();
      j["sphere_image"] = fs::relative(sphere, outDir).string();
    }
    featureReports.push_back(std::move(j));
  }
  // How firmly each setup serves its straight-probe features: the probe's smallest gap to the
  // obstacles along the setup direction over the feature's points, and whether a direction one
  // pixel away (the backend's grid, read from the cone as reported) is blocked at some point — a
  // verdict a finer or coarser grid may change (docs/design.md §2, Discrete cones). Exact cones
  // have no grid. The exact tests run on every core, one feature at a time; the probe's
  // geometry is asked for first, in this thread.
  std::size_t marginalCount = 0;
  {
    std::vector<std::size_t> judged;
    std::vector<std::vector<ProbePrimitive>> shapes;
    for (std::size_t f = 0; f < features.size(); ++f)
      if (!probe->bent() && plan.assigned[f] >= 0) {
        ProbeState st;
        st.setupDirection = st.tipDirection = plan.setupOf[f].normalized();
        judged.push_back(f);
        shapes.push_back(probe->geometry(st));
      }
    struct Margin {
      double clearance = 0.0;
      std::optional<double> angle;  ///< radians; cube-map cones only
      bool marginal = false;
    };
    std::vector<Margin> margins(judged.size());
    if (!judged.empty()) {
      const ProbeCheck& judge = exactTest();
      const double cap = scene.bounds().diagonal().norm();
      const nlohmann::json& reports = featureReports;
      visibility::parallelFor(judged.size(), 0, Termination(), NullProgress::instance(), [&](std::size_t k) {
        const std::size_t f = judged[k];
        const auto& points = results[f].points;
        const auto& geometry = shapes[k];
        const Vec3 v = plan.setupOf[f].normalized();
        Margin& m = margins[k];
        m.clearance = cap;
        for (const auto& p : points) m.clearance = std::min(m.clearance, judge.clearance(geometry, p, v, cap));
        const nlohmann::json& gac = reports[f].at("gac");
        if (gac.value("representation", "") != "cubemap") return;
        const int n = gac.value("resolution", 0);
        const double step = n > 0 ? 0.5 * M_PI / n : 0.0;  // a pixel's width at a face's centre
        // Rings of 16 directions at 1/4, 1/2, 1, 2, ... 32 pixels from the setup direction: the
        // margin is the widest ring whose directions are all free at every point (a lower bound
        // of the angle to the nearest blocked direction, up to the ring's spacing).
        const Vec3 e1 = v.unitOrthogonal(), e2 = v.cross(e1);
        auto ringFree = [&](double angle) {
          for (int i = 0; i < 16; ++i) {
            const double a = 2 * M_PI * i / 16;
            const Vec3 d = (std::cos(angle) * v + std::sin(angle) * (std::cos(a) * e1 + std::sin(a) * e2)).normalized();
            for (const auto& p : points)
              if (!judge.free(geometry, p, d)) return false;
          }
          return true;
        };
        double margin = 0.0;
        for (double pixels = 0.25; pixels <= 32 && step > 0 && ringFree(pixels * step); pixels *= 2) margin = pixels * step;
        m.angle = margin;
        m.marginal = margin < step;
      });
    }
    for (std::size_t k = 0; k < judged.size(); ++k) {
      nlohmann::json& j = featureReports[judged[k]];
      const Margin& m = margins[k];
      j["clearance_mm"] = m.clearance;
      if (!m.angle) continue;
      j["margin_deg"] = *m.angle * 180 / M_PI;
      j["marginal"] = m.marginal;
      if (m.marginal) ++marginalCount;
    }
  }
  if (approach) {
    // Which bodies the verifier checked, and how: every body must be there.
    nlohmann::json list = nlohmann::json::array();
    for (const auto& o : approachVerifier->obstacles(scene))
      list.push_back({{"body", o.body}, {"role", o.role}, {"model", o.model}});
    approachReport["obstacles"] = list;
    approachReport["verifier"] = pluginJson(*approachVerifier);
  }
  const auto t5 = Clock::now();
  nlohmann::json report = {
      {"schema", "vantage.inspection/1"},
      {"vantage_version", VANTAGE_VERSION},
      {"task", "inspection"},
      {"config_file", root.source().file.string()},
      {"config", configEcho(root)},
      {"units", units},
      {"plugins",
       {{"probe", pluginJson(*probe)},
        {"accessibility", pluginJson(*backend)},
        {"cone", pluginJson(*cones)},
        {"setup_cover", pluginJson(*solver)},
        {"loader", {{"name", setup.loaderName}, {"version", setup.loaderVersion}}}}},
      {"scene", {{"bodies", setup.bodyReports}, {"triangles", scene.triangleCount()}}},
      {"features", featureReports},
      {"candidates", plan.candidates},
      {"setups", plan.setups},
      {"pips", plan.pips},
      {"cover", plan.cover},
      {"approach", approachReport},
      {"inaccessible", inaccessible},
      {"left_out", leftOutReport},
      {"warnings", warnings},
      {"timings_s",
       {{"load", seconds(t0, t1)},
        {"accessibility", seconds(t1, t2)},
        {"blockers", seconds(t2, t3)},
        {"cover", seconds(t3, t4)},
        {"planning", plan.timings},
        {"approach", approach ? approach->seconds() : 0.0},
        {"report", seconds(t4, t5)},
        {"total", seconds(t0, Clock::now())}}},
      {"memory", memory.report()}};
  if (images) {
    // From above one corner and from below the opposite one: every face shows in one of them.
    renderPlanPicture(out.file("plan.png"), scene, features, plan.assigned, Vec3(1, -1.3, 1));
    renderPlanPicture(out.file("plan_below.png"), scene, features, plan.assigned, Vec3(-1, 1.3, -1));
    report["pictures"] = {{"plan", "plan.png"}, {"plan_below", "plan_below.png"}};
  }
  report["exports"] = runExporters(exporters, report, out, progress);
  const fs::path file = out.file("report.json");
  out.file("report.html");
  report["files"] = out.files();
  writeJson(file, report);
  writeHtmlReport(outDir, report);
  out.removeEarlierLeft();
  RunResult rr;
  rr.report = file;
  rr.summary = {{"features", features.size()},
                {"accessible", accessible.size()},
                {"setups", plan.setupCount},
                {"optimal", plan.optimal},
                {"lower_bound", plan.lowerBound},
                {"pips", plan.pips.size()},
                {"left_out", leftOut.size()},
                {"seconds", seconds(t0, Clock::now())}};
  if (probe->bent()) rr.summary["orientations"] = plan.orientationCount;
  else rr.summary["marginal"] = marginalCount;
  return rr;
}

}  // namespace vantage::app

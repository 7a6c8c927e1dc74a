// The calibration job (task: calibration): where may a laser tracker stand so that it sees the
// measurement targets past the obstacles, and which fewest stations see them all (the 2005
// paper's problem). Discretizes the observation space (given spacing, the paper's bound from
// the smallest screen-space gap, or resampling), computes the visibility matrix with the chosen
// backend, solves the station cover, explains unseen targets and draws the pictures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "ImageGaps.h"
#include "Job.h"
#include "Limits.h"
#include "vantage/ObservationSpace.h"
#include "vantage/SetCover.h"
#include "vantage/Solid.h"
#include "vantage/Visibility.h"

namespace fs = std::filesystem;

namespace vantage::app {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::vector<MeasurementTarget> loadTargets(const ConfigNode& root, const Scene& scene, double scale) {
  ConfigNode list = root.require("targets");
  list.expectSequence();
  if (list.size() == 0) list.fail("at least one target is needed");
  std::vector<MeasurementTarget> out;
  std::set<std::string> names;
  std::map<std::string, std::string> stems;  // targets/<stem>.png, checked before any work
  for (std::size_t i = 0; i < list.size(); ++i) {
    ConfigNode t = list.at(i);
    t.allowOnly({"name", "point", "normal", "acceptance_deg", "body"});
    MeasurementTarget mt;
    mt.name = t.require("name").asString();
    if (mt.name.empty()) t["name"].fail("a target name may not be empty");
    if (!names.insert(mt.name).second) t["name"].fail("duplicate target name '" + mt.name + "'");
    claimFileStem(stems, mt.name, t["name"], "target");
    mt.point = t.require("point").asVec3() * scale;
    checkReach(t["point"], mt.point);
    if (t["normal"].defined()) {
      const Vec3 n = t["normal"].asVec3();
      if (n.norm() < 1e-12) t["normal"].fail("a normal may not be the zero vector");
      mt.normal = n.normalized();
    }
    if (t["acceptance_deg"].defined()) {
      if (!t["normal"].defined()) t["acceptance_deg"].fail("an acceptance angle needs the target's 'normal'");
      mt.acceptanceDeg = t["acceptance_deg"].asDouble(1e-6, 180.0);
    } else if (t["normal"].defined()) {
      mt.acceptanceDeg = 90.0;  // a target on a surface is seen from its front half-space
    }
    if (t["body"].defined()) {
      mt.body = t["body"].asString();
      const Body* b = scene.find(mt.body);
      if (!b) t["body"].fail("no body named '" + mt.body + "' in the scene");
      // Bound to a body: the point and normal are in the body's coordinates and move with it.
      mt.point = b->transform * mt.point;
      mt.normal = b->transform.linear() * mt.normal;
    }
    out.push_back(mt);
  }
  return out;
}

struct OsConfig {
  ObservationSpace os;
  bool autoSpacing = false;
  double spacing = 0;          ///< given spacing (not auto)
  double initialSpacing = 0;   ///< resampling start (0: a quarter of the OS size)
  bool resample = false;
  std::size_t maxPositions = 100000;
};

OsConfig loadObservationSpace(const ConfigNode& root, double scale) {
  ConfigNode node = root.require("observation_space");
  node.expectMap();
  node.allowOnly({"sphere", "box", "points", "spacing", "resample", "initial_spacing", "max_positions"});
  OsConfig c;
  const int kinds = node["sphere"].defined() + node["box"].defined() + node["points"].defined();
  if (kinds != 1) node.fail("the observation space needs exactly one of 'sphere', 'box' or 'points'");
  if (node["sphere"].defined()) {
    ConfigNode s = node["sphere"];
    s.allowOnly({"center", "radius"});
    c.os.kind = ObservationSpace::Kind::Sphere;
    c.os.center = s.require("center").asVec3() * scale;
    checkReach(s["center"], c.os.center);
    c.os.radius = s.require("radius").asDouble() * scale;
    if (!(c.os.radius > 0)) s["radius"].fail("the sphere's radius must be greater than 0");
    if (c.os.radius > kCoordinateLimitMm) s["radius"].fail("a radius beyond 1e7 mm (10 km) is more than Vantage takes; check the units");
  } else if (node["box"].defined()) {
    ConfigNode b = node["box"];
    b.allowOnly({"min", "max"});
    c.os.kind = ObservationSpace::Kind::Box;
    const Vec3 lo = b.require("min").asVec3() * scale, hi = b.require("max").asVec3() * scale;
    checkReach(b["min"], lo);
    checkReach(b["max"], hi);
    if (!(lo.array() <= hi.array()).all()) b.fail("box min must not exceed max in any coordinate");
    c.os.box = Box3(lo, hi);
  } else {
    c.os.kind = ObservationSpace::Kind::Points;
    const auto listed = node["points"].asVec3List();
    for (std::size_t k = 0; k < listed.size(); ++k) {
      c.os.points.push_back(listed[k] * scale);
      checkReach(node["points"].at(k), c.os.points.back());
    }
    if (c.os.points.empty()) node["points"].fail("the observation space is empty: give at least one position");
    for (const char* k : {"spacing", "resample", "initial_spacing"})
      if (node[k].defined()) node[k].fail(std::string("'") + k + "' applies to a sphere or box, not to explicit points");
  }
  if (c.os.kind != ObservationSpace::Kind::Points) {
    ConfigNode sp = node.require("spacing");
    if (sp.isScalar() && sp.yaml().Scalar() == "auto") c.autoSpacing = true;
    else {
      c.spacing = sp.asDouble() * scale;
      if (!(c.spacing > 0)) sp.fail("expected 'auto' or a spacing greater than 0");
    }
    c.resample = node["resample"].defined() && node["resample"].asBool();
    if (node["initial_spacing"].defined()) {
      if (!c.resample) node["initial_spacing"].fail("'initial_spacing' needs resample: true");
      c.initialSpacing = node["initial_spacing"].asDouble() * scale;
      if (!(c.initialSpacing > 0)) node["initial_spacing"].fail("expected a spacing greater than 0");
    }
  }
  if (node["max_positions"].defined()) c.maxPositions = static_cast<std::size_t>(node["max_positions"].asInt(1, 100000000));
  return c;
}

/// Observation positions outside every closed obstacle (an instrument cannot stand inside a solid).
/// The candidates outside every closed body (a solid index per body: a tree, not every triangle
/// per point); polls `stop` every 4,096 candidates and shows its progress.
std::vector<Vec3> outsideObstacles(const std::vector<Vec3>& candidates, const ObstacleSet& obstacles,
                                   std::map<std::string, std::size_t>& removed, const Termination& stop,
                                   ProgressReporter& progress) {
  std::vector<std::pair<const Body*, solid::SolidIndex>> solids;
  for (const Body* b : obstacles.bodies)
    if (b->diagnostics.closed()) {
      ObstacleSet one;
      one.bodies.push_back(b);
      solids.emplace_back(b, solid::SolidIndex(one));
    }
  std::vector<Vec3> keep;
  keep.reserve(candidates.size());
  progress.begin("positions outside the obstacles", candidates.size());
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (k % 4096 == 0) {
      if (stop()) throw InterruptedError("stopped while placing the lattice's positions");
      progress.advance(k);
    }
    const Vec3& p = candidates[k];
    const Body* in = nullptr;
    for (const auto& [b, index] : solids)
      if (!index.empty() && index.inside(p)) {
        in = b;
        break;
      }
    if (in) ++removed[in->name];
    else keep.push_back(p);
  }
  progress.end();
  return keep;
}

std::string code(const boost::dynamic_bitset<>& row) {
  std::string s(row.size(), '0');
  for (std::size_t j = 0; j < row.size(); ++j)
    if (row.test(j)) s[j] = '1';
  return s;
}

using Rgb = std::array<std::uint8_t, 3>;

/// Top view (x right, y up) of the cell: obstacles shaded by height, OPs, stations, sight lines.
void drawTopView(const fs::path& file, const Scene& scene, const std::vector<MeasurementTarget>& targets,
                 const std::vector<Vec3>& ops, const std::vector<std::size_t>& stations,
                 const std::vector<std::vector<std::size_t>>& assignment) {
  Box3 box = scene.bounds();
  for (const auto& t : targets) box.extend(t.point);
  for (const auto& p : ops) box.extend(p);
  const double span = std::max(box.sizes().x(), box.sizes().y());
  const int size = 900, margin = 30;
  const double k = (size - 2 * margin) / std::max(span, 1e-12);
  const int w = static_cast<int>(box.sizes().x() * k) + 2 * margin, h = static_cast<int>(box.sizes().y() * k) + 2 * margin;
  Canvas canvas(std::max(w, 64), std::max(h, 64), {248, 248, 245});
  auto px = [&](const Vec3& p) { return Eigen::Vector2d(margin + (p.x() - box.min().x()) * k, h - margin - (p.y() - box.min().y()) * k); };
  // Painter's order by height: lower triangles first.
  std::vector<std::pair<double, std::pair<const Body*, std::size_t>>> tris;
  for (const auto& b : scene.bodies)
    for (std::size_t t = 0; t < b.mesh.triangles.size(); ++t)
      tris.push_back({(b.mesh.vertex(t, 0).z() + b.mesh.vertex(t, 1).z() + b.mesh.vertex(t, 2).z()) / 3, {&b, t}});
  std::sort(tris.begin(), tris.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const double z0 = scene.bounds().min().z(), z1 = scene.bounds().max().z();
  for (const auto& [z, bt] : tris) {
    const auto& m = bt.first->mesh;
    const double s = z1 > z0 ? (z - z0) / (z1 - z0) : 0.5;
    const auto g = static_cast<std::uint8_t>(110 + 110 * s);
    canvas.fillTriangle(px(m.vertex(bt.second, 0)), px(m.vertex(bt.second, 1)), px(m.vertex(bt.second, 2)), {g, g, static_cast<std::uint8_t>(g + 15 > 255 ? 255 : g + 15)});
  }
  for (const auto& p : ops) canvas.disc(px(p), 1.2, {150, 150, 150});
  for (std::size_t s = 0; s < stations.size(); ++s)
    for (std::size_t j : assignment[s]) canvas.line(px(ops[stations[s]]), px(targets[j].point), {40, 120, 220});
  for (const auto& t : targets) canvas.disc(px(t.point), 4, {30, 150, 60});
  for (std::size_t s : stations) canvas.disc(px(ops[s]), 6, {210, 40, 40});
  canvas.save(file);
}

/// One target's screen space as in the paper's figures: obstacle images, OPs seen (green) and
/// not seen (red), stations ringed.
void drawTargetMap(const fs::path& file, const VisibilityProblem& problem, const ObservationSpace& os, std::size_t j,
                   const VisibilityMatrix& m, const std::vector<std::size_t>& stations) {
  Vec3 c = os.middle();
  double r = 0;
  for (const auto& p : problem.positions) r = std::max(r, (p - c).norm());
  ScreenFrame f = screenFrame(problem.targets[j].point, c, r);
  if (!f.valid) {
    // Inside the OS's ball: look along +z instead, with unit near plane.
    f = screenFrame(problem.targets[j].point, problem.targets[j].point + Vec3::UnitZ() * 2, 1);
  }
  std::vector<Eigen::Vector2d> s;
  Eigen::AlignedBox2d box;
  std::vector<std::size_t> inFront;
  for (std::size_t i = 0; i < problem.positions.size(); ++i) {
    if (f.depth(problem.positions[i]) <= 1e-9) continue;
    s.push_back(f.project(problem.positions[i]));
    inFront.push_back(i);
    box.extend(s.back());
  }
  const int size = 600, margin = 20;
  Canvas canvas(size, size, {250, 250, 250});
  if (box.isEmpty()) {
    canvas.save(file);
    return;
  }
  const double span = std::max(box.sizes().maxCoeff(), 1e-12) * 1.1;
  const Eigen::Vector2d mid = box.center();
  auto px = [&](const Eigen::Vector2d& p) {
    return Eigen::Vector2d(size / 2.0 + (p.x() - mid.x()) * (size - 2 * margin) / span,
                           size / 2.0 - (p.y() - mid.y()) * (size - 2 * margin) / span);
  };
  const double zmin = 1e-3 * f.nearPlane;
  for (const Body* b : problem.obstacles.bodies)
    for (std::size_t t = 0; t < b->mesh.triangles.size(); ++t) {
      const Vec3 a = b->mesh.vertex(t, 0), bb = b->mesh.vertex(t, 1), cc = b->mesh.vertex(t, 2);
      if (f.depth(a) <= zmin || f.depth(bb) <= zmin || f.depth(cc) <= zmin) continue;
      canvas.fillTriangle(px(f.project(a)), px(f.project(bb)), px(f.project(cc)), {120, 120, 130});
    }
  for (std::size_t k = 0; k < s.size(); ++k) {
    const bool seen = m.rows[inFront[k]].test(j);
    canvas.disc(px(s[k]), 2.5, seen ? Rgb{40, 170, 70} : Rgb{215, 60, 50});
  }
  for (std::size_t st : stations) {
    const auto it = std::find(inFront.begin(), inFront.end(), st);
    if (it == inFront.end()) continue;
    const auto p = px(s[static_cast<std::size_t>(it - inFront.begin())]);
    for (double a = 0; a < 2 * M_PI; a += 0.05) canvas.pixel(static_cast<int>(p.x() + 7 * std::cos(a)), static_cast<int>(p.y() + 7 * std::sin(a)), {30, 60, 200});
  }
  canvas.save(file);
}

}  // namespace

RunResult runCalibration(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  const auto t0 = Clock::now();
  root.allowOnly({"task", "units", "scene", "targets", "instrument", "observation_space", "visibility", "station_cover",
                  "output", "loader", "plugin_path", "limits", "exports"});
  const ResourceLimits limits = loadLimits(root);
  const double unitMm = root["units"].defined() ? unitToMillimetres(root["units"]) : 1.0;
  const std::string units = root["units"].defined() ? root["units"].asString() : "mm";
  const double scale = 1.0;  // lengths stay in the config's units

  const PluginChoice visChoice = parsePluginChoice(root["visibility"], "visibility", host, "embree-rays");
  const PluginChoice coverChoice = parsePluginChoice(root["station_cover"], "set-cover", host, "exact");
  bool images = true;
  const fs::path outDir = outputDir(root, options, images);

  SceneSetup setup = loadScene(root, host, unitMm, progress);
  const Scene& scene = setup.scene;
  VisibilityProblem problem;
  // Keep-out volumes are space nobody may enter, not matter that blocks a beam: they keep
  // instruments out (below) but do not block lines of sight.
  const ObstacleSet everyBody = ObstacleSet::all(scene);
  for (const Body* b : everyBody.bodies)
    if (b->role != BodyRole::KeepOut) problem.obstacles.bodies.push_back(b);
  problem.targets = loadTargets(root, scene, scale);
  OsConfig osc = loadObservationSpace(root, scale);

  const double sceneSize = [&] {
    Box3 b = scene.bounds();
    for (const auto& t : problem.targets) b.extend(t.point);
    b.extend(osc.os.bounds());
    return b.isEmpty() ? 1.0 : b.diagonal().norm();
  }();
  problem.clearance = 1e-5 * sceneSize;
  if (root["instrument"].defined()) {
    ConfigNode in = root["instrument"];
    in.allowOnly({"min_range", "max_range", "clearance"});
    if (in["min_range"].defined()) problem.minRange = in["min_range"].asDouble(0.0, 1e15) * scale;
    if (in["max_range"].defined()) problem.maxRange = in["max_range"].asDouble(0.0, 1e15, true) * scale;
    if (!(problem.maxRange > problem.minRange)) in.fail("max_range must be greater than min_range");
    if (in["clearance"].defined()) problem.clearance = in["clearance"].asDouble(0.0, sceneSize) * scale;
  }
  auto backend = createChosen<VisibilityBackend>(host, visChoice, root["visibility"]);
  auto solver = createChosen<SetCoverSolver>(host, coverChoice, root["station_cover"]);
  const auto exporters = loadExporters(root, host, "vantage.calibration/1");
  // Memory: the meshes with the backend's structures, and at most max_positions rows of the
  // visibility matrix, each held as bits, as its report string and in the cover problem.
  MemoryEstimate memory;
  memory.add("meshes", 512.0 * static_cast<double>(scene.triangleCount()));
  const double rowBound = static_cast<double>(osc.os.points.empty() ? osc.maxPositions : osc.os.points.size());
  memory.add("visibility matrix", rowBound * (3 * static_cast<double>(problem.targets.size()) / 8 + 96 +
                                              static_cast<double>(problem.targets.size()) + 64));
  checkMemory(limits, memory);
  const Termination stop = jobTermination(limits);
  const auto t1 = Clock::now();
  if (options.validateOnly) {
    checkOutputFolder(outDir);
    return {{}, {{"task", "calibration"}, {"bodies", scene.bodies.size()}, {"targets", problem.targets.size()}}};
  }
  // The folder is taken (and checked, and locked) before the work, not after it.
  OutputFolder out(outDir);
  std::string stage = "visibility";
  auto work = [&]() -> RunResult {

  // Targets inside a solid are reported, not silently seen or dropped.
  std::vector<std::string> warnings;
  std::vector<std::string> insideOf(problem.targets.size());
  for (std::size_t j = 0; j < problem.targets.size(); ++j)
    for (const Body* b : problem.obstacles.bodies)
      if (b->diagnostics.closed() && visibility::inside(b->mesh, problem.targets[j].point, problem.clearance)) {
        insideOf[j] = b->name;
        warnings.push_back("target '" + problem.targets[j].name + "' lies inside body '" + b->name + "': no line of sight can leave it");
        progress.message(warnings.back());
        break;
      }

  // Discretization of the OS.
  nlohmann::json osReport = {{"kind", osc.os.kindName()}};
  if (osc.os.kind == ObservationSpace::Kind::Sphere) osReport["sphere"] = {{"center", toJson(osc.os.center)}, {"radius", osc.os.radius}};
  if (osc.os.kind == ObservationSpace::Kind::Box) osReport["box"] = {{"min", toJson(osc.os.box.min())}, {"max", toJson(osc.os.box.max())}};
  double bound = 0;  // the spacing that must be reached (0: explicit points)
  std::string why;
  if (osc.os.kind != ObservationSpace::Kind::Points) {
    if (osc.autoSpacing) {
      VisibilityProblem probe = problem;
      progress.message("measuring the gaps between obstacle images (delta_min)");
      const auto gap = smallestImageGap(probe, osc.os, stop);
      if (gap) {
        bound = kSamplingFactor * gap->delta;
        osReport["delta_min"] = gap->delta;
        osReport["delta_min_at"] = {{"target", problem.targets[gap->target].name}, {"bodies", gap->bodies}, {"kind", gap->kind}};
        std::string bodies;
        for (const auto& b : gap->bodies) bodies += (bodies.empty() ? "'" : ", '") + b + "'";
        why = "the paper's bound D = (2*sqrt(2) - sqrt(6)) * delta_min, delta_min = " + std::to_string(gap->delta) +
              (gap->kind == "enclosed" ? " across a hole enclosed by the images of " : " between the images of ") + bodies +
              " seen from target '" + problem.targets[gap->target].name + "'";
      } else {
        bound = osc.os.size() / 8;
        why = "no two obstacle images are apart in any target's screen space (fewer than two bodies in front, or all "
              "overlap): an eighth of the observation space's size";
      }
    } else {
      bound = osc.spacing;
      why = "given in the config";
    }
    // Keep the lattice within max_positions.
    if (latticeCountEstimate(osc.os, bound) > static_cast<double>(osc.maxPositions)) {
      double h = bound;
      while (latticeCountEstimate(osc.os, h) > static_cast<double>(osc.maxPositions)) h *= 1.25;
      // As a double: the estimate of a tiny spacing is past any integer (it printed
      // -9223372036854775808).
      std::ostringstream ss;
      ss << "spacing " << bound << " would need about " << latticeCountEstimate(osc.os, bound)
         << " positions, more than max_positions = " << osc.maxPositions << "; using " << h
         << " instead (the sampling bound is not met)";
      warnings.push_back(ss.str());
      progress.message(warnings.back());
      osReport["bound_met"] = false;
      osReport["bound"] = bound;
      bound = h;
    } else {
      osReport["bound_met"] = true;
    }
  }

  // Rounds: one at `bound`, or (resampling) from sparse to `bound`, each keeping earlier points.
  std::vector<double> rounds;
  if (osc.os.kind == ObservationSpace::Kind::Points) rounds.push_back(0);
  else if (!osc.resample) rounds.push_back(bound);
  else {
    double h = osc.initialSpacing > 0 ? osc.initialSpacing : std::max(bound, osc.os.size() / 4);
    std::vector<double> hs;
    while (h > bound * (1 + 1e-9)) {
      hs.push_back(h);
      h /= 2;
    }
    hs.push_back(h);
    rounds = hs;
  }
  std::map<std::string, std::size_t> removed;
  std::vector<Vec3> positions;
  VisibilityMatrix matrix;
  matrix.targets = problem.targets.size();
  nlohmann::json roundReports = nlohmann::json::array();
  double usedSpacing = 0;
  std::set<std::tuple<double, double, double>> have;
  for (std::size_t r = 0; r < rounds.size(); ++r) {
    std::vector<Vec3> lattice = rounds[r] > 0 ? latticePoints(osc.os, rounds[r]) : osc.os.points;
    if (stop()) throw InterruptedError("stopped while building the lattice");
    std::vector<Vec3> fresh;
    for (std::size_t k = 0; k < lattice.size(); ++k) {
      if (k % 65536 == 65535 && stop()) throw InterruptedError("stopped while building the lattice");
      const Vec3& p = lattice[k];
      if (have.insert({p.x(), p.y(), p.z()}).second) fresh.push_back(p);
    }
    fresh = outsideObstacles(fresh, everyBody, removed, stop, progress);
    VisibilityProblem step = problem;
    step.positions = fresh;
    VisibilityMatrix part = fresh.empty() ? VisibilityMatrix{problem.targets.size(), {}, 0}
                                          : backend->compute(step, stop, progress);
    positions.insert(positions.end(), fresh.begin(), fresh.end());
    matrix.rows.insert(matrix.rows.end(), part.rows.begin(), part.rows.end());
    matrix.segmentsTested += part.segmentsTested;
    usedSpacing = rounds[r];
    boost::dynamic_bitset<> seen(problem.targets.size());
    for (const auto& row : matrix.rows) seen |= row;
    roundReports.push_back({{"spacing", rounds[r]}, {"new_positions", fresh.size()}, {"positions", positions.size()},
                            {"targets_seen", seen.count()}});
    if (osc.resample && seen.count() == problem.targets.size()) {
      if (r + 1 < rounds.size()) why += "; resampling stopped early: every target is seen from some position";
      break;
    }
  }
  if (positions.empty())
    throw InputError(root.source().file.string(),
                     "observation_space: no observation position is left outside the obstacles (" +
                         std::to_string(std::accumulate(removed.begin(), removed.end(), std::size_t{0},
                                                        [](std::size_t a, const auto& kv) { return a + kv.second; })) +
                         " lie inside bodies)");
  problem.positions = positions;
  osReport["spacing"] = usedSpacing > 0 ? nlohmann::json(usedSpacing) : nlohmann::json(nullptr);
  osReport["spacing_reason"] = osc.os.kind == ObservationSpace::Kind::Points ? "explicit positions" : why;
  osReport["resample"] = osc.resample;
  osReport["rounds"] = roundReports;
  osReport["positions"] = positions.size();
  osReport["removed_inside"] = removed;
  if (!removed.empty()) {
    std::size_t n = 0;
    for (const auto& [b, c] : removed) n += c;
    warnings.push_back("the observation space intersects obstacles: " + std::to_string(n) + " lattice positions inside bodies were removed");
    progress.message(warnings.back());
  }
  const auto t2 = Clock::now();

  // Station cover over the targets some position sees.
  boost::dynamic_bitset<> seen(problem.targets.size());
  for (const auto& row : matrix.rows) seen |= row;
  std::vector<std::size_t> columns;
  for (std::size_t j = 0; j < problem.targets.size(); ++j)
    if (seen.test(j)) columns.push_back(j);
  SetCoverProblem sc;
  sc.columns = columns.size();
  for (const auto& row : matrix.rows) {
    boost::dynamic_bitset<> r(columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) r[c] = row.test(columns[c]);
    sc.rows.push_back(std::move(r));
  }
  const auto kept = setcover::nonDominatedRows(sc);
  SetCoverProblem reduced;
  reduced.columns = sc.columns;
  for (auto k : kept) reduced.rows.push_back(sc.rows[k]);
  SetCoverResult cover;
  std::vector<std::size_t> stations;
  if (!columns.empty()) {
    stage = "station cover";
    progress.begin("station cover (" + solver->pluginName() + ")", 1);
    cover = solver->solve(reduced, stop);
    progress.end();
    for (auto c : cover.chosen) stations.push_back(kept[c]);
    std::sort(stations.begin(), stations.end());
  } else {
    cover.status = SetCoverStatus::Optimal;
    cover.note = "no target is seen from any position";
  }
  // Each seen target is measured from the first station (most targets first) that sees it.
  std::vector<std::size_t> order(stations.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return matrix.rows[stations[a]].count() > matrix.rows[stations[b]].count(); });
  std::vector<std::vector<std::size_t>> assignment(stations.size());
  std::vector<int> stationOf(problem.targets.size(), -1);
  for (auto s : order)
    for (std::size_t j = 0; j < problem.targets.size(); ++j)
      if (matrix.rows[stations[s]].test(j) && stationOf[j] < 0) {
        stationOf[j] = static_cast<int>(s);
        assignment[s].push_back(j);
      }
  const auto t3 = Clock::now();

  // Unseen targets, and why.
  nlohmann::json unseen = nlohmann::json::array();
  for (std::size_t j = 0; j < problem.targets.size(); ++j) {
    if (seen.test(j)) continue;
    nlohmann::json u = {{"name", problem.targets[j].name}};
    std::size_t admissible = 0;
    std::map<std::string, std::size_t> blockers;
    std::size_t examined = 0;
    const std::size_t stride = std::max<std::size_t>(1, positions.size() / 512);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (!visibility::admissible(problem, positions[i], j)) continue;
      ++admissible;
      if (i % stride != 0) continue;
      ++examined;
      const auto line = visibility::sightLine(problem, positions[i], j);
      for (const Body* b : problem.obstacles.bodies)
        if (visibility::segmentHitsMesh(line.from, line.to, b->mesh)) ++blockers[b->name];
    }
    if (!insideOf[j].empty()) u["reason"] = "inside body '" + insideOf[j] + "'";
    else if (admissible == 0) u["reason"] = "no position is within the instrument's range and the target's acceptance angle";
    else u["reason"] = "every line of sight is blocked";
    nlohmann::json by = nlohmann::json::array();
    for (const auto& [name, count] : blockers) by.push_back({{"body", name}, {"sight_lines", count}});
    u["admissible_positions"] = admissible;
    u["sight_lines_examined"] = examined;
    u["blocked_by"] = by;
    unseen.push_back(u);
  }

  // Visibility codes (the paper's VC_i, one per OP) grouped, with their index (targets seen).
  std::map<std::string, std::pair<std::size_t, std::size_t>> groups;  // code -> (count, first OP)
  nlohmann::json rows = nlohmann::json::array(), index = nlohmann::json::array();
  for (std::size_t i = 0; i < matrix.rows.size(); ++i) {
    const std::string c = code(matrix.rows[i]);
    rows.push_back(c);
    index.push_back(matrix.rows[i].count());
    auto [it, inserted] = groups.emplace(c, std::make_pair(std::size_t{0}, i));
    ++it->second.first;
  }
  nlohmann::json table = nlohmann::json::array();
  for (const auto& [c, v] : groups)
    table.push_back({{"code", c}, {"index", std::count(c.begin(), c.end(), '1')}, {"positions", v.first}, {"first_position", v.second}});
  std::stable_sort(table.begin(), table.end(), [](const auto& a, const auto& b) { return a["index"] > b["index"]; });

  stage = "report";
  if (images) {
    progress.message("drawing pictures");
    drawTopView(out.file("top.png"), scene, problem.targets, positions, stations, assignment);
    for (std::size_t j = 0; j < problem.targets.size(); ++j)
      drawTargetMap(out.file("targets/" + fileStem(problem.targets[j].name) + ".png"), problem, osc.os, j, matrix, stations);
  }
  const auto t4 = Clock::now();

  nlohmann::json targets = nlohmann::json::array();
  for (std::size_t j = 0; j < problem.targets.size(); ++j) {
    const auto& t = problem.targets[j];
    std::size_t from = 0;
    for (const auto& row : matrix.rows) from += row.test(j);
    targets.push_back({{"name", t.name},
                       {"point", toJson(t.point)},
                       {"normal", t.normal.squaredNorm() > 0 ? toJson(t.normal) : nlohmann::json(nullptr)},
                       {"acceptance_deg", t.acceptanceDeg},
                       {"body", t.body.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.body)},
                       {"seen_from", from},
                       {"station", stationOf[j] >= 0 ? nlohmann::json(stations[static_cast<std::size_t>(stationOf[j])]) : nlohmann::json(nullptr)},
                       {"inside", insideOf[j].empty() ? nlohmann::json(nullptr) : nlohmann::json(insideOf[j])}});
  }
  nlohmann::json ops = nlohmann::json::array();
  for (const auto& p : positions) ops.push_back(toJson(p));
  nlohmann::json stationReports = nlohmann::json::array();
  for (std::size_t s = 0; s < stations.size(); ++s) {
    nlohmann::json names = nlohmann::json::array(), sees = nlohmann::json::array();
    for (auto j : assignment[s]) names.push_back(problem.targets[j].name);
    for (std::size_t j = 0; j < problem.targets.size(); ++j)
      if (matrix.rows[stations[s]].test(j)) sees.push_back(problem.targets[j].name);
    stationReports.push_back({{"position", stations[s]}, {"point", toJson(positions[stations[s]])}, {"targets", names}, {"sees", sees}});
  }
  const double visSeconds = seconds(t1, t2);
  nlohmann::json report = {
      {"schema", "vantage.calibration/1"},
      {"vantage_version", VANTAGE_VERSION},
      {"task", "calibration"},
      {"config_file", root.source().file.string()},
      {"config", configEcho(root)},
      {"units", units},
      {"plugins",
       {{"visibility", pluginJson(*backend)},
        {"station_cover", pluginJson(*solver)},
        {"loader", {{"name", setup.loaderName}, {"version", setup.loaderVersion}}}}},
      {"scene", {{"bodies", setup.bodyReports}, {"triangles", scene.triangleCount()}}},
      {"instrument",
       {{"min_range", problem.minRange},
        {"max_range", std::isfinite(problem.maxRange) ? nlohmann::json(problem.maxRange) : nlohmann::json(".inf")},
        {"clearance", problem.clearance}}},
      {"observation_space", osReport},
      {"observation_positions", ops},
      {"targets", targets},
      {"visibility",
       {{"backend", backend->pluginName()},
        {"rows", rows},
        {"index", index},
        {"codes", table},
        {"segments_tested", matrix.segmentsTested},
        {"segments_per_second", visSeconds > 0 ? static_cast<double>(matrix.segmentsTested) / visSeconds : 0.0}}},
      {"cover",
       {{"solver", solver->pluginName()},
        {"stations", stations},
        {"size", stations.size()},
        {"lower_bound", cover.lowerBound},
        {"optimal", cover.optimal()},
        {"status", toString(cover.status)},
        {"note", cover.note},
        {"candidates", kept.size()}}},
      {"stations", stationReports},
      {"unseen", unseen},
      {"warnings", warnings},
      {"timings_s",
       {{"load", seconds(t0, t1)},
        {"discretize_and_visibility", visSeconds},
        {"cover", seconds(t2, t3)},
        {"report", seconds(t3, t4)},
        {"total", seconds(t0, Clock::now())}}},
      {"memory", memory.report()}};
  report["exports"] = runExporters(exporters, report, out, progress);
  const fs::path file = out.file("report.json");
  out.file("report.html");
  report["files"] = out.files();
  writeJson(file, report);
  writeHtmlReport(outDir, report);
  out.removeEarlierLeft();
  RunResult rr;
  rr.report = file;
  rr.summary = {{"task", "calibration"},
                {"targets", problem.targets.size()},
                {"seen", columns.size()},
                {"positions", positions.size()},
                {"stations", stations.size()},
                {"optimal", cover.optimal()},
                {"seconds", seconds(t0, Clock::now())}};
  return rr;
  };
  try {
    return work();
  } catch (const InterruptedError& e) {
    // A stopped run leaves a report that says so, and what of the earlier run's output it replaced.
    const fs::path file = out.file("report.json");
    const nlohmann::json earlier = out.replacedByPartial();
    writeJson(file, {{"schema", "vantage.calibration/1"},
                     {"vantage_version", VANTAGE_VERSION},
                     {"task", "calibration"},
                     {"status", "interrupted"},
                     {"stopped_in", stage},
                     {"reason", e.what()},
                     {"config_file", root.source().file.string()},
                     {"earlier_run", earlier},
                     {"files", out.files()}});
    throw InterruptedError(std::string(e.what()) + "; a partial report saying so is in " + file.string());
  }
}

}  // namespace vantage::app

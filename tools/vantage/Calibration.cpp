// The calibration job (task: calibration) as the command line runs it: the config read into a
// planning problem (readCalibration), planned by the planning library (planCalibration:
// positions, visibility matrix, station cover, unseen targets explained), and the plan written as
// report.json with its pictures and HTML page.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "Job.h"
#include "Viewer.h"
#include "Limits.h"
#include "vantage/ObservationSpace.h"
#include "vantage/Visibility.h"

namespace fs = std::filesystem;

namespace vantage::app {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

/// The `targets` or the `references` section: named points with an optional normal, acceptance
/// angle and body. `names` holds the names taken so far (a reference may not take a target's).
std::vector<MeasurementTarget> loadTargets(const ConfigNode& list, const Scene& scene, double scale, std::set<std::string>& names,
                                           bool pictures) {
  const std::string what = pictures ? "target" : "reference point";
  list.expectSequence();
  if (list.size() == 0) list.fail("at least one " + what + " is needed");
  std::vector<MeasurementTarget> out;
  std::map<std::string, std::string> stems;  // targets/<stem>.png, checked before any work
  for (std::size_t i = 0; i < list.size(); ++i) {
    ConfigNode t = list.at(i);
    t.allowOnly({"name", "point", "normal", "acceptance_deg", "body"});
    MeasurementTarget mt;
    mt.name = t.require("name").asString();
    if (mt.name.empty()) t["name"].fail("a " + what + " name may not be empty");
    if (!names.insert(mt.name).second) t["name"].fail("duplicate name '" + mt.name + "' (targets and reference points share one list of names)");
    if (pictures) claimFileStem(stems, mt.name, t["name"], "target");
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

/// The `observation_space` section: the space, and how it becomes positions.
struct OsConfig {
  ObservationSpace os;
  planning::Discretization discretization;
};

OsConfig loadObservationSpace(const ConfigNode& root, double scale) {
  ConfigNode node = root.require("observation_space");
  node.expectMap();
  node.allowOnly({"sphere", "box", "points", "floor", "spacing", "resample", "initial_spacing", "max_positions"});
  OsConfig c;
  const int kinds = node["sphere"].defined() + node["box"].defined() + node["points"].defined() + node["floor"].defined();
  if (kinds != 1) node.fail("the observation space needs exactly one of 'sphere', 'box', 'points' or 'floor'");
  if (node["floor"].defined()) {
    // Where a tracker on a tripod may stand: a floor region and the head's heights above it.
    ConfigNode f = node["floor"];
    f.expectMap();
    f.allowOnly({"polygon", "box", "z", "heights"});
    c.os.kind = ObservationSpace::Kind::Floor;
    if (f["polygon"].defined() == f["box"].defined()) f.fail("a floor needs exactly one of 'polygon' ([[x, y], ...]) or 'box' ({min: [x, y], max: [x, y]})");
    auto xy = [&](ConfigNode v) {
      v.expectSequence();
      if (v.size() != 2) v.fail("expected a floor point [x, y]");
      const Eigen::Vector2d p(v.at(0).asDouble() * scale, v.at(1).asDouble() * scale);
      checkReach(v, Vec3(p.x(), p.y(), 0));
      return p;
    };
    if (f["polygon"].defined()) {
      ConfigNode poly = f["polygon"];
      poly.expectSequence();
      for (std::size_t k = 0; k < poly.size(); ++k) c.os.floor.push_back(xy(poly.at(k)));
    } else {
      ConfigNode b = f["box"];
      b.allowOnly({"min", "max"});
      const Eigen::Vector2d lo = xy(b.require("min")), hi = xy(b.require("max"));
      if (!(lo.array() < hi.array()).all()) b.fail("the floor box's min must be below its max in x and y");
      c.os.floor = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
    }
    const std::string why = c.os.floorProblem();
    if (!why.empty()) f[f["polygon"].defined() ? "polygon" : "box"].fail(why);
    c.os.floorZ = f["z"].defined() ? f["z"].asDouble() * scale : 0.0;
    ConfigNode h = f.require("heights");
    h.expectSequence();
    if (h.size() != 2) h.fail("expected the tripod's head heights above the floor [min, max]");
    c.os.minHeight = h.at(0).asDouble(0.0, kCoordinateLimitMm) * scale;
    c.os.maxHeight = h.at(1).asDouble(0.0, kCoordinateLimitMm) * scale;
    if (c.os.maxHeight < c.os.minHeight) h.fail("the heights must be [min, max] with min <= max");
  } else if (node["sphere"].defined()) {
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
  planning::Discretization& d = c.discretization;
  if (c.os.kind != ObservationSpace::Kind::Points) {
    ConfigNode sp = node.require("spacing");
    if (!(sp.isScalar() && sp.yaml().Scalar() == "auto")) {
      d.spacing = sp.asDouble() * scale;
      if (!(*d.spacing > 0)) sp.fail("expected 'auto' or a spacing greater than 0");
    }
    d.resample = node["resample"].defined() && node["resample"].asBool();
    if (node["initial_spacing"].defined()) {
      if (!d.resample) node["initial_spacing"].fail("'initial_spacing' needs resample: true");
      d.initialSpacing = node["initial_spacing"].asDouble() * scale;
      if (!(d.initialSpacing > 0)) node["initial_spacing"].fail("expected a spacing greater than 0");
    }
  }
  if (node["max_positions"].defined()) d.maxPositions = static_cast<std::size_t>(node["max_positions"].asInt(1, 100000000));
  return c;
}

std::string code(const boost::dynamic_bitset<>& row) {
  std::string s(row.size(), '0');
  for (std::size_t j = 0; j < row.size(); ++j)
    if (row.test(j)) s[j] = '1';
  return s;
}

using Rgb = std::array<std::uint8_t, 3>;

/// Top view (x right, y up) of the cell: obstacles shaded by height, OPs, stations, sight lines.
/// Reference points orange, links between stations as thick red lines, the tracker's body as a
/// red ring around each station.
void drawTopView(const fs::path& file, const Scene& scene, const std::vector<MeasurementTarget>& targets,
                 const std::vector<Vec3>& ops, const std::vector<std::size_t>& stations,
                 const std::vector<std::vector<std::size_t>>& assignment, const std::vector<MeasurementTarget>& references,
                 const std::vector<planning::StationLink>& links, double bodyRadius) {
  Box3 box = scene.bounds();
  for (const auto& t : targets) box.extend(t.point);
  for (const auto& t : references) box.extend(t.point);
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
  for (const auto& l : links)
    for (double d : {-1.0, 0.0, 1.0})
      canvas.line(px(ops[stations[l.a]]) + Eigen::Vector2d(0, d), px(ops[stations[l.b]]) + Eigen::Vector2d(0, d), {210, 40, 40});
  for (const auto& t : references) canvas.disc(px(t.point), 3.5, {235, 140, 20});
  for (const auto& t : targets) canvas.disc(px(t.point), 4, {30, 150, 60});
  for (std::size_t s : stations) canvas.disc(px(ops[s]), 6, {210, 40, 40});
  // The tripod's footprint: the tracker's body as seen from above.
  if (bodyRadius > 0)
    for (std::size_t s : stations)
      for (double a = 0; a < 2 * M_PI; a += 0.02) {
        const auto c = px(ops[s] + bodyRadius * Vec3(std::cos(a), std::sin(a), 0));
        canvas.pixel(static_cast<int>(c.x()), static_cast<int>(c.y()), {210, 40, 40});
      }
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

CalibrationJob readCalibration(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  CalibrationJob job;
  openJob(root, {"targets", "references", "registration", "uncertainty", "instrument", "observation_space", "visibility",
                 "station_cover", "bench"},
          options, job);
  const double unitMm = job.unitMm;
  const double scale = 1.0;  // lengths stay in the config's units

  // Plugins first: a typo in a plugin name fails before any mesh is read.
  const PluginChoice visChoice = parsePluginChoice(root["visibility"], "visibility", host, "embree-rays");
  const PluginChoice coverChoice = parsePluginChoice(root["station_cover"], "set-cover", host, "exact");

  planning::CalibrationProblem& problem = job.problem;
  const auto scene = loadJobScene(root, host, progress, job);
  problem.scene = scene;
  std::set<std::string> names;
  problem.targets = loadTargets(root.require("targets"), *scene, scale, names, true);
  if (root["references"].defined()) problem.registration.references = loadTargets(root["references"], *scene, scale, names, false);
  if (root["registration"].defined()) {
    ConfigNode reg = root["registration"];
    reg.expectMap();
    reg.allowOnly({"shared_points", "targets_as_references", "min_offset", "redundancy", "max_rounds"});
    planning::Registration& r = problem.registration;
    r.sharedPoints = reg["shared_points"].defined() ? static_cast<std::size_t>(reg["shared_points"].asInt(0, 1000)) : 4;
    if (r.sharedPoints > 0 && r.sharedPoints < 3)
      reg["shared_points"].fail("expected 0 (no registration) or at least 3: a rigid transformation needs three points off a line");
    if (reg["targets_as_references"].defined()) r.targetsAsReferences = reg["targets_as_references"].asBool();
    if (reg["min_offset"].defined()) r.minOffset = reg["min_offset"].asDouble(1e-12, 1e15) * scale;
    if (reg["redundancy"].defined()) r.redundancy = static_cast<std::size_t>(reg["redundancy"].asInt(1, 1000));
    if (reg["max_rounds"].defined()) r.maxRounds = static_cast<std::size_t>(reg["max_rounds"].asInt(1, 1000000));
  } else if (root["references"].defined()) {
    root["references"].fail("reference points need a 'registration' section saying how stations share them (e.g. registration: {shared_points: 4})");
  }
  // The tracker's error model, given in µm, µm/m and µrad, held in the config's length unit.
  {
    planning::UncertaintyOptions& u = problem.uncertainty;
    double rangeUm = 10, rangeUmPerM = 1, angleUrad = 6;
    if (root["uncertainty"].defined()) {
      ConfigNode un = root["uncertainty"];
      un.expectMap();
      un.allowOnly({"range_um", "range_um_per_m", "angle_urad", "incidence_penalty", "minimize", "samples", "seed"});
      if (un["range_um"].defined()) rangeUm = un["range_um"].asDouble(0.0, 1e6);
      if (un["range_um_per_m"].defined()) rangeUmPerM = un["range_um_per_m"].asDouble(0.0, 1e6);
      if (un["angle_urad"].defined()) angleUrad = un["angle_urad"].asDouble(0.0, 1e6);
      if (un["incidence_penalty"].defined()) u.model.incidencePenalty = un["incidence_penalty"].asDouble(0.0, 1e3);
      if (un["minimize"].defined()) u.minimize = un["minimize"].asBool();
      if (un["samples"].defined()) u.samples = static_cast<std::size_t>(un["samples"].asInt(0, 10000000));
      if (un["seed"].defined()) u.seed = static_cast<std::uint64_t>(un["seed"].asInt(0, std::numeric_limits<std::int64_t>::max()));
    }
    u.model.rangeConstant = rangeUm * 1e-3 / unitMm;
    u.model.rangeProportional = rangeUmPerM * 1e-6;
    u.model.angular = angleUrad * 1e-6;
    job.errorModelGiven = {rangeUm, rangeUmPerM, angleUrad};
  }
  OsConfig osc = loadObservationSpace(root, scale);
  problem.space = osc.os;
  problem.discretization = osc.discretization;
  if (root["instrument"].defined()) {
    ConfigNode in = root["instrument"];
    in.allowOnly({"min_range", "max_range", "clearance", "elevation_deg", "body_radius"});
    if (in["min_range"].defined()) problem.instrument.minRange = in["min_range"].asDouble(0.0, 1e15) * scale;
    if (in["max_range"].defined()) problem.instrument.maxRange = in["max_range"].asDouble(0.0, 1e15, true) * scale;
    if (!(problem.instrument.maxRange > problem.instrument.minRange)) in.fail("max_range must be greater than min_range");
    if (in["clearance"].defined())
      problem.instrument.clearance = in["clearance"].asDouble(0.0, planning::calibrationSize(problem)) * scale;
    if (in["elevation_deg"].defined()) {
      ConfigNode e = in["elevation_deg"];
      e.expectSequence();
      if (e.size() != 2) e.fail("expected the head's elevation limits [min, max] in degrees");
      problem.instrument.minElevationDeg = e.at(0).asDouble(-90.0, 90.0);
      problem.instrument.maxElevationDeg = e.at(1).asDouble(-90.0, 90.0);
      if (!(problem.instrument.minElevationDeg < problem.instrument.maxElevationDeg)) e.fail("expected [min, max] with min < max");
    }
    if (in["body_radius"].defined()) problem.instrument.bodyRadius = in["body_radius"].asDouble(0.0, kCoordinateLimitMm) * scale;
  }
  // The planning library puts the plugins behind their guards itself.
  problem.backend = createChosen<VisibilityBackend, false>(host, visChoice, root["visibility"]);
  problem.solver = createChosen<SetCoverSolver, false>(host, coverChoice, root["station_cover"]);
  // What run would refuse, validate refuses, at the line of the section to change.
  try {
    planning::checkCalibration(problem);
  } catch (const planning::ProblemError& e) {
    root[e.part()].fail(e.what());
  }
  closeJob(root, host, "vantage.calibration/1", planning::calibrationMemory(problem), job);
  problem.cluster = options.cluster;
  return job;
}

RunResult runCalibration(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  CalibrationJob job = readCalibration(root, host, progress, options);
  if (options.cluster && options.cluster->rank() != 0 && !options.validateOnly) {
    // Another rank of a distributed run (as runInspection's).
    options.cluster->serve(planning::calibrationTasks(job.problem, Termination()));
    return {{}, {{"task", "calibration"}, {"worker", true}}};
  }
  const planning::CalibrationProblem& problem = job.problem;
  const Scene& scene = *problem.scene;
  if (options.validateOnly) {
    checkOutputFolder(job.outDir);
    return {{}, {{"task", "calibration"}, {"bodies", scene.bodies.size()}, {"targets", problem.targets.size()}}};
  }
  // The folder is taken (and checked, and locked) before the work, not after it.
  OutputFolder out(job.outDir);
  auto partial = [&](const std::string& stage, const std::string& reason, std::optional<int> failedRank = std::nullopt) {
    // A stopped run leaves a report that says so, and what of the earlier run's output it replaced.
    const fs::path file = out.file("report.json");
    const nlohmann::json earlier = out.replacedByPartial();
    nlohmann::json report = reportHeader("vantage.calibration/1", root, "calibration");
    report.update(nlohmann::json{{"status", failedRank ? "failed" : "interrupted"},
                                 {"stopped_in", stage},
                                 {"reason", reason},
                                 {"earlier_run", earlier},
                                 {"files", out.files()}});
    if (failedRank) report["failed_rank"] = *failedRank;
    if (const auto mpi = clusterReport(problem.cluster.get()); !mpi.is_null()) report["mpi"] = mpi;
    writeJson(file, report);
    const std::string message = reason + "; a partial report saying so is in " + file.string();
    if (failedRank) throw Error(ErrorKind::Runtime, message);
    return InterruptedError(message);
  };
  planning::CalibrationPlan plan;
  try {
    plan = planning::planCalibration(problem, job.stop, progress);
  } catch (const InputError& e) {
    throw InputError(root.source().file.string(), e.what());  // the file, for the message
  }
  if (plan.status == planning::PlanStatus::Interrupted) throw partial(plan.stoppedIn, plan.stopReason, plan.failedRank);
  try {
    return writeCalibrationReport(root, job, plan, out, progress);
  } catch (const InterruptedError& e) {
    throw partial("report", e.what());
  }
}

RunResult writeCalibrationReport(const ConfigNode& root, const CalibrationJob& job, const planning::CalibrationPlan& plan,
                                 OutputFolder& out, ProgressReporter& progress) {
  const planning::CalibrationProblem& problem = job.problem;
  const Scene& scene = *problem.scene;
  const ObservationSpace& os = problem.space;
  const auto& positions = plan.positions;
  const auto& matrix = plan.matrix;
  const auto& stations = plan.cover.stations;
  const auto t3 = Clock::now();

  nlohmann::json osReport = {{"kind", os.kindName()}};
  if (os.kind == ObservationSpace::Kind::Sphere) osReport["sphere"] = {{"center", toJson(os.center)}, {"radius", os.radius}};
  if (os.kind == ObservationSpace::Kind::Box) osReport["box"] = {{"min", toJson(os.box.min())}, {"max", toJson(os.box.max())}};
  if (os.kind == ObservationSpace::Kind::Floor) {
    nlohmann::json polygon = nlohmann::json::array();
    for (const auto& c : os.floor) polygon.push_back({c.x(), c.y()});
    osReport["floor"] = {{"polygon", polygon}, {"z", os.floorZ}, {"heights", {os.minHeight, os.maxHeight}}};
  }
  if (const auto& gap = plan.spacing.gap) {
    osReport["delta_min"] = gap->delta;
    osReport["delta_min_at"] = {{"target", problem.targets[gap->target].name}, {"bodies", gap->bodies}, {"kind", gap->kind}};
  }
  if (os.kind != ObservationSpace::Kind::Points) {
    osReport["bound_met"] = plan.spacing.boundMet;
    if (!plan.spacing.boundMet) osReport["bound"] = plan.spacing.bound;
  }
  nlohmann::json roundReports = nlohmann::json::array();
  for (const auto& r : plan.rounds)
    roundReports.push_back({{"spacing", r.spacing}, {"new_positions", r.newPositions}, {"positions", r.positions},
                            {"targets_seen", r.targetsSeen}});
  osReport["spacing"] = plan.spacing.spacing > 0 ? nlohmann::json(plan.spacing.spacing) : nlohmann::json(nullptr);
  osReport["spacing_reason"] = plan.spacing.reason;
  osReport["resample"] = problem.discretization.resample;
  osReport["rounds"] = roundReports;
  osReport["positions"] = positions.size();
  osReport["removed_inside"] = plan.removedInside;
  osReport["removed_by_tracker_body"] = plan.removedByBody;

  // Unseen targets, and why.
  nlohmann::json unseen = nlohmann::json::array();
  for (const auto& u : plan.unseen) {
    nlohmann::json by = nlohmann::json::array();
    for (const auto& [name, count] : u.blockedBy) by.push_back({{"body", name}, {"sight_lines", count}});
    unseen.push_back({{"name", problem.targets[u.target].name},
                      {"reason", u.reason},
                      {"admissible_positions", u.admissiblePositions},
                      {"sight_lines_examined", u.sightLinesExamined},
                      {"blocked_by", by}});
  }

  // Visibility codes (the paper's VC_i, one per OP) grouped, with their index (targets seen).
  std::map<std::string, std::pair<std::size_t, std::size_t>> groups;  // code -> (count, first OP)
  nlohmann::json rows = nlohmann::json::array(), index = nlohmann::json::array(), referenceRows = nlohmann::json::array();
  for (const auto& row : plan.referenceMatrix.rows) referenceRows.push_back(code(row));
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

  if (job.images) {
    progress.message("drawing pictures");
    drawTopView(out.file("top.png"), scene, problem.targets, positions, stations, plan.cover.assignment,
                problem.registration.references, plan.cover.links, problem.instrument.bodyRadius);
    VisibilityProblem vis = planning::visibilityProblem(problem);
    vis.positions = positions;
    for (std::size_t j = 0; j < problem.targets.size(); ++j)
      drawTargetMap(out.file("targets/" + fileStem(problem.targets[j].name) + ".png"), vis, os, j, matrix, stations);
  }

  nlohmann::json targets = nlohmann::json::array();
  for (std::size_t j = 0; j < problem.targets.size(); ++j) {
    const auto& t = problem.targets[j];
    std::size_t from = 0;
    for (const auto& row : matrix.rows) from += row.test(j);
    const int s = plan.cover.stationOf[j];
    auto number = [](const std::vector<double>& v, std::size_t k) {
      return k < v.size() && std::isfinite(v[k]) ? nlohmann::json(v[k]) : nlohmann::json(nullptr);
    };
    targets.push_back({{"name", t.name},
                       {"point", toJson(t.point)},
                       {"normal", t.normal.squaredNorm() > 0 ? toJson(t.normal) : nlohmann::json(nullptr)},
                       {"acceptance_deg", t.acceptanceDeg},
                       {"body", t.body.empty() ? nlohmann::json(nullptr) : nlohmann::json(t.body)},
                       {"seen_from", from},
                       // The station (its number in `stations`, from 0) and its observation position.
                       {"station", s >= 0 ? nlohmann::json(s) : nlohmann::json(nullptr)},
                       {"position", s >= 0 ? nlohmann::json(stations[static_cast<std::size_t>(s)]) : nlohmann::json(nullptr)},
                       {"inside", plan.insideOf[j].empty() ? nlohmann::json(nullptr) : nlohmann::json(plan.insideOf[j])},
                       // Expanded (k = 2) 3-D uncertainty, in the config's units: from its station; in the network.
                       {"uncertainty", number(plan.uncertainty.targets, j)},
                       {"network_uncertainty", number(plan.uncertainty.network, j)}});
  }
  const planning::UncertaintyLevel& level = plan.uncertainty;
  const planning::UncertaintyOptions& uo = problem.uncertainty;
  nlohmann::json uncertainty = {
      {"model",
       {{"range_um", job.errorModelGiven[0]},
        {"range_um_per_m", job.errorModelGiven[1]},
        {"angle_urad", job.errorModelGiven[2]},
        {"incidence_penalty", uo.model.incidencePenalty}}},
      {"coverage_factor", 2},
      {"worst", level.worstTarget >= 0 ? nlohmann::json(level.worst) : nlohmann::json(nullptr)},
      {"worst_target", level.worstTarget >= 0 ? nlohmann::json(problem.targets[static_cast<std::size_t>(level.worstTarget)].name)
                                              : nlohmann::json(nullptr)},
      {"network_worst", level.network.empty() ? nlohmann::json(nullptr) : nlohmann::json(level.networkWorst)},
      {"samples", level.network.empty() ? 0 : uo.samples},
      {"seed", uo.seed},
      {"minimized", level.minimized},
      {"proven", level.minimized ? nlohmann::json(level.proven) : nlohmann::json(nullptr)},
      {"solves", level.solves},
      {"note", level.note}};
  nlohmann::json ops = nlohmann::json::array();
  for (const auto& p : positions) ops.push_back(toJson(p));
  nlohmann::json stationReports = nlohmann::json::array();
  for (std::size_t s = 0; s < stations.size(); ++s) {
    nlohmann::json names = nlohmann::json::array(), sees = nlohmann::json::array();
    for (auto j : plan.cover.assignment[s]) names.push_back(problem.targets[j].name);
    for (std::size_t j = 0; j < problem.targets.size(); ++j)
      if (matrix.rows[stations[s]].test(j)) sees.push_back(problem.targets[j].name);
    nlohmann::json station = {{"position", stations[s]}, {"point", toJson(positions[stations[s]])}, {"targets", names}, {"sees", sees}};
    if (!plan.references.empty()) {
      nlohmann::json refs = nlohmann::json::array();
      for (std::size_t k = 0; k < plan.references.size(); ++k)
        if (plan.referenceMatrix.rows[stations[s]].test(k)) refs.push_back(plan.references[k].name);
      station["references"] = refs;
    }
    stationReports.push_back(station);
  }
  // The network: how stations are tied into one frame, and each link with its shared points.
  const planning::Registration& reg = problem.registration;
  nlohmann::json registration = {{"required", reg.required()}, {"redundancy", reg.redundancy}};
  if (reg.required()) {
    nlohmann::json links = nlohmann::json::array(), refs = nlohmann::json::array();
    for (const auto& l : plan.cover.links) {
      nlohmann::json shared = nlohmann::json::array();
      for (auto k : l.shared) shared.push_back(plan.references[k].name);
      links.push_back({{"stations", {l.a, l.b}}, {"shared", shared}});
    }
    for (const auto& r : reg.references)
      refs.push_back({{"name", r.name}, {"point", toJson(r.point)},
                      {"normal", r.normal.squaredNorm() > 0 ? toJson(r.normal) : nlohmann::json(nullptr)},
                      {"acceptance_deg", r.acceptanceDeg}});
    registration.update({{"shared_points", reg.sharedPoints},
                         {"targets_as_references", reg.targetsAsReferences},
                         {"min_offset", plan.cover.minOffset},
                         {"references", refs},
                         {"connected", plan.cover.connected},
                         {"links", links},
                         {"rounds", plan.cover.rounds},
                         {"cuts", plan.cover.cuts}});
  }
  const double visSeconds = plan.timings.visibility;
  const auto t4 = Clock::now();
  nlohmann::json report = reportHeader("vantage.calibration/1", root, "calibration");
  report.update(nlohmann::json{
      {"units", job.units},
      {"plugins",
       {{"visibility", pluginJson(*problem.backend)},
        {"station_cover", pluginJson(*problem.solver)},
        {"loader", {{"name", job.scene.loaderName}, {"version", job.scene.loaderVersion}}}}},
      {"scene", {{"bodies", job.scene.bodyReports}, {"triangles", scene.triangleCount()}}},
      {"instrument",
       {{"min_range", problem.instrument.minRange},
        {"max_range", std::isfinite(problem.instrument.maxRange) ? nlohmann::json(problem.instrument.maxRange) : nlohmann::json(".inf")},
        {"clearance", plan.clearance},
        {"elevation_deg", {problem.instrument.minElevationDeg, problem.instrument.maxElevationDeg}},
        {"body_radius", problem.instrument.bodyRadius},
        {"floor_z", plan.floorZ}}},
      {"observation_space", osReport},
      {"observation_positions", ops},
      {"targets", targets},
      {"visibility",
       {{"backend", problem.backend->pluginName()},
        {"rows", rows},
        {"index", index},
        {"codes", table},
        {"reference_rows", referenceRows},
        {"segments_tested", matrix.segmentsTested},
        {"segments_per_second", visSeconds > 0 ? static_cast<double>(matrix.segmentsTested) / visSeconds : 0.0}}},
      {"cover",
       {{"solver", plan.cover.solver},
        {"stations", stations},
        {"size", stations.size()},
        {"lower_bound", plan.cover.lowerBound},
        {"optimal", plan.cover.optimal()},
        {"status", toString(plan.cover.status)},
        {"note", plan.cover.note},
        {"candidates", plan.cover.candidates},
        {"registration", registration}}},
      {"stations", stationReports},
      {"uncertainty", uncertainty},
      {"unseen", unseen},
      {"warnings", plan.warnings},
      {"timings_s",
       {{"load", seconds(job.started, job.read)},
        {"discretize_and_visibility", visSeconds},
        {"cover", plan.timings.cover},
        {"uncertainty", plan.timings.uncertainty},
        {"report", plan.timings.unseen + seconds(t3, t4)},
        {"total", seconds(job.started, Clock::now())}}},
      {"memory", job.memory.report()}});
  // The ranks of a distributed run, each one's busy time and chunks (docs/report.md).
  if (const auto mpi = clusterReport(problem.cluster.get()); !mpi.is_null()) report["mpi"] = mpi;
  report["exports"] = runExporters(job.exporters, report, out, progress);
  const fs::path file = out.file("report.json");
  out.file("report.html");
  report["files"] = out.files();
  writeJson(file, report);
  writeHtmlReport(job.outDir, report, viewerWanted(root) ? nlohmann::json{{"bodies", viewerBodies(scene)}} : nlohmann::json(nullptr));
  out.removeEarlierLeft();
  RunResult rr;
  rr.report = file;
  rr.summary = {{"task", "calibration"},
                {"targets", problem.targets.size()},
                {"seen", plan.seen.count()},
                {"positions", positions.size()},
                {"stations", stations.size()},
                {"optimal", plan.cover.optimal()},
                {"seconds", seconds(job.started, Clock::now())}};
  return rr;
}

}  // namespace vantage::app

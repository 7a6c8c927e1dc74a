// The inspection job (task: inspection) of the command-line tool: the config read into a
// planning::InspectionProblem, planned by the planning library (vantage/planning/Inspection.h),
// and the plan written as report.json, pictures and report.html.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "Job.h"
#include "Viewer.h"
#include "Limits.h"
#include "vantage/Cone.h"
#include "vantage/Probe.h"
#include "vantage/planning/Inspection.h"

namespace fs = std::filesystem;

namespace vantage::app {
namespace {

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

nlohmann::json pointsJson(const std::vector<Vec3>& points) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : points) out.push_back(toJson(p));
  return out;
}

nlohmann::json namesJson(const std::vector<Feature>& features, const std::vector<std::size_t>& which) {
  nlohmann::json out = nlohmann::json::array();
  for (auto f : which) out.push_back(features[f].name);
  return out;
}

nlohmann::json headAngles(const ProbeState& st) {
  return st.indexed ? nlohmann::json::array({st.headA, st.headB}) : nlohmann::json(nullptr);
}

/// `candidates`: {resolution: N} or {directions: [[x, y, z], ...]}.
planning::CandidateOptions readCandidates(const ConfigNode& root) {
  planning::CandidateOptions out;
  ConfigNode node = root["candidates"];
  if (!node.defined()) return out;
  if (!node.isMap()) node.fail("expected a map: {resolution: N} or {directions: [[x, y, z], ...]}");
  if (node["directions"].defined()) {
    node.allowOnly({"directions"});
    out.directions = node["directions"].asVec3List();
    if (out.directions.empty()) node["directions"].fail("at least one direction is needed");
    for (std::size_t i = 0; i < out.directions.size(); ++i)
      if (out.directions[i].norm() < 1e-12) node["directions"].at(i).fail("a direction may not be the zero vector");
  } else {
    node.allowOnly({"resolution"});
    out.resolution = static_cast<int>(node.require("resolution").asInt(1, 1024));
  }
  return out;
}

}  // namespace

planning::SetupOptions readSetups(const ConfigNode& root, double unitMm) {
  planning::SetupOptions out;
  out.margin /= unitMm;  // the default, 1 mm, in the config's units (the scene's)
  ConfigNode node = root["setups"];
  if (!node.defined()) {
    if (root["candidates"].defined()) out.from = planning::SetupSource::Any;
    out.fallBackToAny = true;  // not asked for: a scene without resting poses plans any direction
    return out;
  }
  if (!node.isMap()) node.fail("expected a map: {from: stable | axes | list | any, ...}");
  node.allowOnly({"from", "directions", "margin", "max_probe_angle_deg"});
  const std::string from = node["from"].defined() ? node["from"].asChoice({"stable", "axes", "list", "any"}) : "stable";
  out.from = from == "axes" ? planning::SetupSource::Axes
             : from == "list" ? planning::SetupSource::List
             : from == "any"  ? planning::SetupSource::Any
                              : planning::SetupSource::Stable;
  if (out.from == planning::SetupSource::List) {
    out.directions = node.require("directions").asVec3List();
    if (out.directions.empty()) node["directions"].fail("at least one direction is needed");
    for (std::size_t i = 0; i < out.directions.size(); ++i)
      if (out.directions[i].norm() < 1e-12) node["directions"].at(i).fail("a direction may not be the zero vector");
  } else if (node["directions"].defined()) {
    node["directions"].fail("directions are for from: list (from is " + from + ")");
  }
  if (node["margin"].defined()) {
    if (out.from != planning::SetupSource::Stable) node["margin"].fail("margin is for from: stable (from is " + from + ")");
    out.margin = node["margin"].asDouble(0.0, 1e9);
  }
  if (node["max_probe_angle_deg"].defined()) out.maxProbeAngleDeg = node["max_probe_angle_deg"].asDouble(1e-6, 180.0);
  if (out.from != planning::SetupSource::Any && root["candidates"].defined())
    root["candidates"].fail("candidates apply to setups: {from: any}, and setups.from is " + from +
                            " (give the directions as setups: {from: list, directions: [...]})");
  return out;
}

planning::MachineModel readMachine(const ConfigNode& root, double unitMm) {
  planning::MachineModel out;
  // The defaults (docs/config.md, `machine`) are in millimetres: in the config's units (the scene's).
  out.clearance /= unitMm;
  out.approachDistance /= unitMm;
  out.moveSpeed /= unitMm;
  out.acceleration /= unitMm;
  out.probingSpeed /= unitMm;
  out.volume /= unitMm;
  ConfigNode node = root["machine"];
  if (!node.defined()) return out;
  if (!node.isMap()) node.fail("expected a map: {table: true, clearance: 10, approach_distance: 5, move_speed: 200, ...}");
  node.allowOnly({"table", "clearance", "approach_distance", "move_speed", "acceleration", "probing_speed", "index_time",
                  "setup_change_time", "volume"});
  if (node["table"].defined()) out.table = node["table"].asBool();
  if (node["clearance"].defined()) out.clearance = node["clearance"].asDouble(0.0, 1e9);
  if (node["approach_distance"].defined()) out.approachDistance = node["approach_distance"].asDouble(1e-9, 1e9);
  if (node["move_speed"].defined()) out.moveSpeed = node["move_speed"].asDouble(1e-9, 1e9);
  if (node["acceleration"].defined()) out.acceleration = node["acceleration"].asDouble(1e-9, 1e12);
  if (node["probing_speed"].defined()) out.probingSpeed = node["probing_speed"].asDouble(1e-9, 1e9);
  if (node["index_time"].defined()) out.indexTime = node["index_time"].asDouble(0.0, 1e6);
  if (node["setup_change_time"].defined()) out.setupChangeTime = node["setup_change_time"].asDouble(0.0, 1e7);
  if (node["volume"].defined()) {
    out.volume = node["volume"].asVec3();
    if (!(out.volume.minCoeff() > 0)) node["volume"].fail("expected the X, Y and Z travel, three positive lengths: [1200, 1500, 1000]");
  }
  return out;
}

planning::SequenceOptions readSequence(const ConfigNode& root) {
  planning::SequenceOptions out;
  ConfigNode node = root["sequence"];
  if (!node.defined()) return out;
  if (!node.isMap())
    node.fail("expected a map: {method: optimised, exact_up_to: 12, direct_moves: true, all_pairs_up_to: 400, neighbours: 16, "
              "planned_transits: true}");
  node.allowOnly({"method", "exact_up_to", "direct_moves", "all_pairs_up_to", "neighbours", "planned_transits"});
  if (node["method"].defined()) {
    const std::string m = node["method"].asString();
    if (m == "optimised") out.method = planning::SequenceMethod::Optimised;
    else if (m == "nearest_neighbour") out.method = planning::SequenceMethod::NearestNeighbour;
    else if (m == "feature_order") out.method = planning::SequenceMethod::FeatureOrder;
    else node["method"].fail("unknown sequence method '" + m + "' (expected optimised, nearest_neighbour or feature_order)");
  }
  if (node["exact_up_to"].defined()) out.exactUpTo = static_cast<std::size_t>(node["exact_up_to"].asInt(0, 16));
  if (node["direct_moves"].defined()) out.directMoves = node["direct_moves"].asBool();
  if (node["planned_transits"].defined()) out.plannedTransits = node["planned_transits"].asBool();
  if (node["all_pairs_up_to"].defined()) out.allPairsUpTo = static_cast<std::size_t>(node["all_pairs_up_to"].asInt(0, 100000));
  if (node["neighbours"].defined()) out.neighbours = static_cast<std::size_t>(node["neighbours"].asInt(0, 1000));
  return out;
}

namespace {

nlohmann::json approachJson(const planning::ApproachOutcome& a) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& r : a.points)
    points.push_back({{"status", toString(r.status)}, {"planner", r.planner}, {"length", r.length},
                      {"path", pointsJson(r.path)}, {"retract", pointsJson(r.retract)}, {"reason", r.reason}});
  const bool any = !a.points.empty();
  return {{"status", a.status},
          {"planner", a.planner},
          {"length", a.length},
          {"path", any ? pointsJson(a.points.front().path) : nlohmann::json::array()},
          {"retract", any ? pointsJson(a.points.front().retract) : nlohmann::json::array()},
          {"points", points},
          {"reason", a.reason},
          {"verifier", a.verifier}};
}

nlohmann::json rejectionsJson(const std::vector<Feature>& features, const std::vector<planning::ApproachRejection>& list) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& r : list) {
    nlohmann::json j = {{"feature", features[r.feature].name}, {"setup_direction", toJson(r.setupDirection)}};
    if (r.tipDirection) j["tip_direction"] = toJson(*r.tipDirection);
    j["reason"] = r.reason;
    out.push_back(std::move(j));
  }
  return out;
}

/// The (feature, state) pairs a probing move refused: how many per feature, and the first few of
/// each feature's (a bent plan sweeps every orientation of a failing feature: thousands).
nlohmann::json probingRejectionsJson(const std::vector<Feature>& features, const planning::SetupPlan& plan) {
  constexpr std::size_t kListed = 3;
  std::map<std::size_t, std::size_t> count;
  std::vector<planning::ApproachRejection> listed;
  for (const auto& r : plan.movesRejections)
    if (++count[r.feature] <= kListed) listed.push_back(r);
  nlohmann::json byFeature = nlohmann::json::array();
  for (const auto& [f, n] : count) byFeature.push_back({{"feature", features[f].name}, {"rejected", n}});
  return {{"rejected", plan.movesRejected}, {"by_feature", byFeature}, {"listed_per_feature", kListed},
          {"rejections", rejectionsJson(features, listed)}};
}

nlohmann::json candidatesJson(const planning::CandidateSummary& c) {
  nlohmann::json j = {{"kind", c.kind}, {"directions", c.directions}};
  auto put = [&j](const char* key, const auto& v) {
    if (v) j[key] = *v;
  };
  put("resolution", c.resolution);
  put("axes", c.axes);
  put("from_cones", c.fromCones);
  put("distinct", c.distinct);
  put("non_dominated", c.nonDominated);
  put("in_some_d2", c.inSomeD2);
  put("tip_samples", c.tipSamples);
  put("setup_state_pairs", c.setupStatePairs);
  put("non_dominated_pairs", c.nonDominatedPairs);
  return j;
}

/// Where the setup directions came from, with the resting poses considered (from: stable).
nlohmann::json setupsFromJson(const planning::SetupOptions& options, const planning::SetupPlan& plan) {
  nlohmann::json j = {{"from", toString(plan.from)}, {"max_probe_angle_deg", options.maxProbeAngleDeg}};
  if (plan.from != planning::SetupSource::Stable) return j;
  j["margin"] = options.margin;
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& p : plan.poses) {
    nlohmann::json support = nlohmann::json::array();
    for (const auto& c : p.support) support.push_back(toJson(c));
    poses.push_back({{"up", toJson(p.up)}, {"area", p.area}, {"com_margin", p.comMargin}, {"stable", p.stable}, {"support", support}});
  }
  j["poses"] = poses;
  return j;
}

nlohmann::json coverJson(const std::vector<Feature>& features, const planning::SetupPlan& plan) {
  const planning::CoverSummary& c = plan.cover;
  nlohmann::json j = {{"solver", c.solver}, {"size", c.size},          {"cost", c.cost},
                      {"lower_bound", c.lowerBound}, {"optimal", c.optimal}, {"status", toString(c.status)},
                      {"note", c.note}};
  nlohmann::json levels = nlohmann::json::array();
  for (const auto& l : c.levels) levels.push_back({{"level", l.name}, {"value", l.value}, {"proven", l.proven}});
  j["levels"] = levels;
  j["objective"] = c.objective;
  j["clearance_deg"] = c.clearanceDeg;
  if (!c.bent) return j;
  j["orientations"] = c.orientations;
  j["setup_lower_bound"] = c.setupLowerBound;
  j["tilt_deg"] = c.tiltDeg;
  j["rounds"] = c.rounds;
  j["rejected_states"] = c.rejectedStates;
  j["approach_rejected"] = plan.approachRejected;
  j["approach_rejections"] = rejectionsJson(features, plan.approachRejections);
  nlohmann::json rejections = nlohmann::json::array();
  for (const auto& r : c.collisions) rejections.push_back({{"feature", features[r.feature].name}, {"body", r.body}});
  j["rejections"] = rejections;
  return j;
}

nlohmann::json pipJson(const std::vector<Feature>& features, const std::vector<FeatureAccessibility>& cones, const planning::Pip& p,
                       const std::map<std::size_t, planning::Margin>& margins) {
  nlohmann::json j = {{"feature", features[p.feature].name},
                      {"setup", p.setup + 1},
                      {"setup_direction", toJson(p.setupDirection)},
                      {"head_angles", headAngles(p.state)},
                      {"tip_direction", toJson(p.state.tipDirection)},
                      {"tip_length", p.tipLength ? nlohmann::json(*p.tipLength) : nlohmann::json(nullptr)},
                      {"points", pointsJson(cones[p.feature].points)}};
  if (p.bent) {
    j["verified"] = true;
    j["d1_prime_solid_angle_sr"] = p.tipConeSolidAngle ? nlohmann::json(*p.tipConeSolidAngle) : nlohmann::json(nullptr);
  }
  if (p.approach) j["approach"] = approachJson(*p.approach);
  // The tip direction's clearance, the objective's last level (docs/planning.md, "Clearance").
  j["clearance_deg"] = p.clearanceDeg ? nlohmann::json(*p.clearanceDeg) : nlohmann::json(nullptr);
  // A straight probe's margins in its setup: how far the setup may tilt with the probe still
  // free at every point by the exact test (rings of directions), and its smallest gap to the obstacles.
  if (auto m = margins.find(p.feature); m != margins.end() && !p.bent) {
    j["clearance_mm"] = m->second.clearanceMm;
    j["margin_deg"] = m->second.angleRad ? nlohmann::json(*m->second.angleRad * 180 / M_PI) : nlohmann::json(nullptr);
  }
  if (!p.probing.empty()) {
    j["probing_angle_deg"] = p.probeAngleDeg;
    nlohmann::json moves = nlohmann::json::array();
    for (const auto& m : p.probing)
      moves.push_back({{"surface", toJson(m.surface)},
                       {"normal", m.normal ? toJson(*m.normal) : nlohmann::json(nullptr)},
                       {"tip", toJson(m.tip)},
                       {"approach", toJson(m.approach)},
                       {"exit", pointsJson(m.exit)},
                       {"clear", toJson(m.clear)},
                       {"approach_distance", m.approachDistance},
                       {"angle_deg", m.angleDeg},
                       {"verified", m.verified},
                       {"collision", m.collision}});
    j["probing"] = moves;
  }
  return j;
}

/// A face's plane or cylinder (docs/report.md, `features[].geometry`).
nlohmann::json geometryJson(const planning::FaceGeometry& g) {
  nlohmann::json j = {{"type", planning::toString(g.kind)}, {"point", toJson(g.point)}, {"deviation", g.deviation}, {"from_file", g.fromFile}};
  if (g.kind == planning::SurfaceKind::Plane) {
    j["normal"] = toJson(g.direction);
  } else {
    j["axis"] = toJson(g.direction);
    j["radius"] = g.radius;
    j["length"] = g.length;
    j["arc_deg"] = g.arcDeg;
    j["inner"] = g.inner;
  }
  return j;
}

nlohmann::json setupJson(const std::vector<Feature>& features, const planning::Setup& s, std::size_t index, bool bent,
                         const planning::SetupAlignment* alignment) {
  nlohmann::json j = {{"number", index + 1}, {"direction", toJson(s.direction)}, {"features", namesJson(features, s.features)},
                      {"covers", namesJson(features, s.covers)}};
  if (alignment) j["alignment"] = alignmentJson(features, *alignment);
  if (!bent) return j;
  nlohmann::json states = nlohmann::json::array();
  for (const auto& o : s.orientations)
    states.push_back({{"head_angles", headAngles(o.state)}, {"tip_direction", toJson(o.state.tipDirection)},
                      {"features", namesJson(features, o.features)}});
  j["orientations"] = states;
  return j;
}

/// The measurement sequence (docs/report.md, `sequence`): per setup its points in order and
/// every move with its waypoints and seconds.
nlohmann::json sequenceJson(const std::vector<Feature>& features, const planning::SetupPlan& plan, const planning::Sequence& seq) {
  nlohmann::json setups = nlohmann::json::array();
  for (const auto& s : seq.setups) {
    nlohmann::json moves = nlohmann::json::array();
    for (const auto& m : s.moves) {
      nlohmann::json j = {{"kind", planning::toString(m.kind)}, {"waypoints", pointsJson(m.waypoints)}, {"seconds", m.seconds}};
      if (m.pip) {
        j["pip"] = *m.pip + 1;
        j["feature"] = features[plan.pips[*m.pip].feature].name;
      }
      if (m.point) j["point"] = *m.point;
      if (m.kind == planning::MoveKind::Index) j["head_angles"] = headAngles(plan.pips[*m.pip].state);
      if (m.kind == planning::MoveKind::Transit) j["planner"] = m.planner;
      if (!m.verified) {
        j["verified"] = false;
        j["collision"] = m.collision;
      }
      moves.push_back(std::move(j));
    }
    nlohmann::json order = nlohmann::json::array();
    for (const auto& [pip, point] : s.order) order.push_back({{"pip", pip + 1}, {"feature", features[plan.pips[pip].feature].name}, {"point", point}});
    setups.push_back({{"setup", s.setup + 1},
                      {"points", s.order.size()},
                      {"seconds", s.seconds},
                      {"lower_bound_s", s.lowerBound},
                      {"gap", s.seconds > 0 ? std::max(0.0, (s.seconds - s.lowerBound) / s.seconds) : 0.0},
                      {"optimal", s.optimal},
                      {"solver", s.solver},
                      {"index_changes", s.indexChanges},
                      {"transits", s.transits},
                      {"order", order},
                      {"moves", moves}});
  }
  return {{"method", planning::toString(seq.method)},
          {"setups", setups},
          {"lower_bound_s", seq.lowerBound},
          {"gap", seq.cycle.total > 0 ? std::max(0.0, (seq.cycle.total - seq.lowerBound) / seq.cycle.total) : 0.0},
          {"optimal", seq.optimal}};
}

nlohmann::json cycleJson(const planning::CycleTime& c) {
  return {{"total", c.total}, {"setup_changes", c.setupChanges}, {"index_changes", c.indexChanges}, {"moves", c.moves}, {"probing", c.probing}};
}

/// A feature's cones as the report holds them.
nlohmann::json coneFields(const Feature& fe, const FeatureAccessibility& res) {
  nlohmann::json j = {{"name", fe.name},
                      {"points", pointsJson(res.points)},
                      {"gac", res.gac->serialize()},
                      {"wgac", res.wgac->serialize()},
                      {"solid_angle_sr", res.gac->solidAngle()},
                      {"wgac_solid_angle_sr", res.wgac->solidAngle()},
                      {"accessible", !res.gac->isEmpty()}};
  return j;
}

}  // namespace

nlohmann::json alignmentJson(const std::vector<Feature>& features, const planning::SetupAlignment& a) {
  if (a.datums.empty()) return {{"kind", "operator"}, {"reason", a.reason}};
  nlohmann::json datums = nlohmann::json::array();
  for (const auto& d : a.datums)
    datums.push_back({{"label", d.label},
                      {"feature", features[d.feature].name},
                      {"pip", d.pip + 1},
                      {"points", {d.points[0], d.points[1], d.points[2]}},
                      {"axis", std::string(1, static_cast<char>('x' + d.axis))},
                      {"sense", d.sense},
                      {"offset", d.offset}});
  return {{"kind", "datums"}, {"datums", datums}};
}

InspectionJob readInspection(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  InspectionJob job;
  // Loading and sampling count towards the time limit.
  openJob(root, {"features", "probe", "accessibility", "cone", "setup_cover", "candidates", "blockers", "bench", "approach",
                 "setups", "machine", "sequence"},
          options, job);
  const double unitMm = job.unitMm;

  // Plugins first: a typo in a plugin name fails before any mesh is read.
  const PluginChoice probeChoice = parsePluginChoice(root["probe"], "probe", host, "straight");
  const PluginChoice accChoice = parsePluginChoice(root.require("accessibility"), "accessibility", host);
  const PluginChoice coneChoice = parsePluginChoice(root["cone"], "cone", host, "cubemap");
  const PluginChoice coverChoice = parsePluginChoice(root["setup_cover"], "set-cover", host, "exact");

  planning::InspectionProblem& problem = job.problem;
  problem.findBlockers = root["blockers"].defined() ? root["blockers"].asBool() : true;
  const auto scene = loadJobScene(root, host, progress, job);
  problem.scene = scene;
  // A feature whose face cannot be sampled is left out, named with its reason; the rest is planned.
  problem.features = loadFeatures(root, *scene, job.stop, progress, &job.leftOut);
  for (const auto& l : job.leftOut)
    progress.message("feature '" + l.name + "' (" + root.source().file.filename().string() + ":" + std::to_string(l.line) +
                     ") is left out: " + l.reason);
  problem.candidates = readCandidates(root);
  problem.setups = readSetups(root, unitMm);
  problem.machine = readMachine(root, unitMm);
  problem.sequence = readSequence(root);
  // Instantiating plugins validates cross-parameter constraints (e.g. far > near). The planning
  // library puts the plugins behind their guards itself.
  problem.probe = createChosen<ProbeModel, false>(host, probeChoice, root["probe"]);
  problem.backend = createChosen<AccessibilityBackend, false>(host, accChoice, root["accessibility"]);
  problem.cones = createChosen<ConeRepresentation, false>(host, coneChoice, root["cone"]);
  problem.solver = createChosen<SetCoverSolver, false>(host, coverChoice, root["setup_cover"]);
  if (root["approach"].defined()) {
    const PluginChoice approachChoice = parsePluginChoice(root["approach"], "approach", host);
    problem.approach = createChosen<ApproachVerifier, false>(host, approachChoice, root["approach"]);
  }
  problem.approachObserver = options.approachObserver;
  problem.cluster = options.cluster;
  problem.limits = job.limits;
  // What run would refuse, validate refuses, at the line of the section to change.
  try {
    planning::checkProblem(problem, [&host](bool truncated, bool dilated) {
      // The backends that declare what the probe needs (a backend that cannot start here offers
      // nothing); one that declares it under some of its policies only is named with them.
      std::vector<std::string> able;
      for (const auto& name : host.available("accessibility")) {
        try {
          const ParamValues defaults = ParamValues::defaults(host.factory("accessibility", name).parameters);
          auto capsWith = [&](const std::string* policy) {
            ParamValues values = defaults;
            if (policy) values.set("policy", *policy);
            return host.create<AccessibilityBackend>("accessibility", name, values)->capabilities();
          };
          auto fits = [&](const AccessibilityCapabilities& c) { return (!truncated || c.truncated) && (!dilated || c.dilated); };
          const auto c = capsWith(nullptr);
          if (fits(c)) {
            able.push_back(name);
            continue;
          }
          if (!defaults.has("policy")) continue;
          std::string with;
          for (SamplingPolicy policy : c.policies) {
            const std::string n = toString(policy);
            if (fits(capsWith(&n))) with += (with.empty() ? "" : " or ") + n;
          }
          if (!with.empty()) able.push_back(name + " (policy " + with + ")");
        } catch (const std::exception&) {
        }
      }
      return able;
    });
  } catch (const planning::ProblemError& e) {
    root[e.part()].fail(e.what());
  }
  job.warnings = planning::inputWarnings(problem, job.units);
  for (const auto& w : job.warnings) progress.message(w);
  closeJob(root, host, "vantage.inspection/1", planning::inspectionMemory(problem), job);
  return job;
}

RunResult runInspection(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  InspectionJob job = readInspection(root, host, progress, options);
  if (options.cluster && options.cluster->rank() != 0 && !options.validateOnly) {
    // Another rank of a distributed run: only its time limit and the interrupt stop it (rank 0
    // counts the job's limit and ends every rank with it).
    options.cluster->serve(planning::inspectionTasks(job.problem, Termination()));
    return {{}, {{"worker", true}}};
  }
  const auto t0 = job.started, t1 = job.read;
  const planning::InspectionProblem& problem = job.problem;
  const auto& scene = problem.scene;
  const std::vector<Feature>& features = problem.features;
  const std::vector<LeftOut>& leftOut = job.leftOut;
  const fs::path& outDir = job.outDir;
  const bool images = job.images;
  const std::string& units = job.units;
  const MemoryEstimate& memory = job.memory;
  const SceneSetup& setup = job.scene;
  std::vector<std::string> warnings = job.warnings;
  const auto& exporters = job.exporters;
  const Termination& stop = job.stop;
  nlohmann::json leftOutReport = nlohmann::json::array();
  for (const auto& l : leftOut) leftOutReport.push_back({{"name", l.name}, {"reason", l.reason}, {"line", l.line}});
  if (options.validateOnly) {
    checkOutputFolder(outDir);
    std::size_t points = 0;
    for (const auto& f : features) points += f.points.size();
    return {{}, {{"features", features.size()}, {"points", points}, {"bodies", scene->bodies.size()}, {"left_out", leftOut.size()}}};
  }
  // The folder is taken (and checked, and locked) before the work, not after it.
  OutputFolder out(outDir);
  const nlohmann::json sceneReport = {{"bodies", setup.bodyReports}, {"triangles", scene->triangleCount()}};

  const planning::InspectionPlan result = planning::planInspection(problem, stop, progress);
  const auto& cones = result.cones;
  if (result.status == planning::PlanStatus::Interrupted) {
    // A job stopped by Ctrl-C or its time limit keeps the cones it finished: they are written to
    // a partial report before it exits.
    nlohmann::json done = nlohmann::json::array(), pending = nlohmann::json::array();
    for (std::size_t f = 0; f < features.size(); ++f) {
      if (f >= cones.size()) {
        pending.push_back(features[f].name);
        continue;
      }
      nlohmann::json j = coneFields(features[f], cones[f]);
      if (features[f].face >= 0) {
        j["body"] = features[f].body;
        j["face"] = features[f].face;
      }
      done.push_back(std::move(j));
    }
    const fs::path file = out.file("report.json");
    const nlohmann::json earlier = out.replacedByPartial();
    nlohmann::json partial = reportHeader("vantage.inspection/1", root, "inspection");
    const bool failed = result.failedRank.has_value();
    partial.update(nlohmann::json{{"status", failed ? "failed" : "interrupted"},
                     {"stopped_in", result.stoppedIn},
                     {"reason", result.stopReason},
                     {"units", units},
                     {"scene", sceneReport},
                     {"features", done},
                     {"pending", pending},
                     {"timings_s", {{"load", seconds(t0, t1)}, {"total", seconds(t0, Clock::now())}}},
                     {"memory", memory.report()},
                     {"earlier_run", earlier},
                     {"files", out.files()}});
    if (failed) partial["failed_rank"] = *result.failedRank;
    if (const auto mpi = clusterReport(problem.cluster.get()); !mpi.is_null()) partial["mpi"] = mpi;
    writeJson(file, partial);
    if (failed)
      throw Error(ErrorKind::Runtime, result.stopReason + "; the " + std::to_string(done.size()) + " of " +
                                          std::to_string(features.size()) + " features finished are in " + file.string());
    throw InterruptedError(result.stopReason + "; the " + std::to_string(done.size()) + " of " +
                           std::to_string(features.size()) + " features finished are in " + file.string());
  }
  const auto t4 = Clock::now();
  const planning::SetupPlan& plan = result.plan;
  const bool bent = problem.probe->bent();
  for (const auto& w : plan.warnings) {
    warnings.push_back(w);
    if (bent) progress.message(w);  // the straight-probe cover said its own as it went
  }
  for (const auto& w : result.sequence.warnings) warnings.push_back(w);  // the planner said them

  // Report.
  nlohmann::json featureReports = nlohmann::json::array();
  nlohmann::json inaccessible = nlohmann::json::array();
  const int rasterN = root["output"].defined() && root["output"]["raster_resolution"].defined()
                          ? static_cast<int>(root["output"]["raster_resolution"].asInt(1, 1024))
                          : 64;
  const int imageN = planning::coneGrid(*problem.backend);
  auto listed = [](const std::vector<std::size_t>& list, std::size_t f) {
    return std::find(list.begin(), list.end(), f) != list.end();
  };
  for (std::size_t f = 0; f < features.size(); ++f) {
    const auto& fe = features[f];
    const auto& res = cones[f];
    nlohmann::json j = coneFields(fe, res);
    // Accessible means measured by the plan; an empty cone is one reason it may not be.
    j["planned"] = plan.assigned[f] >= 0;
    j["accessible"] = plan.assigned[f] >= 0;
    j["gac_empty"] = res.gac->isEmpty();
    j["setup"] = plan.assigned[f] >= 0 ? nlohmann::json(plan.assigned[f] + 1) : nlohmann::json(nullptr);
    if (res.gac->representation() != "cubemap") {
      // Exact cones also as a centre-sampled cube map (docs/design.md §4), for tools that read bits.
      j["gac_cubemap"] = {{"representation", "cubemap"}, {"resolution", rasterN}, {"bits", res.gac->rasterize(rasterN).toBase64()}};
    }
    if (fe.face >= 0) {
      j["body"] = fe.body;
      j["face"] = fe.face;
      if (f < result.geometry.size() && result.geometry[f]) j["geometry"] = geometryJson(*result.geometry[f]);
    }
    if (!res.extra.empty()) j["probe"] = res.extra;
    if (auto b = result.blockers.find(f); b != result.blockers.end()) {
      nlohmann::json list = nlohmann::json::array(), names = nlohmann::json::array();
      for (const auto& x : b->second) {
        list.push_back({{"body", x.body}, {"role", toString(x.role)}, {"blocked_solid_angle_sr", x.blockedSolidAngle},
                        {"alone_leaves_accessible", x.aloneLeavesAccessible}});
        names.push_back(x.body);
      }
      j["blocked_by"] = list;
      std::string reason = res.wgac->isEmpty() ? "no point of the feature is accessible from any direction"
                                                : "each direction is blocked for at least one point of the feature";
      inaccessible.push_back({{"feature", fe.name}, {"blocked_by", names}, {"reason", reason}});
    }
    if (listed(plan.unapproachable, f))
      inaccessible.push_back({{"feature", fe.name},
                              {"blocked_by", nlohmann::json::array()},
                              {"reason", "accessible, but no candidate state gave a verified approach path"},
                              {"approachable", false}});
    else if (listed(plan.unplanned, f))
      inaccessible.push_back({{"feature", fe.name},
                              {"blocked_by", nlohmann::json::array()},
                              {"reason", "D2 is not empty, but no candidate setup and tip orientation passed the ram "
                                         "depth test and the exact collision check"}});
    for (const auto& u : plan.unmeasurable)
      if (u.feature == f)
        inaccessible.push_back({{"feature", fe.name}, {"blocked_by", nlohmann::json::array()}, {"reason", u.reason}, {"unmeasurable", true}});
    // How firmly the setup serves the feature (docs/design.md §2, Discrete cones).
    if (auto m = result.margins.find(f); m != result.margins.end()) {
      j["clearance_mm"] = m->second.clearanceMm;
      if (m->second.angleRad) {
        j["margin_deg"] = *m->second.angleRad * 180 / M_PI;
        j["marginal"] = m->second.marginal;
      }
    }
    if (images) {
      std::vector<Vec3> marks;
      if (plan.assigned[f] >= 0) marks.push_back(plan.setupDirection(f));
      const fs::path png = out.file("cones/" + fileStem(fe.name) + "_gac.png");
      const CubeBitmap bits = res.gac->rasterize(imageN);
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
  nlohmann::json setups = nlohmann::json::array(), pips = nlohmann::json::array();
  for (std::size_t s = 0; s < plan.setups.size(); ++s) setups.push_back(setupJson(features, plan.setups[s], s, bent, s < result.alignments.size() ? &result.alignments[s] : nullptr));
  for (const auto& p : plan.pips) pips.push_back(pipJson(features, cones, p, result.margins));
  nlohmann::json approachReport = nullptr;
  if (result.approach) {
    const planning::ApproachTotals& a = *result.approach;
    approachReport = {{"rejected", plan.approachRejected}, {"calls", a.calls}, {"seconds", a.seconds}};
    if (!bent) {
      approachReport["rounds"] = plan.approachRounds;
      approachReport["rejections"] = rejectionsJson(features, plan.approachRejections);
    }
    // Which bodies the verifier checked, and how: every body must be there.
    nlohmann::json list = nlohmann::json::array();
    for (const auto& o : a.obstacles) list.push_back({{"body", o.body}, {"role", o.role}, {"model", o.model}});
    approachReport["obstacles"] = list;
    approachReport["verifier"] = pluginJson(*problem.approach);
  }
  nlohmann::json planningTimings = nlohmann::json::object();
  for (const auto& [k, v] : plan.timings) planningTimings[k] = v;
  const auto t5 = Clock::now();
  nlohmann::json report = reportHeader("vantage.inspection/1", root, "inspection");
  report.update(nlohmann::json{
      {"units", units},
      {"plugins",
       {{"probe", pluginJson(*problem.probe)},
        {"accessibility", pluginJson(*problem.backend)},
        {"cone", pluginJson(*problem.cones)},
        {"setup_cover", pluginJson(*problem.solver)},
        {"loader", {{"name", setup.loaderName}, {"version", setup.loaderVersion}}}}},
      {"scene", sceneReport},
      {"features", featureReports},
      {"machine",
       {{"table", problem.machine.table},
        {"clearance", problem.machine.clearance},
        {"approach_distance", problem.machine.approachDistance},
        {"move_speed", problem.machine.moveSpeed},
        {"acceleration", problem.machine.acceleration},
        {"probing_speed", problem.machine.probingSpeed},
        {"index_time", problem.machine.indexTime},
        {"setup_change_time", problem.machine.setupChangeTime},
        {"volume", toJson(problem.machine.volume)}}},
      {"setups_from", setupsFromJson(problem.setups, plan)},
      {"candidates", candidatesJson(plan.candidates)},
      {"setups", setups},
      {"pips", pips},
      {"cover", coverJson(features, plan)},
      {"approach", approachReport},
      {"probing", probingRejectionsJson(features, plan)},
      {"sequence", sequenceJson(features, plan, result.sequence)},
      {"cycle_time_s", cycleJson(result.sequence.cycle)},
      {"inaccessible", inaccessible},
      {"left_out", leftOutReport},
      {"warnings", warnings},
      {"timings_s",
       {{"load", seconds(t0, t1)},
        {"accessibility", result.timings.accessibility},
        {"blockers", result.timings.blockers},
        {"cover", result.timings.cover},
        {"planning", planningTimings},
        {"sequence", result.timings.sequence},
        {"approach", result.approach ? result.approach->seconds : 0.0},
        {"report", result.timings.margins + seconds(t4, t5)},
        {"total", seconds(t0, Clock::now())}}},
      {"memory", memory.report()}});
  if (images) {
    // From above one corner and from below the opposite one: every face shows in one of them.
    renderPlanPicture(out.file("plan.png"), *scene, features, plan.assigned, Vec3(1, -1.3, 1));
    renderPlanPicture(out.file("plan_below.png"), *scene, features, plan.assigned, Vec3(-1, 1.3, -1));
    report["pictures"] = {{"plan", "plan.png"}, {"plan_below", "plan_below.png"}};
  }
  // The ranks of a distributed run, each one's busy time and chunks (docs/report.md).
  if (const auto mpi = clusterReport(problem.cluster.get()); !mpi.is_null()) report["mpi"] = mpi;
  report["exports"] = runExporters(exporters, report, out, progress);
  const fs::path file = out.file("report.json");
  out.file("report.html");
  report["files"] = out.files();
  writeJson(file, report);
  nlohmann::json viewer = nullptr;
  if (viewerWanted(root)) {
    // Each PIP's probe assembly, its half-lines cut at twice the scene's size.
    const double reach = 2 * std::max(scene->bounds().sizes().norm(), 1e-9);
    nlohmann::json assemblies = nlohmann::json::array();
    for (const auto& p : plan.pips)
      assemblies.push_back({{"assembly", viewerAssembly(problem.probe->geometry(p.state), p.state.tipDirection, reach)}});
    viewer = {{"bodies", viewerBodies(*scene)}, {"pips", assemblies}};
  }
  writeHtmlReport(outDir, report, viewer);
  out.removeEarlierLeft();
  RunResult rr;
  rr.report = file;
  rr.summary = {{"features", features.size()},
                {"accessible", plan.pips.size()},
                {"unmeasurable", plan.unmeasurable.size()},
                {"setups", plan.cover.size},
                {"optimal", plan.cover.optimal},
                {"lower_bound", bent ? plan.cover.setupLowerBound : plan.cover.lowerBound},
                {"pips", plan.pips.size()},
                {"clearance_deg", plan.cover.clearanceDeg},
                {"clearance_proven", !plan.cover.levels.empty() && plan.cover.levels.back().proven},
                {"cycle_time_s", cycleJson(result.sequence.cycle)},
                {"sequence_gap", result.sequence.cycle.total > 0
                                     ? std::max(0.0, (result.sequence.cycle.total - result.sequence.lowerBound) / result.sequence.cycle.total)
                                     : 0.0},
                {"sequence_optimal", result.sequence.optimal},
                {"left_out", leftOut.size()},
                {"seconds", seconds(t0, Clock::now())}};
  if (bent) {
    rr.summary["orientations"] = plan.cover.orientations;
    rr.summary["tilt_deg"] = plan.cover.tiltDeg;
  }
  else rr.summary["marginal"] = result.marginalCount();
  return rr;
}

}  // namespace vantage::app

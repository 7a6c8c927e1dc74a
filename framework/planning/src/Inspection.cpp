// The inspection planner: the problem's checks and estimates, the cones, the blockers and the
// margins, and planInspection() running every step (vantage/planning/Inspection.h).
#include "vantage/planning/Inspection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <optional>
#include <sstream>
#include <thread>

#include "vantage/Guard.h"
#include "vantage/MeshGeometry.h"
#include "vantage/Parallel.h"
#include "vantage/ProbeCheck.h"
#include "vantage/planning/Steps.h"
#include "vantage/planning/Distribution.h"

namespace vantage::planning {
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

std::string number(double v) {
  std::ostringstream ss;
  ss << v;
  return ss.str();
}

}  // namespace

std::size_t InspectionPlan::accessibleCount() const {
  return static_cast<std::size_t>(
      std::count_if(cones.begin(), cones.end(), [](const FeatureAccessibility& r) { return !r.gac->isEmpty(); }));
}

std::size_t InspectionPlan::marginalCount() const {
  return static_cast<std::size_t>(std::count_if(margins.begin(), margins.end(), [](const auto& m) { return m.second.marginal; }));
}

void checkProblem(const InspectionProblem& problem, const BackendFinder& able) {
  if (!problem.scene) throw ProblemError("scene", "the problem has no scene");
  if (problem.features.empty()) throw ProblemError("features", "the problem has no feature to plan");
  if (!problem.probe) throw ProblemError("probe", "the problem has no probe model");
  if (!problem.backend) throw ProblemError("accessibility", "the problem has no accessibility backend");
  if (!problem.cones) throw ProblemError("cone", "the problem has no cone representation");
  if (!problem.solver) throw ProblemError("setup_cover", "the problem has no set-cover solver");
  for (const auto& f : problem.features) {
    if (f.points.empty()) throw ProblemError("features", "feature '" + f.name + "' has no point");
    if (!f.body.empty() && !problem.scene->find(f.body))
      throw ProblemError("features", "feature '" + f.name + "' names body '" + f.body + "', which the scene does not have");
  }
  if (problem.setups.from != SetupSource::Any && (!problem.candidates.directions.empty() || problem.candidates.resolution > 0))
    throw ProblemError("candidates", std::string("candidates apply to setups from: any, not from: ") + toString(problem.setups.from) +
                                         "; give setups: {from: any} with them, or setups: {from: list, directions: [...]}");
  if (!(problem.setups.maxProbeAngleDeg > 0 && problem.setups.maxProbeAngleDeg <= 180))
    throw ProblemError("setups", "max_probe_angle_deg must lie in (0, 180]");
  if (!(problem.setups.margin >= 0) || !std::isfinite(problem.setups.margin))
    throw ProblemError("setups", "the stability margin must be a finite distance >= 0");
  if (!(problem.machine.clearance >= 0) || !std::isfinite(problem.machine.clearance) ||
      !(problem.machine.approachDistance > 0) || !std::isfinite(problem.machine.approachDistance))
    throw ProblemError("machine", "the clearance must be a finite distance >= 0 and the approach distance one > 0");
  (void)setupDirections(*problem.scene, problem.setups);  // the poses exist, the list is directions
  for (std::size_t i = 0; i < problem.candidates.directions.size(); ++i) {
    const Vec3& d = problem.candidates.directions[i];
    if (!d.allFinite() || d.norm() < 1e-12)
      throw ProblemError("candidates", "candidate direction " + std::to_string(i) + " is not a direction (zero or not finite)");
  }
  if (problem.candidates.resolution < 0 || problem.candidates.resolution > 1024 ||
      (problem.probe->bent() && problem.candidates.resolution > 256))
    throw ProblemError("candidates", "the candidates' resolution must lie in [1, " +
                                         std::string(problem.probe->bent() ? "256" : "1024") + "]");
  if (problem.probe->bent() && !problem.solver->capabilities().grouped)
    throw ProblemError("setup_cover", "set-cover solver '" + problem.solver->pluginName() +
                                          "' cannot honour the setup charges (group charges) of a bent-probe plan; use exact or greedy");
  const auto caps = problem.backend->capabilities();
  if (!caps.coneRepresentation.empty() && caps.coneRepresentation != problem.cones->pluginName())
    throw ProblemError("cone", "backend '" + problem.backend->pluginName() + "' produces " + caps.coneRepresentation +
                                   " cones; set cone: {plugin: " + caps.coneRepresentation + "}");
  // What the probe needs of the backend, by what the backend declares (not by its name).
  const Segment seg = problem.probe->segment();
  const bool needTruncated = seg.near > 0 || std::isfinite(seg.far), needDilated = seg.radius > 0;
  if ((needTruncated && !caps.truncated) || (needDilated && !caps.dilated)) {
    // What it lacks, not all the probe needs.
    const bool lacksTruncated = needTruncated && !caps.truncated, lacksDilated = needDilated && !caps.dilated;
    const std::string need = lacksTruncated && lacksDilated ? "truncated and dilated" : lacksTruncated ? "truncated" : "dilated";
    std::string names;
    if (able)
      for (const auto& n : able(needTruncated, needDilated)) names += (names.empty() ? "" : ", ") + n;
    throw ProblemError("accessibility", "backend '" + problem.backend->pluginName() + "' cannot compute " + need +
                                            " cones, which probe '" + problem.probe->pluginName() + "' needs (near " +
                                            number(seg.near) + ", far " + number(seg.far) + ", radius " + number(seg.radius) +
                                            "); " + (names.empty() ? std::string("no installed backend can") : "backends that can: " + names));
  }
}

std::vector<std::string> inputWarnings(const InspectionProblem& problem, const std::string& units) {
  const Scene& scene = *problem.scene;
  const std::vector<Feature>& features = problem.features;
  const Segment segment = problem.probe->segment();
  const ParamValues& params = problem.backend->parameters();
  const double epsilon = params.has("epsilon") ? params.getDouble("epsilon") : 0.0;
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
        if (b.diagnostics.closed() && b.mesh.bounds().contains(p) && geometry::inside(b.mesh, p, 1e-6 * size)) {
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

int coneGrid(const AccessibilityBackend& backend) {
  const int n = backend.capabilities().resolution;
  return n > 0 ? n : 64;
}

int candidateResolution(const InspectionProblem& problem) {
  if (problem.candidates.resolution > 0) return problem.candidates.resolution;
  if (problem.probe && problem.probe->bent()) return 8;
  return coneGrid(*problem.backend);
}

MemoryEstimate inspectionMemory(const InspectionProblem& problem) {
  const Scene& scene = *problem.scene;
  const std::vector<Feature>& features = problem.features;
  const AccessibilityCapabilities caps = problem.backend->capabilities();
  const int n = coneGrid(*problem.backend);
  const int candidateN = problem.candidates.resolution > 0 ? problem.candidates.resolution : n;
  const bool bent = problem.probe->bent();
  MemoryEstimate e;
  // Per triangle: loading (the reader's triangles, the welding grid and the edge map of the
  // segmentation: ~500 B at its peak, measured on a 1.15M-triangle STL), then the welded mesh
  // and a backend's structures over it (BVHs and vertex buffers, ~200 B; an exact backend's
  // exact triangles and trees, ~2 KB).
  const double perTriangle = caps.exact ? 2048.0 : 512.0;
  e.add("meshes", perTriangle * static_cast<double>(scene.triangleCount()));
  std::size_t points = 0;
  for (const auto& f : features) points += f.points.size();
  const double nn = static_cast<double>(n) * n;
  // A discrete backend's buffers over the 6N^2 pixels: rays or depths (16 B a pixel) per thread
  // where it is thread-safe; one that is not (an OpenGL context) renders batches of points into
  // layered framebuffers (64 B a pixel).
  const double threads = usableCores();
  if (!caps.exact) e.add("backend buffers", 6 * nn * (caps.threadSafe ? 16.0 * threads : 64.0));
  // A cube-map cone is 6N^2 bits; an exact cone's arrangement, some tens of KB.
  const bool cubemap = caps.coneRepresentation == "cubemap";
  const double cone = cubemap ? 6 * nn / 8 + 128 : 64.0 * 1024;
  const double fCount = static_cast<double>(features.size());
  e.add("cones", (bent ? 2.0 : 1.0) * cone * (static_cast<double>(points) + 2 * fCount));
  // The report: two serialized cones per feature (base64, 4/3), and the cube-map copies.
  e.add("report", fCount * 2 * (cubemap ? cone * 4 / 3 : 2 * cone));
  const double cn = 6.0 * candidateN * candidateN;
  // Candidates: every feature's cone at the candidate resolution, one signature per pixel.
  e.add("candidates", fCount * cn / 8 + cn * (fCount / 8 + 48));
  return e;
}

InspectionProblem guardedPlugins(const InspectionProblem& problem) {
  InspectionProblem out = problem;
  out.backend = guarded(problem.backend);
  out.solver = guarded(problem.solver);
  if (problem.approach) out.approach = guarded(problem.approach);
  return out;
}

namespace {

// Features [first, last) holding `points` points.
struct FeatureChunk {
  std::size_t first, last, points;
};

// The features from `first` on in consecutive chunks of at most `chunkPoints` points (a feature
// with more is a chunk of its own).
std::vector<FeatureChunk> featureChunks(const std::vector<Feature>& features, std::size_t first, std::size_t chunkPoints) {
  std::vector<FeatureChunk> out;
  while (first < features.size()) {
    std::size_t last = first, points = 0;
    while (last < features.size() && (last == first || points + features[last].points.size() <= chunkPoints))
      points += features[last++].points.size();
    out.push_back({first, last, points});
    first = last;
  }
  return out;
}

}  // namespace

void computeCones(const InspectionProblem& problem, std::vector<FeatureAccessibility>& out, const Termination& stop,
                  ProgressReporter& progress) {
  const std::vector<Feature>& features = problem.features;
  std::size_t totalPoints = 0;
  for (std::size_t f = out.size(); f < features.size(); ++f) totalPoints += features[f].points.size();
  if (distributed(problem.cluster.get())) {
    // Chunks of about an eighth of a rank's share, dealt on demand (point and face cones vary
    // a thousandfold in cost), gathered in order.
    const std::size_t ranks = static_cast<std::size_t>(problem.cluster->ranks());
    const std::size_t chunkPoints = std::max<std::size_t>(16, (totalPoints + 8 * ranks - 1) / (8 * ranks));
    const std::vector<FeatureChunk> chunks = featureChunks(features, out.size(), chunkPoints);
    std::vector<std::string> payloads;
    std::vector<std::size_t> weights;
    for (const FeatureChunk& c : chunks) {
      payloads.push_back(coneRange(c.first, c.last));
      weights.push_back(c.points);
    }
    problem.cluster->deal(
        "cones", "accessibility", "", payloads, weights,
        [&](const std::string& payload) { return coneChunk(problem, stop, payload); },
        [&](std::size_t k, const std::string& result) {
          auto part = decodeAccessibility(result, *problem.cones);
          if (part.size() != chunks[k].last - chunks[k].first)
            throw PluginError("a distributed chunk of cones holds " + std::to_string(part.size()) + " features, not " +
                              std::to_string(chunks[k].last - chunks[k].first));
          for (auto& r : part) out.push_back(std::move(r));
        },
        [&](std::size_t k) {
          const FeatureChunk& c = chunks[k];
          return "the cones of features '" + features[c.first].name + "'" +
                 (c.last - c.first > 1 ? " to '" + features[c.last - 1].name + "'" : std::string()) + " (chunk " +
                 std::to_string(k + 1) + " of " + std::to_string(chunks.size()) + ")";
        },
        stop, progress);
    return;
  }
  ChunkedProgress chunked(progress, "accessibility", totalPoints);
  const ProbeContext ctx{*problem.scene, *problem.backend, *problem.cones, stop, chunked};
  const std::size_t chunkPoints = std::max<std::size_t>(256, (totalPoints + 15) / 16);
  for (const FeatureChunk& c : featureChunks(features, out.size(), chunkPoints)) {
    chunked.chunk(c.points);
    auto part = analyseChecked(*problem.probe, ctx, std::span<const Feature>(features).subspan(c.first, c.last - c.first));
    for (auto& r : part) out.push_back(std::move(r));
  }
}

std::map<std::size_t, std::vector<Blocker>> findBlockers(const InspectionProblem& problem,
                                                         const std::vector<FeatureAccessibility>& cones,
                                                         const Termination& stop, ProgressReporter& progress) {
  const Scene& scene = *problem.scene;
  std::map<std::size_t, std::vector<Blocker>> blockers;
  std::vector<Feature> blocked;
  for (std::size_t f = 0; f < cones.size(); ++f)
    if (cones[f].gac->isEmpty()) {
      blockers[f];
      blocked.push_back(problem.features[f]);
    }
  if (blocked.empty()) return blockers;
  const ProbeContext ctx{scene, *problem.backend, *problem.cones, stop, progress};
  struct Restore {
    AccessibilityBackend& backend;
    const Scene& scene;
    ~Restore() {
      try {
        backend.setObstacles(ObstacleSet::all(scene));
      } catch (...) {  // the original error (an interrupt) matters more
      }
    }
  } restore{*problem.backend, scene};
  for (const auto& body : scene.bodies) {
    ObstacleSet one;
    one.bodies.push_back(&body);
    problem.backend->setObstacles(one);
    const auto alone = analyseChecked(*problem.probe, ctx, blocked);
    std::size_t i = 0;
    for (auto& [f, list] : blockers) {
      if (!alone[i].gac->isFull())
        list.push_back({body.name, body.role, 4 * M_PI - alone[i].gac->solidAngle(), !alone[i].gac->isEmpty()});
      ++i;
    }
  }
  return blockers;
}

std::map<std::size_t, Margin> setupMargins(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& cones,
                                           const SetupPlan& plan, const ProbeCheck& judge) {
  std::map<std::size_t, Margin> out;
  if (problem.probe->bent()) return out;
  std::vector<std::size_t> judged;
  std::vector<std::vector<ProbePrimitive>> shapes;
  for (std::size_t f = 0; f < cones.size(); ++f)
    if (plan.assigned[f] >= 0) {
      ProbeState st;
      st.setupDirection = st.tipDirection = plan.setupDirection(f).normalized();
      judged.push_back(f);
      shapes.push_back(problem.probe->geometry(st));
    }
  if (judged.empty()) return out;
  std::vector<Margin> margins(judged.size());
  const double cap = problem.scene->bounds().diagonal().norm();
  parallelFor(judged.size(), 0, Termination(), NullProgress::instance(), [&](std::size_t k) {
    const std::size_t f = judged[k];
    const auto& points = cones[f].points;
    const auto& geometry = shapes[k];
    const Vec3 v = plan.setupDirection(f).normalized();
    Margin& m = margins[k];
    m.clearanceMm = cap;
    for (const auto& p : points) m.clearanceMm = std::min(m.clearanceMm, judge.clearance(geometry, p, v, cap));
    // The grid of a cube-map cone, as it serializes (docs/design.md §4); exact cones have none.
    const DirectionCone& gac = *cones[f].gac;
    const int n = gac.representation() == "cubemap" ? gac.serialize().value("resolution", 0) : 0;
    if (n <= 0) return;
    const double step = 0.5 * M_PI / n;  // a pixel's width at a face's centre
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
    for (double pixels = 0.25; pixels <= 32 && ringFree(pixels * step); pixels *= 2) margin = pixels * step;
    m.angleRad = margin;
    m.marginal = margin < step;
  });
  for (std::size_t k = 0; k < judged.size(); ++k) out[judged[k]] = margins[k];
  return out;
}

InspectionPlan planInspection(const InspectionProblem& given, const Termination& stop, ProgressReporter& progress) {
  checkProblem(given);
  const InspectionProblem problem = guardedPlugins(given);
  const Scene& scene = *problem.scene;
  InspectionPlan out;
  out.plan.assigned.assign(problem.features.size(), -1);
  std::string stage = "accessibility";
  try {
    const auto t0 = Clock::now();
    problem.backend->setObstacles(ObstacleSet::all(scene));
    computeCones(problem, out.cones, stop, progress);
    const auto t1 = Clock::now();
    out.timings.accessibility = seconds(t0, t1);
    stage = "blockers";
    if (problem.findBlockers) out.blockers = findBlockers(problem, out.cones, stop, progress);
    else
      for (std::size_t f = 0; f < out.cones.size(); ++f)
        if (out.cones[f].gac->isEmpty()) out.blockers[f];
    const auto t2 = Clock::now();
    out.timings.blockers = seconds(t1, t2);
    stage = "planning";
    std::unique_ptr<ApproachCheck> approach;
    if (problem.approach)
      approach = std::make_unique<ApproachCheck>(problem.approach, scene, *problem.probe, problem.features, out.cones, stop,
                                                 problem.approachObserver);
    // The exact test of probe directions against the whole scene, made once when first needed:
    // by the candidate rows of a straight probe's plan and by the margins.
    std::optional<ProbeCheck> exact;
    auto exactTest = [&]() -> const ProbeCheck& {
      if (!exact) exact.emplace(ObstacleSet::all(scene));
      return *exact;
    };
    // Setup directions from the resting poses, the axes or the user's list become the
    // candidates; the rules (table, probing angle) filter every row.
    InspectionProblem planned = problem;
    const SetupDirections directions = setupDirections(scene, problem.setups);
    planned.setups.from = directions.from;
    if (planned.setups.from != SetupSource::Any) planned.candidates.directions = directions.directions;
    const SetupRules rules(scene, problem.machine, planned.setups);
    // Every chosen PIP's probing moves are checked; a state whose moves hit something is
    // planned around like a failed approach.
    MovesCache checkedMoves;
    const PipCheck moves = movesCheck(problem, out.cones, rules, exactTest(), &checkedMoves);
    if (problem.probe->bent()) {
      out.plan = planBentSetups(planned, out.cones, approach.get(), stop, progress, &rules, &moves);
    } else {
      std::vector<std::size_t> accessible;
      std::vector<ConePtr> gacs;
      for (std::size_t f = 0; f < out.cones.size(); ++f)
        if (!out.cones[f].gac->isEmpty()) {
          accessible.push_back(f);
          gacs.push_back(out.cones[f].gac);
        }
      const RowTest rowOf = ruledRows(*problem.probe, rules, problem.features, out.cones, accessible,
                                      exactRows(*problem.probe, exactTest(), out.cones, accessible));
      // Rows contained in others stay (keepDominated): the probing moves' check (and approach
      // verification) may take the larger away.
      CandidateSet cand = straightCandidates(gacs, planned.candidates, candidateResolution(planned), true, rowOf);
      std::vector<Unmeasurable> unmeasurable;
      dropUnreachedColumns(cand, accessible, planned, rules, out.cones, exactRows(*problem.probe, exactTest(), out.cones, accessible),
                           unmeasurable);
      out.plan = coverSetups(planned, accessible, std::move(cand), approach.get(), stop, progress, &moves);
      out.plan.unmeasurable.insert(out.plan.unmeasurable.begin(), unmeasurable.begin(), unmeasurable.end());
    }
    out.plan.from = planned.setups.from;
    out.plan.poses = directions.poses;
    if (planned.setups.from != SetupSource::Any) out.plan.candidates.kind = toString(planned.setups.from);
    if (!directions.warning.empty()) {
      out.plan.warnings.insert(out.plan.warnings.begin(), directions.warning);
      progress.message(directions.warning);
    }
    for (const auto& u : out.plan.unmeasurable) {
      out.plan.warnings.push_back("feature '" + problem.features[u.feature].name + "' is not measured: " + u.reason);
      progress.message(out.plan.warnings.back());
    }
    if (approach) out.approach = approach->totals();
    const auto t3 = Clock::now();
    out.timings.cover = seconds(t2, t3);
    if (problem.margins) out.margins = setupMargins(problem, out.cones, out.plan, exactTest());
    planProbing(problem, out.cones, rules, exactTest(), out.plan, &checkedMoves);
    const auto t4 = Clock::now();
    out.timings.margins = seconds(t3, t4);
    stage = "sequence";
    out.sequence = sequencePlan(problem, out.plan, rules, exactTest(), problem.sequence, stop);
    for (const auto& w : out.sequence.warnings) progress.message(w);
    out.geometry = featureGeometry(scene, problem.features);
    out.alignments = alignSetups(scene, problem.features, out.geometry, out.plan);
    out.timings.sequence = seconds(t4, Clock::now());
  } catch (const InterruptedError& e) {
    out.status = PlanStatus::Interrupted;
    out.stoppedIn = stage;
    out.stopReason = e.what();
    if (const auto* failure = dynamic_cast<const RankFailure*>(&e)) out.failedRank = failure->rank();
  }
  return out;
}

}  // namespace vantage::planning

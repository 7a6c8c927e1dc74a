// The calibration planner's steps and planCalibration() running them
// (vantage/planning/Calibration.h): positions, visibility, the station cover, unseen targets.
#include "vantage/planning/Calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <sstream>
#include <tuple>

#include "vantage/Guard.h"
#include "vantage/MeshGeometry.h"
#include "vantage/ProbeCheck.h"
#include "vantage/Solid.h"
#include "vantage/TriangleTree.h"
#include "vantage/planning/Distribution.h"

namespace vantage::planning {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

bool finite(const Vec3& v) { return v.allFinite(); }

/// Each seen target measured from the first station (most targets first) that sees it.
void assignTargets(const VisibilityMatrix& matrix, StationCover& out) {
  std::vector<std::size_t> order(out.stations.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) {
    return matrix.rows[out.stations[a]].count() > matrix.rows[out.stations[b]].count();
  });
  out.assignment.assign(out.stations.size(), {});
  out.stationOf.assign(matrix.targets, -1);
  for (auto s : order)
    for (std::size_t j = 0; j < matrix.targets; ++j)
      if (matrix.rows[out.stations[s]].test(j) && out.stationOf[j] < 0) {
        out.stationOf[j] = static_cast<int>(s);
        out.assignment[s].push_back(j);
      }
}

void checkPoint(const MeasurementTarget& t, const char* part, const char* what) {
  if (t.name.empty()) throw ProblemError(part, std::string("a ") + what + " name may not be empty");
  if (!finite(t.point)) throw ProblemError(part, std::string(what) + " '" + t.name + "': its point is not finite");
  if (!finite(t.normal) || (t.normal.squaredNorm() > 0 && std::abs(t.normal.norm() - 1) > 1e-6))
    throw ProblemError(part, std::string(what) + " '" + t.name + "': its normal must be a unit vector or zero");
  if (!(t.acceptanceDeg > 0 && t.acceptanceDeg <= 180))
    throw ProblemError(part, std::string(what) + " '" + t.name + "': its acceptance angle must be in (0, 180] degrees");
}

}  // namespace

std::vector<MeasurementTarget> referencePoints(const CalibrationProblem& problem) {
  std::vector<MeasurementTarget> out = problem.registration.references;
  if (problem.registration.targetsAsReferences) out.insert(out.end(), problem.targets.begin(), problem.targets.end());
  return out;
}

double calibrationSize(const CalibrationProblem& problem) {
  Box3 b = problem.scene ? problem.scene->bounds() : Box3();
  for (const auto& t : problem.targets) b.extend(t.point);
  for (const auto& t : problem.registration.references) b.extend(t.point);
  b.extend(problem.space.bounds());
  return b.isEmpty() ? 1.0 : b.diagonal().norm();
}

void checkCalibration(const CalibrationProblem& problem) {
  if (!problem.scene) throw ProblemError("scene", "no scene is given");
  if (!problem.backend) throw ProblemError("visibility", "no visibility backend is given");
  if (!problem.solver) throw ProblemError("station_cover", "no set-cover solver is given");
  if (problem.targets.empty()) throw ProblemError("targets", "at least one target is needed");
  std::set<std::string> names;
  for (const auto& t : problem.targets) {
    checkPoint(t, "targets", "target");
    if (!names.insert(t.name).second) throw ProblemError("targets", "duplicate target name '" + t.name + "'");
  }
  const Registration& reg = problem.registration;
  const TrackerErrorModel& model = problem.uncertainty.model;
  for (double v : {model.rangeConstant, model.rangeProportional, model.angular, model.incidencePenalty})
    if (!(v >= 0) || !std::isfinite(v))
      throw ProblemError("uncertainty", "the error model's terms must be finite and at least 0");
  for (const auto& t : reg.references) {
    checkPoint(t, "references", "reference point");
    if (!names.insert(t.name).second)
      throw ProblemError("references", "reference point '" + t.name + "': the name is taken by another target or reference point");
  }
  if (reg.sharedPoints > 0 && reg.sharedPoints < 3)
    throw ProblemError("registration", "shared_points must be at least 3 (a rigid transformation needs three points off a line), or 0");
  if (reg.required() && reg.references.empty() && !reg.targetsAsReferences)
    throw ProblemError("registration", "registration needs reference points: give 'references' or let the targets serve");
  if (!reg.required() && (!reg.references.empty() || reg.targetsAsReferences))
    throw ProblemError("registration", "reference points are given but no registration asks for them (shared_points is 0)");
  if (reg.minOffset && !(*reg.minOffset > 0 && std::isfinite(*reg.minOffset)))
    throw ProblemError("registration", "the minimum offset from a line must be greater than 0");
  if (reg.redundancy == 0) throw ProblemError("registration", "the redundancy must be at least 1");
  if (reg.maxRounds == 0) throw ProblemError("registration", "max_rounds must be at least 1");

  const ObservationSpace& os = problem.space;
  switch (os.kind) {
    case ObservationSpace::Kind::Sphere:
      if (!finite(os.center) || !(os.radius > 0) || !std::isfinite(os.radius))
        throw ProblemError("observation_space", "a sphere needs a finite centre and a radius greater than 0");
      break;
    case ObservationSpace::Kind::Box:
      if (os.box.isEmpty() || !finite(os.box.min()) || !finite(os.box.max()))
        throw ProblemError("observation_space", "a box needs finite corners, min not above max");
      break;
    case ObservationSpace::Kind::Floor: {
      const std::string why = os.floorProblem();
      if (!why.empty()) throw ProblemError("observation_space", why);
      if (!std::isfinite(os.floorZ) || !(os.minHeight >= 0) || !(os.maxHeight >= os.minHeight) || !std::isfinite(os.maxHeight))
        throw ProblemError("observation_space", "the tripod's heights must be finite, 0 <= min <= max");
      break;
    }
    case ObservationSpace::Kind::Points:
      if (os.points.empty()) throw ProblemError("observation_space", "the observation space is empty: give at least one position");
      for (const auto& p : os.points)
        if (!finite(p)) throw ProblemError("observation_space", "an observation position is not finite");
      break;
  }
  const Discretization& d = problem.discretization;
  if (d.spacing && !(*d.spacing > 0 && std::isfinite(*d.spacing)))
    throw ProblemError("observation_space", "the spacing must be greater than 0");
  if (!(d.initialSpacing >= 0) || !std::isfinite(d.initialSpacing))
    throw ProblemError("observation_space", "the initial spacing must be greater than 0 (or 0: a quarter of the space)");
  if (d.maxPositions == 0) throw ProblemError("observation_space", "max_positions must be at least 1");
  const Instrument& in = problem.instrument;
  if (!(in.minRange >= 0) || !(in.maxRange > in.minRange))
    throw ProblemError("instrument", "max_range must be greater than min_range, and min_range at least 0");
  if (in.clearance && !(*in.clearance >= 0 && std::isfinite(*in.clearance)))
    throw ProblemError("instrument", "the clearance must be at least 0");
  if (!(in.minElevationDeg >= -90 && in.minElevationDeg < in.maxElevationDeg && in.maxElevationDeg <= 90))
    throw ProblemError("instrument", "the elevation limits must satisfy -90 <= min < max <= 90 degrees");
  if (!(in.bodyRadius >= 0) || !std::isfinite(in.bodyRadius)) throw ProblemError("instrument", "the body radius must be at least 0");
}

MemoryEstimate calibrationMemory(const CalibrationProblem& problem) {
  MemoryEstimate memory;
  memory.add("meshes", 512.0 * static_cast<double>(problem.scene ? problem.scene->triangleCount() : 0));
  // At most max_positions rows, each held as bits, as its report string and in the cover problem.
  const auto& os = problem.space;
  const double rows = static_cast<double>(os.kind == ObservationSpace::Kind::Points ? os.points.size()
                                                                                     : problem.discretization.maxPositions);
  const double targets = static_cast<double>(problem.targets.size() + referencePoints(problem).size());
  memory.add("visibility matrix", rows * (3 * targets / 8 + 96 + targets + 64));
  return memory;
}

VisibilityProblem visibilityProblem(const CalibrationProblem& problem) {
  VisibilityProblem out;
  // Keep-out volumes are space nobody may enter, not matter that blocks a beam.
  for (const Body* b : ObstacleSet::all(*problem.scene).bodies)
    if (b->role != BodyRole::KeepOut) out.obstacles.bodies.push_back(b);
  out.targets = problem.targets;
  out.minRange = problem.instrument.minRange;
  out.maxRange = problem.instrument.maxRange;
  out.clearance = problem.instrument.clearance ? *problem.instrument.clearance : 1e-5 * calibrationSize(problem);
  return out;
}

std::vector<std::string> targetsInside(const VisibilityProblem& problem) {
  std::vector<std::string> out(problem.targets.size());
  for (std::size_t j = 0; j < problem.targets.size(); ++j)
    for (const Body* b : problem.obstacles.bodies)
      if (b->diagnostics.closed() && geometry::inside(b->mesh, problem.targets[j].point, problem.clearance)) {
        out[j] = b->name;
        break;
      }
  return out;
}

SpacingChoice chooseSpacing(const CalibrationProblem& problem, const VisibilityProblem& visibility, const Termination& stop,
                            ProgressReporter& progress) {
  const ObservationSpace& os = problem.space;
  const Discretization& d = problem.discretization;
  SpacingChoice c;
  if (os.kind == ObservationSpace::Kind::Points) {
    c.reason = "explicit positions";
    return c;
  }
  if (d.spacing) {
    c.bound = *d.spacing;
    c.reason = "given in the config";
  } else {
    progress.message("measuring the gaps between obstacle images (delta_min)");
    c.gap = smallestImageGap(visibility, os, stop);
    if (c.gap) {
      c.bound = kSamplingFactor * c.gap->delta;
      std::string bodies;
      for (const auto& b : c.gap->bodies) bodies += (bodies.empty() ? "'" : ", '") + b + "'";
      c.reason = "the paper's bound D = (2*sqrt(2) - sqrt(6)) * delta_min, delta_min = " + std::to_string(c.gap->delta) +
                 (c.gap->kind == "enclosed" ? " across a hole enclosed by the images of " : " between the images of ") + bodies +
                 " seen from target '" + problem.targets[c.gap->target].name + "'";
    } else {
      c.bound = os.size() / 8;
      c.reason = "no two obstacle images are apart in any target's screen space (fewer than two bodies in front, or all "
                 "overlap): an eighth of the observation space's size";
    }
  }
  c.spacing = c.bound;
  const auto limit = static_cast<double>(d.maxPositions);
  if (latticeCountEstimate(os, c.bound) > limit) {
    while (latticeCountEstimate(os, c.spacing) > limit) c.spacing *= 1.25;
    c.boundMet = false;
  }
  return c;
}

std::vector<double> samplingRounds(const ObservationSpace& space, const Discretization& discretization, double spacing) {
  if (space.kind == ObservationSpace::Kind::Points) return {0.0};
  if (!discretization.resample) return {spacing};
  std::vector<double> out;
  double h = discretization.initialSpacing > 0 ? discretization.initialSpacing : std::max(spacing, space.size() / 4);
  while (h > spacing * (1 + 1e-9)) {
    out.push_back(h);
    h /= 2;
  }
  out.push_back(h);
  return out;
}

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

StationCover coverStations(const VisibilityMatrix& matrix, SetCoverSolver& solver, const Termination& stop,
                           ProgressReporter& progress) {
  StationCover out;
  out.solver = solver.pluginName();
  boost::dynamic_bitset<> seen(matrix.targets);
  for (const auto& row : matrix.rows) seen |= row;
  // The cover is over the targets some position sees.
  std::vector<std::size_t> columns;
  for (std::size_t j = 0; j < matrix.targets; ++j)
    if (seen.test(j)) columns.push_back(j);
  SetCoverProblem sc;
  sc.columns = columns.size();
  for (const auto& row : matrix.rows) {
    boost::dynamic_bitset<> r(columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) r[c] = row.test(columns[c]);
    sc.rows.push_back(std::move(r));
  }
  const auto kept = setcover::nonDominatedRows(sc);
  out.candidates = kept.size();
  if (columns.empty()) {
    out.status = SetCoverStatus::Optimal;
    out.note = "no target is seen from any position";
  } else {
    SetCoverProblem reduced;
    reduced.columns = sc.columns;
    for (auto k : kept) reduced.rows.push_back(sc.rows[k]);
    progress.begin("station cover (" + solver.pluginName() + ")", 1);
    const SetCoverResult cover = solver.solve(reduced, stop);
    progress.end();
    for (auto c : cover.chosen) out.stations.push_back(kept[c]);
    std::sort(out.stations.begin(), out.stations.end());
    out.lowerBound = cover.lowerBound;
    out.status = cover.status;
    out.note = cover.note;
  }
  assignTargets(matrix, out);
  return out;
}

StationCover coverNetworkStations(const VisibilityMatrix& matrix, const VisibilityMatrix& referenceMatrix,
                                  const std::vector<MeasurementTarget>& references, const Registration& registration,
                                  double minOffset, SetCoverSolver& solver, const Termination& stop, ProgressReporter& progress,
                                  const std::vector<std::size_t>& demand) {
  std::vector<Vec3> points;
  for (const auto& r : references) points.push_back(r.point);
  const NetworkCover net =
      networkCover(matrix.rows, referenceMatrix.rows, points, registration, minOffset, solver, stop, progress, demand);
  StationCover out;
  if (net.status == SetCoverStatus::Infeasible && net.stations.empty()) {
    // No network (or not as often as asked): the plain cover, said to be no network.
    out = coverStations(matrix, solver, stop, progress);
    out.registration = registration.required();
    out.connected = !registration.required();
    out.note = net.note + "; the plain station cover is given instead (" + out.note + ")";
    out.rounds = net.rounds;
  } else {
    out.solver = solver.pluginName();
    out.stations = net.stations;
    out.lowerBound = net.lowerBound;
    out.status = net.status;
    out.note = net.note;
    out.candidates = net.candidates;
    out.registration = registration.required();
    out.connected = net.connected;
    out.rounds = net.rounds;
    out.cuts = net.cuts;
    assignTargets(matrix, out);
  }
  if (registration.required())
    for (std::size_t a = 0; a < out.stations.size(); ++a)
      for (std::size_t b = a + 1; b < out.stations.size(); ++b) {
        auto shared = linkOf(referenceMatrix.rows[out.stations[a]], referenceMatrix.rows[out.stations[b]], points,
                             registration.sharedPoints, minOffset);
        if (!shared.empty()) out.links.push_back({a, b, std::move(shared)});
      }
  return out;
}

UncertaintyLevel planUncertainty(const CalibrationProblem& problem, CalibrationPlan& plan, double minOffset,
                                 const Termination& stop, ProgressReporter& progress) {
  const UncertaintyOptions& options = problem.uncertainty;
  const Registration& reg = problem.registration;
  const std::size_t nTargets = problem.targets.size();
  UncertaintyLevel out;
  auto u = [&](std::size_t i, std::size_t j) { return pointUncertainty(options.model, plan.positions[i], problem.targets[j]); };
  // Each target from the chosen station that measures it best.
  auto assignBest = [&](StationCover& cover) {
    cover.assignment.assign(cover.stations.size(), {});
    cover.stationOf.assign(nTargets, -1);
    for (std::size_t j = 0; j < nTargets; ++j) {
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t s = 0; s < cover.stations.size(); ++s) {
        if (!plan.matrix.rows[cover.stations[s]].test(j)) continue;
        if (const double v = u(cover.stations[s], j); v < best) {
          best = v;
          cover.stationOf[j] = static_cast<int>(s);
        }
      }
      if (cover.stationOf[j] >= 0) cover.assignment[static_cast<std::size_t>(cover.stationOf[j])].push_back(j);
    }
  };
  const std::size_t K = plan.cover.stations.size();
  if (options.minimize && K > 0 && (!reg.required() || plan.cover.connected)) {
    // The second level: the smallest threshold T such that as few stations, each target from a
    // station within T of it, still cover (and form one network).
    progress.message("uncertainty: the smallest worst target uncertainty with " + std::to_string(K) + " stations");
    double lower = 0;
    std::vector<double> values;
    for (std::size_t j = 0; j < nTargets; ++j) {
      if (!plan.seen.test(j)) continue;
      double best = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < plan.positions.size(); ++i)
        if (plan.matrix.rows[i].test(j)) {
          const double v = u(i, j);
          best = std::min(best, v);
          values.push_back(v);
        }
      lower = std::max(lower, best);
    }
    StationCover best = plan.cover;
    assignBest(best);
    double worst = 0;
    for (std::size_t j = 0; j < nTargets; ++j)
      if (best.stationOf[j] >= 0) worst = std::max(worst, u(best.stations[static_cast<std::size_t>(best.stationOf[j])], j));
    values.erase(std::remove_if(values.begin(), values.end(), [&](double v) { return v < lower || v > worst; }), values.end());
    std::sort(values.begin(), values.end());
    values.erase(std::unique(values.begin(), values.end()), values.end());
    // The demands of the whole matrix: a threshold may not lower how often a target is asked for.
    const std::vector<std::size_t> demand = targetDemands(plan.matrix.rows, nTargets, reg.redundancy);
    bool proven = plan.cover.optimal();
    std::size_t lo = 0, hi = values.empty() ? 0 : values.size() - 1;  // values[hi] is feasible (the plan)
    while (lo < hi) {
      if (stop()) throw InterruptedError("stopped while minimising the worst target uncertainty");
      const std::size_t mid = lo + (hi - lo) / 2;
      const double T = values[mid];
      VisibilityMatrix within = plan.matrix;
      for (std::size_t i = 0; i < within.rows.size(); ++i)
        for (std::size_t j = 0; j < nTargets; ++j)
          if (within.rows[i].test(j) && u(i, j) > T) within.rows[i].reset(j);
      StationCover c = reg.active() ? coverNetworkStations(within, plan.referenceMatrix, plan.references, reg, minOffset,
                                                           *problem.solver, stop, progress, demand)
                                    : coverStations(within, *problem.solver, stop, progress);
      ++out.solves;
      const bool network = !reg.required() || c.connected;
      if (network && c.status != SetCoverStatus::Infeasible && !c.stations.empty() && c.stations.size() <= K) {
        hi = mid;
        best = c;
      } else {
        // Too small a threshold, by a proof unless the solver stopped short of one.
        if (network && c.status != SetCoverStatus::Optimal && c.status != SetCoverStatus::Infeasible) proven = false;
        lo = mid + 1;
      }
    }
    best.lowerBound = plan.cover.lowerBound;
    best.minOffset = plan.cover.minOffset;
    assignBest(best);
    plan.cover = best;
    out.minimized = true;
    out.proven = proven;
    out.note = std::to_string(out.solves) + " covers over " + std::to_string(values.size()) +
               " thresholds; the worst target from its best station can be no better than " + std::to_string(lower);
  }
  out.targets.assign(nTargets, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t j = 0; j < nTargets; ++j) {
    const int s = plan.cover.stationOf[j];
    if (s < 0) continue;
    out.targets[j] = u(plan.cover.stations[static_cast<std::size_t>(s)], j);
    if (out.targets[j] > out.worst) {
      out.worst = out.targets[j];
      out.worstTarget = static_cast<int>(j);
    }
  }
  // The network's frame: one station, or stations that form one network.
  const bool oneFrame = K == 1 || (reg.required() && plan.cover.connected && K > 0);
  if (options.samples > 0 && oneFrame) {
    progress.message("uncertainty: " + std::to_string(options.samples) + " simulated measurements of the network");
    const NetworkSimulation net = networkSimulation(options.model, plan.positions, plan.cover.stations, problem.targets,
                                                    plan.cover.stationOf, plan.references, plan.referenceMatrix.rows,
                                                    plan.cover.links);
    out.network = monteCarloUncertainty(net, options.samples, options.seed, stop);
    for (double v : out.network)
      if (std::isfinite(v)) out.networkWorst = std::max(out.networkWorst, v);
  } else if (K > 1 && !oneFrame) {
    out.note += std::string(out.note.empty() ? "" : "; ") + "the stations are not registered into one frame: no network uncertainty";
  }
  return out;
}

bool withinElevation(const Instrument& instrument, const Vec3& station, const Vec3& point) {
  const Vec3 d = point - station;
  const double n = d.norm();
  if (!(n > 0)) return true;
  const double elevation = std::asin(std::clamp(d.z() / n, -1.0, 1.0)) * 180.0 / M_PI;
  return elevation >= instrument.minElevationDeg - 1e-9 && elevation <= instrument.maxElevationDeg + 1e-9;
}

std::vector<Vec3> clearOfTrackerBody(const std::vector<Vec3>& candidates, const ObstacleSet& obstacles, double floorZ,
                                     double radius, std::map<std::string, std::size_t>& removed, const Termination& stop) {
  if (!(radius > 0)) return candidates;
  const TriangleTree tree(obstacles.bodies);
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (k % 1024 == 1023 && stop()) throw InterruptedError("stopped while placing the tracker's body");
    const Vec3& p = candidates[k];
    const Vec3 foot(p.x(), p.y(), std::min(floorZ, p.z()));
    Box3 reach(foot - Vec3(radius, radius, 0), p + Vec3(radius, radius, 0));
    const TriangleTree::Triangle* met = nullptr;
    tree.walk([&](const Box3& b) { return b.intersects(reach); },
              [&](const TriangleTree::Triangle& t) {
                if (segmentTriangleDistance(foot, p, t.p0, t.p1, t.p2) < radius) met = &t;
                return met != nullptr;
              });
    if (met) ++removed[obstacles.bodies.at(met->body)->name];
    else out.push_back(p);
  }
  return out;
}

std::vector<UnseenTarget> explainUnseen(const VisibilityProblem& problem, const boost::dynamic_bitset<>& seen,
                                        const std::vector<std::string>& insideOf, const Instrument& instrument) {
  std::vector<UnseenTarget> out;
  const auto& positions = problem.positions;
  for (std::size_t j = 0; j < problem.targets.size(); ++j) {
    if (seen.test(j)) continue;
    UnseenTarget u;
    u.target = j;
    const std::size_t stride = std::max<std::size_t>(1, positions.size() / 512);
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (!visibility::admissible(problem, positions[i], j)) continue;
      if (!withinElevation(instrument, positions[i], problem.targets[j].point)) continue;
      ++u.admissiblePositions;
      if (i % stride != 0) continue;
      ++u.sightLinesExamined;
      const auto line = visibility::sightLine(problem, positions[i], j);
      for (const Body* b : problem.obstacles.bodies)
        if (geometry::segmentHitsMesh(line.from, line.to, b->mesh)) ++u.blockedBy[b->name];
    }
    if (j < insideOf.size() && !insideOf[j].empty()) u.reason = "inside body '" + insideOf[j] + "'";
    else if (u.admissiblePositions == 0)
      u.reason = "no position is within the instrument's range and elevation limits and the target's acceptance angle";
    else u.reason = "every line of sight is blocked";
    out.push_back(std::move(u));
  }
  return out;
}

namespace {

// The rows of step's positions computed over the cluster's ranks, in chunks of about an eighth of
// a rank's share, in the order of the positions.
VisibilityMatrix dealtVisibility(const CalibrationProblem& problem, const VisibilityProblem& step, const Termination& stop,
                                 ProgressReporter& progress) {
  const PointChunks chunks = pointChunks(step.positions, static_cast<std::size_t>(problem.cluster->ranks()), 64);
  VisibilityMatrix out{step.targets.size(), {}, 0};
  out.rows.reserve(step.positions.size());
  problem.cluster->deal(
      "visibility", "visibility", "", chunks.payloads, chunks.counts,
      [&](const std::string& payload) { return visibilityChunk(*problem.backend, step, stop, payload); },
      [&](std::size_t k, const std::string& result) {
        VisibilityMatrix part = decodeVisibilityRows(result);
        if (part.targets != out.targets || part.rows.size() != chunks.counts[k])
          throw PluginError("a distributed chunk of visibility rows holds " + std::to_string(part.rows.size()) + " rows of " +
                            std::to_string(part.targets) + " targets, not " + std::to_string(chunks.counts[k]) + " of " +
                            std::to_string(out.targets));
        out.segmentsTested += part.segmentsTested;
        for (auto& row : part.rows) out.rows.push_back(std::move(row));
      },
      [&](std::size_t k) { return "the visibility rows of positions " + chunks.range(k); },
      stop, progress);
  return out;
}

}  // namespace

CalibrationPlan planCalibration(const CalibrationProblem& given, const Termination& stop, ProgressReporter& progress) {
  checkCalibration(given);
  CalibrationProblem problem = given;
  problem.backend = guarded(given.backend);
  problem.solver = guarded(given.solver);
  CalibrationPlan out;
  VisibilityProblem vis = visibilityProblem(problem);
  out.clearance = vis.clearance;
  out.matrix.targets = problem.targets.size();
  out.seen.resize(problem.targets.size());
  // The given reference points are seen in the same visibility pass as the targets (as columns
  // after them); the targets serving as references are their own columns.
  const Registration& reg = problem.registration;
  out.references = referencePoints(problem);
  out.referenceMatrix.targets = out.references.size();
  const std::size_t nTargets = problem.targets.size(), nGiven = reg.references.size();
  std::string stage = "visibility";
  try {
    const auto t0 = Clock::now();
    // Targets inside a solid are reported, not silently seen or dropped.
    out.insideOf = targetsInside(vis);
    for (std::size_t j = 0; j < problem.targets.size(); ++j)
      if (!out.insideOf[j].empty()) {
        out.warnings.push_back("target '" + problem.targets[j].name + "' lies inside body '" + out.insideOf[j] +
                               "': no line of sight can leave it");
        progress.message(out.warnings.back());
      }
    if (nGiven > 0) {
      VisibilityProblem refs = vis;
      refs.targets = reg.references;
      const auto inside = targetsInside(refs);
      for (std::size_t k = 0; k < nGiven; ++k)
        if (!inside[k].empty()) {
          out.warnings.push_back("reference point '" + reg.references[k].name + "' lies inside body '" + inside[k] +
                                 "': no station can see it");
          progress.message(out.warnings.back());
        }
    }
    out.spacing = chooseSpacing(problem, vis, stop, progress);
    if (!out.spacing.boundMet) {
      // As a double: the estimate of a tiny spacing is past any integer.
      std::ostringstream ss;
      ss << "spacing " << out.spacing.bound << " would need about " << latticeCountEstimate(problem.space, out.spacing.bound)
         << " positions, more than max_positions = " << problem.discretization.maxPositions << "; using "
         << out.spacing.spacing << " instead (the sampling bound is not met)";
      out.warnings.push_back(ss.str());
      progress.message(out.warnings.back());
    }
    // Rounds: one at the spacing, or (resampling) from sparse to it, each keeping earlier points.
    const std::vector<double> rounds = samplingRounds(problem.space, problem.discretization, out.spacing.spacing);
    const ObstacleSet everyBody = ObstacleSet::all(*problem.scene);  // keep-out volumes keep instruments out
    out.floorZ = problem.space.kind == ObservationSpace::Kind::Floor ? problem.space.floorZ : problem.scene->bounds().min().z();
    std::set<std::tuple<double, double, double>> have;
    for (std::size_t r = 0; r < rounds.size(); ++r) {
      std::vector<Vec3> lattice = rounds[r] > 0 ? latticePoints(problem.space, rounds[r]) : problem.space.points;
      if (stop()) throw InterruptedError("stopped while building the lattice");
      std::vector<Vec3> fresh;
      for (std::size_t k = 0; k < lattice.size(); ++k) {
        if (k % 65536 == 65535 && stop()) throw InterruptedError("stopped while building the lattice");
        const Vec3& p = lattice[k];
        if (have.insert({p.x(), p.y(), p.z()}).second) fresh.push_back(p);
      }
      fresh = outsideObstacles(fresh, everyBody, out.removedInside, stop, progress);
      fresh = clearOfTrackerBody(fresh, everyBody, out.floorZ, problem.instrument.bodyRadius, out.removedByBody, stop);
      VisibilityProblem step = vis;
      step.positions = fresh;
      step.targets.insert(step.targets.end(), reg.references.begin(), reg.references.end());
      VisibilityMatrix part = fresh.empty()                          ? VisibilityMatrix{step.targets.size(), {}, 0}
                              : distributed(problem.cluster.get()) ? dealtVisibility(problem, step, stop, progress)
                                                                   : problem.backend->compute(step, stop, progress);
      out.positions.insert(out.positions.end(), fresh.begin(), fresh.end());
      out.matrix.segmentsTested += part.segmentsTested;
      for (std::size_t i = 0; i < part.rows.size(); ++i) {
        auto& row = part.rows[i];
        // The head's elevation limits, which the backends do not know.
        for (std::size_t c = 0; c < step.targets.size(); ++c)
          if (row.test(c) && !withinElevation(problem.instrument, fresh[i], step.targets[c].point)) row.reset(c);
        if (!out.references.empty()) {
          boost::dynamic_bitset<> sees(out.references.size());
          for (std::size_t k = 0; k < nGiven; ++k) sees[k] = row.test(nTargets + k);
          if (reg.targetsAsReferences)
            for (std::size_t j = 0; j < nTargets; ++j) sees[nGiven + j] = row.test(j);
          out.referenceMatrix.rows.push_back(std::move(sees));
        }
        row.resize(nTargets);
      }
      out.matrix.rows.insert(out.matrix.rows.end(), part.rows.begin(), part.rows.end());
      out.spacing.spacing = rounds[r];
      for (const auto& row : part.rows) out.seen |= row;
      out.rounds.push_back({rounds[r], fresh.size(), out.positions.size(), out.seen.count()});
      if (problem.discretization.resample && out.seen.count() == problem.targets.size()) {
        if (r + 1 < rounds.size()) out.spacing.reason += "; resampling stopped early: every target is seen from some position";
        break;
      }
    }
    if (out.positions.empty()) {
      std::size_t n = 0, m = 0;
      for (const auto& [b, c] : out.removedInside) n += c;
      for (const auto& [b, c] : out.removedByBody) m += c;
      throw InputError("", "observation_space: no observation position is left outside the obstacles (" + std::to_string(n) +
                               " lie inside bodies" +
                               (m > 0 ? ", " + std::to_string(m) + " would put the tracker's body into one" : std::string()) + ")");
    }
    if (!out.removedByBody.empty()) {
      std::size_t n = 0;
      for (const auto& [b, c] : out.removedByBody) n += c;
      out.warnings.push_back(std::to_string(n) + " positions were removed where the tracker's body (radius " +
                             std::to_string(problem.instrument.bodyRadius) + ", from the floor at " + std::to_string(out.floorZ) +
                             ") would meet a body");
      progress.message(out.warnings.back());
    }
    if (!out.removedInside.empty()) {
      std::size_t n = 0;
      for (const auto& [b, c] : out.removedInside) n += c;
      out.warnings.push_back("the observation space intersects obstacles: " + std::to_string(n) +
                             " lattice positions inside bodies were removed");
      progress.message(out.warnings.back());
    }
    const auto t1 = Clock::now();
    out.timings.visibility = seconds(t0, t1);
    stage = "station cover";
    const double minOffset = reg.minOffset ? *reg.minOffset : 0.01 * calibrationSize(problem);
    if (reg.active()) {
      out.cover = coverNetworkStations(out.matrix, out.referenceMatrix, out.references, reg, minOffset, *problem.solver, stop,
                                       progress);
      out.cover.minOffset = minOffset;
      if (reg.redundancy > 1) {
        std::vector<std::string> fewer;
        const std::vector<std::size_t> demand = targetDemands(out.matrix.rows, nTargets, reg.redundancy);
        for (std::size_t j = 0; j < nTargets; ++j)
          if (demand[j] > 0 && demand[j] < reg.redundancy) fewer.push_back(problem.targets[j].name);
        if (!fewer.empty()) {
          std::string names;
          for (const auto& n : fewer) names += (names.empty() ? "" : ", ") + n;
          out.warnings.push_back(std::to_string(fewer.size()) + " target(s) are seen from fewer than " +
                                 std::to_string(reg.redundancy) + " positions and are measured from as many as see them: " + names);
          progress.message(out.warnings.back());
        }
      }
      if (reg.required() && !out.cover.connected) {
        out.warnings.push_back("the stations cannot be tied into one network: " + out.cover.note);
        progress.message(out.warnings.back());
      }
    } else {
      out.cover = coverStations(out.matrix, *problem.solver, stop, progress);
    }
    if (!reg.required()) {
      if (out.cover.stations.size() > 1) {
        out.warnings.push_back(std::to_string(out.cover.stations.size()) +
                               " stations and no registration asked for: nothing says they share the reference points "
                               "that tie them into one frame (docs/calibration.md, \"Registration\")");
        progress.message(out.warnings.back());
      }
    }
    const auto tc = Clock::now();
    out.timings.cover = seconds(t1, tc);
    stage = "uncertainty";
    out.uncertainty = planUncertainty(problem, out, minOffset, stop, progress);
    const auto t2 = Clock::now();
    out.timings.uncertainty = seconds(tc, t2);
    vis.positions = out.positions;
    out.unseen = explainUnseen(vis, out.seen, out.insideOf, problem.instrument);
    out.timings.unseen = seconds(t2, Clock::now());
  } catch (const InterruptedError& e) {
    out.status = PlanStatus::Interrupted;
    out.stoppedIn = stage;
    out.stopReason = e.what();
    if (const auto* failure = dynamic_cast<const RankFailure*>(&e)) out.failedRank = failure->rank();
  }
  return out;
}

}  // namespace vantage::planning

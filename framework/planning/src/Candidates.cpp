// The straight-probe planner's steps: candidate setup directions with their exact coverage rows,
// and the fewest setups covering them, verified for approach where a verifier is given.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "vantage/CubeMap.h"
#include "vantage/Parallel.h"
#include "vantage/planning/Clearance.h"
#include "vantage/planning/Distribution.h"
#include "vantage/planning/Steps.h"

namespace vantage::planning {
namespace {

// Directions drawn from a cone that no candidate pixel centre falls in.
constexpr std::size_t kSamplesPerThinCone = 8;

// Rows of the cover problem: candidate directions; columns: accessible features.
// With keepDominated (approach verification on), rows contained in others stay: a verification
// failure may take the larger row away from a feature.
// A direction's row (the features it serves) is `rowOf(direction)` — the exact test of that
// direction — not the pixel it falls in; the cones only propose directions. The six axis
// directions come first (an axis often lies on a pixel corner, and a fixture holds a part square).

using ClearanceTable = std::vector<std::vector<double>>;

/// The position in `order` (the chosen setups, largest first) of the setup that measures
/// column c: of those whose row serves it, the one with the largest clearance, then the smallest
/// probing angle (the largest stylus-to-normal angle over its points), the earlier among equals;
/// none when no row serves it.
std::optional<std::size_t> preferredSetup(const CandidateSet& cand, const ClearanceTable& clear, const std::vector<std::size_t>& order,
                                          const Feature& feature, std::size_t c) {
  std::optional<std::size_t> best;
  double bestClear = 0.0, bestAngle = 0.0;
  for (std::size_t s = 0; s < order.size(); ++s) {
    if (!cand.problem.rows[order[s]].test(c)) continue;
    const double cl = clear[order[s]][c];
    const double angle = SetupRules::probeAngleDeg(cand.directions[order[s]], feature);
    if (!best || cl > bestClear + 1e-12 || (cl >= bestClear - 1e-12 && angle < bestAngle - 1e-9)) {
      best = s;
      bestClear = cl;
      bestAngle = angle;
    }
  }
  return best;
}

/// The chosen rows, those serving more columns first (stable).
std::vector<std::size_t> largestFirst(const SetCoverProblem& cp, const std::vector<std::size_t>& chosen) {
  std::vector<std::size_t> order = chosen;
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return cp.rows[a].count() > cp.rows[b].count(); });
  return order;
}

}  // namespace

CandidateSet straightCandidates(const std::vector<ConePtr>& gacs, const CandidateOptions& options, int resolution,
                                bool keepDominated, const RowTest& rowOf) {
  CandidateSet out;
  out.problem.columns = gacs.size();
  std::vector<Vec3> raw;
  std::vector<boost::dynamic_bitset<>> rows;
  if (!options.directions.empty()) {
    for (const auto& d : options.directions) {
      raw.push_back(d.normalized());
      rows.push_back(rowOf(raw.back()));
    }
    out.summary.kind = "list";
    out.summary.directions = raw.size();
  } else {
    const int n = resolution;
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
    out.summary.kind = "cubemap";
    out.summary.resolution = n;
    out.summary.directions = total;
    out.summary.axes = axes;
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
    out.summary.fromCones = sampled;
  }
  out.summary.distinct = rows.size();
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
  out.summary.nonDominated = kept.size();
  // Each kept row's clearance in the cone of every column it serves (ConeClearance).
  std::vector<ConeClearance> clearances;
  for (const auto& g : gacs) clearances.emplace_back(*g);
  out.clearance.assign(out.problem.rows.size(), std::vector<double>(gacs.size(), 0.0));
  parallelFor(out.problem.rows.size(), 0, Termination(), NullProgress::instance(), [&](std::size_t r) {
    for (std::size_t c = 0; c < gacs.size(); ++c)
      if (out.problem.rows[r].test(c)) out.clearance[r][c] = clearances[c](out.directions[r]);
  });
  return out;
}


RowTest exactRows(const ProbeModel& probe, const ProbeCheck& check, const std::vector<FeatureAccessibility>& cones,
                  const std::vector<std::size_t>& columns) {
  // Directions are judged by the exact test of the probe's geometry at every point of the
  // feature (exact cones answer for themselves): docs/design.md §2, Solids, for what blocks.
  return [&probe, &check, &cones, columns](const Vec3& d) {
    ProbeState st;
    st.setupDirection = st.tipDirection = d;
    const auto geometry = probe.geometry(st);
    boost::dynamic_bitset<> row(columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const FeatureAccessibility& r = cones[columns[c]];
      row[c] = r.gac->representation() != "cubemap"
                   ? r.gac->contains(d)
                   : std::all_of(r.points.begin(), r.points.end(), [&](const Vec3& p) { return check.free(geometry, p, d); });
    }
    return row;
  };
}

SetupPlan coverSetups(const InspectionProblem& problem, const std::vector<std::size_t>& accessible, CandidateSet cand, ApproachCheck* approach,
                      const Termination& stop, ProgressReporter& progress, const PipCheck* moves) {
  const std::vector<Feature>& features = problem.features;
  SetCoverSolver& solver = *problem.solver;
  SetupPlan plan;
  plan.assigned.assign(features.size(), -1);
  plan.candidates = cand.summary;
  // Every pair's clearance (the second level of the objective); none known counts as 0.
  if (cand.clearance.size() != cand.problem.rows.size())
    cand.clearance.assign(cand.problem.rows.size(), std::vector<double>(accessible.size(), 0.0));
  const ClearanceTable& clear = cand.clearance;
  SetCoverResult cover;
  // Columns still in play (indices into `accessible`): approach failures can take a feature's
  // last candidate away.
  std::vector<std::size_t> active(accessible.size());
  for (std::size_t c = 0; c < active.size(); ++c) active[c] = c;
  std::vector<std::size_t> order;
  std::set<std::size_t> movesFailed;  // columns that lost a row to a probing move
  // The cover problem over the active columns, with only the pairs of clearance >= floor.
  auto coverProblem = [&](double floor) {
    SetCoverProblem cp;
    cp.columns = active.size();
    for (std::size_t r = 0; r < cand.problem.rows.size(); ++r) {
      boost::dynamic_bitset<> row(active.size());
      for (std::size_t i = 0; i < active.size(); ++i) row[i] = cand.problem.rows[r].test(active[i]) && clear[r][active[i]] >= floor;
      cp.rows.push_back(std::move(row));
    }
    return cp;
  };
  // Checks each active column's preferred pair in `chosen` (probing moves, approach); a failing
  // pair leaves its row. True when one failed.
  auto verifyAssignment = [&](const std::vector<std::size_t>& chosen) {
    if (!approach && !moves) return false;
    // Each active column's preferred setup (an index into `chosen`), in the probe state it gives.
    struct Preferred {
      std::size_t setup;
      ProbeState state;
    };
    std::vector<std::optional<Preferred>> preferred;
    for (auto c : active) {
      const auto first = preferredSetup(cand, clear, chosen, features[accessible[c]], c);
      if (!first) {
        preferred.emplace_back();
        continue;
      }
      ProbeState st;
      st.setupDirection = st.tipDirection = cand.directions[chosen[*first]];
      preferred.push_back(Preferred{*first, st});
    }
    // In a distributed run, the approach checks the loop below makes (the preferred pairs whose
    // probing moves are free) are made first, together, over the ranks.
    if (approach && distributed(problem.cluster.get())) {
      std::vector<std::pair<std::size_t, ProbeState>> wanted;
      for (std::size_t k = 0; k < active.size(); ++k)
        if (preferred[k] && (!moves || !(*moves)(accessible[active[k]], preferred[k]->state)))
          wanted.emplace_back(accessible[active[k]], preferred[k]->state);
      approach->prefetch(wanted, problem.cluster.get(), progress);
    }
    bool changed = false;
    for (std::size_t k = 0; k < active.size(); ++k) {
      if (!preferred[k]) continue;
      const std::size_t c = active[k], s = preferred[k]->setup;
      const ProbeState& st = preferred[k]->state;
      std::optional<std::string> why;
      if (moves) why = (*moves)(accessible[c], st);
      if (moves && why) {
        ++plan.movesRejected;
        plan.movesRejections.push_back({accessible[c], cand.directions[chosen[s]], std::nullopt, *why});
        movesFailed.insert(c);
      } else if (approach) {
        why = approach->failure(accessible[c], st);
        if (why) {
          ++plan.approachRejected;
          plan.approachRejections.push_back({accessible[c], cand.directions[chosen[s]], std::nullopt, *why});
        }
      }
      if (why) {
        cand.problem.rows[chosen[s]].reset(c);
        changed = true;
      }
    }
    return changed;
  };
  // Level 1: the fewest setups.
  while (!active.empty()) {
    ++plan.approachRounds;
    const SetCoverProblem cp = coverProblem(-1.0);
    progress.begin("set cover (" + solver.pluginName() + ")", 1);
    cover = solver.solve(cp, stop);
    progress.end();
    if (cover.status == SetCoverStatus::Infeasible) {
      plan.warnings.push_back("candidate directions do not cover every accessible feature: " + cover.note);
      progress.message(plan.warnings.back());
    }
    order = largestFirst(cp, cover.chosen);
    if (!verifyAssignment(order)) break;
    std::vector<std::size_t> next;
    for (auto c : active) {
      bool any = false;
      for (const auto& row : cand.problem.rows) any = any || row.test(c);
      if (any) {
        next.push_back(c);
      } else if (movesFailed.count(c) && !approach) {
        plan.unmeasurable.push_back({accessible[c], "in every candidate setup that serves it, a probing move (along the normal "
                                                    "or up the ram) would hit a body"});
      } else {
        plan.unapproachable.push_back(accessible[c]);
        plan.warnings.push_back("feature '" + features[accessible[c]].name +
                                "': accessible, but no candidate setup gives free probing moves and a verified approach");
        progress.message(plan.warnings.back());
      }
    }
    active = next;
  }
  if (accessible.empty()) {
    cover.status = SetCoverStatus::Optimal;
    cover.note = "no accessible feature";
  }
  // The plan's clearance: the smallest over its features of the preferred setup's clearance.
  auto planClearance = [&](const std::vector<std::size_t>& chosen) {
    double least = M_PI;
    for (auto c : active)
      if (const auto s = preferredSetup(cand, clear, chosen, features[accessible[c]], c)) least = std::min(least, clear[chosen[*s]][c]);
    return least;
  };
  // Level 2: among covers of as few setups, the largest clearance — the largest of the pairs'
  // clearances at which a cover of that size still exists (bisection; proven when every solve
  // that ruled a floor out was proven).
  double clearance = active.empty() ? 0.0 : planClearance(order);
  bool clearanceProven = cover.optimal();
  if (!active.empty() && cover.status != SetCoverStatus::Infeasible && cover.status != SetCoverStatus::Stopped) {
    const std::size_t k = cover.chosen.size();
    std::vector<double> floors;
    for (std::size_t r = 0; r < cand.problem.rows.size(); ++r)
      for (auto c : active)
        if (cand.problem.rows[r].test(c) && clear[r][c] > clearance) floors.push_back(clear[r][c]);
    std::sort(floors.begin(), floors.end());
    floors.erase(std::unique(floors.begin(), floors.end()), floors.end());
    progress.begin("clearance level (" + solver.pluginName() + ")", 1);
    // A cover of at most k setups whose pairs all have clearance >= floor, verified.
    auto attempt = [&](double floor) -> std::optional<SetCoverResult> {
      for (;;) {
        const SetCoverProblem cp = coverProblem(floor);
        boost::dynamic_bitset<> reach(cp.columns);
        for (const auto& row : cp.rows) reach |= row;
        if (reach.count() != cp.columns) return std::nullopt;  // a column with no such pair: ruled out
        SetCoverResult tried = solver.solve(cp, stop);
        if (tried.status == SetCoverStatus::Stopped) throw InterruptedError("stopped while maximising the clearance");
        if (tried.chosen.size() > k) {
          if (!tried.optimal() && tried.lowerBound <= static_cast<double>(k) + 1e-9) clearanceProven = false;
          return std::nullopt;
        }
        const auto chosen = largestFirst(cp, tried.chosen);
        if (!verifyAssignment(chosen)) {
          tried.chosen = chosen;
          return tried;
        }
      }
    };
    std::ptrdiff_t lo = -1, hi = static_cast<std::ptrdiff_t>(floors.size()) - 1;
    while (lo < hi) {
      const std::ptrdiff_t mid = (lo + hi + 1) / 2;
      if (auto found = attempt(floors[static_cast<std::size_t>(mid)])) {
        lo = mid;
        order = found->chosen;
        // The size and its proof stay those of level 1.
        cover.chosen = found->chosen;
        clearance = planClearance(order);
        while (lo + 1 < static_cast<std::ptrdiff_t>(floors.size()) && floors[static_cast<std::size_t>(lo + 1)] <= clearance) ++lo;
      } else {
        hi = mid - 1;
      }
    }
    progress.end();
  }

  std::vector<bool> inPlay(accessible.size(), false);
  for (auto c : active) inPlay[c] = true;
  for (auto c : active)
    if (const auto s = preferredSetup(cand, clear, order, features[accessible[c]], c)) plan.assigned[accessible[c]] = static_cast<int>(*s);
  const Segment seg = problem.probe->segment();
  for (std::size_t s = 0; s < order.size(); ++s) {
    const auto& row = cand.problem.rows[order[s]];
    Setup setup;
    setup.direction = cand.directions[order[s]];
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (!row.test(c) || !inPlay[c]) continue;
      const std::size_t f = accessible[c];
      setup.covers.push_back(f);
      if (plan.assigned[f] != static_cast<int>(s)) continue;
      setup.features.push_back(f);
      Pip pip;
      pip.feature = f;
      pip.setup = s;
      pip.setupDirection = setup.direction;
      pip.state.setupDirection = pip.state.tipDirection = setup.direction;
      pip.clearanceDeg = clear[order[s]][c] * 180.0 / M_PI;
      if (std::isfinite(seg.far)) pip.tipLength = seg.far;
      if (approach) pip.approach = approach->outcome(f, pip.state);
      plan.pips.push_back(std::move(pip));
    }
    plan.setups.push_back(std::move(setup));
  }
  CoverSummary& cs = plan.cover;
  cs.solver = solver.pluginName();
  cs.size = cover.chosen.size();
  cs.cost = cover.cost;
  cs.lowerBound = cover.lowerBound;
  cs.optimal = cover.optimal();
  cs.status = cover.status;
  cs.note = cover.note;
  cs.clearanceDeg = plan.pips.empty() ? 0.0 : clearance * 180.0 / M_PI;
  cs.objective = "setups, then the largest clearance_deg (the smallest of the PIPs')";
  cs.levels = {{"setups", static_cast<double>(cs.size), cs.optimal}, {"clearance_deg", cs.clearanceDeg, cs.optimal && clearanceProven}};
  return plan;
}

RowTest ruledRows(const ProbeModel& probe, const SetupRules& rules, const std::vector<Feature>& features,
                  const std::vector<FeatureAccessibility>& cones, const std::vector<std::size_t>& columns, RowTest inner) {
  return [&probe, &rules, &features, &cones, columns, inner = std::move(inner)](const Vec3& d) {
    if (rules.outOfVolume(d)) return boost::dynamic_bitset<>(columns.size());  // the part does not fit: no feature
    boost::dynamic_bitset<> row = inner(d);
    ProbeState st;
    st.setupDirection = st.tipDirection = d.normalized();
    const auto geometry = probe.geometry(st);  // once per direction, for every column
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (row.test(c) && rules.check(geometry, st.setupDirection, st, features[columns[c]], cones[columns[c]].points) != RuleBreak::None)
        row.reset(c);
    return row;
  };
}

void dropUnreachedColumns(CandidateSet& cand, std::vector<std::size_t>& columns, const InspectionProblem& problem,
                          const SetupRules& rules, const std::vector<FeatureAccessibility>& cones, const RowTest& plain,
                          std::vector<Unmeasurable>& out) {
  boost::dynamic_bitset<> reached(columns.size());
  for (const auto& row : cand.problem.rows) reached |= row;
  if (reached.count() == columns.size()) return;
  // Every setup direction offered: the stable, axis or listed ones (the problem's candidate
  // directions, as planInspection sets them), or with a cube map the candidates kept.
  const std::vector<Vec3>& offered = problem.setups.from != SetupSource::Any ? problem.candidates.directions : cand.directions;
  std::vector<boost::dynamic_bitset<>> plainRows;
  for (const auto& d : offered) plainRows.push_back(plain(d.normalized()));
  const std::string source = problem.setups.from == SetupSource::Any ? std::string("candidate setup directions")
                                                                    : std::string("setup directions (from: ") +
                                                                          toString(problem.setups.from) + ")";
  std::vector<std::size_t> keep;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (reached.test(c)) {
      keep.push_back(c);
      continue;
    }
    const std::size_t f = columns[c];
    std::size_t inCone = 0, table = 0, angle = 0, volume = 0;
    double bestAngle = 180.0;
    std::string misfit;  // why the part does not fit one of them
    for (std::size_t k = 0; k < offered.size(); ++k) {
      if (!plainRows[k].test(c)) continue;
      ++inCone;
      if (const auto why = rules.outOfVolume(offered[k])) {
        ++volume;
        if (misfit.empty()) misfit = *why;
        continue;
      }
      ProbeState st;
      st.setupDirection = st.tipDirection = offered[k].normalized();
      const RuleBreak why = rules.check(*problem.probe, st.setupDirection, st, problem.features[f], cones[f].points);
      if (why == RuleBreak::Table) ++table;
      if (why == RuleBreak::ProbeAngle) ++angle;
      bestAngle = std::min(bestAngle, SetupRules::probeAngleDeg(st.tipDirection, problem.features[f]));
    }
    std::string reason;
    if (inCone == 0) {
      reason = "none of the " + std::to_string(offered.size()) + " " + source + " lies in its cone";
    } else if (volume == inCone) {
      reason = "in each of the " + std::to_string(inCone) + " " + source + " in its cone " + misfit;
    } else if (angle == 0) {
      reason = "in each of the " + std::to_string(inCone - volume) + " " + source +
               " in its cone the probe would reach below the table top (the face rests on the table or lies within the "
               "ball's reach of it)";
    } else {
      std::ostringstream a;
      a.precision(3);
      a << "the stylus would meet a surface normal at " << bestAngle << "° or more, over max_probe_angle_deg ("
        << problem.setups.maxProbeAngleDeg << "°), in " << angle << " of the " << inCone << " " << source << " in its cone"
        << (table > 0 ? ", and reach below the table top in " + std::to_string(table) : std::string());
      reason = a.str();
    }
    if (volume > 0 && volume < inCone) reason += "; in the other " + std::to_string(volume) + " " + misfit;
    out.push_back({f, reason});
  }
  for (auto& row : cand.problem.rows) {
    boost::dynamic_bitset<> r(keep.size());
    for (std::size_t i = 0; i < keep.size(); ++i) r[i] = row.test(keep[i]);
    row = std::move(r);
  }
  for (auto& row : cand.clearance) {
    std::vector<double> r(keep.size());
    for (std::size_t i = 0; i < keep.size(); ++i) r[i] = keep[i] < row.size() ? row[keep[i]] : 0.0;
    row = std::move(r);
  }
  cand.problem.columns = keep.size();
  std::vector<std::size_t> next;
  for (auto c : keep) next.push_back(columns[c]);
  columns = std::move(next);
}

}  // namespace vantage::planning

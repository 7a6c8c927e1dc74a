// Planning for bent probes and articulating heads: setups (ram directions v2) and per-feature
// tip orientations chosen together. Candidate setups come from the features' D2 cones; for each,
// the probe says which of its states (tip directions, head angles) are usable for which feature.
// The cover minimises setups first, distinct (setup, orientation) pairs second and the tilts of
// the orientations from the ram axis (the head's A angles) third: a set cover whose rows are
// (setup, state) pairs, each costing 1 plus its tilt in degrees / (180 (rows + 1)) — less than 1
// over any selection — grouped by setup at a charge larger than any possible count of
// orientations. Every PIP of the plan is then checked exactly (segments against every triangle);
// a state that fails is removed and the cover solved again. Last, among the covers of that cost,
// the largest clearance (the smallest over the PIPs of the tip direction's angular distance to the
// boundary of the feature's D1): solved again with only the clearer pairs until none is left.
#include <algorithm>
#include <chrono>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include "vantage/BentProbe.h"
#include "vantage/Parallel.h"
#include "vantage/planning/Clearance.h"
#include "vantage/planning/Distribution.h"
#include "vantage/planning/Steps.h"

namespace vantage::planning {
namespace {

struct RowState {
  std::size_t setup;  ///< index into the candidate setups
  ProbeState state;
};

/// The orientation's tilt from the ram axis, degrees (an articulating head's A angle).
double tiltDeg(const ProbeState& st, const Vec3& up) {
  return std::acos(std::clamp(st.tipDirection.normalized().dot(up.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

std::vector<Vec3> candidateSetups(const CandidateOptions& options, const std::vector<FeatureAccessibility>& acc,
                                  CandidateSummary& summary) {
  std::vector<Vec3> out;
  if (!options.directions.empty()) {
    for (const auto& d : options.directions) out.push_back(d.normalized());
    summary.kind = "list";
    summary.directions = out.size();
    return out;
  }
  const int n = options.resolution > 0 ? options.resolution : 8;
  // The six axis directions (how parts are usually set up) and the pixel centres of a cube map,
  // where they lie in some feature's D2.
  std::vector<Vec3> raw = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
  for (int face = 0; face < cubemap::kFaces; ++face)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) raw.push_back(cubemap::pixelCenter(face, r, c, n));
  std::set<std::tuple<double, double, double>> seen;
  for (const auto& d : raw) {
    if (!seen.emplace(d.x(), d.y(), d.z()).second) continue;
    if (std::any_of(acc.begin(), acc.end(), [&](const FeatureAccessibility& a) { return a.gac->contains(d); }))
      out.push_back(d);
  }
  summary.kind = "cubemap";
  summary.resolution = n;
  summary.directions = static_cast<std::size_t>(6) * n * n;
  summary.axes = 6;
  summary.inSomeD2 = out.size();
  return out;
}

// The usable states of the setups over the cluster's ranks, in chunks of about an eighth of a
// rank's share (a setup's depth map of the scene is the work), in the order of the setups; each
// rank has the accessible features' results from `common` (encodeAccessibility).
std::vector<std::vector<boost::dynamic_bitset<>>> dealtUsableStates(const InspectionProblem& problem,
                                                                    const std::vector<FeatureAccessibility>& accessible,
                                                                    const std::string& common, std::span<const Vec3> setups,
                                                                    const Termination& stop, ProgressReporter& progress) {
  const PointChunks chunks = pointChunks(setups, static_cast<std::size_t>(problem.cluster->ranks()), 1);
  std::vector<std::vector<boost::dynamic_bitset<>>> out;
  out.reserve(setups.size());
  problem.cluster->deal(
      "bent-states", "probe states per setup (" + problem.probe->pluginName() + ")", common, chunks.payloads, chunks.counts,
      [&](const std::string& payload) { return bentStatesChunk(problem, accessible, stop, payload); },
      [&](std::size_t k, const std::string& result) {
        for (auto& setup : decodeUsableStates(result, chunks.counts[k], accessible.size())) out.push_back(std::move(setup));
      },
      [&](std::size_t k) { return "the usable probe states of setups " + chunks.range(k); }, stop, progress);
  return out;
}

}  // namespace

SetupPlan planBentSetups(const InspectionProblem& problem, const std::vector<FeatureAccessibility>& results,
                         ApproachCheck* approach, const Termination& stop, ProgressReporter& progress,
                         const SetupRules* rules, const PipCheck* moves) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  ProbeModel& probe = *problem.probe;
  SetCoverSolver& solver = *problem.solver;
  const std::vector<Feature>& features = problem.features;
  const ProbeContext ctx{*problem.scene, *problem.backend, *problem.cones, stop, progress};
  SetupPlan plan;
  plan.cover.bent = true;
  plan.cover.solver = solver.pluginName();
  plan.assigned.assign(features.size(), -1);

  std::vector<std::size_t> accessible;
  std::vector<FeatureAccessibility> accResults;
  for (std::size_t f = 0; f < features.size(); ++f)
    if (!results[f].gac->isEmpty()) {
      accessible.push_back(f);
      accResults.push_back(results[f]);
    }
  const bool listed = !problem.candidates.directions.empty();
  std::vector<Vec3> setups = candidateSetups(problem.candidates, accResults, plan.candidates);

  // Rows: (setup, state) with the accessible features it serves.
  std::vector<RowState> rowStates;
  std::vector<boost::dynamic_bitset<>> rows;
  // Per accessible feature, the usable (setup, state) pairs a rule took away, by rule.
  std::vector<std::size_t> tableBroken(accessible.size(), 0), angleBroken(accessible.size(), 0), volumeBroken(accessible.size(), 0);
  std::string misfit;  // why the part does not fit one candidate setup's measuring volume
  // Every (setup, state) may become a row: bounded before the work, then evaluated in batches of
  // about a million states so that the states themselves never fill the memory.
  const ResourceLimits& limits = problem.limits;
  // What every rank's chunk of a distributed run needs: the accessible features' results.
  const bool dealt = distributed(problem.cluster.get());
  const std::string common = dealt ? encodeAccessibility(accResults) : std::string();
  auto evaluate = [&](std::size_t first) {
    const std::size_t perSetup = std::max<std::size_t>(1, probe.states(setups[first], accResults).size());
    {
      MemoryEstimate estimate;
      estimate.add("cones and scene (now)", peakMemoryBytes());
      const double perRow = sizeof(RowState) + sizeof(boost::dynamic_bitset<>) + accessible.size() / 8.0 + 64;
      estimate.add("probe states x setups (" + std::to_string(perSetup) + " x " + std::to_string(setups.size() - first) + ")",
                   static_cast<double>(perSetup) * static_cast<double>(setups.size() - first) * perRow);
      checkMemory(limits, estimate);
    }
    const std::size_t step = std::max<std::size_t>(1, (std::size_t{1} << 20) / perSetup);
    for (std::size_t from = first; from < setups.size(); from += step) {
    const std::span<const Vec3> batch(setups.data() + from, std::min(step, setups.size() - from));
    ctx.progress.begin("probe states per setup (" + probe.pluginName() + ")", batch.size());
    std::vector<std::vector<ProbeState>> states;
    for (std::size_t s = 0; s < batch.size(); ++s) {
      if (ctx.stop()) throw InterruptedError("stopped while listing probe states");
      ctx.progress.advance(s);
      states.push_back(probe.states(batch[s], accResults));
    }
    // (Dealt, the states are tested under the deal's own stage.)
    if (dealt) ctx.progress.end();
    std::vector<std::vector<boost::dynamic_bitset<>>> usable;
    try {
      usable = dealt ? dealtUsableStates(problem, accResults, common, batch, stop, ctx.progress)
                     : probe.usableStatesBatch(ctx, accResults, batch, states);
    } catch (const RankFailure&) {
      throw;
    } catch (const InterruptedError& e) {
      // A probe may be stopped between its setups (a generic "stopped" of its thread pool) or
      // within one: the message names the stage either way.
      const std::string what = e.what();
      if (what.find("probe states") != std::string::npos) throw;
      throw InterruptedError("stopped while testing probe states (" + what + ")");
    }
    if (usable.size() != batch.size())
      throw PluginError("probe '" + probe.pluginName() + "' returned state sets for " + std::to_string(usable.size()) +
                        " of " + std::to_string(batch.size()) + " setups");
    for (std::size_t s = 0; s < batch.size(); ++s) {
      if (usable[s].size() != accResults.size())
        throw PluginError("probe '" + probe.pluginName() + "' returned " + std::to_string(usable[s].size()) +
                          " state sets for " + std::to_string(accResults.size()) + " features");
      // A setup in which the part does not fit the measuring volume serves nothing.
      const auto outside = rules ? rules->outOfVolume(batch[s]) : std::nullopt;
      if (outside && misfit.empty()) misfit = *outside;
      for (std::size_t k = 0; k < states[s].size(); ++k) {
        if ((k & 4095) == 4095 && ctx.stop()) throw InterruptedError("stopped while testing probe states against the setup rules");
        std::optional<std::vector<ProbePrimitive>> geometry;  // the state's, asked for once
        boost::dynamic_bitset<> row(accessible.size());
        for (std::size_t c = 0; c < accessible.size(); ++c) {
          if (usable[s][c].size() != states[s].size())
            throw PluginError("probe '" + probe.pluginName() + "' returned a state set of the wrong size");
          row[c] = usable[s][c].test(k);
          if (!row[c] || !rules) continue;
          if (outside) {
            row[c] = false;
            ++volumeBroken[c];
            continue;
          }
          if (!geometry) geometry = probe.geometry(states[s][k]);
          const RuleBreak why = rules->check(*geometry, batch[s], states[s][k], features[accessible[c]], accResults[c].points);
          if (why == RuleBreak::None) continue;
          row[c] = false;
          ++(why == RuleBreak::Table ? tableBroken : angleBroken)[c];
        }
        if (row.none()) continue;
        rows.push_back(std::move(row));
        rowStates.push_back({from + s, states[s][k]});
      }
    }
    if (!dealt) ctx.progress.end();
    }
  };
  if (!accessible.empty()) {
    evaluate(0);
    // Second pass: features no candidate serves get their own sampled tip directions as setups
    // where the straight ram lies in their D2 (A = 0 on a head: the stylus along the ram).
    if (!listed) {
      boost::dynamic_bitset<> servedSoFar(accessible.size());
      for (const auto& r : rows) servedSoFar |= r;
      const std::size_t first = setups.size();
      std::set<std::tuple<double, double, double>> seen;
      for (const auto& d : setups) seen.emplace(d.x(), d.y(), d.z());
      for (std::size_t c = 0; c < accessible.size(); ++c) {
        if (servedSoFar.test(c)) continue;
        for (const auto& v : accResults[c].tipSamples)
          if (accResults[c].gac->contains(v) && seen.emplace(v.x(), v.y(), v.z()).second) setups.push_back(v);
      }
      plan.candidates.tipSamples = setups.size() - first;
      if (setups.size() > first) evaluate(first);
    }
  }
  plan.candidates.setupStatePairs = rows.size();
  const auto t1 = Clock::now();

  // Columns: accessible features some row serves.
  boost::dynamic_bitset<> served(accessible.size());
  for (const auto& r : rows) served |= r;
  std::vector<std::size_t> columns;  // index into `accessible`
  for (std::size_t c = 0; c < accessible.size(); ++c) {
    if (served.test(c)) {
      columns.push_back(c);
    } else if (tableBroken[c] + angleBroken[c] + volumeBroken[c] > 0) {
      std::string why = "every usable setup and tip orientation breaks a rule: ";
      if (angleBroken[c] > 0)
        why += std::to_string(angleBroken[c]) + " put the stylus over max_probe_angle_deg (" +
               std::to_string(static_cast<int>(std::lround(problem.setups.maxProbeAngleDeg))) + "°) of a surface normal";
      if (tableBroken[c] > 0)
        why += std::string(angleBroken[c] > 0 ? ", " : "") + std::to_string(tableBroken[c]) + " reach below the table top";
      if (volumeBroken[c] > 0)
        why += std::string(angleBroken[c] + tableBroken[c] > 0 ? ", " : "") + std::to_string(volumeBroken[c]) +
               " are in setups where " + misfit;
      plan.unmeasurable.push_back({accessible[c], why});
    } else {
      plan.unplanned.push_back(accessible[c]);
      plan.warnings.push_back("feature '" + features[accessible[c]].name +
                              "': D2 is not empty, but no candidate setup and tip orientation passed the ram test");
    }
  }
  auto projected = [&](const boost::dynamic_bitset<>& row) {
    boost::dynamic_bitset<> out(columns.size());
    for (std::size_t i = 0; i < columns.size(); ++i) out[i] = row.test(columns[i]);
    return out;
  };

  // Solve, check every PIP exactly, drop failing (row, feature) pairs, solve again.
  const bent::SegmentIndex obstacles(ObstacleSet::all(ctx.scene));
  SetCoverResult cover;
  std::vector<std::size_t> kept;
  SetCoverProblem cp;
  std::size_t rounds = 0, rejected = 0;
  // The third level: every row's tilt, weighted so that all of them together cost less than one
  // orientation.
  std::vector<double> tilts;
  for (const auto& rs : rowStates) tilts.push_back(tiltDeg(rs.state, setups[rs.setup]));
  const double tiltWeight = 1.0 / (180.0 * static_cast<double>(rowStates.size() + 1));
  std::map<std::pair<std::size_t, std::size_t>, std::string> refused;  // (row, feature) -> body hit
  std::set<std::pair<std::size_t, std::size_t>> verified;               // (row, column) known free
  // Exact check of one (row, column) pair; a failure removes the feature from the row.
  auto verifyPair = [&](std::size_t r, std::size_t c) {
    if (verified.count({r, c})) return true;
    const RowState& rs = rowStates[r];
    const std::size_t f = accessible[c];
    for (const auto& p : results[f].points) {
      const std::string hit = bent::collision(obstacles, p, rs.state.tipDirection, setups[rs.setup], probe.tipLength());
      if (!hit.empty()) {
        rows[r].reset(c);
        refused[{r, f}] = hit;
        return false;
      }
    }
    verified.insert({r, c});
    return true;
  };
  double verifySeconds = 0;
  std::set<std::size_t> approachFailed;  // columns that lost a row to an approach failure
  std::set<std::size_t> movesFailed;     // columns that lost a row to a probing move
  // Columns that lost every row leave the plan.
  auto dropLostColumns = [&] {
    boost::dynamic_bitset<> still(accessible.size());
    for (const auto& r : rows) still |= r;
    std::vector<std::size_t> next;
    for (auto c : columns) {
      if (still.test(c)) {
        next.push_back(c);
      } else if (movesFailed.count(c) && !approachFailed.count(c)) {
        plan.unmeasurable.push_back({accessible[c], "every usable setup and tip orientation that serves it has a probing move "
                                                    "(along the normal or up the ram) that would hit a body"});
      } else if (approachFailed.count(c)) {
        plan.unapproachable.push_back(accessible[c]);
        plan.warnings.push_back("feature '" + features[accessible[c]].name +
                                "': accessible, but no usable state gives a verified approach path");
      } else {
        plan.unplanned.push_back(accessible[c]);
        plan.warnings.push_back("feature '" + features[accessible[c]].name +
                                "': every usable state failed the exact collision check");
      }
    }
    columns = next;
  };
  // The last level: each (row, feature) pair's clearance, the tip direction's angular distance
  // to the boundary of the feature's D1 (ConeClearance), worked out once for every pair.
  std::vector<std::optional<ConeClearance>> tipClearance(accessible.size());
  for (std::size_t c = 0; c < accessible.size(); ++c)
    if (accResults[c].tipCone) tipClearance[c].emplace(*accResults[c].tipCone);
  std::vector<std::vector<std::pair<std::size_t, double>>> pairClearance(rows.size());  // by column, ascending
  parallelFor(rows.size(), 0, Termination(), NullProgress::instance(), [&](std::size_t r) {
    for (std::size_t c = rows[r].find_first(); c != boost::dynamic_bitset<>::npos; c = rows[r].find_next(c))
      pairClearance[r].emplace_back(c, tipClearance[c] ? (*tipClearance[c])(rowStates[r].state.tipDirection) : 0.0);
  });
  auto clearanceOf = [&](std::size_t r, std::size_t c) {
    const auto& list = pairClearance[r];
    const auto it = std::lower_bound(list.begin(), list.end(), c, [](const auto& x, std::size_t v) { return x.first < v; });
    return it != list.end() && it->first == c ? it->second : 0.0;
  };
  // Builds cp and kept over the columns from the rows' pairs of clearance above `floor` (every
  // pair when floor < 0), every pair the cover may use checked exactly first; false when a check
  // failed (the rows changed: build again).
  auto build = [&](double floor) {
    SetCoverProblem all;
    all.columns = columns.size();
    std::vector<std::size_t> groupOf(setups.size(), setups.size());
    std::size_t groups = 0;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      boost::dynamic_bitset<> row = projected(rows[r]);
      if (floor >= 0.0)
        for (std::size_t i = 0; i < columns.size(); ++i)
          if (row.test(i) && !(clearanceOf(r, columns[i]) > floor)) row.reset(i);
      all.rows.push_back(std::move(row));
      std::size_t& g = groupOf[rowStates[r].setup];
      if (g == setups.size()) g = groups++;
      all.groups.push_back(g);
    }
    all.groupCosts.assign(groups, static_cast<double>(columns.size() + 1));
    for (std::size_t r = 0; r < rows.size(); ++r) all.costs.push_back(1.0 + tiltWeight * tilts[r]);
    kept = setcover::nonDominatedRows(all);
    cp = SetCoverProblem{};
    cp.columns = all.columns;
    std::vector<std::size_t> compact(groups, groups);
    std::size_t used = 0;
    for (auto k : kept) {
      cp.rows.push_back(all.rows[k]);
      cp.costs.push_back(all.costs[k]);
      std::size_t& g = compact[all.groups[k]];
      if (g == groups) g = used++;
      cp.groups.push_back(g);
    }
    cp.groupCosts.assign(used, static_cast<double>(columns.size() + 1));
    const auto tp = Clock::now();
    bool failed = false;
    for (std::size_t k = 0; k < kept.size(); ++k)
      for (std::size_t i = 0; i < columns.size(); ++i)
        if (cp.rows[k].test(i) && !verifyPair(kept[k], columns[i])) {
          ++rejected;
          failed = true;
        }
    verifySeconds += std::chrono::duration<double>(Clock::now() - tp).count();
    return !failed;
  };
  // Checks every pair of the cover's rows (exactly, then the probing moves, then the approach);
  // true when one failed (the rows changed).
  auto checkChosen = [&]() {
    const auto tv = Clock::now();
    bool changed = false;
    // A failing feature has all its rows checked at once, so the next cover avoids them all.
    auto sweep = [&](std::size_t c) {
      for (std::size_t r = 0; r < rows.size(); ++r)
        if (rows[r].test(c) && !verifyPair(r, c)) ++rejected;
    };
    // In a distributed run, the approach checks the loop below makes (the pairs checked exactly
    // already whose probing moves are free) are made first, together, over the ranks.
    if (approach && dealt) {
      std::vector<std::pair<std::size_t, ProbeState>> wanted;
      for (std::size_t r : cover.chosen)
        for (std::size_t i = 0; i < columns.size(); ++i) {
          if (!cp.rows[r].test(i) || !rows[kept[r]].test(columns[i]) || !verified.count({kept[r], columns[i]})) continue;
          const ProbeState& st = rowStates[kept[r]].state;
          if (!moves || !(*moves)(accessible[columns[i]], st)) wanted.emplace_back(accessible[columns[i]], st);
        }
      approach->prefetch(wanted, problem.cluster.get(), ctx.progress);
    }
    for (std::size_t r : cover.chosen) {
      for (std::size_t i = 0; i < columns.size(); ++i) {
        if (!cp.rows[r].test(i) || !rows[kept[r]].test(columns[i])) continue;
        if (!verifyPair(kept[r], columns[i])) {
          ++rejected;
          sweep(columns[i]);
          changed = true;
          continue;
        }
        const RowState& rs = rowStates[kept[r]];
        if (moves) {
          // A feature whose moves fail in one state has them checked in every state of its rows
          // at once (as a failing exact check is swept): one cover round per feature, not one
          // per state tried.
          auto movesFree = [&](std::size_t row) {
            const RowState& st = rowStates[row];
            const auto why = (*moves)(accessible[columns[i]], st.state);
            if (!why) return true;
            rows[row].reset(columns[i]);
            ++plan.movesRejected;
            plan.movesRejections.push_back({accessible[columns[i]], setups[st.setup], st.state.tipDirection, *why});
            return false;
          };
          if (!movesFree(kept[r])) {
            movesFailed.insert(columns[i]);
            for (std::size_t other = 0; other < rows.size(); ++other) {
              if (other == kept[r] || !rows[other].test(columns[i])) continue;
              if (!verifyPair(other, columns[i])) ++rejected;
              else movesFree(other);
            }
            changed = true;
            continue;
          }
        }
        if (!approach) continue;
        if (const auto why = approach->failure(accessible[columns[i]], rs.state)) {
          rows[kept[r]].reset(columns[i]);
          approachFailed.insert(columns[i]);
          ++plan.approachRejected;
          plan.approachRejections.push_back({accessible[columns[i]], setups[rs.setup], rs.state.tipDirection, *why});
          changed = true;
        }
      }
    }
    verifySeconds += std::chrono::duration<double>(Clock::now() - tv).count();
    return changed;
  };
  while (!columns.empty()) {
    ++rounds;
    if (!build(-1.0)) {
      dropLostColumns();
      continue;
    }
    plan.candidates.nonDominatedPairs = kept.size();
    ctx.progress.begin("setup and orientation cover (" + solver.pluginName() + ")", 1);
    cover = solver.solve(cp, ctx.stop);
    ctx.progress.end();
    if (cover.status == SetCoverStatus::Infeasible || cover.status == SetCoverStatus::Stopped) break;
    if (!checkChosen()) break;
    dropLostColumns();
  }
  // Each column's row among the cover's: the largest clearance, then the least tilt (the
  // earlier row among equals); cover.chosen.size() where none serves it.
  auto servedFromOf = [&]() {
    std::vector<std::size_t> from(columns.size(), cp.rows.size());
    for (auto r : cover.chosen)
      for (std::size_t i = 0; i < columns.size(); ++i) {
        if (!cp.rows[r].test(i)) continue;
        const std::size_t b = from[i];
        if (b == cp.rows.size()) {
          from[i] = r;
          continue;
        }
        const double cr = clearanceOf(kept[r], columns[i]), cb = clearanceOf(kept[b], columns[i]);
        if (cr > cb || (cr == cb && cp.costs[r] < cp.costs[b])) from[i] = r;
      }
    return from;
  };
  auto planClearance = [&]() {
    double least = M_PI;
    const auto from = servedFromOf();
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (from[i] < cp.rows.size()) least = std::min(least, clearanceOf(kept[from[i]], columns[i]));
    return least;
  };
  // Among the covers of the same cost (setups, orientations, tilt), the largest clearance: the
  // cover is solved again with only the pairs clearer than the plan's, until none of that cost
  // is left (proven when every such solve was).
  bool clearanceProven = cover.optimal();
  double clearanceSeconds = 0.0;
  double clearance = columns.empty() ? 0.0 : planClearance();
  if (!columns.empty() && (cover.status == SetCoverStatus::Optimal || cover.status == SetCoverStatus::Feasible)) {
    const auto tc = Clock::now();
    const double verifiedBefore = verifySeconds;  // the checks in this phase count as verify time
    ctx.progress.begin("clearance level (" + solver.pluginName() + ")", 1);
    const double cost = cover.cost, tolerance = 1e-9 * std::max(1.0, cost);
    const SetCoverResult levelled = cover;
    SetCoverResult bestCover = cover;
    SetCoverProblem bestCp = cp;
    std::vector<std::size_t> bestKept = kept;
    // Whether every column has a pair clearer than `floor` left (before building the problem).
    auto reachable = [&](double floor) {
      std::vector<bool> reach(accessible.size(), false);
      for (std::size_t r = 0; r < rows.size(); ++r)
        for (const auto& [c, value] : pairClearance[r])
          if (value > floor && rows[r].test(c)) reach[c] = true;
      return std::all_of(columns.begin(), columns.end(), [&](std::size_t c) { return reach[c]; });
    };
    for (;;) {
      if (!reachable(clearance)) break;  // a feature with no clearer pair: proven
      if (!build(clearance)) continue;
      boost::dynamic_bitset<> reach(cp.columns);
      for (const auto& row : cp.rows) reach |= row;
      if (reach.count() != cp.columns) break;  // every clearer pair of a feature failed its check: proven
      SetCoverResult tried = solver.solve(cp, ctx.stop);
      if (tried.status == SetCoverStatus::Stopped) throw InterruptedError("stopped while maximising the clearance");
      if (tried.status == SetCoverStatus::Infeasible) break;
      if (tried.cost > cost + tolerance) {
        if (!tried.optimal() && tried.lowerBound <= cost + tolerance) clearanceProven = false;
        break;
      }
      cover = tried;
      if (checkChosen()) continue;  // a pair of it failed: solve again at the same floor
      const double better = planClearance();
      if (!(better > clearance)) break;
      clearance = better;
      bestCover = cover;
      bestCp = cp;
      bestKept = kept;
    }
    // The cost, its bound and proof stay those of the levels before.
    bestCover.status = levelled.status;
    bestCover.lowerBound = levelled.lowerBound;
    bestCover.note = levelled.note;
    cover = std::move(bestCover);
    cp = std::move(bestCp);
    kept = std::move(bestKept);
    ctx.progress.end();
    clearanceSeconds = std::chrono::duration<double>(Clock::now() - tc).count() - (verifySeconds - verifiedBefore);
  }
  const auto t2 = Clock::now();

  // Setups (largest first) and PIPs: each feature to the first chosen row that serves it.
  std::vector<std::size_t> chosen = columns.empty() ? std::vector<std::size_t>{} : cover.chosen;
  std::map<std::size_t, std::vector<std::size_t>> bySetup;  // setup -> chosen rows (into problem)
  for (auto r : chosen) bySetup[rowStates[kept[r]].setup].push_back(r);
  std::vector<std::pair<std::size_t, std::vector<std::size_t>>> order(bySetup.begin(), bySetup.end());
  auto servedBy = [&](const std::vector<std::size_t>& rs) {
    boost::dynamic_bitset<> u(columns.size());
    for (auto r : rs) u |= cp.rows[r];
    return u.count();
  };
  std::stable_sort(order.begin(), order.end(), [&](const auto& a, const auto& b) { return servedBy(a.second) > servedBy(b.second); });
  // Each feature to the chosen row that serves it with the largest clearance, then the least tilt.
  const std::vector<std::size_t> servedFrom = servedFromOf();
  std::size_t orientations = 0;
  double tiltTotal = 0.0;
  for (std::size_t si = 0; si < order.size(); ++si) {
    Setup setup;
    setup.direction = setups[order[si].first];
    boost::dynamic_bitset<> all(columns.size());
    for (auto r : order[si].second) all |= cp.rows[r];
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (all.test(i)) setup.covers.push_back(accessible[columns[i]]);
    for (auto r : order[si].second) {
      const ProbeState& st = rowStates[kept[r]].state;
      Orientation mine{st, {}};
      for (std::size_t i = 0; i < columns.size(); ++i) {
        const std::size_t f = accessible[columns[i]];
        if (servedFrom[i] != r || plan.assigned[f] >= 0) continue;
        plan.assigned[f] = static_cast<int>(si);
        setup.features.push_back(f);
        mine.features.push_back(f);
        Pip pip;
        pip.feature = f;
        pip.setup = si;
        pip.setupDirection = setup.direction;
        pip.state = st;
        pip.tipLength = probe.tipLength();
        pip.bent = true;
        pip.clearanceDeg = clearanceOf(kept[r], columns[i]) * 180.0 / M_PI;
        if (const ConePtr prime = probe.tipConeForSetup(ctx, results[f], setup.direction)) pip.tipConeSolidAngle = prime->solidAngle();
        if (approach) pip.approach = approach->outcome(f, st);
        plan.pips.push_back(std::move(pip));
      }
      if (mine.features.empty()) continue;
      ++orientations;
      tiltTotal += tilts[kept[r]];
      setup.orientations.push_back(std::move(mine));
    }
    plan.setups.push_back(std::move(setup));
  }
  const double charge = static_cast<double>(columns.size() + 1);
  CoverSummary& cs = plan.cover;
  cs.size = order.size();
  cs.orientations = orientations;
  cs.cost = columns.empty() ? 0.0 : cover.cost;
  cs.lowerBound = columns.empty() ? 0.0 : cover.lowerBound;
  cs.setupLowerBound = columns.empty() ? 0.0 : std::floor(cover.lowerBound / charge);
  cs.optimal = columns.empty() || cover.optimal();
  cs.status = columns.empty() ? SetCoverStatus::Optimal : cover.status;
  cs.objective = "setups x " + std::to_string(static_cast<long long>(charge)) + " + orientations + tilt_deg / " +
                 std::to_string(static_cast<long long>(180 * (rowStates.size() + 1))) +
                 ", then the largest clearance_deg (the smallest of the PIPs')";
  cs.tiltDeg = tiltTotal;
  {
    // A level is proven when the bound leaves no room below it once the levels before it are
    // met: setups when floor(bound / charge) reaches them, orientations when the bound less the
    // setups' charges exceeds one fewer, the tilt only with the whole cover proven.
    const double setupsLeft = cs.lowerBound - static_cast<double>(cs.size) * charge;
    const bool setupsProven = cs.optimal || cs.setupLowerBound >= static_cast<double>(cs.size);
    const bool orientationsProven = cs.optimal || (setupsProven && setupsLeft > static_cast<double>(orientations) - 1.0 + 1e-9);
    cs.clearanceDeg = plan.pips.empty() ? 0.0 : clearance * 180.0 / M_PI;
    cs.levels = {{"setups", static_cast<double>(cs.size), setupsProven},
                 {"orientations", static_cast<double>(orientations), orientationsProven},
                 {"tilt_deg", tiltTotal, cs.optimal},
                 {"clearance_deg", cs.clearanceDeg, cs.optimal && clearanceProven}};
  }
  cs.note = columns.empty() ? std::string("nothing to plan") : cover.note;
  cs.rounds = rounds;
  cs.rejectedStates = rejected;
  for (const auto& [key, body] : refused) cs.collisions.push_back({key.second, body});
  if (cover.status == SetCoverStatus::Infeasible) plan.warnings.push_back("the cover is infeasible: " + cover.note);
  plan.timings = {{"states", std::chrono::duration<double>(t1 - t0).count()},
                  {"cover", std::chrono::duration<double>(t2 - t1).count() - verifySeconds - clearanceSeconds},
                  {"clearance", clearanceSeconds},
                  {"verify", verifySeconds},
                  {"pips", std::chrono::duration<double>(Clock::now() - t2).count()}};
  return plan;
}

}  // namespace vantage::planning

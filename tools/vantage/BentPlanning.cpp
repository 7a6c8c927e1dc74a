// Planning for bent probes and articulating heads: setups (ram directions v2) and per-feature
// tip orientations chosen together. Candidate setups come from the features' D2 cones; for each,
// the probe says which of its states (tip directions, head angles) are usable for which feature.
// The cover minimises setups first and distinct (setup, orientation) pairs second: a set cover
// whose rows are (setup, state) pairs, each costing 1, grouped by setup at a charge larger than
// any possible count of orientations. Every PIP of the plan is then checked exactly (segments
// against every triangle); a state that fails is removed and the cover solved again.
#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <tuple>

#include "BentPlanning.h"
#include "Limits.h"
#include "vantage/BentProbe.h"

namespace vantage::app {
namespace {

struct RowState {
  std::size_t setup;  ///< index into the candidate setups
  ProbeState state;
};

std::vector<Vec3> candidateSetups(const ConfigNode& root, const std::vector<FeatureAccessibility>& acc,
                                  nlohmann::json& report) {
  ConfigNode node = root["candidates"];
  std::vector<Vec3> out;
  if (node.defined() && node["directions"].defined()) {
    node.allowOnly({"directions"});
    out = node["directions"].asVec3List();
    if (out.empty()) node["directions"].fail("at least one direction is needed");
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (out[i].norm() < 1e-12) node["directions"].at(i).fail("a direction may not be the zero vector");
      out[i].normalize();
    }
    report = {{"kind", "list"}, {"directions", out.size()}};
    return out;
  }
  int n = 8;
  if (node.defined()) {
    node.allowOnly({"resolution"});
    n = static_cast<int>(node.require("resolution").asInt(1, 256));
  }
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
  report = {{"kind", "cubemap"}, {"resolution", n}, {"directions", 6 * n * n}, {"axes", 6}, {"in_some_d2", out.size()}};
  return out;
}

}  // namespace

BentPlan planBent(const ConfigNode& root, ProbeModel& probe, const ProbeContext& ctx, const std::vector<Feature>& features,
                  const std::vector<FeatureAccessibility>& results, SetCoverSolver& solver, ApproachCheck* approach) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  BentPlan plan;
  plan.assigned.assign(features.size(), -1);
  plan.setupOf.assign(features.size(), Vec3::Zero());

  std::vector<std::size_t> accessible;
  std::vector<FeatureAccessibility> accResults;
  for (std::size_t f = 0; f < features.size(); ++f)
    if (!results[f].gac->isEmpty()) {
      accessible.push_back(f);
      accResults.push_back(results[f]);
    }
  const bool listed = root["candidates"].defined() && root["candidates"]["directions"].defined();
  std::vector<Vec3> setups = candidateSetups(root, accResults, plan.candidates);

  // Rows: (setup, state) with the accessible features it serves.
  std::vector<RowState> rowStates;
  std::vector<boost::dynamic_bitset<>> rows;
  // Every (setup, state) may become a row: bounded before the work, then evaluated in batches of
  // about a million states so that the states themselves never fill the memory.
  const ResourceLimits limits = loadLimits(root);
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
    for (const auto& v2 : batch) {
      if (ctx.stop()) throw InterruptedError("stopped while listing probe states");
      states.push_back(probe.states(v2, accResults));
    }
    const auto usable = probe.usableStatesBatch(ctx, accResults, batch, states);
    if (usable.size() != batch.size())
      throw PluginError("probe '" + probe.pluginName() + "' returned state sets for " + std::to_string(usable.size()) +
                        " of " + std::to_string(batch.size()) + " setups");
    for (std::size_t s = 0; s < batch.size(); ++s) {
      if (usable[s].size() != accResults.size())
        throw PluginError("probe '" + probe.pluginName() + "' returned " + std::to_string(usable[s].size()) +
                          " state sets for " + std::to_string(accResults.size()) + " features");
      for (std::size_t k = 0; k < states[s].size(); ++k) {
        boost::dynamic_bitset<> row(accessible.size());
        for (std::size_t c = 0; c < accessible.size(); ++c) {
          if (usable[s][c].size() != states[s].size())
            throw PluginError("probe '" + probe.pluginName() + "' returned a state set of the wrong size");
          row[c] = usable[s][c].test(k);
        }
        if (row.none()) continue;
        rows.push_back(std::move(row));
        rowStates.push_back({from + s, states[s][k]});
      }
    }
    ctx.progress.end();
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
      plan.candidates["tip_samples"] = setups.size() - first;
      if (setups.size() > first) evaluate(first);
    }
  }
  plan.candidates["setup_state_pairs"] = rows.size();
  const auto t1 = Clock::now();

  // Columns: accessible features some row serves.
  boost::dynamic_bitset<> served(accessible.size());
  for (const auto& r : rows) served |= r;
  std::vector<std::size_t> columns;  // index into `accessible`
  for (std::size_t c = 0; c < accessible.size(); ++c) {
    if (served.test(c)) {
      columns.push_back(c);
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
  SetCoverProblem problem;
  std::size_t rounds = 0, rejected = 0;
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
  std::size_t approachRejected = 0;
  nlohmann::json approachRejections = nlohmann::json::array();
  // Columns that lost every row leave the plan.
  auto dropLostColumns = [&] {
    boost::dynamic_bitset<> still(accessible.size());
    for (const auto& r : rows) still |= r;
    std::vector<std::size_t> next;
    for (auto c : columns) {
      if (still.test(c)) {
        next.push_back(c);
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
  while (!columns.empty()) {
    ++rounds;
    SetCoverProblem all;
    all.columns = columns.size();
    std::vector<std::size_t> groupOf(setups.size(), setups.size());
    std::size_t groups = 0;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      all.rows.push_back(projected(rows[r]));
      std::size_t& g = groupOf[rowStates[r].setup];
      if (g == setups.size()) g = groups++;
      all.groups.push_back(g);
    }
    all.groupCosts.assign(groups, static_cast<double>(columns.size() + 1));
    all.costs.assign(rows.size(), 1.0);
    kept = setcover::nonDominatedRows(all);
    problem = SetCoverProblem{};
    problem.columns = all.columns;
    std::vector<std::size_t> compact(groups, groups);
    std::size_t used = 0;
    for (auto k : kept) {
      problem.rows.push_back(all.rows[k]);
      problem.costs.push_back(1.0);
      std::size_t& g = compact[all.groups[k]];
      if (g == groups) g = used++;
      problem.groups.push_back(g);
    }
    problem.groupCosts.assign(used, static_cast<double>(columns.size() + 1));
    plan.candidates["non_dominated_pairs"] = kept.size();
    {
      // Every pair this cover may use is checked exactly before solving; a failure changes the
      // rows (and which dominate), so the problem is built again.
      const auto tp = Clock::now();
      bool failed = false;
      for (auto k : kept)
        for (auto c : columns)
          if (rows[k].test(c) && !verifyPair(k, c)) {
            ++rejected;
            failed = true;
          }
      verifySeconds += std::chrono::duration<double>(Clock::now() - tp).count();
      if (failed) {
        dropLostColumns();
        continue;
      }
    }
    ctx.progress.begin("setup and orientation cover (" + solver.pluginName() + ")", 1);
    cover = solver.solve(problem, ctx.stop);
    ctx.progress.end();
    if (cover.status == SetCoverStatus::Infeasible || cover.status == SetCoverStatus::Stopped) break;

    const auto tv = Clock::now();
    bool changed = false;
    // A failing feature has all its rows checked at once, so the next cover avoids them all.
    auto sweep = [&](std::size_t c) {
      for (std::size_t r = 0; r < rows.size(); ++r)
        if (rows[r].test(c) && !verifyPair(r, c)) ++rejected;
    };
    for (std::size_t r : cover.chosen) {
      for (std::size_t i = 0; i < columns.size(); ++i) {
        if (!problem.rows[r].test(i) || !rows[kept[r]].test(columns[i])) continue;
        if (!verifyPair(kept[r], columns[i])) {
          ++rejected;
          sweep(columns[i]);
          changed = true;
          continue;
        }
        if (!approach) continue;
        const RowState& rs = rowStates[kept[r]];
        if (const auto why = approach->failure(accessible[columns[i]], rs.state)) {
          rows[kept[r]].reset(columns[i]);
          approachFailed.insert(columns[i]);
          ++approachRejected;
          approachRejections.push_back({{"feature", features[accessible[columns[i]]].name},
                                        {"setup_direction", toJson(setups[rs.setup])},
                                        {"tip_direction", toJson(rs.state.tipDirection)},
                                        {"reason", *why}});
          changed = true;
        }
      }
    }
    verifySeconds += std::chrono::duration<double>(Clock::now() - tv).count();
    if (!changed) break;
    dropLostColumns();
  }
  const auto t2 = Clock::now();

  // Setups (largest first) and PIPs: each feature to the first chosen row that serves it.
  std::vector<std::size_t> chosen = columns.empty() ? std::vector<std::size_t>{} : cover.chosen;
  std::map<std::size_t, std::vector<std::size_t>> bySetup;  // setup -> chosen rows (into problem)
  for (auto r : chosen) bySetup[rowStates[kept[r]].setup].push_back(r);
  std::vector<std::pair<std::size_t, std::vector<std::size_t>>> order(bySetup.begin(), bySetup.end());
  auto servedBy = [&](const std::vector<std::size_t>& rs) {
    boost::dynamic_bitset<> u(columns.size());
    for (auto r : rs) u |= problem.rows[r];
    return u.count();
  };
  std::stable_sort(order.begin(), order.end(), [&](const auto& a, const auto& b) { return servedBy(a.second) > servedBy(b.second); });
  plan.setups = nlohmann::json::array();
  plan.pips = nlohmann::json::array();
  std::size_t orientations = 0;
  for (std::size_t si = 0; si < order.size(); ++si) {
    const Vec3 v2 = setups[order[si].first];
    nlohmann::json names = nlohmann::json::array(), servesAll = nlohmann::json::array(), states = nlohmann::json::array();
    boost::dynamic_bitset<> all(columns.size());
    for (auto r : order[si].second) all |= problem.rows[r];
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (all.test(i)) servesAll.push_back(features[accessible[columns[i]]].name);
    for (auto r : order[si].second) {
      const ProbeState& st = rowStates[kept[r]].state;
      nlohmann::json mine = nlohmann::json::array();
      for (std::size_t i = 0; i < columns.size(); ++i) {
        const std::size_t f = accessible[columns[i]];
        if (!problem.rows[r].test(i) || plan.assigned[f] >= 0) continue;
        plan.assigned[f] = static_cast<int>(si);
        plan.setupOf[f] = v2;
        names.push_back(features[f].name);
        mine.push_back(features[f].name);
        nlohmann::json pts = nlohmann::json::array();
        for (const auto& p : results[f].points) pts.push_back(toJson(p));
        const ConePtr prime = probe.tipConeForSetup(ctx, results[f], v2);
        plan.pips.push_back({{"feature", features[f].name},
                             {"setup", si},
                             {"setup_direction", toJson(v2)},
                             {"head_angles", st.indexed ? nlohmann::json::array({st.headA, st.headB}) : nlohmann::json(nullptr)},
                             {"tip_direction", toJson(st.tipDirection)},
                             {"tip_length", probe.tipLength()},
                             {"points", pts},
                             {"verified", true},
                             {"d1_prime_solid_angle_sr", prime ? nlohmann::json(prime->solidAngle()) : nlohmann::json(nullptr)}});
        if (approach) plan.pips.back()["approach"] = approach->report(f, st);
      }
      if (mine.empty()) continue;
      ++orientations;
      states.push_back({{"head_angles", st.indexed ? nlohmann::json::array({st.headA, st.headB}) : nlohmann::json(nullptr)},
                        {"tip_direction", toJson(st.tipDirection)},
                        {"features", mine}});
    }
    plan.setups.push_back({{"direction", toJson(v2)}, {"features", names}, {"covers", servesAll}, {"orientations", states}});
  }
  plan.setupCount = order.size();
  plan.orientationCount = orientations;
  const double charge = static_cast<double>(columns.size() + 1);
  plan.optimal = columns.empty() || cover.optimal();
  plan.cover = {{"solver", solver.pluginName()},
                {"size", order.size()},
                {"orientations", orientations},
                {"cost", columns.empty() ? 0.0 : cover.cost},
                {"lower_bound", columns.empty() ? 0.0 : cover.lowerBound},
                {"setup_lower_bound", columns.empty() ? 0.0 : std::floor(cover.lowerBound / charge)},
                {"optimal", plan.optimal},
                {"status", columns.empty() ? "optimal" : toString(cover.status)},
                {"objective", "setups x " + std::to_string(static_cast<long long>(charge)) + " + orientations"},
                {"note", columns.empty() ? std::string("nothing to plan") : cover.note},
                {"rounds", rounds},
                {"rejected_states", rejected}};
  plan.cover["approach_rejected"] = approachRejected;
  plan.cover["approach_rejections"] = approachRejections;
  nlohmann::json rejections = nlohmann::json::array();
  for (const auto& [key, body] : refused) rejections.push_back({{"feature", features[key.second].name}, {"body", body}});
  plan.cover["rejections"] = rejections;
  if (cover.status == SetCoverStatus::Infeasible) plan.warnings.push_back("the cover is infeasible: " + cover.note);
  plan.lowerBound = columns.empty() ? 0.0 : std::floor(cover.lowerBound / charge);
  plan.timings = {{"states", std::chrono::duration<double>(t1 - t0).count()},
                  {"cover", std::chrono::duration<double>(t2 - t1).count() - verifySeconds},
                  {"verify", verifySeconds},
                  {"pips", std::chrono::duration<double>(Clock::now() - t2).count()}};
  return plan;
}

}  // namespace vantage::app

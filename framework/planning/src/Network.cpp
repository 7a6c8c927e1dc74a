// Station networks (vantage/planning/Network.h): links between positions through shared reference
// points, and the fewest stations that cover the targets and form one network.
#include "vantage/planning/Network.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>

#include "vantage/Error.h"

namespace vantage::planning {
namespace {

using Blocks = std::vector<boost::dynamic_bitset<>::block_type>;

Blocks blocksOf(const boost::dynamic_bitset<>& bits) {
  Blocks out;
  out.reserve(bits.num_blocks());
  boost::to_block_range(bits, std::back_inserter(out));
  return out;
}

std::size_t commonCount(const Blocks& a, const Blocks& b) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) n += static_cast<std::size_t>(__builtin_popcountl(a[k] & b[k]));
  return n;
}

/// Per column: how many of the chosen rows hold it.
std::vector<std::size_t> heldBy(const std::vector<boost::dynamic_bitset<>>& rows, const std::vector<std::size_t>& chosen,
                                std::size_t columns) {
  std::vector<std::size_t> got(columns, 0);
  for (auto r : chosen)
    for (auto c = rows[r].find_first(); c != boost::dynamic_bitset<>::npos; c = rows[r].find_next(c)) ++got[c];
  return got;
}

/// How many columns the held counts meet as often as they are asked for.
std::size_t columnsMet(const std::vector<std::size_t>& got, const std::vector<std::size_t>& need) {
  std::size_t met = 0;
  for (std::size_t c = 0; c < need.size(); ++c) met += need[c] > 0 && got[c] >= need[c];
  return met;
}
std::size_t columnsMet(const std::vector<boost::dynamic_bitset<>>& rows, const std::vector<std::size_t>& chosen,
                       const std::vector<std::size_t>& need) {
  return columnsMet(heldBy(rows, chosen, need.size()), need);
}

std::size_t columnsAsked(const std::vector<std::size_t>& need) {
  return static_cast<std::size_t>(std::count_if(need.begin(), need.end(), [](std::size_t n) { return n > 0; }));
}

/// Grows `chosen` (rows of `rows`, nodes of `graph`) until every column is met and the chosen rows
/// are connected, then drops what is no longer needed. False when no path joins two parts.
bool repair(std::vector<std::size_t>& chosen, const std::vector<boost::dynamic_bitset<>>& rows,
            const std::vector<std::size_t>& need, const std::vector<std::vector<std::size_t>>* graph,
            const std::vector<char>& allowed) {
  std::vector<char> in(rows.size(), 0);
  for (auto r : chosen) in[r] = 1;
  const std::size_t asked = columnsAsked(need);
  // Redundancy: the row that meets most of what is still missing, until nothing is.
  for (auto got = heldBy(rows, chosen, need.size()); columnsMet(got, need) < asked; got = heldBy(rows, chosen, need.size())) {
    std::size_t best = rows.size(), bestGain = 0;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      if (in[r] || !allowed[r]) continue;
      std::size_t gain = 0;
      for (auto c = rows[r].find_first(); c != boost::dynamic_bitset<>::npos; c = rows[r].find_next(c)) gain += got[c] < need[c];
      if (gain > bestGain) {
        bestGain = gain;
        best = r;
      }
    }
    if (best == rows.size()) return false;
    in[best] = 1;
    chosen.push_back(best);
  }
  if (graph) {
    // Joins the part of the first station to the nearest other chosen station by a shortest path.
    while (true) {
      const auto parts = connectedParts(*graph, chosen);
      if (parts.size() <= 1) break;
      std::vector<char> inFirst(rows.size(), 0);
      for (auto r : parts.front()) inFirst[r] = 1;
      std::vector<std::size_t> from(rows.size(), std::numeric_limits<std::size_t>::max());
      std::deque<std::size_t> queue(parts.front().begin(), parts.front().end());
      for (auto r : parts.front()) from[r] = r;
      std::size_t reached = rows.size();
      while (!queue.empty() && reached == rows.size()) {
        const std::size_t u = queue.front();
        queue.pop_front();
        for (auto v : (*graph)[u]) {
          if (from[v] != std::numeric_limits<std::size_t>::max() || !allowed[v]) continue;
          from[v] = u;
          if (in[v]) {
            reached = v;
            break;
          }
          queue.push_back(v);
        }
      }
      if (reached == rows.size()) return false;
      for (std::size_t v = from[reached]; !inFirst[v]; v = from[v]) {
        in[v] = 1;
        chosen.push_back(v);
      }
    }
  }
  // Drops stations, the last added first, while the rest still meets every column and connects.
  std::sort(chosen.begin(), chosen.end());
  for (std::size_t k = chosen.size(); k-- > 0;) {
    std::vector<std::size_t> without = chosen;
    without.erase(without.begin() + static_cast<std::ptrdiff_t>(k));
    if (without.empty() || columnsMet(rows, without, need) < asked) continue;
    if (graph && connectedParts(*graph, without).size() > 1) continue;
    chosen = without;
  }
  return true;
}

}  // namespace

std::vector<std::size_t> targetDemands(const std::vector<boost::dynamic_bitset<>>& rows, std::size_t columns,
                                       std::size_t redundancy) {
  std::vector<std::size_t> held(columns, 0);
  for (const auto& r : rows)
    for (auto c = r.find_first(); c != boost::dynamic_bitset<>::npos; c = r.find_next(c)) ++held[c];
  for (auto& h : held) h = std::min(h, std::max<std::size_t>(redundancy, 1));
  return held;
}

bool offOneLine(const std::vector<Vec3>& points, double minOffset) {
  if (points.size() < 3) return false;
  std::size_t a = 0, b = 1;
  double far = -1;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j)
      if (const double d = (points[i] - points[j]).squaredNorm(); d > far) {
        far = d;
        a = i;
        b = j;
      }
  if (std::sqrt(far) < minOffset) return false;
  const Vec3 axis = (points[b] - points[a]).normalized();
  for (const auto& p : points) {
    const Vec3 d = p - points[a];
    if ((d - d.dot(axis) * axis).norm() >= minOffset) return true;
  }
  return false;
}

std::vector<std::size_t> linkOf(const boost::dynamic_bitset<>& a, const boost::dynamic_bitset<>& b,
                                const std::vector<Vec3>& referencePoints, std::size_t sharedPoints, double minOffset) {
  const boost::dynamic_bitset<> both = a & b;
  if (sharedPoints == 0 || both.count() < sharedPoints) return {};
  std::vector<std::size_t> shared;
  std::vector<Vec3> points;
  for (auto c = both.find_first(); c != boost::dynamic_bitset<>::npos; c = both.find_next(c)) {
    shared.push_back(c);
    points.push_back(referencePoints.at(c));
  }
  return offOneLine(points, minOffset) ? shared : std::vector<std::size_t>{};
}

std::vector<std::vector<std::size_t>> linkGraph(const std::vector<boost::dynamic_bitset<>>& referenceRows,
                                                const std::vector<Vec3>& referencePoints, std::size_t sharedPoints,
                                                double minOffset, const Termination& stop) {
  const std::size_t n = referenceRows.size();
  std::vector<std::vector<std::size_t>> graph(n);
  if (sharedPoints == 0) return graph;
  std::vector<Blocks> blocks;
  blocks.reserve(n);
  for (const auto& r : referenceRows) blocks.push_back(blocksOf(r));
  std::map<Blocks, bool> offLine;  // the same shared set recurs between many pairs
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 64 == 63 && stop()) throw InterruptedError("stopped while linking the positions");
    if (referenceRows[i].count() < sharedPoints) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (commonCount(blocks[i], blocks[j]) < sharedPoints) continue;
      Blocks both(blocks[i].size());
      for (std::size_t k = 0; k < both.size(); ++k) both[k] = blocks[i][k] & blocks[j][k];
      auto it = offLine.find(both);
      if (it == offLine.end())
        it = offLine.emplace(both, !linkOf(referenceRows[i], referenceRows[j], referencePoints, sharedPoints, minOffset).empty()).first;
      if (!it->second) continue;
      graph[i].push_back(j);
      graph[j].push_back(i);
    }
  }
  return graph;
}

std::vector<std::vector<std::size_t>> connectedParts(const std::vector<std::vector<std::size_t>>& graph,
                                                     const std::vector<std::size_t>& nodes) {
  std::vector<char> member(graph.size(), 0), done(graph.size(), 0);
  for (auto v : nodes) member.at(v) = 1;
  std::vector<std::size_t> sorted = nodes;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::vector<std::size_t>> parts;
  for (auto start : sorted) {
    if (done[start]) continue;
    std::vector<std::size_t> part{start};
    done[start] = 1;
    for (std::size_t k = 0; k < part.size(); ++k)
      for (auto v : graph[part[k]])
        if (member[v] && !done[v]) {
          done[v] = 1;
          part.push_back(v);
        }
    std::sort(part.begin(), part.end());
    parts.push_back(std::move(part));
  }
  return parts;
}

NetworkCover networkCover(const std::vector<boost::dynamic_bitset<>>& targetRows,
                          const std::vector<boost::dynamic_bitset<>>& referenceRows,
                          const std::vector<Vec3>& referencePoints, const Registration& registration, double minOffset,
                          SetCoverSolver& solver, const Termination& stop, ProgressReporter& progress,
                          const std::vector<std::size_t>& demand) {
  NetworkCover out;
  const bool linking = registration.required();
  std::size_t r = std::max<std::size_t>(registration.redundancy, 1);
  const std::size_t k = registration.sharedPoints;
  if (linking && referenceRows.size() != targetRows.size())
    throw InputError("", "station network: " + std::to_string(referenceRows.size()) + " reference rows for " +
                             std::to_string(targetRows.size()) + " positions");
  if (targetRows.empty()) {
    out.status = SetCoverStatus::Infeasible;
    out.note = "no observation positions";
    return out;
  }
  const std::size_t columns = targetRows.front().size();
  if (!demand.empty() && demand.size() != columns)
    throw InputError("", "station network: " + std::to_string(demand.size()) + " demands for " + std::to_string(columns) + " targets");
  const std::vector<std::size_t> need = demand.empty() ? targetDemands(targetRows, columns, r) : demand;
  for (auto n : need) r = std::max(r, n);  // the dominance below keeps as many dominated rows as are asked for
  const std::size_t asked = columnsAsked(need);
  // Some target needs this many stations: no cover is smaller.
  const double atLeast = static_cast<double>(*std::max_element(need.begin(), need.end()));
  if (asked == 0) {
    out.status = SetCoverStatus::Optimal;
    out.connected = true;
    out.note = "no target is seen from any position";
    return out;
  }

  // 1. Candidates: rows that r others do not dominate (a dominated row can be swapped for one of
  // its dominators, which covers and links at least as much), most seen first.
  progress.message("station network: choosing candidate positions");
  auto weight = [&](std::size_t i) { return targetRows[i].count() + (linking ? referenceRows[i].count() : 0); };
  std::vector<std::size_t> order(targetRows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return weight(a) > weight(b); });
  std::vector<std::size_t> kept;
  for (std::size_t n = 0; n < order.size(); ++n) {
    if (n % 256 == 255 && stop()) throw InterruptedError("stopped while choosing the candidate positions");
    const std::size_t i = order[n];
    if (targetRows[i].none() && (!linking || referenceRows[i].count() < k)) continue;
    std::size_t dominators = 0;
    for (auto j : kept)
      if (targetRows[i].is_subset_of(targetRows[j]) && (!linking || referenceRows[i].is_subset_of(referenceRows[j])))
        if (++dominators >= r) break;
    if (dominators < r) kept.push_back(i);
  }
  std::sort(kept.begin(), kept.end());
  out.candidates = kept.size();

  // 2. The link graph among the candidates, and its parts that could hold a network alone.
  std::vector<boost::dynamic_bitset<>> rows, refs;
  for (auto i : kept) {
    rows.push_back(targetRows[i]);
    if (linking) refs.push_back(referenceRows[i]);
  }
  std::vector<std::vector<std::size_t>> graph;
  std::vector<std::vector<std::size_t>> parts;
  std::vector<std::size_t> all(kept.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  if (linking) {
    progress.message("station network: linking " + std::to_string(kept.size()) + " candidate positions");
    graph = linkGraph(refs, referencePoints, k, minOffset, stop);
    parts = connectedParts(graph, all);
  } else {
    parts = {all};
  }
  std::vector<std::vector<std::size_t>> feasible;
  std::size_t bestMet = 0, bestSize = 0;
  for (const auto& p : parts) {
    const std::size_t met = columnsMet(rows, p, need);
    if (met > bestMet) {
      bestMet = met;
      bestSize = p.size();
    }
    if (met == asked) feasible.push_back(p);
  }
  if (feasible.empty()) {
    out.status = SetCoverStatus::Infeasible;
    out.note = "no network of linked positions sees every seen target" + std::string(r > 1 ? " as often as asked" : "") +
               ": the best one (" + std::to_string(bestSize) + " positions, of " + std::to_string(parts.size()) +
               " networks) meets " + std::to_string(bestMet) + " of " + std::to_string(asked) + " targets";
    return out;
  }
  std::vector<char> allowed(rows.size(), 0);
  for (const auto& p : feasible)
    for (auto v : p) allowed[v] = 1;

  // The set-cover problem over the allowed candidates (local index l -> candidate cand[l]).
  std::vector<std::size_t> cand, local(rows.size(), std::numeric_limits<std::size_t>::max());
  for (std::size_t v = 0; v < rows.size(); ++v)
    if (allowed[v]) {
      local[v] = cand.size();
      cand.push_back(v);
    }
  std::vector<std::size_t> colOf;  // the problem's columns: the targets asked for
  for (std::size_t c = 0; c < columns; ++c)
    if (need[c] > 0) colOf.push_back(c);
  SetCoverProblem plain;
  plain.columns = colOf.size();
  for (auto v : cand) {
    boost::dynamic_bitset<> row(colOf.size());
    for (std::size_t c = 0; c < colOf.size(); ++c) row[c] = rows[v].test(colOf[c]);
    plain.rows.push_back(std::move(row));
  }
  auto finish = [&](std::vector<std::size_t> chosenLocal, SetCoverStatus status, double bound) {
    out.stations.clear();
    for (auto l : chosenLocal) out.stations.push_back(kept[cand[l]]);
    std::sort(out.stations.begin(), out.stations.end());
    out.lowerBound = bound;
    out.status = static_cast<double>(out.stations.size()) <= bound + 1e-9 ? SetCoverStatus::Optimal : status;
    out.connected = true;
    return out;
  };
  auto toCandidates = [&](const std::vector<std::size_t>& chosenLocal) {
    std::vector<std::size_t> v;
    for (auto l : chosenLocal) v.push_back(cand[l]);
    return v;
  };
  auto toLocal = [&](const std::vector<std::size_t>& candidates) {
    std::vector<std::size_t> v;
    for (auto c : candidates) v.push_back(local[c]);
    return v;
  };
  const std::vector<std::vector<std::size_t>>* links = linking ? &graph : nullptr;

  // A network grown from a cover (no side constraints asked of the solver): per feasible part,
  // the solver's cover of the part, grown into a network and pruned; the smallest wins. The
  // bound: a network lies in one part, so the smallest of the parts' plain bounds.
  auto grown = [&](std::string why) {
    std::vector<std::size_t> best;
    double bound = std::numeric_limits<double>::infinity();
    for (const auto& p : feasible) {
      SetCoverProblem sub;
      sub.columns = plain.columns;
      for (auto v : p) sub.rows.push_back(plain.rows[local[v]]);
      progress.begin("station cover (" + solver.pluginName() + ")", 1);
      const SetCoverResult res = solver.solve(sub, stop);
      progress.end();
      ++out.rounds;
      if (res.status == SetCoverStatus::Stopped) throw InterruptedError("stopped in the station cover: " + res.note);
      bound = std::min(bound, std::max(res.lowerBound, atLeast));
      std::vector<std::size_t> chosen;
      for (auto c : res.chosen) chosen.push_back(p[c]);
      if (!repair(chosen, rows, need, links, allowed)) continue;
      if (best.empty() || chosen.size() < best.size()) best = chosen;
    }
    if (best.empty()) throw PluginError("station network: no grown cover formed a network");
    out.note = why + "; " + std::to_string(best.size()) + " stations, lower bound " + std::to_string(static_cast<long>(std::ceil(bound - 1e-9)));
    return finish(toLocal(best), SetCoverStatus::Feasible, std::ceil(bound - 1e-9));
  };

  if (!solver.capabilities().constrained)
    return grown(solver.pluginName() + " takes no side constraints: a cover grown into a network by shortest paths");

  // Exact: redundancy as side constraints, then rounds of connectivity cuts. A chosen set with
  // separate parts S, T (i in S, j in T) adds sum of x over N(S) >= x_i + x_j - 1, where N(S) are
  // the candidates linked to S outside it: any network holding i and j leaves S through N(S).
  SetCoverProblem sc = plain;
  for (std::size_t c = 0; c < colOf.size(); ++c) {
    if (need[colOf[c]] < 2) continue;
    SideConstraint redundant;
    redundant.lower = static_cast<double>(need[colOf[c]]);
    for (std::size_t l = 0; l < sc.rows.size(); ++l)
      if (sc.rows[l].test(c)) redundant.terms.push_back({l, 1.0});
    sc.constraints.push_back(std::move(redundant));
  }
  std::vector<std::size_t> last;
  double lastBound = atLeast;
  const std::size_t maxRounds = std::max<std::size_t>(registration.maxRounds, 1);
  for (std::size_t round = 0; round < maxRounds; ++round) {
    if (stop()) throw InterruptedError("stopped in the station network's round " + std::to_string(round + 1));
    progress.begin("station network (" + solver.pluginName() + "), round " + std::to_string(round + 1), 1);
    const SetCoverResult res = solver.solve(sc, stop);
    progress.end();
    ++out.rounds;
    if (res.status == SetCoverStatus::Infeasible) {
      out.status = SetCoverStatus::Infeasible;
      out.note = "the solver found no network: " + res.note;
      return out;
    }
    if (res.status == SetCoverStatus::Stopped) {
      if (last.empty()) return grown("the solver stopped in round " + std::to_string(round + 1) + " (" + res.note + ")");
      break;
    }
    lastBound = std::max(lastBound, res.lowerBound);
    last = res.chosen;
    if (!linking) {
      out.note = res.note + "; every target from at least " + std::to_string(r) + " stations where it can be";
      return finish(res.chosen, res.status, res.optimal() ? static_cast<double>(res.chosen.size()) : lastBound);
    }
    const auto split = connectedParts(graph, toCandidates(res.chosen));
    if (split.size() == 1) {
      out.note = res.note + "; one network after " + std::to_string(out.rounds) + " round(s), " +
                 std::to_string(out.cuts) + " connectivity cut(s)";
      return finish(res.chosen, res.status, res.optimal() ? static_cast<double>(res.chosen.size()) : lastBound);
    }
    progress.message("station network: round " + std::to_string(round + 1) + " chose " + std::to_string(res.chosen.size()) +
                     " stations in " + std::to_string(split.size()) + " separate networks; cutting them off");
    for (std::size_t s = 0; s < split.size(); ++s) {
      const auto& S = split[s];
      const std::size_t i = S.front(), j = split[(s + 1) % split.size()].front();
      std::vector<char> inS(rows.size(), 0);
      for (auto v : S) inS[v] = 1;
      std::vector<char> seen(rows.size(), 0);
      SideConstraint cut;
      cut.lower = -1.0;
      for (auto u : S)
        for (auto v : graph[u])
          if (!inS[v] && allowed[v] && !seen[v]) {
            seen[v] = 1;
            cut.terms.push_back({local[v], 1.0});
          }
      cut.terms.push_back({local[i], -1.0});
      cut.terms.push_back({local[j], -1.0});
      sc.constraints.push_back(std::move(cut));
      ++out.cuts;
    }
  }
  // The rounds ran out: the last solution grown into a network, or one grown from a cover.
  std::vector<std::size_t> chosen = toCandidates(last);
  const std::string why = "no network within " + std::to_string(maxRounds) + " rounds of connectivity cuts (" +
                          std::to_string(out.cuts) + " cuts); the last solution grown into a network";
  if (!last.empty() && repair(chosen, rows, need, links, allowed)) {
    out.note = why + ", lower bound " + std::to_string(static_cast<long>(std::ceil(lastBound - 1e-9)));
    return finish(toLocal(chosen), SetCoverStatus::Feasible, std::ceil(lastBound - 1e-9));
  }
  return grown(why);
}

}  // namespace vantage::planning

// The measurement sequence and its cycle time (vantage/planning/Sequence.h): the move model,
// the routes between points checked against every body, and the open-path solvers.
#include "vantage/planning/Sequence.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "vantage/Approach.h"
#include "vantage/Error.h"
#include "vantage/Parallel.h"
#include "vantage/Progress.h"
#include "vantage/planning/Distribution.h"
#include "vantage/planning/Inspection.h"

namespace vantage::planning {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

const char* toString(SequenceMethod method) {
  switch (method) {
    case SequenceMethod::Optimised: return "optimised";
    case SequenceMethod::NearestNeighbour: return "nearest_neighbour";
    case SequenceMethod::FeatureOrder: return "feature_order";
  }
  return "?";
}

const char* toString(MoveKind kind) {
  switch (kind) {
    case MoveKind::Descend: return "descend";
    case MoveKind::Probe: return "probe";
    case MoveKind::Direct: return "direct";
    case MoveKind::Clearance: return "clearance";
    case MoveKind::Rise: return "rise";
    case MoveKind::Index: return "index";
    case MoveKind::Transit: return "transit";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Open paths

double pathCost(const PathProblem& problem, const std::vector<std::size_t>& order) {
  if (order.empty()) return 0.0;
  double c = problem.start[order.front()] + problem.end[order.back()];
  for (std::size_t k = 0; k + 1 < order.size(); ++k) c += problem.at(order[k], order[k + 1]);
  return c;
}

PathSolution solvePathExactly(const PathProblem& problem) {
  const std::size_t n = problem.n;
  if (n > 16) throw std::invalid_argument("solvePathExactly: " + std::to_string(n) + " nodes (at most 16)");
  PathSolution out;
  if (n == 0) {
    out.optimal = true;
    return out;
  }
  // best[mask * n + j]: the cheapest path through the nodes of `mask` that ends at j.
  const std::size_t masks = std::size_t{1} << n;
  std::vector<double> best(masks * n, kInf);
  std::vector<std::uint8_t> previous(masks * n, 0xff);
  for (std::size_t j = 0; j < n; ++j) best[(std::size_t{1} << j) * n + j] = problem.start[j];
  for (std::size_t mask = 1; mask < masks; ++mask)
    for (std::size_t j = 0; j < n; ++j) {
      if (!(mask >> j & 1)) continue;
      const double here = best[mask * n + j];
      if (here == kInf) continue;
      for (std::size_t k = 0; k < n; ++k) {
        if (mask >> k & 1) continue;
        const std::size_t next = (mask | std::size_t{1} << k) * n + k;
        const double c = here + problem.at(j, k);
        if (c < best[next]) {
          best[next] = c;
          previous[next] = static_cast<std::uint8_t>(j);
        }
      }
    }
  const std::size_t full = masks - 1;
  std::size_t last = 0;
  double total = kInf;
  for (std::size_t j = 0; j < n; ++j)
    if (best[full * n + j] + problem.end[j] < total) {
      total = best[full * n + j] + problem.end[j];
      last = j;
    }
  std::size_t mask = full;
  for (std::size_t j = last;;) {
    out.order.push_back(j);
    const std::uint8_t p = previous[mask * n + j];
    mask &= ~(std::size_t{1} << j);
    if (p == 0xff) break;
    j = p;
  }
  std::reverse(out.order.begin(), out.order.end());
  out.cost = total;
  out.lowerBound = total;
  out.optimal = true;
  return out;
}

std::vector<std::size_t> nearestNeighbourPath(const PathProblem& problem, std::size_t first) {
  std::vector<std::size_t> order;
  if (problem.n == 0) return order;
  std::vector<char> used(problem.n, 0);
  order.push_back(first);
  used[first] = 1;
  while (order.size() < problem.n) {
    std::size_t pick = problem.n;
    double c = kInf;
    for (std::size_t k = 0; k < problem.n; ++k)
      if (!used[k] && (pick == problem.n || problem.at(order.back(), k) < c)) {
        pick = k;
        c = problem.at(order.back(), k);
      }
    order.push_back(pick);
    used[pick] = 1;
  }
  return order;
}

double pathLowerBound(const PathProblem& problem) {
  const std::size_t n = problem.n;
  if (n == 0) return 0.0;
  if (n == 1) return problem.start[0] + problem.end[0];
  // Prim's minimum spanning tree over min(c_ij, c_ji): a path's edges are a spanning tree.
  std::vector<double> key(n, kInf);
  std::vector<char> in(n, 0);
  key[0] = 0.0;
  double tree = 0.0;
  for (std::size_t round = 0; round < n; ++round) {
    std::size_t u = n;
    for (std::size_t k = 0; k < n; ++k)
      if (!in[k] && (u == n || key[k] < key[u])) u = k;
    in[u] = 1;
    tree += key[u];
    for (std::size_t k = 0; k < n; ++k)
      if (!in[k]) key[k] = std::min(key[k], std::min(problem.bound(u, k), problem.bound(k, u)));
  }
  // The path begins and ends at two different nodes.
  std::size_t s1 = 0, e1 = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (problem.start[k] < problem.start[s1]) s1 = k;
    if (problem.end[k] < problem.end[e1]) e1 = k;
  }
  double ends = kInf;
  if (s1 != e1) {
    ends = problem.start[s1] + problem.end[e1];
  } else {
    for (std::size_t k = 0; k < n; ++k)
      if (k != s1) ends = std::min({ends, problem.start[s1] + problem.end[k], problem.start[k] + problem.end[e1]});
  }
  return tree + ends;
}

PathSolution solvePathHeuristically(const PathProblem& problem, const Termination& stop) {
  const std::size_t n = problem.n;
  PathSolution out;
  out.lowerBound = pathLowerBound(problem);
  if (n == 0) {
    out.optimal = true;
    return out;
  }
  // Nearest neighbour from evenly spaced starts: every node of a small problem (at most 64), as
  // many as 2^24 cost lookups allow in a large one (each start takes about n^2 / 2), at least one.
  const std::size_t starts = std::clamp<std::size_t>((std::size_t{1} << 24) / (n * n), 1, std::min<std::size_t>(n, 64));
  double bestCost = kInf;
  for (std::size_t s = 0; s < starts; ++s) {
    auto order = nearestNeighbourPath(problem, s * n / starts);
    const double c = pathCost(problem, order);
    if (c < bestCost) {
      bestCost = c;
      out.order = std::move(order);
    }
  }
  // Local search on the path between a virtual start S and end E: cc(S, j) = start[j],
  // cc(i, E) = end[i].
  const std::size_t S = n, E = n + 1;
  auto cc = [&](std::size_t a, std::size_t b) {
    if (a == S) return b == E ? 0.0 : problem.start[b];
    if (b == E) return problem.end[a];
    return problem.at(a, b);
  };
  std::vector<std::size_t> p;
  p.push_back(S);
  p.insert(p.end(), out.order.begin(), out.order.end());
  p.push_back(E);
  constexpr double kGain = 1e-9;
  const bool listed = !problem.neighbours.empty();
  // The cost of p[0..t] forwards and backwards (for a reversal's cost), and each node's place.
  std::vector<double> forward(p.size()), backward(p.size());
  std::vector<std::size_t> place(n + 2);
  auto refresh = [&] {
    forward[0] = backward[0] = 0.0;
    for (std::size_t t = 1; t < p.size(); ++t) {
      forward[t] = forward[t - 1] + cc(p[t - 1], p[t]);
      backward[t] = backward[t - 1] + ((t - 1 == 0 || t == p.size() - 1) ? cc(p[t - 1], p[t]) : cc(p[t], p[t - 1]));
    }
    for (std::size_t t = 0; t < p.size(); ++t) place[p[t]] = t;
  };
  // 2-opt: reverse p[i..j] (1 <= i < j <= n).
  auto twoOpt = [&](std::size_t i, std::size_t j) {
    const double inner = (backward[j] - backward[i]) - (forward[j] - forward[i]);
    const double delta = cc(p[i - 1], p[j]) + cc(p[i], p[j + 1]) - cc(p[i - 1], p[i]) - cc(p[j], p[j + 1]) + inner;
    if (!(delta < -kGain)) return false;
    std::reverse(p.begin() + static_cast<std::ptrdiff_t>(i), p.begin() + static_cast<std::ptrdiff_t>(j) + 1);
    refresh();
    return true;
  };
  // Or-opt: the run p[i..i+len-1], kept in its direction, between p[g] and p[g + 1] instead.
  auto orOpt = [&](std::size_t i, std::size_t len, std::size_t g) {
    if (g + 1 >= p.size() || (g + 1 >= i && g < i + len)) return false;  // the gap must lie outside the run
    const std::size_t a = p[i - 1], f = p[i], l = p[i + len - 1], b = p[i + len];
    const std::size_t x = p[g], y = p[g + 1];
    const double delta = cc(x, f) + cc(l, y) - cc(x, y) - (cc(a, f) + cc(l, b) - cc(a, b));
    if (!(delta < -kGain)) return false;
    std::vector<std::size_t> run(p.begin() + static_cast<std::ptrdiff_t>(i), p.begin() + static_cast<std::ptrdiff_t>(i + len));
    p.erase(p.begin() + static_cast<std::ptrdiff_t>(i), p.begin() + static_cast<std::ptrdiff_t>(i + len));
    const std::size_t at = g < i ? g + 1 : g + 1 - len;
    p.insert(p.begin() + static_cast<std::ptrdiff_t>(at), run.begin(), run.end());
    refresh();
    return true;
  };
  for (int pass = 0; pass < 100 && !stop(); ++pass) {
    bool improved = false;
    refresh();
    for (std::size_t i = 1; i + 1 < p.size() - 1 && !stop(); ++i) {
      if (!listed) {
        for (std::size_t j = i + 1; j < p.size() - 1; ++j) improved = twoOpt(i, j) || improved;
      } else if (p[i - 1] != S) {
        // The new edge p[i-1] -> p[j] to one of p[i-1]'s candidates.
        for (std::size_t c : problem.neighbours[p[i - 1]])
          if (place[c] > i && place[c] < p.size() - 1) improved = twoOpt(i, place[c]) || improved;
      }
    }
    for (std::size_t len = 1; len <= 3; ++len)
      for (std::size_t i = 1; i + len < p.size() && !stop(); ++i) {
        bool moved = false;
        if (!listed) {
          for (std::size_t g = 0; g + 1 < p.size() && !moved; ++g) moved = orOpt(i, len, g);
        } else {
          // After a candidate of the run's first node, or before one of its last's.
          const std::size_t f = p[i], l = p[i + len - 1];
          for (std::size_t k = 0; k < problem.neighbours[f].size() && !moved; ++k) moved = orOpt(i, len, place[problem.neighbours[f][k]]);
          for (std::size_t k = 0; k < problem.neighbours[l].size() && !moved; ++k) moved = orOpt(i, len, place[problem.neighbours[l][k]] - 1);
        }
        improved = improved || moved;
      }
    if (!improved) break;
  }
  out.order.assign(p.begin() + 1, p.end() - 1);
  out.cost = pathCost(problem, out.order);
  out.optimal = out.cost <= out.lowerBound + 1e-9 * std::max(1.0, out.cost);
  return out;
}

// ---------------------------------------------------------------------------------------------
// The move model

namespace {

/// Seconds of a route stopping at each waypoint.
double routeSeconds(const MachineModel& m, const std::vector<Vec3>& w) {
  double t = 0.0;
  for (std::size_t k = 0; k + 1 < w.size(); ++k) t += m.moveSeconds((w[k + 1] - w[k]).norm());
  return t;
}

/// The waypoints without repeats (a rise of zero length, say).
std::vector<Vec3> distinct(std::vector<Vec3> w) {
  std::vector<Vec3> out;
  for (const auto& p : w)
    if (out.empty() || (p - out.back()).norm() > 1e-12) out.push_back(p);
  return out;
}

std::vector<Vec3> joined(std::vector<Vec3> a, const std::vector<Vec3>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return distinct(std::move(a));
}

/// One point of a setup as the sequencer sees it.
struct Node {
  std::size_t pip, point, state;
  Vec3 approach, tip, clear, high;
  std::vector<Vec3> rise;  ///< approach, exit waypoints, clear
  double riseSeconds = 0, probeSeconds = 0, highSeconds = 0;
  bool verified = true, highVerified = true;
  std::string collision;
};

/// A route between two nodes, and whether it was verified.
struct Route {
  enum class Kind { Direct, Clearance, High, Index, Transit } kind = Kind::Clearance;
  double seconds = kInf;
  bool verified = true;
  std::string collision;
  std::vector<Vec3> path;  ///< a Transit's waypoints, from the first node's approach point
  std::string planner;     ///< a Transit's planner
};

class SetupSequencer {
 public:
  SetupSequencer(const InspectionProblem& problem, const SetupPlan& plan, const SetupRules& rules, const ProbeCheck& check,
                 const SequenceOptions& options, std::size_t setup)
      : plan_(plan), machine_(problem.machine), options_(options), setup_(setup) {
    up_ = plan.setups[setup].direction.normalized();
    clearance_ = rules.clearanceHeight(up_);
    top_ = clearance_ - machine_.clearance;
    tipLength_ = problem.probe->tipLength();
    if (options.plannedTransits && problem.approach) verifier_ = problem.approach.get();
    if (distributed(problem.cluster.get())) cluster_ = problem.cluster.get();
    scene_ = problem.scene.get();
    for (std::size_t k = 0; k < plan.pips.size(); ++k) {
      const Pip& pip = plan.pips[k];
      if (pip.setup != setup) continue;
      std::size_t state = 0;
      while (state < tips_.size() && (tips_[state] - pip.state.tipDirection.normalized()).norm() > 1e-9) ++state;
      if (state == tips_.size()) {
        tips_.push_back(pip.state.tipDirection.normalized());
        // Geometry asked for in this thread: plugins need not be thread-safe.
        const auto geometry = problem.probe->geometry(pip.state);
        checks_.emplace_back(geometry, check, rules, up_, pip.state.tipDirection);
        geometry_.push_back(geometry);
        states_.push_back(pip.state);
      }
      for (std::size_t i = 0; i < pip.probing.size(); ++i) addNode(k, i, state);
    }
    checkHighRises();
  }

  std::size_t size() const { return nodes_.size(); }

  /// The routes the solver prices: between every two nodes in a setup of at most
  /// SequenceOptions::allPairsUpTo, else from each node to its nearest in the same state (the
  /// others estimated, and worked out where the sequence takes them).
  void routes(const Termination& stop) {
    const std::size_t n = nodes_.size();
    acrossFree_.resize(tips_.size());
    for (std::size_t s = 0; s < tips_.size(); ++s) acrossFree_[s] = clearance_ + checks_[s].lowestOffset() > top_ + tolerance();
    dense_ = n <= options_.allPairsUpTo || options_.neighbours == 0;
    if (dense_) {
      // Both directions of a pair in one state are the same segments (the index routes are not).
      routes_.assign(n * n, Route{});
      parallelFor(n, 0, stop, NullProgress::instance(), [&](std::size_t i) {
        for (std::size_t j = 0; j < n; ++j) {
          const bool same = nodes_[i].state == nodes_[j].state;
          if (i == j || (same && j < i)) continue;
          routes_[i * n + j] = route(i, j);
          if (same) routes_[j * n + i] = routes_[i * n + j];
        }
      });
      // A setup solved exactly has its planned transits priced too: every pair of one
      // orientation whose straight move collides, asked in this thread (plugins need not be
      // thread-safe), the way back the same path reversed.
      transitsPriced_ = verifier_ && n <= options_.exactUpTo && options_.method == SequenceMethod::Optimised;
      if (!transitsPriced_) return;
      std::vector<std::pair<std::size_t, std::size_t>> pairs;
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
          const Route& r = routes_[i * n + j];
          if (nodes_[i].state == nodes_[j].state && (r.kind == Route::Kind::Clearance || r.kind == Route::Kind::High))
            pairs.emplace_back(i, j);
        }
      auto planned = transits(pairs, stop);
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        if (!planned[k]) continue;
        const auto [i, j] = pairs[k];
        routes_[i * n + j] = std::move(*planned[k]);
        Route back = routes_[i * n + j];
        std::reverse(back.path.begin(), back.path.end());
        routes_[j * n + i] = std::move(back);
      }
      return;
    }
    // Each node's nearest by approach point in its state, and the pairs they make.
    near_.assign(n, {});
    std::vector<std::vector<std::size_t>> nearest(n);
    parallelFor(n, 0, stop, NullProgress::instance(), [&](std::size_t i) {
      std::vector<std::pair<double, std::size_t>> d;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i && nodes_[j].state == nodes_[i].state) d.emplace_back((nodes_[j].approach - nodes_[i].approach).squaredNorm(), j);
      const std::size_t k = std::min(options_.neighbours, d.size());
      std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
      for (std::size_t t = 0; t < k; ++t) nearest[i].push_back(d[t].second);
    });
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j : nearest[i]) pairs.emplace_back(std::min(i, j), std::max(i, j));
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    std::vector<Route> priced(pairs.size());
    parallelFor(pairs.size(), 0, stop, NullProgress::instance(),
                            [&](std::size_t k) { priced[k] = route(pairs[k].first, pairs[k].second); });
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      near_[pairs[k].first].emplace_back(pairs[k].second, priced[k]);
      near_[pairs[k].second].emplace_back(pairs[k].first, priced[k]);
    }
    for (auto& list : near_) std::sort(list.begin(), list.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  }

  PathProblem pathProblem() const {
    PathProblem p;
    p.n = nodes_.size();
    for (std::size_t i = 0; i < p.n; ++i) {
      p.start.push_back(nodes_[i].riseSeconds);  // down from the clearance plane
      p.end.push_back(nodes_[i].riseSeconds);    // and up again at the end
    }
    if (dense_) {
      p.cost.resize(p.n * p.n, 0.0);
      for (std::size_t i = 0; i < p.n; ++i)
        for (std::size_t j = 0; j < p.n; ++j)
          if (i != j) p.cost[i * p.n + j] = routes_[i * p.n + j].seconds;
      return p;
    }
    p.costOf = [this](std::size_t i, std::size_t j) {
      const Route* r = priced(i, j);
      return r ? r->seconds : estimate(i, j);
    };
    // No route is quicker than the straight move between the approach points, nor (the high
    // route being longer) than over the clearance plane; an index route's time is its estimate.
    p.boundOf = [this](std::size_t i, std::size_t j) {
      if (const Route* r = priced(i, j)) return r->seconds;
      const double over = estimate(i, j);
      if (nodes_[i].state != nodes_[j].state || !options_.directMoves) return over;
      return std::min(over, machine_.moveSeconds((nodes_[j].approach - nodes_[i].approach).norm()));
    };
    for (const auto& list : near_) {
      p.neighbours.emplace_back();
      for (const auto& [j, r] : list) p.neighbours.back().push_back(j);
    }
    return p;
  }

  /// Whether the solver's costs are those of the routes (every pair worked out).
  bool dense() const { return dense_; }
  /// Whether the routes include every pair's planned transit (the solver's bound then holds).
  bool transitsPriced() const { return transitsPriced_; }

  double probingSeconds() const {
    double t = 0.0;
    for (const auto& n : nodes_) t += n.probeSeconds;
    return t;
  }

  /// The solver's problem with every route between two nodes of one orientation priced at no
  /// more than the straight move between their approach points (no transit is quicker): for the
  /// lower bound of a sequence that takes planned transits.
  PathProblem transitBound() const {
    PathProblem p = pathProblem();
    auto straight = [this](std::size_t i, std::size_t j) { return machine_.moveSeconds((nodes_[j].approach - nodes_[i].approach).norm()); };
    if (!p.cost.empty()) {
      for (std::size_t i = 0; i < p.n; ++i)
        for (std::size_t j = 0; j < p.n; ++j)
          if (i != j && nodes_[i].state == nodes_[j].state) p.cost[i * p.n + j] = std::min(p.cost[i * p.n + j], straight(i, j));
      return p;
    }
    auto bound = p.boundOf;
    p.boundOf = [this, bound, straight](std::size_t i, std::size_t j) {
      const double b = bound(i, j);
      return nodes_[i].state == nodes_[j].state ? std::min(b, straight(i, j)) : b;
    };
    p.costOf = p.boundOf;
    return p;
  }

  /// The setup's sequence for an order of its nodes.
  SetupSequence build(const std::vector<std::size_t>& order, const Termination& stop) const {
    SetupSequence out;
    out.setup = setup_;
    // The transits the order's moves may take instead of a clearance move, asked together.
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    if (!transitsPriced_)
      for (std::size_t k = 0; k + 1 < order.size(); ++k) {
        const Route r = routeOf(order[k], order[k + 1]);
        if (r.kind == Route::Kind::Clearance || r.kind == Route::Kind::High) pairs.emplace_back(order[k], order[k + 1]);
      }
    const std::vector<std::optional<Route>> planned = transits(pairs, stop);
    std::size_t nextPlanned = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const Node& a = nodes_[order[k]];
      out.order.emplace_back(a.pip, a.point);
      if (k == 0) push(out, MoveKind::Descend, reversed(a.rise), a, a.verified, a.collision);
      Move probe;
      probe.kind = MoveKind::Probe;
      probe.waypoints = {a.approach, a.tip, a.approach};
      probe.seconds = a.probeSeconds;
      probe.pip = a.pip;
      probe.point = a.point;
      out.moves.push_back(probe);
      if (k + 1 == order.size()) {
        push(out, MoveKind::Rise, a.rise, a, a.verified, a.collision);
        break;
      }
      const Node& b = nodes_[order[k + 1]];
      const Route r = routeOf(order[k], order[k + 1]);
      switch (r.kind) {
        case Route::Kind::Direct: push(out, MoveKind::Direct, {a.approach, b.approach}, b, true, {}); break;
        case Route::Kind::Transit: pushTransit(out, r, b); break;
        case Route::Kind::Clearance:
        case Route::Kind::High:
          if (!transitsPriced_)
            if (const auto& transit = planned[nextPlanned++]) {
              pushTransit(out, *transit, b);
              break;
            }
          if (r.kind == Route::Kind::Clearance) {
            push(out, MoveKind::Clearance, joined(a.rise, reversed(b.rise)), b, r.verified, r.collision);
            break;
          }
          push(out, MoveKind::Clearance, joined(joined(a.rise, {a.high, b.high}), reversed(b.rise)), b, r.verified, r.collision);
          break;
        case Route::Kind::Index: {
          const Vec3 turned = turnedBall(a, b);
          push(out, MoveKind::Rise, joined(a.rise, {a.high}), a, a.verified && a.highVerified, a.collision);
          Move index;
          index.kind = MoveKind::Index;
          index.waypoints = {a.high, turned};
          index.seconds = machine_.indexTime;
          index.pip = b.pip;
          out.moves.push_back(index);
          ++out.indexChanges;
          push(out, MoveKind::Descend, joined({turned, b.high}, reversed(b.rise)), b, r.verified, r.collision);
          break;
        }
      }
    }
    for (const auto& m : out.moves) out.seconds += m.seconds;
    return out;
  }

 private:
  double tolerance() const { return 1e-9 * std::max(1.0, std::abs(clearance_)); }

  void addNode(std::size_t pip, std::size_t point, std::size_t state) {
    const PointProbing& p = plan_.pips[pip].probing[point];
    Node node;
    node.pip = pip;
    node.point = point;
    node.state = state;
    node.approach = p.approach;
    node.tip = p.tip;
    node.clear = p.clear;
    node.rise = distinct(joined({p.approach}, joined(p.exit, {p.clear})));
    node.riseSeconds = routeSeconds(machine_, node.rise);
    node.probeSeconds = p.approachDistance / machine_.probingSpeed + machine_.moveSeconds(p.approachDistance);
    node.verified = p.verified;
    node.collision = p.collision;
    // Where the head turns: the joint the stylus length and ball above the clearance plane, so
    // that the stylus and ball, within that reach of the joint at every angle, clear the scene.
    const Vec3 v = tips_[state];
    const double jointAt = clearance_ + tipLength_ + checks_[state].ballRadius();
    node.high = p.clear + std::max(0.0, jointAt - (p.clear + tipLength_ * v).dot(up_)) * up_;
    node.highSeconds = machine_.moveSeconds((node.high - node.clear).norm());
    nodes_.push_back(std::move(node));
  }

  /// The rise from the clearance plane to where the head turns, checked where a route uses it:
  /// with more than one head orientation, or where the probe dips below the scene's top on the plane.
  void checkHighRises() {
    for (auto& node : nodes_) {
      if (tips_.size() < 2 && clearance_ + checks_[node.state].lowestOffset() > top_ + tolerance()) continue;
      std::string why;
      node.highVerified = checks_[node.state].free(node.clear, node.high, false, &why);
      if (!node.highVerified && node.verified) node.collision = "rise to where the head turns: " + why;
    }
  }

  /// The ball after the head turned from a's orientation to b's, the joint where it was.
  Vec3 turnedBall(const Node& a, const Node& b) const { return a.high + tipLength_ * (tips_[a.state] - tips_[b.state]); }

  /// The route from node i to node j, checked: in one state straight between the approach
  /// points where that is free and quicker, else over the clearance plane (or the higher plane
  /// where the head turns, where the clearance plane is not free); between states by a head index.
  Route route(std::size_t i, std::size_t j) const {
    const Node& a = nodes_[i];
    const Node& b = nodes_[j];
    Route r;
    if (a.state != b.state) {
      indexRoute(a, b, r);
      return r;
    }
    r.kind = Route::Kind::Clearance;
    r.seconds = estimate(a, b);
    r.verified = a.verified && b.verified;
    // Across the clearance plane is free by height when the whole probe is above the scene's top.
    if (!acrossFree_[a.state] && !checks_[a.state].free(a.clear, b.clear, false)) {
      r.kind = Route::Kind::High;
      r.seconds = a.riseSeconds + a.highSeconds + machine_.moveSeconds((b.high - a.high).norm()) + b.highSeconds + b.riseSeconds;
      r.verified = r.verified && a.highVerified && b.highVerified;
    }
    if (!r.verified) r.collision = !a.verified ? a.collision : b.collision;
    if (options_.directMoves) {
      const double t = machine_.moveSeconds((b.approach - a.approach).norm());
      if (t < r.seconds && checks_[a.state].free(a.approach, b.approach, false)) r = Route{Route::Kind::Direct, t, true, {}, {}, {}};
    }
    return r;
  }

  /// The time of the route from a to b unchecked: over the clearance plane, or by a head index.
  double estimate(std::size_t i, std::size_t j) const { return estimate(nodes_[i], nodes_[j]); }
  double estimate(const Node& a, const Node& b) const {
    if (a.state != b.state)
      return a.riseSeconds + a.highSeconds + machine_.indexTime + machine_.moveSeconds((b.high - turnedBall(a, b)).norm()) + b.highSeconds +
             b.riseSeconds;
    return a.riseSeconds + machine_.moveSeconds((b.clear - a.clear).norm()) + b.riseSeconds;
  }

  /// A route worked out by routes(), or none.
  const Route* priced(std::size_t i, std::size_t j) const {
    if (dense_) return &routes_[i * nodes_.size() + j];
    const auto& list = near_[i];
    const auto it = std::lower_bound(list.begin(), list.end(), j, [](const auto& x, std::size_t v) { return x.first < v; });
    return it != list.end() && it->first == j ? &it->second : nullptr;
  }

  Route routeOf(std::size_t i, std::size_t j) const {
    const Route* r = priced(i, j);
    return r ? *r : route(i, j);
  }

  void indexRoute(const Node& a, const Node& b, Route& r) const {
    r.kind = Route::Kind::Index;
    const Vec3 turned = turnedBall(a, b);
    r.seconds = estimate(a, b);
    r.verified = a.verified && b.verified && a.highVerified && b.highVerified;
    // From the turned ball to above b: free by height when the probe is clear of the scene's top
    // at both ends (a translation's lowest point moves linearly between them).
    const double low = checks_[b.state].lowestOffset();
    if (r.verified && (turned.dot(up_) + low <= top_ + tolerance() || b.high.dot(up_) + low <= top_ + tolerance())) {
      std::string why;
      if (!checks_[b.state].free(turned, b.high, false, &why)) {
        r.verified = false;
        r.collision = "move after the head index: " + why;
      }
    }
    if (!r.verified && r.collision.empty()) r.collision = !(a.verified && a.highVerified) ? a.collision : b.collision;
  }

  static std::vector<Vec3> reversed(std::vector<Vec3> w) {
    std::reverse(w.begin(), w.end());
    return w;
  }

  /// The approach verifier's transits from a's approach point to b's for the node pairs (a, b)
  /// (one orientation each), each checked again segment by segment, as routes: where one is
  /// quicker than the pair's route or that could not be verified; none without a verifier, or
  /// where it finds no verified path. Asked together: over the ranks in a distributed run, else
  /// here in order.
  std::vector<std::optional<Route>> transits(const std::vector<std::pair<std::size_t, std::size_t>>& pairs,
                                             const Termination& stop) const {
    std::vector<std::optional<Route>> out(pairs.size());
    if (!verifier_ || !options_.directMoves) return out;
    std::vector<std::size_t> asked;
    std::vector<std::vector<ApproachRequest>> items;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Node& a = nodes_[pairs[k].first];
      const Node& b = nodes_[pairs[k].second];
      if (!a.verified || !b.verified) continue;
      ApproachRequest q;
      q.scene = scene_;
      q.probe = geometry_[a.state];
      q.state = states_[a.state];
      q.point = b.approach;
      q.start = a.approach;
      items.push_back({std::move(q)});
      asked.push_back(k);
    }
    if (items.empty()) return out;
    if (stop()) throw InterruptedError("stopped while planning transits");
    const std::vector<ApproachAnswer> answers =
        cluster_ ? dealtApproaches(*cluster_, *verifier_, items, "planned transits", stop, NullProgress::instance())
                 : answerApproaches(*verifier_, items, stop);
    for (std::size_t m = 0; m < asked.size(); ++m) {
      const auto [i, j] = pairs[asked[m]];
      out[asked[m]] = transitRoute(nodes_[i], nodes_[j], routeOf(i, j), answers[m].results.front());
    }
    return out;
  }

  /// The verifier's transit `got` from a's approach point to b's as a route, checked again
  /// segment by segment: where it is quicker than route r or r could not be verified.
  std::optional<Route> transitRoute(const Node& a, const Node& b, const Route& r, const ApproachResult& got) const {
    if (got.status != ApproachStatus::Verified) return std::nullopt;
    std::vector<Vec3> path = distinct(got.path);
    if (path.size() < 2) return std::nullopt;
    path.front() = a.approach;
    path.back() = b.approach;
    for (std::size_t i = 0; i + 1 < path.size(); ++i)
      if (!checks_[a.state].free(path[i], path[i + 1], false)) return std::nullopt;
    const double seconds = routeSeconds(machine_, path);
    if (r.verified && seconds >= r.seconds) return std::nullopt;
    return Route{Route::Kind::Transit, seconds, true, {}, std::move(path), got.planner};
  }

  void pushTransit(SetupSequence& out, const Route& r, const Node& to) const {
    push(out, MoveKind::Transit, r.path, to, true, {});
    out.moves.back().planner = r.planner;
    ++out.transits;
  }

  void push(SetupSequence& out, MoveKind kind, std::vector<Vec3> waypoints, const Node& node, bool verified, const std::string& collision) const {
    Move m;
    m.kind = kind;
    m.waypoints = distinct(std::move(waypoints));
    m.seconds = routeSeconds(machine_, m.waypoints);
    m.pip = node.pip;
    m.point = node.point;
    m.verified = verified;
    if (!verified) m.collision = collision.empty() ? "not verified" : collision;
    out.moves.push_back(std::move(m));
  }

  const SetupPlan& plan_;
  const MachineModel& machine_;
  const SequenceOptions& options_;
  ApproachVerifier* verifier_ = nullptr;  // planned transits, where the options and the problem give one
  Cluster* cluster_ = nullptr;            // the ranks that plan them, in a distributed run
  bool transitsPriced_ = false;           // every pair's transit worked out before solving
  const Scene* scene_ = nullptr;
  std::vector<std::vector<ProbePrimitive>> geometry_;  // per orientation
  std::vector<ProbeState> states_;
  std::size_t setup_;
  Vec3 up_;
  double clearance_ = 0, top_ = 0, tipLength_ = 0;
  std::vector<Vec3> tips_;
  std::vector<MoveCheck> checks_;
  std::vector<Node> nodes_;
  std::vector<char> acrossFree_;
  bool dense_ = true;
  std::vector<Route> routes_;                                      // dense: n * n
  std::vector<std::vector<std::pair<std::size_t, Route>>> near_;  // else: each node's nearest, by index
};

}  // namespace

Sequence sequencePlan(const InspectionProblem& problem, const SetupPlan& plan, const SetupRules& rules, const ProbeCheck& check,
                      const SequenceOptions& options, const Termination& stop) {
  if (options.exactUpTo > 16) throw ProblemError("sequence", "sequence.exact_up_to is at most 16 (Held-Karp's table doubles per point)");
  const MachineModel& m = problem.machine;
  for (const auto& [name, value] : {std::pair{"move_speed", m.moveSpeed}, {"acceleration", m.acceleration}, {"probing_speed", m.probingSpeed}})
    if (!(value > 0) || !std::isfinite(value)) throw ProblemError("machine", std::string("machine.") + name + " must be a positive speed");
  Sequence out;
  out.method = options.method;
  out.optimal = true;
  for (std::size_t s = 0; s < plan.setups.size(); ++s) {
    if (stop()) throw InterruptedError("stopped while sequencing setup " + std::to_string(s + 1));
    SetupSequencer sequencer(problem, plan, rules, check, options, s);
    sequencer.routes(stop);
    if (stop()) throw InterruptedError("stopped while sequencing setup " + std::to_string(s + 1));
    const PathProblem path = sequencer.pathProblem();
    PathSolution solved;
    std::string solver;
    switch (options.method) {
      case SequenceMethod::Optimised:
        if (path.n <= options.exactUpTo) {
          solved = solvePathExactly(path);
          solver = "held-karp";
        } else {
          solved = solvePathHeuristically(path, stop);
          solver = "nearest-neighbour+2-opt+or-opt";
          if (!sequencer.dense()) solver += " (" + std::to_string(options.neighbours) + " nearest)";
        }
        break;
      case SequenceMethod::NearestNeighbour:
        solved.order = nearestNeighbourPath(path, 0);
        solver = "nearest-neighbour";
        break;
      case SequenceMethod::FeatureOrder:
        solved.order.resize(path.n);
        std::iota(solved.order.begin(), solved.order.end(), std::size_t{0});
        solver = "feature-order";
        break;
    }
    if (options.method != SequenceMethod::Optimised) solved.lowerBound = path.n <= options.exactUpTo ? solvePathExactly(path).cost : pathLowerBound(path);
    SetupSequence seq = sequencer.build(solved.order, stop);
    seq.solver = solver;
    seq.lowerBound = solved.lowerBound + sequencer.probingSeconds();
    // Where the solver priced some routes by estimate, the sequence's own time decides.
    seq.optimal = options.method == SequenceMethod::Optimised &&
                  (sequencer.dense() ? solved.optimal : seq.seconds <= seq.lowerBound + 1e-9 * std::max(1.0, seq.seconds));
    if (seq.transits > 0 && !sequencer.transitsPriced()) {
      // Transits were not priced: the bound is taken again with every route of one orientation
      // at no more than its straight move, and the sequence is optimal only if it meets that.
      const PathProblem bound = sequencer.transitBound();
      seq.lowerBound = (bound.n <= options.exactUpTo ? solvePathExactly(bound).cost : pathLowerBound(bound)) + sequencer.probingSeconds();
      seq.optimal = options.method == SequenceMethod::Optimised && seq.seconds <= seq.lowerBound + 1e-9 * std::max(1.0, seq.seconds);
    }
    out.optimal = out.optimal && seq.optimal;
    for (const auto& move : seq.moves) {
      switch (move.kind) {
        case MoveKind::Probe: out.cycle.probing += move.seconds; break;
        case MoveKind::Index: out.cycle.indexChanges += move.seconds; break;
        default: out.cycle.moves += move.seconds; break;
      }
      if (!move.verified)
        out.warnings.push_back("setup " + std::to_string(s + 1) + ": the " + toString(move.kind) + " move to feature '" +
                               problem.features[plan.pips[*move.pip].feature].name + "' point " + std::to_string(*move.point) +
                               " is not verified free: " + move.collision);
    }
    out.lowerBound += seq.lowerBound;
    out.setups.push_back(std::move(seq));
  }
  if (!plan.setups.empty()) out.cycle.setupChanges = static_cast<double>(plan.setups.size() - 1) * m.setupChangeTime;
  out.lowerBound += out.cycle.setupChanges;
  out.cycle.total = out.cycle.setupChanges + out.cycle.indexChanges + out.cycle.moves + out.cycle.probing;
  return out;
}

}  // namespace vantage::planning

// Set-cover solvers: `exhaustive` (the 2005 paper's enumeration by growing size K, with a
// limit), `greedy` (the classic ln n approximation with a lower bound), and `exact` (integer
// programming with COIN-OR CBC, which proves optimality or reports the bound it reached).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>

#include <coin/Cbc_C_Interface.h>

#include "vantage/Error.h"
#include "vantage/PluginLibrary.h"
#include "vantage/SetCover.h"

namespace vantage::plugins {
namespace {

SetCoverResult infeasible(const SetCoverProblem& problem) {
  SetCoverResult r;
  r.status = SetCoverStatus::Infeasible;
  const auto missing = setcover::uncoverable(problem);
  r.note = std::to_string(missing.size()) + " column(s) are in no row, e.g. column " + std::to_string(missing.front());
  return r;
}

double costOf(const SetCoverProblem& problem, const std::vector<std::size_t>& rows) {
  return setcover::totalCost(problem, rows);
}

// A row's cost when its group is not yet paid for.
double openingCost(const SetCoverProblem& problem, std::size_t row) {
  return problem.cost(row) + (problem.grouped() ? problem.groupCosts[problem.groups[row]] : 0.0);
}

// Lower bound valid with costs: columns no two of which share a row each need a distinct row.
double lowerBound(const SetCoverProblem& problem) {
  if (!problem.weighted()) return static_cast<double>(setcover::independentColumnBound(problem));
  double best = 0;
  for (std::size_t c = 0; c < problem.columns; ++c) {
    double cheapest = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < problem.rows.size(); ++r)
      if (problem.rows[r].test(c)) cheapest = std::min(cheapest, openingCost(problem, r));
    best = std::max(best, cheapest);
  }
  return best;
}

std::vector<std::size_t> greedyCover(const SetCoverProblem& problem) {
  boost::dynamic_bitset<> uncovered(problem.columns);
  uncovered.set();
  std::vector<std::size_t> chosen;
  std::vector<bool> open(problem.groupCosts.size(), false);
  while (uncovered.any()) {
    std::size_t best = problem.rows.size();
    double bestScore = 0;
    for (std::size_t r = 0; r < problem.rows.size(); ++r) {
      const double gain = static_cast<double>((problem.rows[r] & uncovered).count());
      if (gain == 0) continue;
      const double price = problem.grouped() && open[problem.groups[r]] ? problem.cost(r) : openingCost(problem, r);
      const double score = price > 0 ? gain / price : std::numeric_limits<double>::infinity();
      if (score > bestScore) {
        bestScore = score;
        best = r;
      }
    }
    if (best == problem.rows.size()) break;
    chosen.push_back(best);
    if (problem.grouped()) open[problem.groups[best]] = true;
    uncovered -= problem.rows[best];
  }
  // Drop rows made redundant by later choices (keeps the cover minimal by inclusion).
  for (std::size_t i = chosen.size(); i-- > 0;) {
    std::vector<std::size_t> without = chosen;
    without.erase(without.begin() + static_cast<std::ptrdiff_t>(i));
    if (setcover::covers(problem, without)) chosen = without;
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

class GreedySolver final : public SetCoverSolver {
 public:
  SetCoverCapabilities capabilities() const override { return {false, true, true, false}; }
  SetCoverResult solve(const SetCoverProblem& problem, const Termination&) override {
    if (problem.constrained())
      throw PluginError("greedy: cannot honour side constraints (" + std::to_string(problem.constraints.size()) +
                        " given); use 'exact' or 'exhaustive'");
    setcover::checkProblem(problem);
    if (problem.columns == 0) return {SetCoverStatus::Optimal, {}, 0, 0, "nothing to cover"};
    if (!setcover::uncoverable(problem).empty()) return infeasible(problem);
    SetCoverResult r;
    r.chosen = greedyCover(problem);
    r.cost = costOf(problem, r.chosen);
    r.lowerBound = lowerBound(problem);
    r.status = r.cost <= r.lowerBound + 1e-9 ? SetCoverStatus::Optimal : SetCoverStatus::Feasible;
    r.note = "greedy; lower bound from pairwise-exclusive columns";
    return r;
  }
};

class ExhaustiveSolver final : public SetCoverSolver {
 public:
  explicit ExhaustiveSolver(const ParamValues& p) : maxSubsets_(static_cast<std::uint64_t>(p.getInt("max_subsets"))) {}
  SetCoverCapabilities capabilities() const override { return {true, false, false, true}; }
  SetCoverResult solve(const SetCoverProblem& problem, const Termination& stop) override {
    if (problem.weighted())
      throw PluginError("exhaustive: minimises the number of rows and cannot honour costs or group charges; use 'exact'");
    setcover::checkProblem(problem);
    if (problem.columns == 0) return {SetCoverStatus::Optimal, {}, 0, 0, "nothing to cover"};
    if (!setcover::uncoverable(problem).empty()) return infeasible(problem);
    const std::size_t n = problem.rows.size();
    std::uint64_t tried = 0;
    boost::dynamic_bitset<> acc(problem.columns);
    for (std::size_t k = 1; k <= n; ++k) {
      // Lexicographic enumeration of k-subsets.
      std::vector<std::size_t> idx(k);
      std::iota(idx.begin(), idx.end(), 0);
      while (true) {
        if (++tried > maxSubsets_ || ((tried & 0xfff) == 0 && stop())) {
          SetCoverResult r;
          const std::string why = (tried > maxSubsets_ ? "max_subsets reached" : std::string("stopped")) +
                                  " while trying size " + std::to_string(k) + "; every smaller size was exhausted";
          if (problem.constrained()) {
            // A greedy cover need not satisfy the side constraints: no cover is known.
            r.status = SetCoverStatus::Stopped;
            r.lowerBound = static_cast<double>(k);
            r.note = why + "; no cover satisfying the side constraints was found";
            return r;
          }
          r.chosen = greedyCover(problem);
          r.cost = static_cast<double>(r.chosen.size());
          r.lowerBound = static_cast<double>(k);
          r.status = r.cost <= r.lowerBound ? SetCoverStatus::Optimal : SetCoverStatus::Feasible;
          r.note = why + "; greedy cover returned";
          return r;
        }
        acc.reset();
        for (auto i : idx) acc |= problem.rows[i];
        if (acc.all() && setcover::satisfies(problem, idx)) {
          SetCoverResult r;
          r.chosen = idx;
          r.cost = static_cast<double>(k);
          r.lowerBound = static_cast<double>(k);
          r.status = SetCoverStatus::Optimal;
          r.note = "exhaustive by growing size; " + std::to_string(tried) + " subsets tried";
          return r;
        }
        std::size_t i = k;
        while (i > 0 && idx[i - 1] == n - k + i - 1) --i;
        if (i == 0) break;
        ++idx[i - 1];
        for (std::size_t j = i; j < k; ++j) idx[j] = idx[j - 1] + 1;
      }
    }
    SetCoverResult r;
    r.status = SetCoverStatus::Infeasible;
    r.note = "no set of rows covers every column and satisfies the " + std::to_string(problem.constraints.size()) +
             " side constraint(s); " + std::to_string(tried) + " subsets tried";
    return r;
  }

 private:
  std::uint64_t maxSubsets_;
};

// Integral costs and charges: every cover costs an integer, so bounds round up.
bool integralCosts(const SetCoverProblem& problem) {
  for (std::size_t r = 0; r < problem.rows.size(); ++r)
    if (problem.cost(r) != std::floor(problem.cost(r))) return false;
  for (double c : problem.groupCosts)
    if (c != std::floor(c)) return false;
  return true;
}

class CbcSolver final : public SetCoverSolver {
 public:
  explicit CbcSolver(const ParamValues& p) : timeLimit_(p.getDouble("time_limit_s")) {}
  SetCoverCapabilities capabilities() const override { return {true, true, true, true}; }
  SetCoverResult solve(const SetCoverProblem& problem, const Termination& stop) override {
    setcover::checkProblem(problem);
    if (problem.columns == 0 && !problem.constrained()) return {SetCoverStatus::Optimal, {}, 0, 0, "nothing to cover"};
    if (!setcover::uncoverable(problem).empty()) return infeasible(problem);
    if (stop()) throw InterruptedError("exact: stopped before solving");
    const auto greedy = greedyCover(problem);
    // The greedy cover is a fallback only where it satisfies the side constraints.
    const bool greedyValid = setcover::satisfies(problem, greedy);
    const double bound = lowerBound(problem);
    SetCoverResult r;
    if (greedyValid && costOf(problem, greedy) <= bound + 1e-9) {
      r.chosen = greedy;
      r.cost = r.lowerBound = costOf(problem, greedy);
      r.status = SetCoverStatus::Optimal;
      r.note = "greedy cover meets the lower bound; optimal without branch and bound";
      return r;
    }
    // The model in column form, loaded at once (adding rows one by one is quadratic in CBC).
    // Columns: x_r for every row, then y_g for every group. Constraints: one covering row per
    // column of the problem (sum of x over the rows holding it >= 1), then x_r - y_g <= 0, then
    // the side constraints.
    const std::size_t nx = problem.rows.size();
    const std::size_t ny = problem.grouped() ? problem.groupCosts.size() : 0;
    const std::size_t ncover = problem.columns;
    const std::size_t nlinks = problem.grouped() ? nx : 0;
    const std::size_t nrows = ncover + nlinks + problem.constraints.size();
    std::vector<std::vector<std::pair<int, double>>> sideTerms(nx);  // per row: (constraint row, coefficient)
    for (std::size_t k = 0; k < problem.constraints.size(); ++k)
      for (const auto& [row, coefficient] : problem.constraints[k].terms)
        sideTerms[row].push_back({static_cast<int>(ncover + nlinks + k), coefficient});
    std::vector<CoinBigIndex> start{0};
    std::vector<int> index;
    std::vector<double> value;
    std::vector<std::vector<int>> groupLinks(ny);
    for (std::size_t i = 0; i < nx; ++i) {
      const auto& row = problem.rows[i];
      for (auto c = row.find_first(); c != boost::dynamic_bitset<>::npos; c = row.find_next(c)) {
        index.push_back(static_cast<int>(c));
        value.push_back(1.0);
      }
      if (problem.grouped()) {
        index.push_back(static_cast<int>(ncover + i));
        value.push_back(1.0);
        groupLinks[problem.groups[i]].push_back(static_cast<int>(ncover + i));
      }
      // A row named twice in one constraint: CBC wants each (row, column) once, so sum them.
      std::map<int, double> side;
      for (const auto& [k, coefficient] : sideTerms[i]) side[k] += coefficient;
      for (const auto& [k, coefficient] : side) {
        index.push_back(k);
        value.push_back(coefficient);
      }
      start.push_back(static_cast<CoinBigIndex>(index.size()));
    }
    for (std::size_t g = 0; g < ny; ++g) {
      for (int link : groupLinks[g]) {
        index.push_back(link);
        value.push_back(-1.0);
      }
      start.push_back(static_cast<CoinBigIndex>(index.size()));
    }
    std::vector<double> lo(nx + ny, 0.0), hi(nx + ny, 1.0), obj;
    for (std::size_t i = 0; i < nx; ++i) obj.push_back(problem.cost(i));
    for (std::size_t g = 0; g < ny; ++g) obj.push_back(problem.groupCosts[g]);
    std::vector<double> rowLo(nrows), rowHi(nrows);
    for (std::size_t k = 0; k < nrows; ++k) {
      const bool link = k >= ncover && k < ncover + nlinks;
      rowLo[k] = k < ncover ? 1.0 : link ? -std::numeric_limits<double>::infinity() : problem.constraints[k - ncover - nlinks].lower;
      rowHi[k] = link ? 0.0 : std::numeric_limits<double>::infinity();
    }
    Cbc_Model* model = Cbc_newModel();
    Cbc_setLogLevel(model, 0);
    Cbc_setMaximumSeconds(model, timeLimit_);
    Cbc_setParameter(model, "threads", "1");
    Cbc_loadProblem(model, static_cast<int>(nx + ny), static_cast<int>(nrows), start.data(), index.data(), value.data(),
                    lo.data(), hi.data(), obj.data(), rowLo.data(), rowHi.data());
    for (std::size_t i = 0; i < nx + ny; ++i) Cbc_setInteger(model, static_cast<int>(i));
    Cbc_solve(model);
    const double* x = Cbc_getColSolution(model);
    std::vector<std::size_t> chosen;
    const bool solved = x != nullptr;
    if (x)
      for (std::size_t i = 0; i < problem.rows.size(); ++i)
        if (x[i] > 0.5) chosen.push_back(i);
    const bool proven = Cbc_isProvenOptimal(model) != 0;
    const bool provenInfeasible = Cbc_isProvenInfeasible(model) != 0;
    double best = Cbc_getBestPossibleObjValue(model);
    Cbc_deleteModel(model);
    if (provenInfeasible) {
      r.status = SetCoverStatus::Infeasible;
      r.note = "no cover satisfies the " + std::to_string(problem.constraints.size()) + " side constraint(s) (CBC proved it)";
      return r;
    }
    const bool valid = solved && setcover::covers(problem, chosen) && setcover::satisfies(problem, chosen);
    if (!valid || (greedyValid && costOf(problem, chosen) > costOf(problem, greedy))) {
      if (!greedyValid) {
        r.status = SetCoverStatus::Stopped;
        r.lowerBound = std::isfinite(best) ? std::max(bound, best) : bound;
        r.note = "CBC stopped at its time limit (" + std::to_string(timeLimit_) +
                 " s) before finding a cover that satisfies the side constraints";
        return r;
      }
      chosen = greedy;
    }
    r.chosen = chosen;
    r.cost = costOf(problem, chosen);
    if (!std::isfinite(best)) best = 0;
    r.lowerBound = std::max(bound, proven ? r.cost : best);
    if (!problem.weighted() || integralCosts(problem)) r.lowerBound = std::ceil(r.lowerBound - 1e-9);
    r.status = (proven || r.cost <= r.lowerBound + 1e-9) ? SetCoverStatus::Optimal : SetCoverStatus::Feasible;
    r.note = proven ? "integer program solved to proven optimality (CBC)"
                    : "CBC stopped at its time limit (" + std::to_string(timeLimit_) + " s) before proving optimality";
    if (proven) r.lowerBound = r.cost;
    return r;
  }

 private:
  double timeLimit_;
};

}  // namespace

VANTAGE_PLUGINS("set-cover",
    factoryOf<SetCoverSolver>(
        "greedy", "1.0.0",
        "Greedy set cover (best gain per cost), redundant rows pruned; reports a lower bound and "
        "optimality when the bound is met.",
        {}, [](const ParamValues&) { return new GreedySolver(); }),
    factoryOf<SetCoverSolver>(
        "exhaustive", "1.0.0",
        "Exhaustive enumeration by growing size K = 1, 2, ... (the 2005 paper); exact, exponential; "
        "falls back to greedy at the subset limit.",
        {ParamSpec::integer("max_subsets", 10000000, 1, 1e15, "subsets tried before giving up")},
        [](const ParamValues& p) { return new ExhaustiveSolver(p); }),
    factoryOf<SetCoverSolver>(
        "exact", "1.0.0",
        "Optimal set cover as a 0-1 integer program solved by COIN-OR CBC, with a proof (lower bound "
        "= cost) or the bound reached at the time limit.",
        {ParamSpec::real("time_limit_s", 60.0, 0.001, 1e6, "CBC time limit", "s")},
        [](const ParamValues& p) { return new CbcSolver(p); }))

}  // namespace vantage::plugins

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "vantage/Error.h"

#include "vantage/SetCover.h"

namespace vantage::setcover {

std::vector<std::size_t> uncoverable(const SetCoverProblem& problem) {
  boost::dynamic_bitset<> any(problem.columns);
  for (const auto& row : problem.rows) any |= row;
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < problem.columns; ++c)
    if (!any.test(c)) out.push_back(c);
  return out;
}

bool covers(const SetCoverProblem& problem, const std::vector<std::size_t>& chosen) {
  boost::dynamic_bitset<> covered(problem.columns);
  for (std::size_t r : chosen) covered |= problem.rows.at(r);
  return covered.count() == problem.columns;
}

double totalCost(const SetCoverProblem& problem, const std::vector<std::size_t>& chosen) {
  double c = 0;
  std::vector<bool> used(problem.groupCosts.size(), false);
  for (std::size_t r : chosen) {
    c += problem.cost(r);
    if (problem.grouped() && !used[problem.groups[r]]) {
      used[problem.groups[r]] = true;
      c += problem.groupCosts[problem.groups[r]];
    }
  }
  return c;
}

bool satisfies(const SetCoverProblem& problem, const std::vector<std::size_t>& chosen) {
  if (!problem.constrained()) return true;
  std::vector<char> in(problem.rows.size(), 0);
  for (std::size_t r : chosen) in.at(r) = 1;
  for (const auto& c : problem.constraints) {
    double sum = 0;
    for (const auto& [row, coefficient] : c.terms) sum += in.at(row) ? coefficient : 0.0;
    if (sum < c.lower - 1e-9) return false;
  }
  return true;
}

void checkProblem(const SetCoverProblem& problem) {
  for (const auto& row : problem.rows)
    if (row.size() != problem.columns)
      throw InputError("", "set cover: a row has " + std::to_string(row.size()) + " columns, expected " +
                               std::to_string(problem.columns));
  if (!problem.costs.empty() && problem.costs.size() != problem.rows.size())
    throw InputError("", "set cover: " + std::to_string(problem.costs.size()) + " costs for " +
                             std::to_string(problem.rows.size()) + " rows");
  for (double c : problem.costs)
    if (!(c >= 0) || !std::isfinite(c)) throw InputError("", "set cover: row costs must be finite and non-negative");
  if (problem.grouped()) {
    if (problem.groups.size() != problem.rows.size())
      throw InputError("", "set cover: " + std::to_string(problem.groups.size()) + " group ids for " +
                               std::to_string(problem.rows.size()) + " rows");
    for (auto g : problem.groups)
      if (g >= problem.groupCosts.size())
        throw InputError("", "set cover: group id " + std::to_string(g) + " has no charge (" +
                                 std::to_string(problem.groupCosts.size()) + " groups)");
    for (double c : problem.groupCosts)
      if (!(c >= 0) || !std::isfinite(c)) throw InputError("", "set cover: group charges must be finite and non-negative");
  }
  for (std::size_t k = 0; k < problem.constraints.size(); ++k) {
    const auto& c = problem.constraints[k];
    if (!std::isfinite(c.lower))
      throw InputError("", "set cover: side constraint " + std::to_string(k) + " has a bound that is not a finite number");
    for (const auto& [row, coefficient] : c.terms) {
      if (row >= problem.rows.size())
        throw InputError("", "set cover: side constraint " + std::to_string(k) + " names row " + std::to_string(row) + " of " +
                                 std::to_string(problem.rows.size()));
      if (!std::isfinite(coefficient))
        throw InputError("", "set cover: side constraint " + std::to_string(k) + " has a coefficient that is not a finite number");
    }
  }
}

std::vector<std::size_t> nonDominatedRows(const SetCoverProblem& problem) {
  // Rows compete only within their group (all rows form one group when ungrouped).
  std::map<std::size_t, std::vector<std::size_t>> byGroup;
  for (std::size_t r = 0; r < problem.rows.size(); ++r)
    if (problem.rows[r].any()) byGroup[problem.grouped() ? problem.groups[r] : 0].push_back(r);
  std::vector<std::size_t> kept;
  for (auto& [group, order] : byGroup) {
    // Larger rows first; a row can only be dominated by one at least as large. Ties by cost then
    // index keep the result deterministic.
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const auto ca = problem.rows[a].count(), cb = problem.rows[b].count();
      if (ca != cb) return ca > cb;
      return problem.cost(a) < problem.cost(b);
    });
    std::vector<std::size_t> mine;
    for (std::size_t r : order) {
      bool dominated = false;
      for (std::size_t k : mine)
        if (problem.rows[r].is_subset_of(problem.rows[k]) && problem.cost(k) <= problem.cost(r)) {
          dominated = true;
          break;
        }
      if (!dominated) mine.push_back(r);
    }
    kept.insert(kept.end(), mine.begin(), mine.end());
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

std::size_t independentColumnBound(const SetCoverProblem& problem) {
  if (problem.columns == 0) return 0;
  std::size_t largest = 0;
  for (const auto& row : problem.rows) largest = std::max(largest, row.count());
  const std::size_t sizeBound = largest ? (problem.columns + largest - 1) / largest : 0;
  // Columns that appear in few rows first: they are the hardest to cover together.
  std::vector<std::size_t> frequency(problem.columns, 0);
  for (const auto& row : problem.rows)
    for (auto c = row.find_first(); c != boost::dynamic_bitset<>::npos; c = row.find_next(c)) ++frequency[c];
  std::vector<std::size_t> order(problem.columns);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return frequency[a] < frequency[b]; });
  boost::dynamic_bitset<> blocked(problem.columns);  // columns sharing a row with a chosen one
  std::size_t independent = 0;
  for (std::size_t c : order) {
    if (blocked.test(c) || frequency[c] == 0) continue;
    ++independent;
    for (const auto& row : problem.rows)
      if (row.test(c)) blocked |= row;
  }
  return std::max(sizeBound, independent);
}

}  // namespace vantage::setcover

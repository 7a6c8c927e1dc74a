#pragma once
// Set cover: the fewest (or cheapest) rows whose union covers every column.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <boost/dynamic_bitset.hpp>

#include "vantage/Plugin.h"
#include "vantage/Termination.h"

namespace vantage {

/// A side constraint over the rows: the sum of coefficient * x_row over its terms is at least
/// `lower`, where x_row is 1 when the row is chosen and 0 otherwise. Covers with more than one
/// row per column ("every target from at least r stations") and the cuts that keep a network of
/// stations connected (docs/calibration.md, "Registration") are written this way.
struct SideConstraint {
  std::vector<std::pair<std::size_t, double>> terms;  ///< (row, coefficient)
  double lower = 0.0;
};

struct SetCoverProblem {
  std::size_t columns = 0;                       ///< elements to cover (features, targets)
  std::vector<boost::dynamic_bitset<>> rows;     ///< each of size `columns`
  std::vector<double> costs;                     ///< empty: every row costs 1
  /// Optional fixed charges: row r belongs to group groups[r], and a cover that uses any row of
  /// group g pays groupCosts[g] once (a setup, shared by the probe orientations used in it).
  std::vector<std::size_t> groups;
  std::vector<double> groupCosts;
  double cost(std::size_t row) const { return costs.empty() ? 1.0 : costs[row]; }
  /// Side constraints every cover must also satisfy; only solvers whose capabilities say
  /// `constrained` accept them (the others throw PluginError).
  std::vector<SideConstraint> constraints;
  bool weighted() const { return !costs.empty() || grouped(); }
  bool grouped() const { return !groups.empty(); }
  bool constrained() const { return !constraints.empty(); }
};

enum class SetCoverStatus {
  Optimal,      ///< proven optimal: lower bound equals the cost
  Feasible,     ///< a cover, optimality not proven (heuristic or stopped by a limit)
  Infeasible,   ///< some column is in no row, or no cover satisfies the side constraints
  Stopped       ///< stopped before any cover was found
};
const char* toString(SetCoverStatus status);

struct SetCoverResult {
  SetCoverStatus status = SetCoverStatus::Stopped;
  std::vector<std::size_t> chosen;  ///< row indices, ascending
  double cost = 0.0;
  double lowerBound = 0.0;          ///< a proven lower bound on the optimal cost
  bool optimal() const { return status == SetCoverStatus::Optimal; }
  std::string note;                 ///< why it stopped, which bound was used, ...
};

struct SetCoverCapabilities {
  bool exact = false;    ///< proves optimality when not stopped
  bool weighted = false; ///< honours costs
  bool grouped = false;  ///< honours group charges
  bool constrained = false;  ///< honours side constraints
};

class SetCoverSolver : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.SetCoverSolver/3";
  static constexpr const char* kKind = "set-cover";  ///< what configs and manifests call the kind
  ~SetCoverSolver() override;
  virtual SetCoverCapabilities capabilities() const = 0;
  virtual SetCoverResult solve(const SetCoverProblem& problem, const Termination& stop) = 0;
};

/// Helpers every solver and job shares.
namespace setcover {
/// Columns that no row covers.
std::vector<std::size_t> uncoverable(const SetCoverProblem& problem);
/// True when the chosen rows cover every column.
bool covers(const SetCoverProblem& problem, const std::vector<std::size_t>& chosen);
/// The cost of a selection: its rows' costs plus the charge of every group it uses.
double totalCost(const SetCoverProblem& problem, const std::vector<std::size_t>& chosen);
/// True when the chosen rows satisfy every side constraint (within 1e-9).
bool satisfies(const SetCoverProblem& problem, const std::vector<std::size_t>& chosen);
/// Throws InputError when costs, groups, group charges or side constraints are malformed (sizes,
/// negative, NaN, a row out of range).
void checkProblem(const SetCoverProblem& problem);
/// Removes duplicate rows and rows contained in another row of no greater cost (of the same
/// group, when grouped). Returns the indices (into the input) of the rows kept, in input order.
/// Side constraints are not looked at: a reduction that keeps them is the caller's to make.
std::vector<std::size_t> nonDominatedRows(const SetCoverProblem& problem);
/// Lower bound on the number of rows: a set of columns no two of which share a row (greedy
/// independent set), and ceil(columns / largest row).
std::size_t independentColumnBound(const SetCoverProblem& problem);
}  // namespace setcover

}  // namespace vantage

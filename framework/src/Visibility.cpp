#include "vantage/Visibility.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "vantage/Error.h"
#include "vantage/Parallel.h"

namespace vantage::visibility {

bool admissible(const VisibilityProblem& problem, const Vec3& position, std::size_t target) {
  const MeasurementTarget& t = problem.targets[target];
  const Vec3 d = position - t.point;
  const double range = d.norm();
  if (range < problem.minRange || range > problem.maxRange) return false;
  if (t.acceptanceDeg < 180.0 && t.normal.squaredNorm() > 0.0) {
    if (range == 0.0) return false;
    // Compare cosines: angle <= acceptance  <=>  cos(angle) >= cos(acceptance).
    const double cosAngle = t.normal.dot(d) / range;
    if (cosAngle < std::cos(t.acceptanceDeg * M_PI / 180.0)) return false;
  }
  return true;
}

SightLine sightLine(const VisibilityProblem& problem, const Vec3& position, std::size_t target) {
  SightLine s;
  const Vec3& mt = problem.targets[target].point;
  const Vec3 d = position - mt;
  const double len = d.norm();
  if (len <= 2.0 * problem.clearance) {
    s.from = mt;
    s.to = position;
    s.empty = true;
    return s;
  }
  const Vec3 u = d / len;
  s.from = mt + problem.clearance * u;
  s.to = position - problem.clearance * u;
  return s;
}

void validate(const VisibilityProblem& problem) {
  if (!(problem.minRange >= 0.0) || !(problem.maxRange > problem.minRange))
    throw InputError("", "instrument range: need 0 <= min_range < max_range, got [" + std::to_string(problem.minRange) +
                             ", " + std::to_string(problem.maxRange) + "]");
  if (!(problem.clearance >= 0.0) || !std::isfinite(problem.clearance))
    throw InputError("", "clearance must be a finite length >= 0");
  for (const auto& t : problem.targets) {
    if (!t.point.allFinite()) throw InputError("", "target '" + t.name + "': point has a non-finite coordinate");
    if (!t.normal.allFinite()) throw InputError("", "target '" + t.name + "': normal has a non-finite coordinate");
    if (t.normal.squaredNorm() > 0.0 && std::abs(t.normal.norm() - 1.0) > 1e-9)
      throw InputError("", "target '" + t.name + "': normal must be a unit vector");
    if (!(t.acceptanceDeg > 0.0 && t.acceptanceDeg <= 180.0))
      throw InputError("", "target '" + t.name + "': acceptance half-angle must be in (0, 180] degrees");
  }
  for (std::size_t i = 0; i < problem.positions.size(); ++i)
    if (!problem.positions[i].allFinite())
      throw InputError("", "observation position " + std::to_string(i) + " has a non-finite coordinate");
}

double sceneSize(const VisibilityProblem& problem) {
  Box3 box = problem.obstacles.bounds();
  for (const auto& t : problem.targets) box.extend(t.point);
  for (const auto& p : problem.positions) box.extend(p);
  return box.isEmpty() ? 1.0 : std::max(box.diagonal().norm(), 1e-300);
}

VisibilityMatrix assemble(const VisibilityProblem& problem, const std::vector<std::vector<char>>& columns) {
  VisibilityMatrix m;
  m.targets = problem.targets.size();
  m.rows.assign(problem.positions.size(), boost::dynamic_bitset<>(m.targets));
  for (std::size_t j = 0; j < columns.size(); ++j)
    for (std::size_t i = 0; i < columns[j].size(); ++i)
      if (columns[j][i]) m.rows[i].set(j);
  return m;
}

VisibilityMatrix computeBySightLines(const VisibilityProblem& problem, int threads, std::size_t blockSize,
                                     const Termination& stop, ProgressReporter& progress, const SightLineTest& test) {
  validate(problem);
  const std::size_t n = problem.positions.size(), m = problem.targets.size();
  blockSize = std::max<std::size_t>(1, blockSize);
  const std::size_t blocks = (n + blockSize - 1) / blockSize;
  std::vector<std::vector<char>> columns(m, std::vector<char>(n, 0));
  std::atomic<std::size_t> tested{0};
  progress.begin("visibility", m * blocks);
  parallelFor(m * blocks, threads, stop, progress, [&](std::size_t item) {
    const std::size_t j = item / blocks, first = (item % blocks) * blockSize, last = std::min(n, first + blockSize);
    std::vector<SightLine> lines;
    std::vector<std::size_t> owner;
    for (std::size_t i = first; i < last; ++i) {
      if (!admissible(problem, problem.positions[i], j)) continue;
      const SightLine s = sightLine(problem, problem.positions[i], j);
      if (s.empty) {
        columns[j][i] = 1;
        continue;
      }
      lines.push_back(s);
      owner.push_back(i);
    }
    if (lines.empty()) return;
    std::vector<char> blocked(lines.size(), 0);
    test(j, lines, blocked);
    for (std::size_t k = 0; k < lines.size(); ++k)
      if (!blocked[k]) columns[j][owner[k]] = 1;
    tested += lines.size();
  });
  progress.end();
  VisibilityMatrix out = assemble(problem, columns);
  out.segmentsTested = tested.load();
  return out;
}

}  // namespace vantage::visibility

#include "vantage/Visibility.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "vantage/Error.h"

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

bool segmentHitsTriangle(const Vec3& a, const Vec3& b, const Vec3& p0, const Vec3& p1, const Vec3& p2) {
  const Vec3 dir = b - a;
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const Vec3 p = dir.cross(e2);
  const double det = e1.dot(p);
  if (det == 0.0) return false;  // parallel to the plane: at most a grazing contact
  const double inv = 1.0 / det;
  const Vec3 s = a - p0;
  const double u = s.dot(p) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 q = s.cross(e1);
  const double v = dir.dot(q) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(q) * inv;
  return t > 0.0 && t < 1.0;
}

bool segmentHitsMesh(const Vec3& a, const Vec3& b, const TriangleMesh& mesh) {
  Box3 seg;
  seg.extend(a);
  seg.extend(b);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 p0 = mesh.vertex(t, 0), p1 = mesh.vertex(t, 1), p2 = mesh.vertex(t, 2);
    Box3 tb;
    tb.extend(p0);
    tb.extend(p1);
    tb.extend(p2);
    if (!seg.intersects(tb)) continue;
    if (segmentHitsTriangle(a, b, p0, p1, p2)) return true;
  }
  return false;
}

double windingNumber(const TriangleMesh& mesh, const Vec3& point) {
  // Sum of the signed solid angles of the triangles seen from the point (Van Oosterom and
  // Strackee's formula), over 4π.
  double total = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 a = mesh.vertex(t, 0) - point, b = mesh.vertex(t, 1) - point, c = mesh.vertex(t, 2) - point;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * M_PI);
}

bool inside(const TriangleMesh& mesh, const Vec3& point, double margin) {
  if (!mesh.bounds().contains(point)) return false;
  if (windingNumber(mesh, point) <= 0.5) return false;
  return margin <= 0.0 || distanceToMesh(mesh, point) > margin;
}

double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Region tests on the barycentric coordinates of the projection (Ericson's formulation).
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (a + ab * (d1 / (d1 - d3)) - p).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (a + ac * (d2 / (d2 - d6)) - p).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))) - p).norm();
  const double den = 1.0 / (va + vb + vc);
  return (a + ab * (vb * den) + ac * (vc * den) - p).norm();
}

double distanceToMesh(const TriangleMesh& mesh, const Vec3& point) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    best = std::min(best, pointTriangleDistance(point, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2)));
  return best;
}

void parallelFor(std::size_t targets, int threads, const Termination& stop, ProgressReporter& progress,
                 const std::function<void(std::size_t)>& body) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t workers = std::min<std::size_t>(targets, threads <= 0 ? hw : static_cast<unsigned>(threads));
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex errorMutex;
  // Every thread takes the next target; only the calling thread reports progress.
  auto run = [&](bool reporter) {
    for (;;) {
      if (failed.load() || stop()) {
        failed = true;
        return;
      }
      const std::size_t j = next.fetch_add(1);
      if (j >= targets) return;
      try {
        body(j);
      } catch (...) {
        std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
      ++done;
      if (reporter) progress.advance(done.load());
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(run, false);
  run(true);
  for (auto& t : pool) t.join();
  progress.advance(done.load());
  if (error) std::rethrow_exception(error);
  if (stop() || done.load() < targets) throw InterruptedError("the computation was stopped");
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

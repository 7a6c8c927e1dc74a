// Cleaning a triangle soup (cleanMesh, framework/src/MeshLoader.cpp) against a reference written
// here from the rule alone (docs/robustness.md): copies of one position are one vertex; over the
// positions in the order of their first use, each joins the earliest kept vertex within the
// tolerance, or is kept; triangles left with a repeated vertex or no area go, and of triangles on
// the same three vertices the first stays; the edges are counted by their uses. The soup is big
// enough for every sort to run in two parts on two cores (sortedRuns, vantage/Parallel.h), and its
// points sit on and about the weld grid's cell walls. Also the parallel helpers themselves and
// the face count.
#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>

#include "vantage/MeshLoader.h"
#include "vantage/Parallel.h"

using namespace vantage;

namespace {

struct Reference {
  std::vector<Vec3> vertices;
  std::vector<Vec3i> triangles;
  std::vector<int> faceIds;
  std::vector<std::size_t> kept;
  std::size_t welded = 0, degenerate = 0, duplicate = 0, open = 0, nonManifold = 0, inconsistent = 0;
};

Reference clean(const TriangleMesh& raw, double tol) {
  Reference r;
  // Copies of one position (with -0 as 0): the first one's index.
  auto key = [](const Vec3& p) { return std::tuple(p.x() + 0.0, p.y() + 0.0, p.z() + 0.0); };
  std::map<std::tuple<double, double, double>, std::size_t> firstAt;
  // Kept vertices in cubes of the tolerance's size (a different search from the code's grid of
  // cells eight times as big): all within reach lie in the 27 cubes around a point.
  std::map<std::tuple<long, long, long>, std::vector<int>> keptIn;
  auto cube = [&](double v) { return static_cast<long>(std::floor(v / tol)); };
  std::vector<Vec3> keptPos;
  std::vector<int> remap(raw.vertices.size());
  for (std::size_t i = 0; i < raw.vertices.size(); ++i) {
    const Vec3& p = raw.vertices[i];
    auto [it, fresh] = firstAt.emplace(key(p), i);
    if (!fresh) {
      remap[i] = remap[it->second];
      continue;
    }
    int found = -1;
    for (long x = cube(p.x()) - 1; x <= cube(p.x()) + 1; ++x)
      for (long y = cube(p.y()) - 1; y <= cube(p.y()) + 1; ++y)
        for (long z = cube(p.z()) - 1; z <= cube(p.z()) + 1; ++z)
          if (auto c = keptIn.find({x, y, z}); c != keptIn.end())
            for (int k : c->second)
              if ((keptPos[static_cast<std::size_t>(k)] - p).norm() <= tol && (found < 0 || k < found)) found = k;
    if (found < 0) {
      found = static_cast<int>(keptPos.size());
      keptPos.push_back(p);
      keptIn[{cube(p.x()), cube(p.y()), cube(p.z())}].push_back(found);
    }
    remap[i] = found;
  }
  r.welded = raw.vertices.size() - keptPos.size();
  Box3 box;
  for (const auto& p : raw.vertices) box.extend(p);
  const double diag = box.diagonal().norm();
  std::set<std::array<int, 3>> seen;
  std::vector<Vec3i> stays;
  for (std::size_t t = 0; t < raw.triangles.size(); ++t) {
    const Vec3i w(remap[static_cast<std::size_t>(raw.triangles[t][0])], remap[static_cast<std::size_t>(raw.triangles[t][1])],
                  remap[static_cast<std::size_t>(raw.triangles[t][2])]);
    const Vec3 a = keptPos[static_cast<std::size_t>(w[0])], b = keptPos[static_cast<std::size_t>(w[1])],
               c = keptPos[static_cast<std::size_t>(w[2])];
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || (b - a).cross(c - a).norm() <= 1e-14 * diag * diag) {
      ++r.degenerate;
      continue;
    }
    std::array<int, 3> s{w[0], w[1], w[2]};
    std::sort(s.begin(), s.end());
    if (!seen.insert(s).second) {
      ++r.duplicate;
      continue;
    }
    stays.push_back(w);
    r.faceIds.push_back(raw.faceIds[t]);
    r.kept.push_back(t);
  }
  // The vertices the kept triangles use, in the order of their first use.
  std::map<int, int> renumber;
  for (auto& tri : stays) {
    for (int k = 0; k < 3; ++k) {
      auto [it, fresh] = renumber.emplace(tri[k], static_cast<int>(r.vertices.size()));
      if (fresh) r.vertices.push_back(keptPos[static_cast<std::size_t>(tri[k])]);
      tri[k] = it->second;
    }
    r.triangles.push_back(tri);
  }
  std::map<std::pair<int, int>, std::pair<int, int>> uses;  // (min, max) -> (uses, uses min -> max)
  for (const auto& tri : r.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = tri[k], b = tri[(k + 1) % 3];
      auto& u = uses[{std::min(a, b), std::max(a, b)}];
      ++u.first;
      u.second += a < b;
    }
  for (const auto& [edge, u] : uses) {
    if (u.first == 1) ++r.open;
    else if (u.first > 2) ++r.nonManifold;
    else if (u.second != 1) ++r.inconsistent;
  }
  return r;
}

// A soup of 100,000 triangles on about 270,000 vertices: corners drawn from a lattice whose
// spacing is the weld grid's cell (8 x the tolerance), each copied exactly, moved within the
// tolerance, or moved just past it; some triangles repeated (either winding), some with two
// corners from one lattice point (degenerate once welded), some sharing edges.
TriangleMesh soup(double tol, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> lattice(0, 39), choice(0, 9);
  std::uniform_real_distribution<double> unit(-1, 1);
  const double cell = 8 * tol;
  auto corner = [&](int i, int j, int k) {
    Vec3 p(i * cell, j * cell, k * cell);
    switch (choice(rng)) {
      case 0:
      case 1:
      case 2: break;  // exactly the lattice point (a cell wall)
      case 3: p.x() = -0.0 * p.x(); break;  // -0 where the point is at 0
      case 4: p += Vec3(unit(rng), unit(rng), unit(rng)).normalized() * (1.01 * tol); break;  // just out of reach
      default: p += Vec3(unit(rng), unit(rng), unit(rng)) * (0.3 * tol); break;  // within reach
    }
    return p;
  };
  TriangleMesh m;
  for (int t = 0; t < 100000; ++t) {
    const int i = lattice(rng), j = lattice(rng), k = lattice(rng);
    const int base = static_cast<int>(m.vertices.size());
    const int kind = choice(rng);
    if (kind == 0 && !m.triangles.empty()) {  // a triangle again, wound the other way
      const Vec3i old = m.triangles[static_cast<std::size_t>(std::uniform_int_distribution<int>(0, t - 1)(rng))];
      m.triangles.emplace_back(old[0], old[2], old[1]);
      m.faceIds.push_back(t % 7);
      continue;
    }
    m.vertices.push_back(corner(i, j, k));
    m.vertices.push_back(kind == 1 ? corner(i, j, k) : corner(i + 1, j, k));  // kind 1: two corners at one point
    m.vertices.push_back(corner(i, j + 1, k + (kind == 2)));
    m.triangles.emplace_back(base, base + 1, base + 2);
    m.faceIds.push_back(t % 7);
  }
  return m;
}

TEST(Cleaning, AgreesWithTheRuleWrittenOutOnABigSoup) {
  for (unsigned seed : {1u, 2u}) {
    const double tol = 1e-3;
    const TriangleMesh raw = soup(tol, seed);
    ASSERT_GT(raw.vertices.size(), 65536u) << "big enough for the sorts' two parts";
    MeshDiagnostics d;
    std::vector<std::size_t> kept;
    const TriangleMesh m = cleanMesh(raw, tol, d, "soup", &kept);
    const Reference r = clean(raw, tol);
    ASSERT_GT(r.welded, raw.vertices.size() / 2) << "the soup welds";
    ASSERT_GT(r.degenerate, 1000u);
    ASSERT_GT(r.duplicate, 1000u);
    ASSERT_GT(r.triangles.size() + r.duplicate, 65536u) << "the duplicate search in two parts too";
    EXPECT_EQ(d.weldedVertices, r.welded) << "seed " << seed;
    EXPECT_EQ(d.degenerateRemoved, r.degenerate);
    EXPECT_EQ(d.duplicateRemoved, r.duplicate);
    EXPECT_EQ(d.openEdges, r.open);
    EXPECT_EQ(d.nonManifoldEdges, r.nonManifold);
    EXPECT_EQ(d.inconsistentEdges, r.inconsistent);
    EXPECT_EQ(kept, r.kept);
    EXPECT_EQ(m.faceIds, r.faceIds);
    ASSERT_EQ(m.vertices.size(), r.vertices.size());
    for (std::size_t v = 0; v < r.vertices.size(); ++v) ASSERT_EQ(m.vertices[v], r.vertices[v]) << "vertex " << v;
    ASSERT_EQ(m.triangles.size(), r.triangles.size());
    for (std::size_t t = 0; t < r.triangles.size(); ++t) ASSERT_EQ(m.triangles[t], r.triangles[t]) << "triangle " << t;
  }
}

TEST(Parallel, SortedRunsVisitEveryRunWholeOnceInTwoParts) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> value(0, 20000);
  std::vector<int> items(200000);
  for (auto& v : items) v = value(rng);
  std::map<int, std::size_t> expected;
  for (int v : items) ++expected[v];
  std::map<int, std::size_t> runs;
  std::vector<int> last(2, INT_MIN);
  std::size_t partOne = 0;
  bool ordered = true;
  std::mutex mutex;
  sortedRuns(
      items.begin(), items.end(), [](int v) { return v & 1; }, [](auto f, auto l) { std::sort(f, l); },
      [](int a, int b) { return a == b; },
      [&](auto first, auto last_, int part) {
        std::lock_guard<std::mutex> lock(mutex);
        EXPECT_TRUE(std::all_of(first, last_, [&](int v) { return v == *first; }));
        EXPECT_EQ(runs.count(*first), 0u) << "run " << *first << " visited twice (split across the parts?)";
        runs[*first] = static_cast<std::size_t>(last_ - first);
        ordered = ordered && *first > last[static_cast<std::size_t>(part)];
        last[static_cast<std::size_t>(part)] = *first;
        partOne += part == 1;
        EXPECT_EQ(*first & 1, part) << "a run in the part its half names";
      });
  EXPECT_EQ(runs, expected);
  EXPECT_TRUE(ordered) << "within a part the runs come in sorted order";
  if (usableCores() >= 2) {
    EXPECT_GT(partOne, 0u);
  }
  // An exception on either thread ends the call with it.
  for (int failing : {0, 1}) {
    EXPECT_THROW(sortedRuns(
                     items.begin(), items.end(), [](int v) { return v & 1; }, [](auto f, auto l) { std::sort(f, l); },
                     [](int a, int b) { return a == b; },
                     [&](auto, auto, int part) {
                       if (part == failing) throw std::runtime_error("visit failed");
                     }),
                 std::runtime_error);
  }
}

TEST(Mesh, FaceCountCountsDistinctIdsDenseOrSparse) {
  TriangleMesh m;
  EXPECT_EQ(m.faceCount(), 0);
  m.faceIds = {3, 3, 7, -2, 7};
  EXPECT_EQ(m.faceCount(), 3);
  m.faceIds = {INT_MIN, INT_MAX, 0, 0, INT_MAX};
  EXPECT_EQ(m.faceCount(), 3) << "ids far apart are sorted, not tabled";
  m.faceIds.assign(100000, 5);
  EXPECT_EQ(m.faceCount(), 1);
}

}  // namespace

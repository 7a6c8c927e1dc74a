#include <cmath>
#include <algorithm>
#include <map>
#include <set>

#include <boost/sort/spreadsort/integer_sort.hpp>

#include "vantage/Memory.h"
#include "vantage/Parallel.h"
#include "vantage/Mesh.h"

namespace vantage {

Vec3 TriangleMesh::areaNormal(std::size_t tri) const {
  const Vec3 a = vertex(tri, 0), b = vertex(tri, 1), c = vertex(tri, 2);
  return (b - a).cross(c - a);
}

Box3 TriangleMesh::bounds() const {
  Box3 box;
  for (const auto& v : vertices) box.extend(v);
  return box;
}

int TriangleMesh::faceCount() const {
  if (faceIds.empty()) return 0;
  // (Ids are few and dense: marked in a table over their range; else sorted. A set of a
  // million-triangle mesh's ids took a tenth of a second.)
  const auto [lo, hi] = std::minmax_element(faceIds.begin(), faceIds.end());
  const auto span = static_cast<std::size_t>(static_cast<long long>(*hi) - *lo) + 1;
  if (span <= 4 * faceIds.size() + 1024) {
    std::vector<char> seen(span, 0);
    int count = 0;
    for (int id : faceIds) {
      char& s = seen[static_cast<std::size_t>(static_cast<long long>(id) - *lo)];
      count += s == 0;
      s = 1;
    }
    return count;
  }
  std::vector<int> ids(faceIds);
  std::sort(ids.begin(), ids.end());
  return static_cast<int>(std::unique(ids.begin(), ids.end()) - ids.begin());
}

void TriangleMesh::transform(const Isometry3& t) {
  for (auto& v : vertices) v = t * v;
  if (t.linear().determinant() < 0)
    for (auto& tri : triangles) std::swap(tri[1], tri[2]);
}

void TriangleMesh::append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& tri : other.triangles) triangles.push_back(tri + Vec3i::Constant(offset));
  faceIds.insert(faceIds.end(), other.faceIds.begin(), other.faceIds.end());
}

void analyseEdges(const TriangleMesh& mesh, MeshDiagnostics& diag) {
  // Every use of an edge as its (min, max) vertex pair and whether it runs min -> max, sorted
  // (a million triangles in a fraction of a second): a run of one pair is that edge's uses.
  std::vector<std::uint64_t> uses;
  reserveHuge(uses, 3 * mesh.triangles.size());
  for (const auto& tri : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(tri[k]);
      const auto b = static_cast<std::uint32_t>(tri[(k + 1) % 3]);
      const std::uint64_t pair = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      uses.push_back((pair << 1) | (a < b ? 1u : 0u));  // (vertex indices are below 2^31)
    }
  // (On two cores, split by the parity of the vertices' sum.)
  std::size_t open[2] = {0, 0}, nonManifold[2] = {0, 0}, inconsistent[2] = {0, 0};
  sortedRuns(
      uses.begin(), uses.end(), [](std::uint64_t u) { return static_cast<int>(((u >> 1) ^ (u >> 33)) & 1); },
      [](auto f, auto l) { boost::sort::spreadsort::integer_sort(f, l); },
      [](std::uint64_t a, std::uint64_t b) { return (a >> 1) == (b >> 1); },
      [&](auto first, auto last, int part) {
        const auto count = last - first;
        const auto forward = std::count_if(first, last, [](std::uint64_t u) { return (u & 1u) != 0; });
        if (count == 1) ++open[part];
        else if (count > 2) ++nonManifold[part];
        else if (forward != 1) ++inconsistent[part];
      });
  diag.openEdges = open[0] + open[1];
  diag.nonManifoldEdges = nonManifold[0] + nonManifold[1];
  diag.inconsistentEdges = inconsistent[0] + inconsistent[1];
}

double signedVolume(const TriangleMesh& mesh) {
  double v = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    v += mesh.vertex(t, 0).dot(mesh.vertex(t, 1).cross(mesh.vertex(t, 2)));
  return v / 6.0;
}

TriangleMesh TriangleMesh::box(const Vec3& lo, const Vec3& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  // Outward-facing quads (two triangles each), one face id per side: -X +X -Y +Y -Z +Z.
  const int quads[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (int f = 0; f < 6; ++f) {
    m.triangles.emplace_back(quads[f][0], quads[f][1], quads[f][2]);
    m.triangles.emplace_back(quads[f][0], quads[f][2], quads[f][3]);
    m.faceIds.push_back(f);
    m.faceIds.push_back(f);
  }
  return m;
}

TriangleMesh TriangleMesh::sphere(const Vec3& c, double r, int segments) {
  TriangleMesh m;
  const int rings = std::max(2, segments / 2);
  m.vertices.push_back(c + Vec3(0, 0, r));  // north pole
  for (int i = 1; i < rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      m.vertices.push_back(c + r * Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  m.vertices.push_back(c - Vec3(0, 0, r));  // south pole
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto at = [&](int ring, int j) { return 1 + (ring - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) m.triangles.emplace_back(0, at(1, j), at(1, j + 1));
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  for (int j = 0; j < segments; ++j) m.triangles.emplace_back(south, at(rings - 1, j + 1), at(rings - 1, j));
  m.faceIds.assign(m.triangles.size(), 0);
  return m;
}

TriangleMesh TriangleMesh::cylinder(const Vec3& a, const Vec3& b, double r, int segments) {
  TriangleMesh m;
  const Vec3 axis = (b - a).normalized();
  const Vec3 u = axis.unitOrthogonal(), v = axis.cross(u);
  for (const Vec3& end : {a, b})
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      m.vertices.push_back(end + r * (std::cos(phi) * u + std::sin(phi) * v));
    }
  m.vertices.push_back(a);
  m.vertices.push_back(b);
  const int ca = 2 * segments, cb = ca + 1;
  for (int j = 0; j < segments; ++j) {
    const int j1 = (j + 1) % segments;
    m.triangles.emplace_back(j, j1, segments + j1);
    m.triangles.emplace_back(j, segments + j1, segments + j);
    m.faceIds.push_back(0);
    m.faceIds.push_back(0);
    m.triangles.emplace_back(ca, j1, j);
    m.faceIds.push_back(1);
    m.triangles.emplace_back(cb, segments + j, segments + j1);
    m.faceIds.push_back(2);
  }
  return m;
}

}  // namespace vantage

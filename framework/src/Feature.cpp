#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "vantage/Error.h"
#include "vantage/Feature.h"

namespace vantage {
namespace {

double pointSegmentDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

double frac(double x) { return x - std::floor(x); }

}  // namespace

std::vector<SurfacePoint> sampleFace(const TriangleMesh& mesh, int faceId, const FaceSamplingOptions& options) {
  std::vector<std::size_t> tris;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    if (mesh.faceIds[t] == faceId && mesh.area(t) > 0) tris.push_back(t);
  if (tris.empty() && std::find(mesh.faceIds.begin(), mesh.faceIds.end(), faceId) != mesh.faceIds.end())
    throw InputError("", "face " + std::to_string(faceId) + " has no area (its triangles are all degenerate)");
  if (tris.empty()) {
    int minId = std::numeric_limits<int>::max(), maxId = -1;
    for (int id : mesh.faceIds) {
      minId = std::min(minId, id);
      maxId = std::max(maxId, id);
    }
    throw InputError("", "face " + std::to_string(faceId) + " does not exist; face ids run from " + std::to_string(minId) +
                             " to " + std::to_string(maxId));
  }
  if (options.samples < 1) throw InputError("", "samples must be at least 1");

  // Boundary of the face: edges used once within it.
  std::unordered_map<std::uint64_t, int> edgeUse;
  for (std::size_t t : tris)
    for (int k = 0; k < 3; ++k) {
      auto a = static_cast<std::uint32_t>(mesh.triangles[t][k]);
      auto b = static_cast<std::uint32_t>(mesh.triangles[t][(k + 1) % 3]);
      if (a > b) std::swap(a, b);
      ++edgeUse[(static_cast<std::uint64_t>(a) << 32) | b];
    }
  std::vector<std::pair<Vec3, Vec3>> boundary;
  for (const auto& [key, uses] : edgeUse)
    if (uses == 1)
      boundary.emplace_back(mesh.vertices[key >> 32], mesh.vertices[key & 0xffffffffULL]);
  // Deterministic order (the map's order is not).
  std::sort(boundary.begin(), boundary.end(), [](const auto& x, const auto& y) {
    for (int i = 0; i < 3; ++i) {
      if (x.first[i] != y.first[i]) return x.first[i] < y.first[i];
    }
    for (int i = 0; i < 3; ++i) {
      if (x.second[i] != y.second[i]) return x.second[i] < y.second[i];
    }
    return false;
  });

  std::vector<double> cumulative;
  double total = 0;
  for (std::size_t t : tris) cumulative.push_back(total += mesh.area(t));

  // A 3-D additive recurrence (the R3 sequence): one coordinate picks a triangle by area, two
  // place the point in it. Low discrepancy spreads points over the face; no RNG, so the result
  // is identical on every platform.
  const double g = 1.2207440846057594754;
  const double a1 = 1 / g, a2 = 1 / (g * g), a3 = 1 / (g * g * g);
  std::vector<SurfacePoint> points;
  const std::size_t attempts = static_cast<std::size_t>(options.samples) * 400 + 1000;
  const double start = static_cast<double>(options.seed % 1000003);
  for (std::size_t i = 0; i < attempts && points.size() < static_cast<std::size_t>(options.samples); ++i) {
    const double n = start + static_cast<double>(i) + 1;
    const double u = frac(0.5 + n * a1), v0 = frac(0.5 + n * a2), w0 = frac(0.5 + n * a3);
    const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), u * total);
    const std::size_t t = tris[std::min<std::size_t>(static_cast<std::size_t>(it - cumulative.begin()), tris.size() - 1)];
    double v = v0, w = w0;
    if (v + w > 1) {
      v = 1 - v;
      w = 1 - w;
    }
    const Vec3 a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
    const Vec3 p = a + v * (b - a) + w * (c - a);
    bool ok = true;
    for (const auto& [e0, e1] : boundary)
      if (pointSegmentDistance(p, e0, e1) < options.inset) {
        ok = false;
        break;
      }
    if (!ok) continue;
    SurfacePoint sp;
    sp.position = p;
    sp.normal = mesh.areaNormal(t).normalized();
    sp.face = faceId;
    points.push_back(sp);
  }
  if (points.empty()) {
    std::ostringstream ss;
    ss << "face " << faceId << ": no point lies at least " << options.inset << " from the face boundary; lower 'inset'";
    throw InputError("", ss.str());
  }
  return points;
}

}  // namespace vantage

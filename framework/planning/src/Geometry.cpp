#include "vantage/planning/Geometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <Eigen/Eigenvalues>

#include "vantage/planning/Inspection.h"

namespace vantage::planning {

const char* toString(SurfaceKind kind) { return kind == SurfaceKind::Plane ? "plane" : "cylinder"; }

namespace {

constexpr double kDeg = M_PI / 180;

/// The plane through the face's vertices, when every vertex lies within `tol` of it and every
/// triangle faces its normal.
std::optional<FaceGeometry> fitPlane(const TriangleMesh& mesh, const std::vector<std::size_t>& tris, const std::vector<Vec3>& points,
                                     double tol) {
  Vec3 mean = Vec3::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Vec3 normal = eig.eigenvectors().col(0);
  Vec3 areaNormal = Vec3::Zero(), centroid = Vec3::Zero();
  double area = 0;
  for (std::size_t t : tris) {
    const Vec3 n = mesh.areaNormal(t);
    areaNormal += n;
    area += 0.5 * n.norm();
    centroid += 0.5 * n.norm() * (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2)) / 3.0;
  }
  if (!(area > 0)) return std::nullopt;
  if (normal.dot(areaNormal) < 0) normal = -normal;
  for (std::size_t t : tris) {
    const Vec3 n = mesh.areaNormal(t);
    if (n.norm() > 0 && n.normalized().dot(normal) < std::cos(1 * kDeg)) return std::nullopt;
  }
  FaceGeometry g;
  g.kind = SurfaceKind::Plane;
  g.direction = normal;
  for (const auto& p : points) g.deviation = std::max(g.deviation, std::abs((p - mean).dot(normal)));
  if (g.deviation > tol) return std::nullopt;
  centroid /= area;
  g.point = centroid - (centroid - mean).dot(normal) * normal;
  return g;
}

/// The cylinder through the face's vertices: the axis square to every triangle normal (the
/// least eigenvector of their area-weighted scatter), the circle fitted to the vertices seen
/// along it (algebraically, about their mean), every vertex within `tol` of it.
std::optional<FaceGeometry> fitCylinder(const TriangleMesh& mesh, const std::vector<std::size_t>& tris, const std::vector<Vec3>& points,
                                        double tol) {
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  double area = 0;
  for (std::size_t t : tris) {
    const Vec3 n = mesh.areaNormal(t);
    const double a = 0.5 * n.norm();
    if (!(a > 0)) continue;
    scatter += a * n.normalized() * n.normalized().transpose();
    area += a;
  }
  if (!(area > 0)) return std::nullopt;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  // Normals square to the axis (within a degree: sin² 1° of the area), spread about it (not one
  // plane's normal).
  if (eig.eigenvalues()[0] > std::pow(std::sin(1 * kDeg), 2) * area || eig.eigenvalues()[1] < 1e-4 * area) return std::nullopt;
  const Vec3 axis = eig.eigenvectors().col(0).normalized();
  const Vec3 u = axis.unitOrthogonal(), w = axis.cross(u);
  Vec3 mean = Vec3::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  // x² + y² + D x + E y + F = 0 in least squares, (x, y) about the mean.
  Eigen::MatrixXd a(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = (points[i] - mean).dot(u), y = (points[i] - mean).dot(w);
    a(static_cast<Eigen::Index>(i), 0) = x;
    a(static_cast<Eigen::Index>(i), 1) = y;
    a(static_cast<Eigen::Index>(i), 2) = 1;
    b(static_cast<Eigen::Index>(i)) = -(x * x + y * y);
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  const double cx = -def[0] / 2, cy = -def[1] / 2, r2 = cx * cx + cy * cy - def[2];
  if (!(r2 > 0) || !def.allFinite()) return std::nullopt;
  FaceGeometry g;
  g.kind = SurfaceKind::Cylinder;
  g.direction = axis;
  g.radius = std::sqrt(r2);
  const Vec3 centre = mean + cx * u + cy * w;  // on the axis
  double lo = INFINITY, hi = -INFINITY;
  std::vector<double> angles;
  for (const auto& p : points) {
    const Vec3 radial = (p - centre) - (p - centre).dot(axis) * axis;
    g.deviation = std::max(g.deviation, std::abs(radial.norm() - g.radius));
    lo = std::min(lo, (p - centre).dot(axis));
    hi = std::max(hi, (p - centre).dot(axis));
    angles.push_back(std::atan2(radial.dot(w), radial.dot(u)));
  }
  if (g.deviation > tol) return std::nullopt;
  g.length = hi - lo;
  g.point = centre + 0.5 * (lo + hi) * axis;
  // The arc: the full turn less the largest gap between consecutive vertex angles, unless that
  // gap is no wider than the tessellation's step (a whole bore: its vertices evenly spaced).
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end(), [](double x, double y) { return y - x < 1e-9; }), angles.end());
  std::vector<double> gaps;
  for (std::size_t i = 0; i < angles.size(); ++i)
    gaps.push_back(i + 1 < angles.size() ? angles[i + 1] - angles[i] : angles.front() + 2 * M_PI - angles.back());
  std::vector<double> sorted = gaps;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2], widest = sorted.back();
  g.arcDeg = angles.size() >= 6 && widest <= 1.5 * median ? 360.0 : (2 * M_PI - widest) / kDeg;
  // Inner: the outward normals point at the axis.
  double toward = 0;
  for (std::size_t t : tris) {
    const Vec3 c = (mesh.vertex(t, 0) + mesh.vertex(t, 1) + mesh.vertex(t, 2)) / 3.0;
    const Vec3 radial = (c - centre) - (c - centre).dot(axis) * axis;
    toward += mesh.areaNormal(t).dot(radial);
  }
  g.inner = toward < 0;
  return g;
}

}  // namespace

namespace {

/// The fit of the face made of `tris` (faceGeometry()).
std::optional<FaceGeometry> fitFace(const TriangleMesh& mesh, const std::vector<std::size_t>& tris, const std::string& surface) {
  if (!surface.empty() && surface != "plane" && surface != "cylinder") return std::nullopt;
  if (tris.empty()) return std::nullopt;
  std::vector<int> used;  // (sorted and made unique: a set of a big face's vertices was slow)
  used.reserve(3 * tris.size());
  for (std::size_t t : tris)
    for (int k = 0; k < 3; ++k) used.push_back(mesh.triangles[t][k]);
  std::sort(used.begin(), used.end());
  used.erase(std::unique(used.begin(), used.end()), used.end());
  std::vector<Vec3> points;
  points.reserve(used.size());
  Box3 box;
  for (int v : used) {
    points.push_back(mesh.vertices[static_cast<std::size_t>(v)]);
    box.extend(points.back());
  }
  const double tol = std::max(1e-4 * box.diagonal().norm(), 1e-12);
  std::optional<FaceGeometry> g;
  if (surface != "cylinder") g = fitPlane(mesh, tris, points, tol);
  if (!g && surface != "plane") g = fitCylinder(mesh, tris, points, tol);
  if (g) g->fromFile = surface == toString(g->kind);
  return g;
}

}  // namespace

std::optional<FaceGeometry> faceGeometry(const TriangleMesh& mesh, int face, const std::string& surface) {
  std::vector<std::size_t> tris;
  for (std::size_t t = 0; t < mesh.triangleCount() && t < mesh.faceIds.size(); ++t)
    if (mesh.faceIds[t] == face) tris.push_back(t);
  return fitFace(mesh, tris, surface);
}

namespace {

/// The mesh's triangles by face id.
std::map<int, std::vector<std::size_t>> trianglesByFace(const TriangleMesh& mesh) {
  std::map<int, std::vector<std::size_t>> byFace;
  for (std::size_t t = 0; t < mesh.triangleCount() && t < mesh.faceIds.size(); ++t) byFace[mesh.faceIds[t]].push_back(t);
  return byFace;
}

}  // namespace

std::map<int, FaceGeometry> meshFaceGeometry(const TriangleMesh& mesh, const std::vector<FaceInfo>& faces) {
  const auto byFace = trianglesByFace(mesh);
  std::map<int, std::string> surface;
  for (const auto& f : faces) surface[f.id] = f.surface;
  std::map<int, FaceGeometry> out;
  for (const auto& [id, tris] : byFace)
    if (auto g = fitFace(mesh, tris, surface.count(id) ? surface[id] : std::string())) out[id] = *g;
  return out;
}

std::vector<std::optional<FaceGeometry>> featureGeometry(const Scene& scene, const std::vector<Feature>& features) {
  std::vector<std::optional<FaceGeometry>> out(features.size());
  // Each body's triangles by face id, gathered once (a body may have thousands of faces).
  std::map<const Body*, std::map<int, std::vector<std::size_t>>> byFace;
  std::map<std::pair<const Body*, int>, std::optional<FaceGeometry>> fitted;  // features may share a face
  for (std::size_t f = 0; f < features.size(); ++f) {
    const Feature& feature = features[f];
    if (feature.face < 0) continue;
    const Body* body = scene.find(feature.body);
    if (!body) continue;
    const auto key = std::pair{body, feature.face};
    if (auto it = fitted.find(key); it != fitted.end()) {
      out[f] = it->second;
      continue;
    }
    if (!byFace.count(body)) byFace[body] = trianglesByFace(body->mesh);
    const auto& faces = byFace[body];
    const auto tris = faces.find(feature.face);
    const FaceInfo* info = body->faceInfo(feature.face);
    out[f] = fitted[key] = tris == faces.end() ? std::nullopt : fitFace(body->mesh, tris->second, info ? info->surface : std::string());
  }
  return out;
}

namespace {

std::string datumLabel(std::size_t n) {
  std::string label;
  for (std::size_t k = n + 1; k > 0; k = (k - 1) / 26) label.insert(label.begin(), static_cast<char>('A' + (k - 1) % 26));
  return label;
}

const char* axisName(int axis) { return axis == 0 ? "x" : axis == 1 ? "y" : "z"; }

}  // namespace

std::vector<SetupAlignment> alignSetups(const Scene& scene, const std::vector<Feature>& features,
                                        const std::vector<std::optional<FaceGeometry>>& geometry, const SetupPlan& plan) {
  const double extent = scene.bounds().diagonal().norm();
  const double smallest = 1e-4 * extent * extent;
  std::vector<SetupAlignment> out(plan.setups.size());
  std::size_t labels = 0;
  for (std::size_t s = 0; s < plan.setups.size(); ++s) {
    struct Candidate {
      Datum datum;
      double area = 0;
    };
    std::array<std::optional<Candidate>, 3> best;
    bool planes = false;
    for (std::size_t p = 0; p < plan.pips.size(); ++p) {
      const Pip& pip = plan.pips[p];
      if (pip.setup != s || pip.feature >= geometry.size() || pip.feature >= features.size()) continue;
      const auto& g = geometry[pip.feature];
      if (!g || g->kind != SurfaceKind::Plane) continue;
      planes = true;
      int axis = -1;
      for (int k = 0; k < 3; ++k)
        if (std::abs(g->direction[k]) >= std::cos(0.05 * kDeg)) axis = k;
      if (axis < 0) continue;
      std::vector<std::size_t> hits;
      for (std::size_t k = 0; k < pip.probing.size() && hits.size() < 40; ++k)
        if (pip.probing[k].normal) hits.push_back(k);
      Candidate c;
      for (std::size_t i = 0; i < hits.size(); ++i)
        for (std::size_t j = i + 1; j < hits.size(); ++j)
          for (std::size_t k = j + 1; k < hits.size(); ++k) {
            const Vec3 a = pip.probing[hits[i]].surface, b = pip.probing[hits[j]].surface, d = pip.probing[hits[k]].surface;
            const double area = 0.5 * (b - a).cross(d - a).norm();
            if (area > c.area) {
              c.area = area;
              c.datum.points = {hits[i], hits[j], hits[k]};
            }
          }
      if (c.area < smallest) continue;
      c.datum.feature = pip.feature;
      c.datum.pip = p;
      c.datum.axis = axis;
      c.datum.sense = g->direction[axis] > 0 ? 1 : -1;
      c.datum.offset = g->point[axis];
      if (!best[static_cast<std::size_t>(axis)] || c.area > best[static_cast<std::size_t>(axis)]->area) best[static_cast<std::size_t>(axis)] = c;
    }
    std::vector<std::string> missing;
    for (int k = 0; k < 3; ++k)
      if (!best[static_cast<std::size_t>(k)]) missing.push_back(axisName(k));
    if (!missing.empty()) {
      std::string list;
      for (std::size_t i = 0; i < missing.size(); ++i) list += (i == 0 ? "" : i + 1 == missing.size() ? " and " : ", ") + missing[i];
      out[s].reason = planes ? "no plane feature measured in this setup with three points spread over it has its normal along the part's " +
                                   list + (missing.size() > 1 ? " axes" : " axis")
                             : "no plane feature is measured in this setup";
      continue;
    }
    std::vector<Candidate> order = {*best[0], *best[1], *best[2]};
    std::stable_sort(order.begin(), order.end(), [](const Candidate& a, const Candidate& b) { return a.area > b.area; });
    for (auto& c : order) {
      c.datum.label = datumLabel(labels++);
      out[s].datums.push_back(c.datum);
    }
  }
  return out;
}

}  // namespace vantage::planning

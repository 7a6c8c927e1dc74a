#pragma once
// Visibility cells built in code (no data files): the 2005 paper's kind (two targets, eight
// cubes, a spherical observation space) and random boxes with fixed seeds. The conformance kit
// (tools/conformance) and the tests share them.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "vantage/Visibility.h"

namespace vantage::test {

inline Body boxBody(const std::string& name, const Vec3& centre, double size, const Isometry3& pose = Isometry3::Identity()) {
  Body b;
  b.name = name;
  b.mesh = TriangleMesh::box(centre - Vec3::Constant(size / 2), centre + Vec3::Constant(size / 2));
  b.mesh.transform(pose);
  return b;
}

/// Points of a cubic lattice of spacing h centred on c inside the ball of radius r.
inline std::vector<Vec3> ballLattice(const Vec3& c, double r, double h) {
  std::vector<Vec3> out;
  const int n = static_cast<int>(std::floor(r / h));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const Vec3 p = c + h * Vec3(i, j, k);
        if ((p - c).norm() <= r) out.push_back(p);
      }
  return out;
}

struct OwnedProblem {
  std::vector<Body> bodies;
  VisibilityProblem problem;
  void bind() {
    problem.obstacles.bodies.clear();
    for (const auto& b : bodies) problem.obstacles.bodies.push_back(&b);
  }
};

/// Two targets on the floor, eight 120 mm cubes between them and a ball of OPs above.
inline OwnedProblem paperScene(double spacing = 100.0) {
  OwnedProblem s;
  const Vec3 centres[8] = {{-150, -150, 400}, {150, -150, 500}, {450, -150, 400}, {-150, 150, 500},
                           {150, 150, 400},   {450, 150, 500},  {0, 0, 800},      {300, 0, 800}};
  for (int k = 0; k < 8; ++k) s.bodies.push_back(boxBody("cube" + std::to_string(k + 1), centres[k], 120));
  s.bind();
  s.problem.targets = {{"MT1", Vec3(0, 0, 0), Vec3::UnitZ(), 90, ""}, {"MT2", Vec3(300, 0, 0), Vec3::UnitZ(), 90, ""}};
  s.problem.positions = ballLattice(Vec3(150, 0, 1500), 400, spacing);
  return s;
}

/// Random rotated boxes, one non-convex L-shaped body, targets on box faces and in free
/// space, OPs in a box around everything (so some targets lie inside the OPs' ball).
inline OwnedProblem randomScene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  OwnedProblem s;
  const int boxes = 6 + static_cast<int>(seed % 5);
  for (int k = 0; k < boxes; ++k) {
    Isometry3 pose = Isometry3::Identity();
    const Vec3 axis = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
    pose.linear() = Eigen::AngleAxisd(u(rng) * M_PI, axis).toRotationMatrix();
    const Vec3 c(u(rng) * 200, u(rng) * 200, u(rng) * 200);
    pose.translation() = c - pose.linear() * c;
    s.bodies.push_back(boxBody("box" + std::to_string(k), c, 20 + 40 * u(rng), pose));
  }
  // An L of two boxes as one (non-convex) body.
  Body l = boxBody("ell", Vec3(100, 100, 100), 30);
  TriangleMesh arm = TriangleMesh::box(Vec3(115, 85, 85), Vec3(160, 100, 100));
  l.mesh.append(arm);
  s.bodies.push_back(std::move(l));
  s.bind();
  for (int k = 0; k < 8; ++k) {
    MeasurementTarget t;
    t.name = "t" + std::to_string(k);
    if (k % 2 == 0) {
      // On a face of a box, looking out, with a tracker's acceptance angle.
      const Body& b = s.bodies[static_cast<std::size_t>(k) % s.bodies.size()];
      const std::size_t tri = static_cast<std::size_t>(u(rng) * 12) % 12;
      const double a = 0.2 + 0.3 * u(rng), c = 0.2 + 0.3 * u(rng);
      t.point = b.mesh.vertex(tri, 0) + a * (b.mesh.vertex(tri, 1) - b.mesh.vertex(tri, 0)) +
                c * 0.5 * (b.mesh.vertex(tri, 2) - b.mesh.vertex(tri, 0));
      t.normal = b.mesh.areaNormal(tri).normalized();
      t.acceptanceDeg = 60;
      t.body = b.name;
    } else {
      t.point = Vec3(u(rng) * 200, u(rng) * 200, u(rng) * 200);
    }
    s.problem.targets.push_back(t);
  }
  for (int k = 0; k < 150; ++k) s.problem.positions.emplace_back(-60 + 320 * u(rng), -60 + 320 * u(rng), -60 + 320 * u(rng));
  s.problem.clearance = 1e-3;
  return s;
}

}  // namespace vantage::test

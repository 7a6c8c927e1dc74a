// The viewer's data: the scene's triangles by face, probe assemblies; and whether to draw it.
#include "Viewer.h"

#include <algorithm>
#include <cstring>
#include <numeric>

#include <Eigen/Geometry>

#include "vantage/CubeMap.h"

namespace vantage::app {
namespace {

template <class T>
std::string packed(const std::vector<T>& values) {
  std::vector<std::uint8_t> bytes(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());  // little-endian, as typed arrays read it
  return base64Encode(bytes);
}

nlohmann::json xyz(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json viewerBodies(const Scene& scene) {
  nlohmann::json bodies = nlohmann::json::array();
  for (const auto& body : scene.bodies) {
    const TriangleMesh& m = body.mesh;
    std::vector<float> positions;
    positions.reserve(3 * m.vertices.size());
    for (const auto& v : m.vertices)
      for (int k = 0; k < 3; ++k) positions.push_back(static_cast<float>(v[k]));
    std::vector<std::size_t> order(m.triangleCount());
    std::iota(order.begin(), order.end(), std::size_t{0});
    auto face = [&](std::size_t t) { return t < m.faceIds.size() ? m.faceIds[t] : -1; };
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return face(a) < face(b); });
    std::vector<std::uint32_t> indices;
    indices.reserve(3 * order.size());
    nlohmann::json runs = nlohmann::json::array();
    for (std::size_t k = 0; k < order.size(); ++k) {
      const int id = face(order[k]);
      if (k == 0 || face(order[k - 1]) != id) runs.push_back({id, indices.size(), 0});
      for (int c = 0; c < 3; ++c) indices.push_back(static_cast<std::uint32_t>(m.triangles[order[k]][c]));
      runs.back()[2] = runs.back()[2].get<std::size_t>() + 3;
    }
    bodies.push_back({{"name", body.name},
                      {"role", toString(body.role)},
                      {"vertices", m.vertices.size()},
                      {"triangles", m.triangleCount()},
                      {"positions", packed(positions)},
                      {"indices", packed(indices)},
                      {"faces", runs}});
  }
  return bodies;
}

nlohmann::json viewerAssembly(const std::vector<ProbePrimitive>& parts, const Vec3& tipDirection, double reach) {
  // The probe's frame has the tip direction along +Z (ProbeModel::geometry).
  const Eigen::Quaterniond toScene = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), tipDirection.normalized());
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : parts) {
    const Vec3 from = toScene * p.from;
    Vec3 to = toScene * p.to;
    if (p.shape == ProbePrimitive::Shape::Capsule && (to - from).norm() > reach) to = from + reach * (to - from).normalized();
    nlohmann::json j = {{"part", p.part}, {"shape", p.shape == ProbePrimitive::Shape::Sphere ? "sphere" : "capsule"},
                        {"from", xyz(from)}, {"radius", p.radius}};
    if (p.shape == ProbePrimitive::Shape::Capsule) j["to"] = xyz(to);
    out.push_back(std::move(j));
  }
  return out;
}

bool viewerWanted(const ConfigNode& root) {
  return !(root["output"].defined() && root["output"]["viewer"].defined()) || root["output"]["viewer"].asBool();
}

}  // namespace vantage::app

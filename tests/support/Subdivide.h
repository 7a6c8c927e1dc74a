#pragma once
// Bigger meshes from the shared parts, for benchmarks and the big-input tests.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>

#include "vantage/Mesh.h"

namespace vantage::test {

/// Four-way midpoint subdivision (each triangle into four, face ids kept): the same surface
/// with four times the triangles.
inline TriangleMesh subdivide(const TriangleMesh& m) {
  TriangleMesh out;
  out.vertices = m.vertices;
  std::map<std::pair<int, int>, int> mids;
  auto mid = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto [it, fresh] = mids.emplace(std::make_pair(key.first, key.second), static_cast<int>(out.vertices.size()));
    if (fresh) out.vertices.push_back(0.5 * (m.vertices[static_cast<std::size_t>(a)] + m.vertices[static_cast<std::size_t>(b)]));
    return it->second;
  };
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const int a = m.triangles[t][0], b = m.triangles[t][1], c = m.triangles[t][2];
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    for (const Vec3i& tri : {Vec3i(a, ab, ca), Vec3i(ab, b, bc), Vec3i(ca, bc, c), Vec3i(ab, bc, ca)}) {
      out.triangles.push_back(tri);
      out.faceIds.push_back(m.faceIds[t]);
    }
  }
  return out;
}

/// Writes a binary STL (float coordinates, zero normals: readers recompute them).
inline void writeBinaryStl(const std::filesystem::path& file, const TriangleMesh& m) {
  std::ofstream out(file, std::ios::binary);
  const std::string header(80, ' ');
  out.write(header.data(), 80);
  const auto n = static_cast<std::uint32_t>(m.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    float rec[12] = {};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) rec[3 + 3 * k + c] = static_cast<float>(m.vertex(t, k)[c]);
    out.write(reinterpret_cast<const char*>(rec), sizeof rec);
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
}

}  // namespace vantage::test

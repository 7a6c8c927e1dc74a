// mesh-assimp on the real parts, and on broken files.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "support/TempConfig.h"

using namespace vantage;
using namespace vantage::test;

namespace {

std::shared_ptr<MeshLoader> loader() {
  static auto l = host().create<MeshLoader>("mesh", "mesh-assimp", params("mesh", "mesh-assimp"));
  return l;
}

TEST(MeshAssimp, RealPartsLoadClosedWithTheirKnownDefects) {
  struct Part {
    const char* file;
    std::size_t triangles;  // after removing degenerate triangles (data/README.md)
  };
  for (const auto& p : std::vector<Part>{{"nist_ctc01.stl", 3838}, {"nist_ctc03.stl", 4278}, {"nist_ftc10.stl", 18030},
                                         {"cgal_anchor.off", 1050}, {"gmsh_lever.stl", 774}, {"occt_io1_flange.stl", 1680}}) {
    auto m = loader()->load(dataDir() / p.file);
    EXPECT_EQ(m.mesh.triangleCount(), p.triangles) << p.file;
    EXPECT_EQ(m.diagnostics.openEdges, 0u) << p.file;
    EXPECT_EQ(m.diagnostics.nonManifoldEdges, 0u) << p.file;
    EXPECT_EQ(m.diagnostics.inconsistentEdges, 0u) << p.file;
    EXPECT_GT(m.diagnostics.signedVolume, 0) << p.file << ": outward normals give a positive volume";
    EXPECT_EQ(m.mesh.faceIds.size(), m.mesh.triangleCount());
    EXPECT_GT(m.diagnostics.faces, 1) << p.file;
  }
}

TEST(MeshAssimp, ToleranceWeldingClosesFloatNoise) {
  // trimesh's featuretype: float32 coordinates differ by ~1e-7; exact welding leaves 576 open edges.
  auto m = loader()->load(dataDir() / "trimesh_featuretype.stl");
  EXPECT_EQ(m.diagnostics.openEdges, 0u);
  auto exact = host().create<MeshLoader>("mesh", "mesh-assimp", params("mesh", "mesh-assimp", {{"weld_tolerance", 0.0}}));
  auto e = exact->load(dataDir() / "trimesh_featuretype.stl");
  EXPECT_GT(e.diagnostics.openEdges, 0u);
}

TEST(MeshAssimp, CadSegmentationRecoversTheFlangesBrepFaces) {
  // The io1 flange's STEP file has 17 B-rep faces (data/README.md): flat, cylindrical and
  // toroidal; its tessellation must segment back into exactly those.
  EXPECT_EQ(loader()->load(dataDir() / "occt_io1_flange.stl").diagnostics.faces, 17);
}

TEST(MeshAssimp, SegmentationIsStableAndPlanarFacesAreFlat) {
  auto planar = host().create<MeshLoader>("mesh", "mesh-assimp",
                                          params("mesh", "mesh-assimp", {{"segmentation", std::string("planar")}, {"region_angle_deg", 1.0}}));
  auto a = planar->load(dataDir() / "nist_ctc01.stl");
  auto b = planar->load(dataDir() / "nist_ctc01.stl");
  EXPECT_EQ(a.mesh.faceIds, b.mesh.faceIds);
  // Every triangle of a planar face shares the normal of the face within the angle.
  std::map<int, Vec3> first;
  for (std::size_t t = 0; t < a.mesh.triangleCount(); ++t) {
    const Vec3 n = a.mesh.areaNormal(t).normalized();
    auto [it, inserted] = first.emplace(a.mesh.faceIds[t], n);
    if (!inserted) {
      EXPECT_GT(it->second.dot(n), std::cos(1.0 * M_PI / 180) - 1e-9);
    }
  }
  // Face ids are numbered in order of their first triangle.
  int seen = -1;
  for (int id : a.mesh.faceIds) {
    EXPECT_LE(id, seen + 1);
    seen = std::max(seen, id);
  }
}

TEST(MeshAssimp, BrokenFilesGiveClearErrors) {
  TempDir dir;
  auto expectError = [&](const std::filesystem::path& f, const std::string& says) {
    try {
      loader()->load(f);
      ADD_FAILURE() << f << " loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  expectError(dir.path() / "missing.stl", "file not found");
  expectError(dir.write("empty.stl", ""), "empty");
  // A binary STL whose header promises 1000 triangles but holds one.
  {
    std::ofstream os(dir.path() / "truncated.stl", std::ios::binary);
    std::string header(80, ' ');
    os.write(header.data(), 80);
    std::uint32_t count = 1000;
    os.write(reinterpret_cast<const char*>(&count), 4);
    std::vector<char> one(50, 0);
    os.write(one.data(), 50);
  }
  expectError(dir.path() / "truncated.stl", "cannot read");
  expectError(dir.write("nan.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\n"
                                   "endloop\nendfacet\nendsolid x\n"),
              "NaN");
  expectError(dir.write("flat.off", "OFF\n3 1 0\n0 0 0\n0 0 0\n0 0 0\n3 0 1 2\n"), "extent");
  expectError(dir.write("degenerate.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n"), "degenerate");
}

// Welding (framework/src/MeshLoader.cpp, cleanMesh): copies of a position are one vertex; a
// point joins the earliest kept vertex within the tolerance (not a vertex that itself joined
// another: no chains); of triangles on the same three vertices the first is kept, as it was
// wound. Tolerance 1e-3 of the 1 x 1 square's diagonal: 1.41e-3.
TEST(MeshAssimp, WeldingJoinsTheEarliestVertexWithinTheToleranceAndNoChains) {
  TempDir dir;
  auto welding = host().create<MeshLoader>("mesh", "mesh-assimp", params("mesh", "mesh-assimp", {{"weld_tolerance", 1e-3}}));
  // 0 a, 1, 2, 3 b = a + 1e-3 x (joins a), 4 c = a + 2e-3 x (too far from a: kept; b was not
  // kept), 5 d (7e-4 from c: joins c), 6 e (1.005e-3 from both a and c: joins a, the earlier),
  // 7 a again as -0, 8 (1, 1, 0). The last triangle is the first again, wound the other way.
  const auto loaded = welding->load(dir.write("weld.off",
                                              "OFF\n9 6 0\n0 0 0\n1 0 0\n0 1 0\n0.001 0 0\n0.002 0 0\n0.0015 0.0005 0\n"
                                              "0.001 0.0001 0\n-0.0 0 0\n1 1 0\n"
                                              "3 0 1 2\n3 3 8 2\n3 4 1 8\n3 5 8 2\n3 6 1 8\n3 7 2 1\n"));
  const TriangleMesh& m = loaded.mesh;
  EXPECT_EQ(m.vertices.size(), 5u) << "a, (1, 0), (0, 1), c, (1, 1)";
  ASSERT_EQ(m.triangleCount(), 5u);
  EXPECT_EQ(loaded.diagnostics.duplicateRemoved, 1u);
  // (assimp reads OFF coordinates as floats.)
  auto at = [&](std::size_t t, int k, const Vec3& p) { return (m.vertex(t, k) - p).norm() < 1e-6; };
  const Vec3 a(0, 0, 0), c(0.002, 0, 0);
  EXPECT_TRUE(at(0, 0, a));
  EXPECT_TRUE(at(0, 1, Vec3(1, 0, 0))) << "the first of the two copies, as it was wound";
  EXPECT_TRUE(at(1, 0, a)) << "b joined a";
  EXPECT_TRUE(at(2, 0, c)) << "c is its own vertex";
  EXPECT_TRUE(at(3, 0, c)) << "d joined c";
  EXPECT_TRUE(at(4, 0, a)) << "e joined a, the earlier of the two within reach";
}

TEST(MeshAssimp, OpenAndNonManifoldMeshesAreReported) {
  TempDir dir;
  // A tetrahedron without its base: three open edges.
  auto open = loader()->load(dir.write("open.off", "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n"));
  EXPECT_EQ(open.diagnostics.openEdges, 3u);
  EXPECT_FALSE(open.diagnostics.closed());
  // Three triangles on one edge.
  auto fin = loader()->load(dir.write("fin.off", "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 1 4\n"));
  EXPECT_EQ(fin.diagnostics.nonManifoldEdges, 1u);
  // Duplicate triangles are removed and counted.
  auto dup = loader()->load(dir.write("dup.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"));
  EXPECT_EQ(dup.diagnostics.duplicateRemoved, 1u);
  EXPECT_EQ(dup.mesh.triangleCount(), 1u);
}

}  // namespace

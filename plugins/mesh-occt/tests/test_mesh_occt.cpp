// mesh-occt on the shared STEP files: B-rep faces kept (counted in the file's own text), areas
// against the exact B-rep areas, the tessellation against the STL OCCT made of the same file,
// the AS1 assembly's product structure and placements, IGES written here by OpenCASCADE, face
// selection by id, name and point in a job, and broken files.
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <BRep_Builder.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Writer.hxx>
#include <STEPControl_Reader.hxx>
#include <TopoDS_Shape.hxx>

#include "support/Run.h"
#include "support/TempConfig.h"

using namespace vantage;
using namespace vantage::test;

namespace {

std::shared_ptr<MeshLoader> occt() {
  static auto l = host().create<MeshLoader>("mesh", "mesh-occt", params("mesh", "mesh-occt"));
  return l;
}

/// How many `ADVANCED_FACE` entities the STEP text holds, and their numbers.
std::set<std::string> advancedFaces(const std::filesystem::path& file) {
  const std::string text = readText(file);
  std::set<std::string> ids;
  const std::regex re(R"((#\d+)\s*=\s*ADVANCED_FACE\s*\()");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it) ids.insert((*it)[1]);
  return ids;
}

std::map<int, double> areaByFace(const TriangleMesh& m) {
  std::map<int, double> area;
  for (std::size_t t = 0; t < m.triangleCount(); ++t) area[m.faceIds[t]] += m.area(t);
  return area;
}

TriangleMesh rangeOf(const LoadedMesh& l, const MeshPart& p) {
  TriangleMesh m;
  m.vertices = l.mesh.vertices;
  for (std::size_t t = p.firstTriangle; t < p.firstTriangle + p.triangles; ++t) {
    m.triangles.push_back(l.mesh.triangles[t]);
    m.faceIds.push_back(l.mesh.faceIds[t]);
  }
  return m;
}

TEST(MeshOcct, StepFacesAreTheFilesBrepFaces) {
  const auto file = dataDir() / "nist_ctc01.stp";
  const auto l = occt()->load(file);
  const auto entities = advancedFaces(file);
  ASSERT_EQ(entities.size(), 139u);
  EXPECT_TRUE(l.parts.empty());
  EXPECT_EQ(l.mesh.faceCount(), 139);
  EXPECT_EQ(l.diagnostics.faces, 139);
  ASSERT_EQ(l.faces.size(), 139u);
  EXPECT_EQ(l.diagnostics.faceIdSource, "b-rep");
  // Ids 1..139, each naming a distinct ADVANCED_FACE of the file.
  std::set<std::string> named;
  for (std::size_t i = 0; i < l.faces.size(); ++i) {
    EXPECT_EQ(l.faces[i].id, static_cast<int>(i));  // ids from 0, as for every loader
    EXPECT_TRUE(entities.count(l.faces[i].entity)) << "face " << l.faces[i].id << ": " << l.faces[i].entity;
    named.insert(l.faces[i].entity);
    // Every face is "Medium Steel", COLOUR_RGB('Medium Steel',0.596063172350652,0.666666666666667,0.686259250782025).
    ASSERT_TRUE(l.faces[i].colour.has_value());
    EXPECT_NEAR((*l.faces[i].colour)[0], 0.596063, 1e-4);
    EXPECT_NEAR((*l.faces[i].colour)[2], 0.686259, 1e-4);
  }
  EXPECT_EQ(named.size(), 139u);
  // The tessellated area of each face against its exact B-rep area: planar faces bounded by
  // lines match to rounding; curved faces and holes lose the chords' segments, within 1 %.
  const auto area = areaByFace(l.mesh);
  double mesh = 0, brep = 0;
  for (const auto& f : l.faces) {
    ASSERT_GT(f.area, 0);
    EXPECT_NEAR(area.at(f.id), f.area, 0.01 * f.area + 1e-9) << "face " << f.id << " (" << f.surface << ")";
    mesh += area.at(f.id);
    brep += f.area;
  }
  EXPECT_NEAR(mesh, brep, 0.002 * brep);
  std::map<std::string, int> surfaces;
  for (const auto& f : l.faces) ++surfaces[f.surface];
  EXPECT_GT(surfaces["plane"], 50);
  EXPECT_GT(surfaces["cylinder"], 20);
}

TEST(MeshOcct, TessellationMatchesTheStlOcctMadeOfTheSameFile) {
  // data/README.md: nist_ctc01.stl is OCCT's `incmesh 0.01 -relative -a 20` of this STEP file,
  // which are mesh-occt's defaults; mesh-assimp reads the STL independently.
  const auto step = occt()->load(dataDir() / "nist_ctc01.stp");
  const auto stl = host().create<MeshLoader>("mesh", "mesh-assimp", params("mesh", "mesh-assimp"))->load(dataDir() / "nist_ctc01.stl");
  EXPECT_EQ(step.mesh.triangleCount(), stl.mesh.triangleCount());
  EXPECT_EQ(step.diagnostics.degenerateRemoved, 2u);
  EXPECT_TRUE(step.diagnostics.closed());
  EXPECT_EQ(step.diagnostics.inconsistentEdges, 0u);
  EXPECT_GT(step.diagnostics.signedVolume, 0);
  EXPECT_NEAR(step.diagnostics.signedVolume, stl.diagnostics.signedVolume, 1e-6 * stl.diagnostics.signedVolume);
  EXPECT_TRUE(step.mesh.bounds().isApprox(stl.mesh.bounds(), 1e-6));
  // A finer tessellation has more triangles and comes closer to the exact areas.
  auto fine = host().create<MeshLoader>("mesh", "mesh-occt", params("mesh", "mesh-occt", {{"linear_deflection", 0.001}}))
                  ->load(dataDir() / "nist_ctc01.stp");
  EXPECT_GT(fine.mesh.triangleCount(), 3 * step.mesh.triangleCount() / 2);
  double errCoarse = 0, errFine = 0;
  const auto a = areaByFace(step.mesh), b = areaByFace(fine.mesh);
  for (const auto& f : step.faces) {
    errCoarse += std::abs(a.at(f.id) - f.area);
    errFine += std::abs(b.at(f.id) - f.area);
  }
  EXPECT_LT(errFine, 0.5 * errCoarse);
}

TEST(MeshOcct, AssemblyLoadsAsPlacedPartInstances) {
  const auto file = dataDir() / "occt_as1_assembly.stp";
  const auto l = occt()->load(file);
  ASSERT_EQ(l.parts.size(), 18u);
  std::map<std::string, int> products;
  std::map<std::string, std::size_t> facesOfProduct;
  std::size_t covered = 0;
  for (const auto& p : l.parts) {
    ++products[p.product];
    facesOfProduct[p.product] = p.faces.size();
    EXPECT_EQ(p.firstTriangle, covered);
    covered += p.triangles;
    const auto m = rangeOf(l, p);
    MeshDiagnostics d;
    analyseEdges(m, d);
    EXPECT_TRUE(d.closed()) << p.name;
    EXPECT_EQ(d.inconsistentEdges, 0u) << p.name;
    EXPECT_GT(signedVolume(m), 0) << p.name;
    EXPECT_EQ(m.faceCount(), static_cast<int>(p.faces.size())) << p.name;
  }
  EXPECT_EQ(covered, l.mesh.triangleCount());
  EXPECT_EQ(products, (std::map<std::string, int>{{"bolt", 6}, {"nut", 8}, {"l-bracket", 2}, {"rod", 1}, {"plate", 1}}));
  // The file's 53 ADVANCED_FACEs are those of its five products, each instanced.
  std::size_t unique = 0;
  for (const auto& [product, n] : facesOfProduct) unique += n;
  EXPECT_EQ(unique, advancedFaces(file).size());
  EXPECT_EQ(unique, 53u);
  // Names are paths in the product structure.
  std::set<std::string> names;
  for (const auto& p : l.parts) names.insert(p.name);
  EXPECT_EQ(names.size(), 18u);
  EXPECT_TRUE(names.count("plate_1"));
  EXPECT_TRUE(names.count("l-bracket-assembly_2/nut-bolt-assembly_3/bolt_1"));
  // Placements: every bolt, moved back by its placement, is the same bolt.
  std::vector<Box3> local;
  for (const auto& p : l.parts) {
    if (p.product != "bolt") continue;
    Box3 box;
    const auto m = rangeOf(l, p);
    for (const auto& tri : m.triangles)
      for (int k = 0; k < 3; ++k) box.extend(p.placement.inverse() * m.vertices[static_cast<std::size_t>(tri[k])]);
    local.push_back(box);
  }
  ASSERT_EQ(local.size(), 6u);
  for (const auto& b : local) EXPECT_TRUE(b.isApprox(local.front(), 1e-6));
  // The whole against the STL OCCT made of the file (data/README.md): 200 x 150 x 84.
  const auto stl = host().create<MeshLoader>("mesh", "mesh-assimp", params("mesh", "mesh-assimp"))->load(dataDir() / "occt_as1_assembly.stl");
  EXPECT_TRUE(l.mesh.bounds().isApprox(stl.mesh.bounds(), 1e-6));
  EXPECT_NEAR(l.diagnostics.signedVolume, stl.diagnostics.signedVolume, 0.005 * stl.diagnostics.signedVolume);
  // Part colours: the plate's is COLOUR_RGB('',1.,0.5,0.) or the brackets' (0.8, 1, 0).
  int orange = 0;
  for (const auto& p : l.parts)
    for (const auto& f : p.faces)
      if (f.colour && std::abs((*f.colour)[0] - 1) < 1e-3 && std::abs((*f.colour)[1] - 0.5) < 1e-3) ++orange;
  EXPECT_GT(orange, 0);
}

TEST(MeshOcct, IgesWrittenByOpenCascadeLoadsWithTheSameFaces) {
  TempDir dir;
  STEPControl_Reader reader;
  ASSERT_EQ(reader.ReadFile((dataDir() / "nist_ctc01.stp").c_str()), IFSelect_RetDone);
  reader.TransferRoots();
  IGESControl_Controller::Init();
  IGESControl_Writer writer("MM", 1);  // mode 1: B-rep faces and solids (MSBO)
  ASSERT_TRUE(writer.AddShape(reader.OneShape()));
  writer.ComputeModel();
  const auto iges = dir.path() / "ctc01.igs";
  ASSERT_TRUE(writer.Write(iges.c_str()));
  const auto l = occt()->load(iges);
  const auto step = occt()->load(dataDir() / "nist_ctc01.stp");
  EXPECT_EQ(l.mesh.faceCount(), 139);
  ASSERT_EQ(l.faces.size(), 139u);
  for (const auto& f : l.faces) EXPECT_EQ(f.entity.substr(0, 1), "D");
  EXPECT_NEAR(l.diagnostics.signedVolume, step.diagnostics.signedVolume, 0.001 * step.diagnostics.signedVolume);
  EXPECT_TRUE(l.diagnostics.closed());
}

TEST(MeshOcct, BrokenFilesGiveClearErrors) {
  TempDir dir;
  auto expectError = [&](const std::filesystem::path& f, const std::string& says) {
    try {
      occt()->load(f);
      ADD_FAILURE() << f << " loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(f.filename().string()), std::string::npos) << e.what();
    }
  };
  expectError(dir.path() / "missing.stp", "not found");
  expectError(dir.write("empty.step", ""), "empty");
  expectError(dir.write("text.stp", "this is not STEP\n"), "STEP");
  expectError(dir.write("text.igs", "this is not IGES either\n"), "IGES");
  expectError(dir.write("part.stl", "solid x\nendsolid x\n"), "reads STEP");
  // The first half of a real file: refused or read in part, but never a crash.
  const std::string text = readText(dataDir() / "nist_ctc01.stp");
  const auto half = dir.write("half.stp", text.substr(0, text.size() / 2));
  try {
    const auto l = occt()->load(half);
    EXPECT_LT(l.mesh.faceCount(), 139);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("half.stp"), std::string::npos) << e.what();
  }
}

// A copy of CTC-01 whose face #297 (face 0, on the underside of a lug) is named, as CAD systems
// that name faces write it.
std::filesystem::path namedCopy(const TempDir& dir) {
  std::string text = readText(dataDir() / "nist_ctc01.stp");
  const std::string from = "#297=ADVANCED_FACE(''";
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, from.size(), "#297=ADVANCED_FACE('lug datum'");
  return dir.write("ctc01-named.stp", text);
}

TEST(MeshOcct, FaceNamesFromTheFileAreKept) {
  TempDir dir;
  const auto l = occt()->load(namedCopy(dir));
  ASSERT_EQ(l.faces.size(), 139u);
  EXPECT_EQ(l.faces[0].entity, "#297");
  EXPECT_EQ(l.faces[0].name, "lug datum");
  for (std::size_t i = 1; i < l.faces.size(); ++i) EXPECT_EQ(l.faces[i].name, "");
}

TEST(MeshOcct, JobSelectsFacesByIdNameAndPointAndReportsBodies) {
  TempDir dir;
  namedCopy(dir);
  std::filesystem::copy_file(dataDir() / "occt_as1_assembly.stp", dir.path() / "as1.stp");
  // Face 3 is the plate's top (z = 0, 222,936 mm²); face 0 is named; `picked` is the centre of
  // face 0's largest triangle.
  const auto loaded = occt()->load(dataDir() / "nist_ctc01.stp");
  std::size_t largest = 0;
  for (std::size_t t = 0; t < loaded.mesh.triangleCount(); ++t)
    if (loaded.mesh.faceIds[t] == 0 && (loaded.mesh.faceIds[largest] != 0 || loaded.mesh.area(t) > loaded.mesh.area(largest))) largest = t;
  const Vec3 on1 = (loaded.mesh.vertex(largest, 0) + loaded.mesh.vertex(largest, 1) + loaded.mesh.vertex(largest, 2)) / 3;
  std::ostringstream at;
  at.precision(17);
  at << "[" << on1.x() << ", " << on1.y() << ", " << on1.z() << "]";
  std::string yaml = R"(task: inspection
scene:
  bodies:
    - {name: part, mesh: ctc01-named.stp, role: workpiece}
    - {name: cell, mesh: as1.stp, role: fixture, transform: {translation: [0, 0, 1000]}}
features:
  - {name: top, face: 3, samples: 3}
  - {name: datum, face: lug datum, samples: 2}
  - {name: picked, face_at: @AT@, samples: 2}
  - {name: bolt-head, body: cell/l-bracket-assembly_1/nut-bolt-assembly_1/bolt_1, face: 0, samples: 2}
accessibility: {plugin: raster, params: {resolution: 16}}
output: {dir: out}
)";
  yaml.replace(yaml.find("@AT@"), 4, at.str());
  const auto config = dir.write("job.yaml", yaml);
  const auto report = runToReport(config, dir.path() / "out");
  const auto& bodies = report.at("scene").at("bodies");
  ASSERT_EQ(bodies.size(), 19u);
  EXPECT_EQ(bodies[0].at("name"), "part");
  EXPECT_EQ(bodies[0].at("faces"), 139);
  EXPECT_EQ(bodies[0].at("triangles"), 3838);
  const auto& row = bodies[0].at("face_table")[0];
  EXPECT_EQ(row.at("name"), "lug datum");
  EXPECT_EQ(row.at("entity"), "#297");
  EXPECT_EQ(row.at("surface"), "plane");
  int parts = 0;
  for (const auto& b : bodies)
    if (b.value("part_of", "") == "cell") {
      ++parts;
      EXPECT_EQ(b.at("role"), "fixture");
      EXPECT_GT(b.at("triangles").get<int>(), 0);
      EXPECT_GT(b.at("faces").get<int>(), 0);
      EXPECT_GE(b.at("placement").at("translation")[2].get<double>(), 1000 - 1e-9) << b.at("name");
    }
  EXPECT_EQ(parts, 18);
  std::map<std::string, json> features;
  for (const auto& f : report.at("features")) features[f.at("name")] = f;
  EXPECT_EQ(features.at("top").at("face"), 3);
  EXPECT_EQ(features.at("datum").at("face"), 0);
  EXPECT_EQ(features.at("picked").at("face"), 0);
  EXPECT_EQ(features.at("bolt-head").at("body"), "cell/l-bracket-assembly_1/nut-bolt-assembly_1/bolt_1");
}

TEST(MeshOcct, BadFaceSelectionsAreNamed) {
  TempDir dir;
  namedCopy(dir);
  auto run = [&](const std::string& feature) {
    const auto config = dir.write("bad.yaml", "task: inspection\nscene:\n  bodies:\n    - {name: part, mesh: ctc01-named.stp, role: workpiece}\n"
                                              "features:\n  - " + feature + "\naccessibility: {plugin: raster, params: {resolution: 8}}\n");
    return cli("run " + config.string() + " --out " + (dir.path() / "o").string() + " --quiet");
  };
  // Exit 3: a configuration error (docs/cli.md).
  auto r = run("{name: f, face: lug datun}");
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("did you mean 'lug datum'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad.yaml:6"), std::string::npos) << r.out;
  r = run("{name: f, face_at: [0, 0, 500]}");
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("a point on the face is expected"), std::string::npos) << r.out;
  r = run("{name: f, face: 3, face_at: [0, 0, 0]}");
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("not both"), std::string::npos) << r.out;
  r = run("{name: f, face: 139}");
  EXPECT_EQ(r.exit, 3) << r.out;
  EXPECT_NE(r.out.find("face ids run from 0 to 138"), std::string::npos) << r.out;
}

}  // namespace

namespace {
TEST(MeshOcct, StepExampleRunsOnCadFaces) {
  TempDir dir;
  const json r = runToReport(sourceDir() / "configs/examples/ctc01-step.yaml", dir.path());
  std::map<std::string, json> features;
  for (const auto& f : r.at("features")) features[f.at("name")] = f;
  EXPECT_EQ(features.at("top").at("face"), 3);
  EXPECT_EQ(features.at("lug-hole").at("face"), 77);
  EXPECT_EQ(r.at("scene").at("bodies")[0].at("faces"), 139);
  EXPECT_EQ(r.at("scene").at("bodies")[0].at("face_table")[77].at("surface"), "cylinder");
  // The same plan as the STL example on the same faces (its ids are mesh-assimp's segmentation).
  const json stl = runToReport(sourceDir() / "configs/examples/ctc01-straight.yaml", dir.path() / "stl");
  EXPECT_EQ(r.at("setups").size(), stl.at("setups").size());
  ASSERT_EQ(r.at("inaccessible").size(), 1u);
  ASSERT_EQ(stl.at("inaccessible").size(), 1u);
  EXPECT_EQ(r.at("inaccessible")[0].at("feature"), "lug-hole");
  EXPECT_EQ(stl.at("inaccessible")[0].at("feature"), "lug-hole");
}
}  // namespace

// The mesh suite: a loader names its extensions plainly; refuses a missing file, a folder and an
// empty file at once with an input error naming the path; turns bytes that are no mesh (random,
// or a good file cut short) into an input error or a well-formed mesh, never a crash or another
// exception; and reads a closed box the kit writes in each text format it knows (STL, OBJ, OFF,
// PLY) faithfully: its extent, closed and outward (the kit's own signed volume), each face id on
// one side, the same mesh on a second load. Formats the kit cannot write (STEP, IGES, ...) get
// the checks that need no sample file.
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "Kit.h"
#include "vantage/Error.h"
#include "vantage/MeshLoader.h"

namespace fs = std::filesystem;

namespace vantage::kit {
namespace {

// The box: 20 x 10 x 5, off the origin.
const Vec3 kLo(3, -2, 1), kHi(23, 8, 6);

/// A folder of the suite's files, removed afterwards.
class Folder {
 public:
  Folder() {
    path_ = fs::temp_directory_path() / ("vantage-conformance-mesh-" + std::to_string(::getpid()));
    fs::create_directories(path_);
  }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// The box in a text format, written here (the kit's own writers, one per format).
std::optional<std::string> boxFile(const std::string& extension) {
  const TriangleMesh m = TriangleMesh::box(kLo, kHi);
  std::ostringstream out;
  out.precision(17);
  if (extension == "stl") {
    out << "solid box\n";
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
      const Vec3 n = m.areaNormal(t).normalized();
      out << "facet normal " << n.x() << " " << n.y() << " " << n.z() << "\nouter loop\n";
      for (int c = 0; c < 3; ++c) out << "vertex " << m.vertex(t, c).x() << " " << m.vertex(t, c).y() << " " << m.vertex(t, c).z() << "\n";
      out << "endloop\nendfacet\n";
    }
    out << "endsolid box\n";
  } else if (extension == "obj") {
    for (const auto& v : m.vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& t : m.triangles) out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  } else if (extension == "off") {
    out << "OFF\n" << m.vertices.size() << " " << m.triangles.size() << " 0\n";
    for (const auto& v : m.vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& t : m.triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  } else if (extension == "ply") {
    out << "ply\nformat ascii 1.0\nelement vertex " << m.vertices.size()
        << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << m.triangles.size()
        << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& v : m.vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& t : m.triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  } else {
    return std::nullopt;
  }
  return out.str();
}

/// What every loaded mesh must be: finite vertices, indices in range, a face id per triangle,
/// no triangle of zero area, `faces` and `parts` consistent with the triangles. Empty when so.
std::string malformed(const LoadedMesh& loaded) {
  const TriangleMesh& m = loaded.mesh;
  if (m.triangles.empty()) return "no triangles (a loader throws InputError instead)";
  for (const auto& v : m.vertices)
    if (!v.allFinite()) return "a vertex is not finite";
  for (const auto& t : m.triangles)
    for (int c = 0; c < 3; ++c)
      if (t[c] < 0 || static_cast<std::size_t>(t[c]) >= m.vertices.size()) return "a triangle refers to a vertex past the list";
  if (m.faceIds.size() != m.triangles.size()) return "not one face id per triangle";
  for (std::size_t t = 0; t < m.triangleCount(); ++t)
    if (!(m.area(t) > 0)) return "triangle " + std::to_string(t) + " has no area (cleaning removes such)";
  std::size_t covered = 0;
  for (const auto& part : loaded.parts) {
    if (part.firstTriangle != covered) return "the parts' triangle ranges do not follow each other";
    covered += part.triangles;
  }
  if (!loaded.parts.empty() && covered != m.triangleCount()) return "the parts do not cover the triangles";
  if (loaded.parts.size() == 1) return "one part (a single-part file has none: parts are two or more)";
  return "";
}

class MeshConformance : public ::testing::TestWithParam<std::string> {
 protected:
  std::shared_ptr<MeshLoader> loader() { return make<MeshLoader>("mesh", GetParam()); }
  Folder folder_;
};

TEST_P(MeshConformance, NamesItsExtensionsPlainly) {
  const auto extensions = loader()->extensions();
  ASSERT_FALSE(extensions.empty()) << "a loader reads some extension";
  for (const auto& e : extensions) {
    EXPECT_FALSE(e.empty());
    EXPECT_EQ(e.find('.'), std::string::npos) << "'" << e << "': without the dot";
    for (const char c : e) EXPECT_FALSE(std::isupper(static_cast<unsigned char>(c))) << "'" << e << "': lower case";
  }
}

TEST_P(MeshConformance, RefusesWhatIsNoMeshFileNamingIt) {
  auto l = loader();
  for (const auto& e : l->extensions()) {
    const fs::path missing = folder_.path() / ("missing." + e);
    const fs::path dir = folder_.path() / ("folder." + e);
    fs::create_directories(dir);
    const fs::path empty = folder_.write("empty." + e, "");
    for (const fs::path& p : {missing, dir, empty}) {
      try {
        (void)l->load(p);
        ADD_FAILURE() << p << ": loaded";
      } catch (const Error& err) {
        EXPECT_EQ(err.kind(), ErrorKind::Input) << p << ": " << err.what();
        EXPECT_NE(std::string(err.what()).find(p.filename().string()), std::string::npos)
            << "the error does not name the file: " << err.what();
      }
    }
  }
}

TEST_P(MeshConformance, BytesThatAreNoMeshAreAnInputErrorOrAWellFormedMesh) {
  auto l = loader();
  std::mt19937 rng(20261218);
  for (const auto& e : l->extensions()) {
    std::vector<std::string> inputs;
    for (const std::size_t size : {1u, 17u, 512u, 4096u}) {
      std::string bytes(size, '\0');
      for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
      inputs.push_back(bytes);
    }
    // A good file cut short. (assimp loops on a PLY file cut in its data; mesh-assimp's reader
    // child is stopped after 10 s, which is most of this suite's time on it.)
    if (const auto good = boxFile(e)) inputs.push_back(good->substr(0, good->size() / 2));
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const fs::path p = folder_.write("bad" + std::to_string(i) + "." + e, inputs[i]);
      try {
        const LoadedMesh m = l->load(p);
        EXPECT_EQ(malformed(m), "") << p << ": loaded, but malformed";
      } catch (const Error& err) {
        EXPECT_EQ(err.kind(), ErrorKind::Input) << p << ": " << err.what();
      } catch (const std::exception& other) {
        ADD_FAILURE() << p << ": threw " << other.what() << ", not a vantage::Error";
      }
    }
  }
}

TEST_P(MeshConformance, ReadsAClosedBoxFaithfully) {
  auto l = loader();
  int checked = 0;
  for (const auto& e : l->extensions()) {
    const auto text = boxFile(e);
    if (!text) continue;
    ++checked;
    const fs::path p = folder_.write("box." + e, *text);
    const LoadedMesh loaded = l->load(p);
    ASSERT_EQ(malformed(loaded), "") << p;
    const TriangleMesh& m = loaded.mesh;
    const Box3 b = m.bounds();
    EXPECT_LT((b.min() - kLo).norm(), 1e-6) << p << ": extent from " << b.min().transpose();
    EXPECT_LT((b.max() - kHi).norm(), 1e-6) << p << ": extent to " << b.max().transpose();
    EXPECT_TRUE(loaded.diagnostics.closed()) << p << ": " << loaded.diagnostics.openEdges << " open, "
                                             << loaded.diagnostics.nonManifoldEdges << " non-manifold edges";
    EXPECT_EQ(loaded.diagnostics.inconsistentEdges, 0u) << p;
    // The kit's own signed volume: positive when the triangles face outward.
    double volume = 0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) volume += m.vertex(t, 0).dot(m.vertex(t, 1).cross(m.vertex(t, 2))) / 6;
    const double expected = (kHi - kLo).prod();
    EXPECT_NEAR(volume, expected, 1e-6 * expected) << p << ": the triangles do not enclose the box facing outward";
    // Each face id lies on one side of the box (a face id is one surface patch).
    std::map<int, std::set<int>> sides;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
      const Vec3 n = m.areaNormal(t).normalized();
      int axis = 0;
      n.cwiseAbs().maxCoeff(&axis);
      sides[m.faceIds[t]].insert(2 * axis + (n[axis] > 0 ? 1 : 0));
    }
    for (const auto& [id, s] : sides) EXPECT_EQ(s.size(), 1u) << p << ": face id " << id << " spans " << s.size() << " sides";
    EXPECT_TRUE(loaded.parts.empty()) << p << ": one body, no assembly";
    // Deterministic: the same file loads to the same mesh.
    const LoadedMesh again = l->load(p);
    EXPECT_EQ(again.mesh.vertices, m.vertices) << p;
    EXPECT_EQ(again.mesh.triangles, m.triangles) << p;
    EXPECT_EQ(again.mesh.faceIds, m.faceIds) << p;
  }
  if (checked == 0) GTEST_SKIP() << "the kit writes no sample of the loader's extensions (it writes stl, obj, off, ply)";
}

INSTANTIATE_TEST_SUITE_P(Plugin, MeshConformance, ::testing::ValuesIn(subjects("mesh")), testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(MeshConformance);

}  // namespace
}  // namespace vantage::kit

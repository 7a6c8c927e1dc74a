// `mesh-assimp`: STL (ASCII and binary), OBJ, PLY, OFF and the other formats assimp reads,
// cleaned for accessibility analysis: vertices welded within a tolerance, degenerate and
// duplicate triangles removed, open and non-manifold edges counted, and, since these formats
// carry no CAD faces, faces segmented into planar / smoothly connected regions.
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <queue>
#include <set>

#include <assimp/DefaultIOSystem.h>
#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/LogStream.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "vantage/Error.h"
#include "vantage/Memory.h"
#include "vantage/MeshLoader.h"
#include "vantage/Parallel.h"
#include "vantage/PluginLibrary.h"

namespace fs = std::filesystem;

namespace vantage::plugins {
namespace {

// Triangle adjacency across manifold edges (edges with exactly two triangles), and unit normals:
// every edge's (vertex pair, slot) sorted once, so that a mesh of a million triangles is
// adjacent in a fraction of a second (a hash map of vectors took seconds).
class Adjacency {
 public:
  explicit Adjacency(const TriangleMesh& mesh)
      : normal(hugeVector<Vec3>(mesh.triangles.size())), across_(hugeVector<long>(3 * mesh.triangles.size(), -1)) {
    const std::size_t n = mesh.triangles.size();
    std::vector<std::pair<std::uint64_t, std::size_t>> edges;  // (vertex pair, 3 t + k)
    reserveHuge(edges, 3 * n);
    for (std::size_t t = 0; t < n; ++t) {
      normal[t] = mesh.areaNormal(t).normalized();
      for (int k = 0; k < 3; ++k) {
        auto a = static_cast<std::uint32_t>(mesh.triangles[t][k]), b = static_cast<std::uint32_t>(mesh.triangles[t][(k + 1) % 3]);
        if (a > b) std::swap(a, b);
        edges.emplace_back((static_cast<std::uint64_t>(a) << 32) | b, 3 * t + static_cast<std::size_t>(k));
      }
    }
    // (Only the vertex pair orders: a run of two is an edge's two uses either way round. On two
    // cores.)
    keyedRuns(edges.begin(), edges.end(), [&](auto first, auto last, int) {
      if (last - first != 2) return;
      across_[first->second] = static_cast<long>((first + 1)->second / 3);
      across_[(first + 1)->second] = static_cast<long>(first->second / 3);
    });
  }
  /// The triangle across edge k of t, or -1 for an open or non-manifold edge.
  long neighbour(std::size_t t, int k) const { return across_[3 * t + static_cast<std::size_t>(k)]; }

  std::vector<Vec3> normal;

 private:
  std::vector<long> across_;  ///< per edge slot 3 t + k
};

class AssimpLoader final : public MeshLoader {
 public:
  explicit AssimpLoader(const ParamValues& p)
      : weldRelative_(p.getDouble("weld_tolerance")),
        segmentation_(p.getString("segmentation")),
        angleDeg_(p.getDouble("region_angle_deg")) {}

  std::vector<std::string> extensions() const override { return {"stl", "obj", "ply", "off"}; }

  LoadedMesh load(const fs::path& file) const override {
    checkMeshFile(file, "a mesh file");

    // assimp 5.2's readers crash on some malformed files (found by tests/fuzz: an assertion that
    // aborts in its triangulation of OFF faces, a wild read in the PLY reader on a truncated
    // binary file, leaks in the STL reader) and loop on others: it reads in a child process.
    // Our own cleaning runs here, where the sanitizers and the fuzzers see it.
    LoadedMesh out;
    const TriangleMesh raw = loadIsolated(file, "assimp", [&] { return LoadedMesh{read(file), {}, {}, {}}; }).mesh;
    out.diagnostics.inputTriangles = raw.triangles.size();
    out.diagnostics.inputVertices = raw.vertices.size();
    if (raw.triangles.empty()) throw InputError(file.string(), "the file contains no triangles");
    clean(raw, out, file);
    return out;
  }

 private:
  /// assimp opens only the mesh file itself: an OBJ's `mtllib /etc/shadow` (or any file a mesh
  /// names) is never read, so no other file's content can reach a message. Materials are not used.
  class OnlyTheMesh final : public Assimp::DefaultIOSystem {
   public:
    explicit OnlyTheMesh(fs::path file) : file_(fs::weakly_canonical(file)) {}
    bool Exists(const char* path) const override { return allowed(path) && DefaultIOSystem::Exists(path); }
    Assimp::IOStream* Open(const char* path, const char* mode) override {
      return allowed(path) ? DefaultIOSystem::Open(path, mode) : nullptr;
    }

   private:
    bool allowed(const char* path) const {
      std::error_code ec;
      return path && fs::weakly_canonical(fs::path(path), ec) == file_ && !ec;
    }
    fs::path file_;
  };

  /// Reads the file with assimp into a raw mesh (throws InputError).
  TriangleMesh read(const fs::path& file) const {
    Assimp::Importer importer;
    importer.SetIOHandler(new OnlyTheMesh(file));  // the importer owns it
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // Some defects assimp reports only in its log and then repairs silently (an OFF face index
    // past the vertex list becomes the last vertex): its errors are read, and an index out of
    // range is refused. (This runs in the reader's own process, see load.)
    struct ErrorLog : Assimp::LogStream {
      std::vector<std::string> lines;
      void write(const char* message) override { lines.emplace_back(message); }
    } log;
    const bool ownLogger = Assimp::DefaultLogger::isNullLogger();
    if (ownLogger) Assimp::DefaultLogger::create("", Assimp::Logger::NORMAL, 0);  // no default streams
    Assimp::DefaultLogger::get()->attachStream(&log, Assimp::Logger::Err);
    const aiScene* scene = importer.ReadFile(file.string(), aiProcess_Triangulate | aiProcess_DropNormals |
                                                                aiProcess_SortByPType);
    Assimp::DefaultLogger::get()->detachStream(&log, Assimp::Logger::Err);
    if (ownLogger) Assimp::DefaultLogger::kill();
    for (std::string line : log.lines)
      if (line.find("out of range") != std::string::npos) {
        while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
        const auto colon = line.find(": ");  // "Error, T0: OFF: Vertex index is out of range"
        throw InputError(file.string(), "a face refers to a vertex past the vertex list (assimp: " +
                                            (colon == std::string::npos ? line : line.substr(colon + 2)) + ")");
      }
    if (!scene || !scene->mRootNode)
      throw InputError(file.string(), std::string("cannot read the mesh: ") + importer.GetErrorString());
    TriangleMesh raw;
    std::size_t vertices = 0, faces = 0;  // (a mesh several nodes place counts once: a hint)
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
      vertices += scene->mMeshes[i]->mNumVertices;
      faces += scene->mMeshes[i]->mNumFaces;
    }
    reserveHuge(raw.vertices, vertices);
    reserveHuge(raw.triangles, faces);
    reserveHuge(raw.faceIds, faces);
    collect(scene, scene->mRootNode, aiMatrix4x4(), raw, file);
    return raw;
  }

  void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& raw,
               const fs::path& file) const {
    const aiMatrix4x4 transform = parent * node->mTransformation;
    for (unsigned i = 0; i < node->mNumMeshes; ++i) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
      const int offset = static_cast<int>(raw.vertices.size());
      const bool identity = transform == aiMatrix4x4();  // (exactly: no rounding for a plain file)
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = identity ? mesh->mVertices[v] : transform * mesh->mVertices[v];
        Vec3 q(p.x, p.y, p.z);
        if (!q.allFinite())
          throw InputError(file.string(), "vertex " + std::to_string(v) + " of mesh " + std::to_string(i) +
                                              " has a NaN or infinite coordinate");
        raw.vertices.push_back(q);
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;
        for (unsigned k = 0; k < 3; ++k)
          if (face.mIndices[k] >= mesh->mNumVertices)
            throw InputError(file.string(), "face " + std::to_string(f) + " of mesh " + std::to_string(i) + " refers to vertex " +
                                                std::to_string(face.mIndices[k]) + " of " + std::to_string(mesh->mNumVertices));
        raw.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]), offset + static_cast<int>(face.mIndices[1]),
                                   offset + static_cast<int>(face.mIndices[2]));
        raw.faceIds.push_back(static_cast<int>(node->mMeshes[i]));
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) collect(scene, node->mChildren[c], transform, raw, file);
  }

  void clean(const TriangleMesh& raw, LoadedMesh& out, const fs::path& file) const {
    auto& diag = out.diagnostics;
    std::vector<std::size_t> kept;
    out.mesh = cleanMesh(raw, weldRelative_ * raw.bounds().diagonal().norm(), diag, file.string(), &kept);
    std::vector<int> group(kept.size());
    for (std::size_t t = 0; t < kept.size(); ++t) group[t] = raw.faceIds[kept[t]];
    segment(out.mesh, group);
    diag.faces = out.mesh.faceCount();
    diag.faceIdSource = segmentation_ == "none" ? "file-groups" : "segmented-" + segmentation_;
  }

  // Region growing over manifold edges. "dihedral": neighbours whose normals differ by at most
  // the angle join (smooth patches: a cylinder stays one face). "planar": a triangle joins when
  // its normal is within the angle of the region's first triangle. "none": the file's groups.
  void segment(TriangleMesh& mesh, const std::vector<int>& group) const {
    const std::size_t n = mesh.triangles.size();
    mesh.faceIds.assign(n, -1);
    if (segmentation_ == "cad") return segmentCad(mesh, group);
    if (segmentation_ == "none") {
      std::map<int, int> ids;
      for (std::size_t t = 0; t < n; ++t) {
        auto it = ids.emplace(group[t], static_cast<int>(ids.size())).first;
        mesh.faceIds[t] = it->second;
      }
      return;
    }
    const Adjacency adj(mesh);
    const auto& normal = adj.normal;
    const double cosLimit = std::cos(angleDeg_ * M_PI / 180.0);
    const bool planar = segmentation_ == "planar";
    int next = 0;
    for (std::size_t seed = 0; seed < n; ++seed) {
      if (mesh.faceIds[seed] >= 0) continue;
      const int id = next++;
      std::queue<std::size_t> queue;
      queue.push(seed);
      mesh.faceIds[seed] = id;
      while (!queue.empty()) {
        const std::size_t t = queue.front();
        queue.pop();
        for (int k = 0; k < 3; ++k) {
          const long across = adj.neighbour(t, k);
          if (across < 0) continue;
          const auto u = static_cast<std::size_t>(across);
          if (mesh.faceIds[u] >= 0 || group[u] != group[t]) continue;
          const Vec3& reference = planar ? normal[seed] : normal[t];
          if (reference.dot(normal[u]) < cosLimit) continue;
          mesh.faceIds[u] = id;
          queue.push(u);
        }
      }
    }
  }

  // CAD-style faces: flat faces exactly (normals within 0.5 degree of the face's first
  // triangle), and curved faces as chains of narrow flat facets joined across edges that bend by
  // at most the angle. A facet is a flat region of at most four triangles whose shape is a
  // sliver (isoperimetric ratio below 0.3), as tessellators cut cylinders and fillets; a wide
  // flat face never joins a curved one, so fillets stay apart from the faces they blend.
  void segmentCad(TriangleMesh& mesh, const std::vector<int>& group) const {
    const std::size_t n = mesh.triangles.size();
    const Adjacency adj(mesh);
    const auto& normal = adj.normal;
    auto neighbour = [&](std::size_t t, int k) { return adj.neighbour(t, k); };
    // Flat regions.
    std::vector<int> flat(n, -1);
    std::vector<std::vector<std::size_t>> members;
    const double flatCos = std::cos(0.5 * M_PI / 180.0);
    for (std::size_t seed = 0; seed < n; ++seed) {
      if (flat[seed] >= 0) continue;
      const int id = static_cast<int>(members.size());
      members.emplace_back();
      std::queue<std::size_t> queue;
      queue.push(seed);
      flat[seed] = id;
      while (!queue.empty()) {
        const std::size_t t = queue.front();
        queue.pop();
        members[static_cast<std::size_t>(id)].push_back(t);
        for (int k = 0; k < 3; ++k) {
          const long u = neighbour(t, k);
          if (u < 0 || flat[static_cast<std::size_t>(u)] >= 0 || group[static_cast<std::size_t>(u)] != group[t]) continue;
          if (normal[seed].dot(normal[static_cast<std::size_t>(u)]) < flatCos) continue;
          flat[static_cast<std::size_t>(u)] = id;
          queue.push(static_cast<std::size_t>(u));
        }
      }
    }
    // Which flat regions are facets of a curved surface: a sliver of at most four triangles, or a
    // region bent by at most the angle against a neighbouring region of comparable area (a large
    // flat face next to a small fillet facet is not).
    const double bendCos = std::cos(angleDeg_ * M_PI / 180.0);
    std::vector<double> regionArea(members.size(), 0.0);
    for (std::size_t t = 0; t < n; ++t) regionArea[static_cast<std::size_t>(flat[t])] += mesh.area(t);
    std::vector<bool> facet(members.size(), false);
    for (std::size_t r = 0; r < members.size(); ++r) {
      double perimeter = 0;
      for (std::size_t t : members[r])
        for (int k = 0; k < 3; ++k) {
          const long u = neighbour(t, k);
          if (u >= 0 && flat[static_cast<std::size_t>(u)] == static_cast<int>(r)) continue;
          perimeter += (mesh.vertex(t, (k + 1) % 3) - mesh.vertex(t, k)).norm();
          if (u < 0 || group[static_cast<std::size_t>(u)] != group[t]) continue;
          const double d = normal[t].dot(normal[static_cast<std::size_t>(u)]);
          const double ratio = regionArea[r] / regionArea[static_cast<std::size_t>(flat[static_cast<std::size_t>(u)])];
          if (d >= bendCos && ratio <= 4.0 && ratio >= 0.25) facet[r] = true;
        }
      if (members[r].size() <= 4 && perimeter > 0 && 4 * M_PI * regionArea[r] / (perimeter * perimeter) < 0.3) facet[r] = true;
    }
    // Join facets into curved faces.
    std::vector<int> merged(members.size(), -1);
    int next = 0;
    mesh.faceIds.assign(n, -1);
    for (std::size_t t0 = 0; t0 < n; ++t0) {
      const auto r0 = static_cast<std::size_t>(flat[t0]);
      if (merged[r0] >= 0) continue;
      const int id = next++;
      std::queue<std::size_t> queue;
      queue.push(r0);
      merged[r0] = id;
      while (!queue.empty()) {
        const std::size_t r = queue.front();
        queue.pop();
        for (std::size_t t : members[r]) {
          mesh.faceIds[t] = id;
          if (!facet[r]) continue;
          for (int k = 0; k < 3; ++k) {
            const long u = neighbour(t, k);
            if (u < 0 || group[static_cast<std::size_t>(u)] != group[t]) continue;
            const auto ru = static_cast<std::size_t>(flat[static_cast<std::size_t>(u)]);
            if (merged[ru] >= 0 || !facet[ru]) continue;
            if (normal[t].dot(normal[static_cast<std::size_t>(u)]) < bendCos) continue;
            merged[ru] = id;
            queue.push(ru);
          }
        }
      }
    }
  }

  double weldRelative_;
  std::string segmentation_;
  double angleDeg_;
};

}  // namespace

VANTAGE_PLUGINS("mesh-assimp",
    factoryOf<MeshLoader>(
        "mesh-assimp", "1.0.0",
        "Meshes through assimp (STL ASCII/binary, OBJ, PLY, OFF, ...): welding, degenerate and "
        "duplicate removal, open/non-manifold edge report, face segmentation.",
        {ParamSpec::real("weld_tolerance", 1e-6, 0, 1e-2,
                         "vertices closer than this times the bounding-box diagonal are merged"),
         ParamSpec::choice("segmentation", "cad", {"cad", "dihedral", "planar", "none"},
                           "how triangles are grouped into faces: cad = flat faces plus curved faces "
                           "made of sliver facets (like a CAD tessellation's B-rep faces); dihedral = "
                           "smoothly connected patches; planar = flat faces only; none = the file's own groups"),
         ParamSpec::real("region_angle_deg", 25.0, 0.0, 90.0,
                         "largest normal change across an edge inside one curved face (cad, dihedral), "
                         "or from the face's first triangle (planar)",
                         "deg")},
        [](const ParamValues& p) { return new AssimpLoader(p); }))

}  // namespace vantage::plugins

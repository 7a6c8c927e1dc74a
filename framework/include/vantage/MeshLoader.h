#pragma once
// Mesh loaders: read a file into a cleaned triangle mesh with face ids, and, where the file says,
// what each face is (its name, colour, surface type) and which parts of an assembly the
// triangles belong to.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vantage/Mesh.h"
#include "vantage/Plugin.h"

namespace vantage {

/// One part instance of an assembly: the triangles [firstTriangle, firstTriangle + triangles) of
/// the loaded mesh, already placed, with the placement that put them there.
struct MeshPart {
  std::string name;  ///< the instance path in the product structure ("bracket_1/bolt_2")
  std::string product;  ///< the product (part) it instantiates
  Isometry3 placement = Isometry3::Identity();
  std::size_t firstTriangle = 0, triangles = 0;
  std::vector<FaceInfo> faces;  ///< by face id of this part
};

struct LoadedMesh {
  TriangleMesh mesh;
  MeshDiagnostics diagnostics;
  std::vector<FaceInfo> faces;  ///< per face id, when the file has faces (single-part files)
  std::vector<MeshPart> parts;  ///< empty, or two or more: the scene makes each a body of its own
};

class MeshLoader : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.MeshLoader/2";
  static constexpr const char* kKind = "mesh";  ///< what configs and manifests call the kind
  ~MeshLoader() override;
  /// Lower-case file extensions without the dot.
  virtual std::vector<std::string> extensions() const = 0;
  /// Throws InputError naming the file and the problem.
  virtual LoadedMesh load(const std::filesystem::path& file) const = 0;
};

/// Welds vertices closer than `weldTolerance` (absolute), removes zero-area and duplicate
/// triangles, drops unused vertices, and fills the diagnostics (edges, volume, warnings).
/// `raw.faceIds` are kept for the triangles that stay; `kept`, when given, receives the index in
/// `raw` of each triangle of the result. Throws InputError (naming `file`) when nothing is left.
TriangleMesh cleanMesh(const TriangleMesh& raw, double weldTolerance, MeshDiagnostics& diagnostics,
                       const std::string& file, std::vector<std::size_t>* kept = nullptr);

/// Appends a warning for each defect the diagnostics count (open, non-manifold, inconsistent
/// edges; degenerate and duplicate triangles removed). cleanMesh does it for the mesh it cleans.
void addDefectWarnings(MeshDiagnostics& diagnostics);

/// The checks every loader makes before reading: the file exists, is a regular file (a folder,
/// a FIFO, a device or a socket is refused at once: a reader would block on it or read without
/// end) and is not empty. `expected` says what it should be ("a mesh file"). Throws InputError
/// naming the file.
void checkMeshFile(const std::filesystem::path& file, const std::string& expected);

/// Runs `read` in a child process, so that a reader library that crashes or loops on a malformed
/// file cannot take the job down: the result comes back in a memory file (memfd) the parent maps,
/// the status or the reader's error through a pipe; a child that dies or
/// runs past 10 s plus 2 s a megabyte of `file` becomes an InputError naming the file, the
/// reader (`readerName`) and what happened. An InputError thrown by `read` is passed on.
LoadedMesh loadIsolated(const std::filesystem::path& file, const std::string& readerName,
                        const std::function<LoadedMesh()>& read);
/// The same; `slowBecause`, when not empty, names the loader's own setting that can make the
/// reader slow (a very fine tessellation), so that a reader past its time is blamed on it and not
/// only on the file. The parent stops the child and throws InterruptedError within a second of
/// Ctrl-C or SIGTERM (Termination::interrupted()).
LoadedMesh loadIsolated(const std::filesystem::path& file, const std::string& readerName,
                        const std::function<LoadedMesh()>& read, const std::string& slowBecause);

}  // namespace vantage

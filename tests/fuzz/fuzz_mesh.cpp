// libFuzzer target: a mesh loader (VANTAGE_FUZZ_LOADER, mesh-assimp or mesh-occt) on one file
// format, chosen at build time by VANTAGE_FUZZ_EXTENSION (stl, obj, ply, off; step, igs). The bytes are written to a file of that
// extension and loaded; a loaded mesh must be one the rest of the pipeline can use: finite
// coordinates, indices in range, a face id for every triangle.
#include <cmath>

#include "FuzzSupport.h"
#include "vantage/Error.h"
#include "vantage/MeshLoader.h"

using namespace vantage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static auto loader = fuzz::host().create<MeshLoader>("mesh", VANTAGE_FUZZ_LOADER,
                                                       ParamValues::defaults(fuzz::host().factory("mesh", VANTAGE_FUZZ_LOADER).parameters));
  static const auto file = fuzz::scratch() / ("input." VANTAGE_FUZZ_EXTENSION);
  fuzz::writeBytes(file, data, size);
  try {
    const LoadedMesh loaded = loader->load(file);
    const TriangleMesh& m = loaded.mesh;
    if (m.triangles.empty()) fuzz::fail("a loaded mesh has no triangles");
    for (const auto& v : m.vertices)
      if (!v.allFinite()) fuzz::fail("a loaded vertex is not finite");
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k)
        if (t[k] < 0 || static_cast<std::size_t>(t[k]) >= m.vertices.size()) fuzz::fail("a triangle index is out of range");
    if (m.faceIds.size() != m.triangles.size()) fuzz::fail("not every triangle has a face id");
    for (int f : m.faceIds)
      if (f < 0) fuzz::fail("a face id is negative");
  } catch (const Error&) {
    // A clear error: the expected outcome for bad bytes.
  }
  return 0;
}

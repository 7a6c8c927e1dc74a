// Shared by the mesh loaders: cleaning a raw triangle soup, and running a reader library in a
// child process.
#include "vantage/MeshLoader.h"

#include <poll.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <sstream>
#include <string_view>
#include <type_traits>

#include <boost/sort/spreadsort/integer_sort.hpp>

#include "vantage/Error.h"
#include "vantage/Memory.h"
#include "vantage/Parallel.h"
#include "vantage/Termination.h"

namespace fs = std::filesystem;

namespace vantage {
namespace {

struct CellKey {
  std::int64_t x, y, z;
  auto operator<=>(const CellKey&) const = default;
};

/// A file descriptor closed when it goes.
struct OwnedFd {
  explicit OwnedFd(int f) : fd(f) {}
  OwnedFd(const OwnedFd&) = delete;
  OwnedFd& operator=(const OwnedFd&) = delete;
  ~OwnedFd() {
    if (fd >= 0) ::close(fd);
  }
  int fd;
};

void compactVertices(TriangleMesh& mesh) {
  std::vector<int> used = hugeVector<int>(mesh.vertices.size(), -1);
  std::vector<Vec3> vertices;
  reserveHuge(vertices, mesh.vertices.size());
  for (auto& tri : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      auto& u = used[static_cast<std::size_t>(tri[k])];
      if (u < 0) {
        u = static_cast<int>(vertices.size());
        vertices.push_back(mesh.vertices[static_cast<std::size_t>(tri[k])]);
      }
      tri[k] = u;
    }
  mesh.vertices = std::move(vertices);
}

// A flat byte encoding of a LoadedMesh, for the hand-over from the reading child. A Writer
// without a buffer only counts (the first pass, which sizes the buffer); with one it writes.
class Writer {
 public:
  Writer() = default;
  Writer(char* out, std::size_t capacity) : out_(out), capacity_(capacity) {}
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    append(&value, sizeof(T));
  }
  template <class T>
  void putVector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    append(v.data(), v.size() * sizeof(T));
  }
  void putString(const std::string& s) {
    put<std::uint64_t>(s.size());
    append(s.data(), s.size());
  }
  std::size_t size() const { return size_; }

 private:
  void append(const void* data, std::size_t n) {
    if (out_ && n) {
      if (capacity_ - size_ < n) throw std::logic_error("mesh encoding: the sizing pass and the writing pass differ");
      std::memcpy(out_ + size_, data, n);
    }
    size_ += n;
  }
  char* out_ = nullptr;
  std::size_t capacity_ = 0, size_ = 0;
};

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& file) : bytes_(bytes), file_(file) {}
  template <class T>
  T get() {
    T value;
    take(&value, sizeof(T));
    return value;
  }
  template <class T>
  std::vector<T> getVector() {
    const auto n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / std::max<std::size_t>(sizeof(T), 1)) short_();
    std::vector<T> v;
    reserveHuge(v, static_cast<std::size_t>(n));
    v.resize(static_cast<std::size_t>(n));
    take(v.data(), v.size() * sizeof(T));
    return v;
  }
  /// n values of T in place (unaligned), checked to be there.
  template <class T>
  const char* getArray(std::uint64_t n) {
    if (n > (bytes_.size() - at_) / sizeof(T)) short_();
    const char* at = bytes_.data() + at_;
    at_ += static_cast<std::size_t>(n) * sizeof(T);
    return at;
  }
  std::string getString() {
    const auto n = get<std::uint64_t>();
    if (n > bytes_.size() - at_) short_();
    std::string s(static_cast<std::size_t>(n), '\0');
    take(s.data(), s.size());
    return s;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  void take(void* out, std::size_t n) {
    if (n == 0) return;
    if (bytes_.size() - at_ < n) short_();
    std::memcpy(out, bytes_.data() + at_, n);
    at_ += n;
  }
  [[noreturn]] void short_() const { throw InputError(file_, "cannot read the mesh: the reader's output was cut short"); }
  std::string_view bytes_;
  std::size_t at_ = 0;
  std::string file_;
};

void putFaces(Writer& w, const std::vector<FaceInfo>& faces) {
  w.put<std::uint64_t>(faces.size());
  for (const auto& f : faces) {
    w.put(f.id);
    w.putString(f.name);
    w.put<std::uint8_t>(f.colour.has_value());
    if (f.colour) w.put(*f.colour);
    w.putString(f.surface);
    w.put(f.area);
    w.putString(f.entity);
  }
}

std::vector<FaceInfo> getFaces(Reader& r) {
  std::vector<FaceInfo> faces(static_cast<std::size_t>(std::min<std::uint64_t>(r.get<std::uint64_t>(), 1u << 26)));
  for (auto& f : faces) {
    f.id = r.get<int>();
    f.name = r.getString();
    if (r.get<std::uint8_t>()) f.colour = r.get<std::array<double, 3>>();
    f.surface = r.getString();
    f.area = r.get<double>();
    f.entity = r.getString();
  }
  return faces;
}

void encode(const LoadedMesh& m, Writer& w) {
  // What a reader gives is often plainer than its types: coordinates that are floats (assimp's
  // are), triangles that take the vertices three by three (an STL's), one face id for all.
  // Each such part goes as a flag and the plain form: a million-triangle STL sends 42 MB, not 102.
  const auto& vs = m.mesh.vertices;
  const bool floats = std::all_of(vs.begin(), vs.end(), [](const Vec3& p) {
    return static_cast<double>(static_cast<float>(p.x())) == p.x() && static_cast<double>(static_cast<float>(p.y())) == p.y() &&
           static_cast<double>(static_cast<float>(p.z())) == p.z();
  });
  w.put<std::uint8_t>(floats);
  if (floats) {
    w.put<std::uint64_t>(vs.size());
    for (const Vec3& p : vs) w.put(std::array<float, 3>{static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
  } else {
    w.putVector(vs);
  }
  const auto& t = m.mesh.triangles;
  bool threeByThree = true;
  for (std::size_t i = 0; i < t.size() && threeByThree; ++i)
    threeByThree = t[i] == Vec3i(static_cast<int>(3 * i), static_cast<int>(3 * i + 1), static_cast<int>(3 * i + 2));
  w.put<std::uint8_t>(threeByThree);
  if (threeByThree) w.put<std::uint64_t>(t.size());
  else w.putVector(t);
  const auto& ids = m.mesh.faceIds;
  const bool oneId = !ids.empty() && std::all_of(ids.begin(), ids.end(), [&](int id) { return id == ids.front(); });
  w.put<std::uint8_t>(oneId);
  if (oneId) {
    w.put<std::uint64_t>(ids.size());
    w.put(ids.front());
  } else {
    w.putVector(ids);
  }
  const auto& d = m.diagnostics;
  for (std::size_t v : {d.inputTriangles, d.inputVertices, d.weldedVertices, d.degenerateRemoved, d.duplicateRemoved,
                        d.openEdges, d.nonManifoldEdges, d.inconsistentEdges})
    w.put<std::uint64_t>(v);
  w.put(d.faces);
  w.putString(d.faceIdSource);
  w.put(d.signedVolume);
  w.put<std::uint64_t>(d.warnings.size());
  for (const auto& s : d.warnings) w.putString(s);
  putFaces(w, m.faces);
  w.put<std::uint64_t>(m.parts.size());
  for (const auto& p : m.parts) {
    w.putString(p.name);
    w.putString(p.product);
    std::array<double, 16> matrix{};
    Eigen::Map<Eigen::Matrix4d>(matrix.data()) = p.placement.matrix();
    w.put(matrix);
    w.put<std::uint64_t>(p.firstTriangle);
    w.put<std::uint64_t>(p.triangles);
    putFaces(w, p.faces);
  }
}

LoadedMesh decode(std::string_view bytes, const std::string& file) {
  Reader r(bytes, file);
  LoadedMesh m;
  if (r.get<std::uint8_t>()) {
    const auto n = r.get<std::uint64_t>();
    const char* f = r.getArray<std::array<float, 3>>(n);
    reserveHuge(m.mesh.vertices, static_cast<std::size_t>(n));
    m.mesh.vertices.resize(static_cast<std::size_t>(n));
    for (auto& v : m.mesh.vertices) {
      std::array<float, 3> p;
      std::memcpy(p.data(), f, sizeof p);
      f += sizeof p;
      v = Vec3(p[0], p[1], p[2]);
    }
  } else {
    m.mesh.vertices = r.getVector<Vec3>();
  }
  // (Counts sent in place of arrays are bounded by the vertices they use: no huge allocation
  // from a cut or corrupt stream.)
  if (r.get<std::uint8_t>()) {
    const auto n = r.get<std::uint64_t>();
    if (n > m.mesh.vertices.size() / 3) throw InputError(file, "cannot read the mesh: the reader's output is inconsistent");
    reserveHuge(m.mesh.triangles, static_cast<std::size_t>(n));
    m.mesh.triangles.resize(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < m.mesh.triangles.size(); ++i)
      m.mesh.triangles[i] = Vec3i(static_cast<int>(3 * i), static_cast<int>(3 * i + 1), static_cast<int>(3 * i + 2));
  } else {
    m.mesh.triangles = r.getVector<Vec3i>();
  }
  if (r.get<std::uint8_t>()) {
    const auto n = r.get<std::uint64_t>();
    const int id = r.get<int>();
    if (n != m.mesh.triangles.size()) throw InputError(file, "cannot read the mesh: the reader's output is inconsistent");
    m.mesh.faceIds = hugeVector<int>(static_cast<std::size_t>(n), id);
  } else {
    m.mesh.faceIds = r.getVector<int>();
  }
  auto& d = m.diagnostics;
  for (std::size_t* v : {&d.inputTriangles, &d.inputVertices, &d.weldedVertices, &d.degenerateRemoved, &d.duplicateRemoved,
                         &d.openEdges, &d.nonManifoldEdges, &d.inconsistentEdges})
    *v = static_cast<std::size_t>(r.get<std::uint64_t>());
  d.faces = r.get<int>();
  d.faceIdSource = r.getString();
  d.signedVolume = r.get<double>();
  d.warnings.resize(static_cast<std::size_t>(std::min<std::uint64_t>(r.get<std::uint64_t>(), 1u << 20)));
  for (auto& s : d.warnings) s = r.getString();
  m.faces = getFaces(r);
  m.parts.resize(static_cast<std::size_t>(std::min<std::uint64_t>(r.get<std::uint64_t>(), 1u << 20)));
  for (auto& p : m.parts) {
    p.name = r.getString();
    p.product = r.getString();
    const auto matrix = r.get<std::array<double, 16>>();
    p.placement.matrix() = Eigen::Map<const Eigen::Matrix4d>(matrix.data());
    p.firstTriangle = static_cast<std::size_t>(r.get<std::uint64_t>());
    p.triangles = static_cast<std::size_t>(r.get<std::uint64_t>());
    p.faces = getFaces(r);
  }
  if (!r.done() || m.mesh.faceIds.size() != m.mesh.triangles.size())
    throw InputError(file, "cannot read the mesh: the reader's output is inconsistent");
  return m;
}

}  // namespace

TriangleMesh cleanMesh(const TriangleMesh& raw, double weldTolerance, MeshDiagnostics& diag, const std::string& file,
                       std::vector<std::size_t>* kept) {
  const Box3 box = raw.bounds();
  const double diagLen = box.diagonal().norm();
  if (!(diagLen > 0)) throw InputError(file, "all vertices coincide; the mesh has no extent");
  const double tol = weldTolerance;

  // Weld: vertices at one position are one (an STL repeats each about six times: they are
  // found by sorting, not by the grid); then, over the positions in the order of their first
  // use, the first vertex of each cluster within the tolerance wins (deterministic).
  const std::size_t nv = raw.vertices.size();
  for (std::size_t i = 0; i < nv; ++i)
    if (!raw.vertices[i].allFinite())
      throw InputError(file, "vertex " + std::to_string(i) + " has a NaN or infinite coordinate");
  std::vector<std::size_t> first = hugeVector<std::size_t>(nv);
  std::size_t positions = 0;
  {
    // By a hash of the coordinates' bits (integers sort fast), then, within a run of one hash,
    // by the coordinates themselves (a collision is not a match).
    auto bits = [](double v) {
      std::uint64_t u = 0;
      const double z = v == 0 ? 0.0 : v;  // -0 and +0 are one position
      std::memcpy(&u, &z, sizeof u);
      return u;
    };
    // (hash's high half << 32 | index): one integer sort (Boost's spreadsort) puts equal
    // hashes together in input order; vertex counts past 2^32 sort (hash, index) pairs.
    std::vector<std::uint64_t> order = hugeVector<std::uint64_t>(nv);
    const bool packed = nv < (std::size_t{1} << 32);
    std::vector<std::pair<std::uint64_t, std::size_t>> wide(packed ? 0 : nv);
    for (std::size_t i = 0; i < nv; ++i) {
      const Vec3& p = raw.vertices[i];
      std::uint64_t h = bits(p.x()) * 0x9E3779B97F4A7C15ULL;
      h = (h ^ (h >> 31) ^ bits(p.y())) * 0xC2B2AE3D27D4EB4FULL;
      h = (h ^ (h >> 29) ^ bits(p.z())) * 0x165667B19E3779F9ULL;
      h ^= h >> 32;
      if (packed) order[i] = (h & 0xFFFFFFFF00000000ULL) | i;
      else wide[i] = {h, i};
    }
    // Within a run of one hash (in input order), each vertex's first equal one among the run's
    // positions so far (one, but for a collision). On two cores, split by a bit of the hash.
    std::size_t found[2] = {0, 0};
    std::vector<std::size_t> distinct[2];
    auto deduplicate = [&](auto& keys, auto hashOf, auto vertexOf, auto sort) {
      sortedRuns(
          keys.begin(), keys.end(), [&](const auto& k) { return static_cast<int>(hashOf(k) & 1); }, sort,
          [&](const auto& a, const auto& b) { return hashOf(a) == hashOf(b); },
          [&](auto runFirst, auto runLast, int part) {
            auto& seen = distinct[part];
            seen.clear();
            for (auto j = runFirst; j != runLast; ++j) {
              const std::size_t v = vertexOf(*j);
              first[v] = v;
              for (std::size_t d : seen)
                if (raw.vertices[d] == raw.vertices[v]) {
                  first[v] = d;
                  break;
                }
              if (first[v] == v) {
                seen.push_back(v);
                ++found[part];
              }
            }
          });
    };
    if (packed)
      deduplicate(
          order, [](std::uint64_t k) { return k >> 32; }, [](std::uint64_t k) { return static_cast<std::size_t>(k & 0xFFFFFFFFULL); },
          [](auto f, auto l) { boost::sort::spreadsort::integer_sort(f, l); });
    else
      deduplicate(
          wide, [](const auto& k) { return k.first; }, [](const auto& k) { return k.second; },
          [](auto f, auto l) { std::sort(f, l); });
    positions = found[0] + found[1];
  }
  // The kept vertices in a grid of cells eight times the tolerance: those within it of a point
  // lie in the one or (a time in four) two cells its tolerance box spans along each axis. A
  // point joins the earliest kept vertex within the tolerance. The grid's cells are the
  // positions' own cells, sorted (a hash map of cells took a third of a second for a million
  // triangles); per cell its first and last kept vertex, per kept vertex the next in its cell
  // (-1: none).
  const double cell = std::max(8 * tol, diagLen * 1e-12);
  auto index = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell)); };
  auto cellOf = [&](const Vec3& p) { return CellKey{index(p.x()), index(p.y()), index(p.z())}; };
  std::vector<CellKey> cells;  // the distinct cells of the positions, sorted
  std::vector<int> cellAt;     // per position (in the order of first use), its cell in `cells`
  {
    std::vector<std::pair<CellKey, int>> byCell;
    reserveHuge(byCell, positions);
    for (std::size_t i = 0; i < nv; ++i)
      if (first[i] == i) byCell.emplace_back(cellOf(raw.vertices[i]), static_cast<int>(byCell.size()));
    std::sort(byCell.begin(), byCell.end());
    cellAt = hugeVector<int>(positions);
    for (std::size_t s = 0; s < byCell.size(); ++s) {
      if (s == 0 || byCell[s].first != byCell[s - 1].first) cells.push_back(byCell[s].first);
      cellAt[static_cast<std::size_t>(byCell[s].second)] = static_cast<int>(cells.size()) - 1;
    }
  }
  std::vector<std::pair<int, int>> keptIn(cells.size(), {-1, -1});
  std::vector<int> nextInCell;
  std::vector<int> remap = hugeVector<int>(nv);
  TriangleMesh mesh;
  reserveHuge(mesh.vertices, positions);
  reserveHuge(nextInCell, positions);
  for (std::size_t i = 0, position = 0; i < nv; ++i) {
    if (first[i] != i) {
      remap[i] = remap[first[i]];
      continue;
    }
    const Vec3& p = raw.vertices[i];
    const CellKey own = cellOf(p);
    const int ownCell = cellAt[position++];
    int found = -1;
    const std::int64_t x1 = index(p.x() + tol), y1 = index(p.y() + tol), z1 = index(p.z() + tol);
    for (std::int64_t x = index(p.x() - tol); x <= x1; ++x)
      for (std::int64_t y = index(p.y() - tol); y <= y1; ++y)
        for (std::int64_t z = index(p.z() - tol); z <= z1; ++z) {
          const CellKey key{x, y, z};
          int c = ownCell;
          if (key != own) {
            const auto it = std::lower_bound(cells.begin(), cells.end(), key);
            if (it == cells.end() || *it != key) continue;
            c = static_cast<int>(it - cells.begin());
          }
          for (int j = keptIn[static_cast<std::size_t>(c)].first; j >= 0; j = nextInCell[static_cast<std::size_t>(j)])  // (in the order kept)
            if ((mesh.vertices[static_cast<std::size_t>(j)] - p).norm() <= tol) {
              if (found < 0 || j < found) found = j;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(p);
      nextInCell.push_back(-1);
      auto& [head, tail] = keptIn[static_cast<std::size_t>(ownCell)];
      if (head < 0) head = found;
      else nextInCell[static_cast<std::size_t>(tail)] = found;
      tail = found;
    }
    remap[i] = found;
  }
  diag.weldedVertices = raw.vertices.size() - mesh.vertices.size();

  // Degenerate triangles out; of triangles on the same three vertices (any order), the first.
  const std::size_t nt = raw.triangles.size();
  std::vector<Vec3i> welded = hugeVector<Vec3i>(nt);
  std::vector<std::array<int, 3>> sortedOf = hugeVector<std::array<int, 3>>(nt);
  std::vector<char> degenerate = hugeVector<char>(nt, 0), duplicate = hugeVector<char>(nt, 0);
  std::vector<std::size_t> byVertices;
  reserveHuge(byVertices, nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3i tri(remap[static_cast<std::size_t>(raw.triangles[t][0])], remap[static_cast<std::size_t>(raw.triangles[t][1])],
                    remap[static_cast<std::size_t>(raw.triangles[t][2])]);
    welded[t] = tri;
    const Vec3 a = mesh.vertices[static_cast<std::size_t>(tri[0])], b = mesh.vertices[static_cast<std::size_t>(tri[1])],
               c = mesh.vertices[static_cast<std::size_t>(tri[2])];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || (b - a).cross(c - a).norm() <= 1e-14 * diagLen * diagLen) {
      degenerate[t] = 1;
      continue;
    }
    sortedOf[t] = {tri[0], tri[1], tri[2]};
    std::sort(sortedOf[t].begin(), sortedOf[t].end());
    byVertices.push_back(t);
  }
  if (mesh.vertices.size() < (std::size_t{1} << 21)) {
    // Three vertex indices of 21 bits in one integer, sorted with the triangle's index.
    std::vector<std::pair<std::uint64_t, std::size_t>> keys;
    reserveHuge(keys, byVertices.size());
    for (std::size_t t : byVertices) {
      const auto& v = sortedOf[t];
      keys.emplace_back((static_cast<std::uint64_t>(v[0]) << 42) | (static_cast<std::uint64_t>(v[1]) << 21) | static_cast<std::uint64_t>(v[2]), t);
    }
    // Of a run of one key, all but the earliest triangle (on two cores).
    keyedRuns(keys.begin(), keys.end(), [&](auto runFirst, auto runLast, int) {
      std::size_t earliest = runFirst->second;
      for (auto j = runFirst; j != runLast; ++j) earliest = std::min(earliest, j->second);
      for (auto j = runFirst; j != runLast; ++j)
        if (j->second != earliest) duplicate[j->second] = 1;
    });
  } else {
    std::sort(byVertices.begin(), byVertices.end(), [&](std::size_t a, std::size_t b) {
      return sortedOf[a] != sortedOf[b] ? sortedOf[a] < sortedOf[b] : a < b;
    });
    for (std::size_t k = 1; k < byVertices.size(); ++k)
      if (sortedOf[byVertices[k]] == sortedOf[byVertices[k - 1]]) duplicate[byVertices[k]] = 1;
  }
  if (kept) kept->clear();
  reserveHuge(mesh.triangles, nt);
  reserveHuge(mesh.faceIds, nt);
  if (kept) reserveHuge(*kept, nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3i& tri = welded[t];
    if (degenerate[t]) {
      ++diag.degenerateRemoved;
      continue;
    }
    if (duplicate[t]) {
      ++diag.duplicateRemoved;
      continue;
    }
    mesh.triangles.push_back(tri);
    mesh.faceIds.push_back(t < raw.faceIds.size() ? raw.faceIds[t] : 0);
    if (kept) kept->push_back(t);
  }
  if (mesh.triangles.empty()) throw InputError(file, "every triangle is degenerate (zero area)");
  compactVertices(mesh);
  analyseEdges(mesh, diag);
  diag.signedVolume = signedVolume(mesh);
  addDefectWarnings(diag);
  return mesh;
}

void addDefectWarnings(MeshDiagnostics& diag) {
  // Such meshes block by their surface only (docs/design.md §2, Solids).
  const char* surface = ", so it is a surface, not a solid (a probe segment inside it is not blocked)";
  if (diag.openEdges) diag.warnings.push_back(std::to_string(diag.openEdges) + " open edges: the mesh is not closed" + surface);
  if (diag.nonManifoldEdges) diag.warnings.push_back(std::to_string(diag.nonManifoldEdges) + " non-manifold edges" + surface);
  if (diag.inconsistentEdges)
    diag.warnings.push_back(std::to_string(diag.inconsistentEdges) + " edges with inconsistent triangle orientation" + surface);
  if (diag.degenerateRemoved) diag.warnings.push_back(std::to_string(diag.degenerateRemoved) + " degenerate triangles removed");
  if (diag.duplicateRemoved) diag.warnings.push_back(std::to_string(diag.duplicateRemoved) + " duplicate triangles removed");
}

void checkMeshFile(const fs::path& file, const std::string& expected) {
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) throw InputError(file.string(), "file not found");
  if (fs::is_directory(status)) throw InputError(file.string(), "is a folder, expected " + expected);
  if (!fs::is_regular_file(status))
    throw InputError(file.string(), "is not a regular file (a FIFO, a device or a socket), expected " + expected);
  if (fs::file_size(file, ec) == 0) throw InputError(file.string(), "the file is empty");
}

LoadedMesh loadIsolated(const fs::path& file, const std::string& readerName, const std::function<LoadedMesh()>& read) {
  return loadIsolated(file, readerName, read, "");
}

LoadedMesh loadIsolated(const fs::path& file, const std::string& readerName, const std::function<LoadedMesh()>& read,
                        const std::string& slowBecause) {
  // The child's mesh comes back in a memory file: written in place there, mapped here (a pipe
  // copied a million-triangle STL's 42 MB three times over, 0.7 s). The pipe carries a status
  // byte, or the reader's error.
  const OwnedFd memory(::memfd_create("vantage-reader", MFD_CLOEXEC));
  int fds[2];
  if (memory.fd < 0 || ::pipe(fds) != 0) return read();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return read();
  }
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // the child never outlives the job
    // A reader's crash is the parent's to report (below, as "crashed on it"): the crash handlers
    // the child inherits from its host (a sanitizer's, libFuzzer's, which wrote every OpenCASCADE
    // and assimp null dereference it met as a crash-* finding of its own) are put back to the
    // default, which ends the child by the signal.
    struct sigaction fallback {};
    fallback.sa_handler = SIG_DFL;
    sigemptyset(&fallback.sa_mask);
    for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP}) ::sigaction(sig, &fallback, nullptr);
    ::close(fds[0]);
    std::string payload(1, '\0');
    try {
      const LoadedMesh mesh = read();
      Writer sizing;
      encode(mesh, sizing);
      const std::size_t bytes = sizing.size();
      void* at = MAP_FAILED;
      if (::ftruncate(memory.fd, static_cast<off_t>(bytes)) == 0)
        at = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, memory.fd, 0);
      if (at == MAP_FAILED)
        throw InputError(file.string(), "cannot read the mesh: no memory for the reader's " + std::to_string(bytes >> 20) +
                                            " MiB result (" + std::strerror(errno) + ")");
      Writer w(static_cast<char*>(at), bytes);
      encode(mesh, w);
    } catch (const std::exception& e) {
      payload.assign(1, '\1');
      payload += e.what();
    }
    const char* p = payload.data();
    std::size_t bytes = payload.size();
    while (bytes > 0) {
      const ssize_t n = ::write(fds[1], p, bytes);
      if (n <= 0) ::_exit(3);
      p += n;
      bytes -= static_cast<std::size_t>(n);
    }
    ::close(fds[1]);
    ::_exit(0);  // no destructors, no leak check: the child's memory goes with it
  }
  ::close(fds[1]);
  // Readers also loop forever on some malformed files (assimp on a PLY header whose property
  // list runs into the data): 10 s plus 2 s a megabyte (a 57 MB STL reads in ~3 s).
  std::error_code sizeError;
  const double megabytes = static_cast<double>(fs::file_size(file, sizeError)) / 1e6;
  double allowed = 10 + 2 * megabytes;
  // The tests' hook (docs/robustness.md, "Test hook"): another allowance, so that a reader out of
  // time is tested without racing the clock (0: out of time before it reads).
  if (const char* test = std::getenv("VANTAGE_TEST_READER_SECONDS"); test && *test) {
    char* end = nullptr;
    const double s = std::strtod(test, &end);
    if (*end != '\0' || !(s >= 0) || !std::isfinite(s))
      throw Error(ErrorKind::Usage, "VANTAGE_TEST_READER_SECONDS='" + std::string(test) + "': expected seconds, 0 or more");
    allowed = s;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(allowed);
  std::string buffer;
  std::array<char, 1 << 16> chunk{};
  bool late = false, stopped = false;
  for (;;) {
    if (Termination::interrupted()) {
      stopped = true;
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      late = true;
      break;
    }
    pollfd pfd{fds[0], POLLIN, 0};
    const int ready = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) continue;
    const ssize_t n = ::read(fds[0], chunk.data(), chunk.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    buffer.append(chunk.data(), static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (stopped) {
    ::kill(pid, SIGKILL);
    int ignored = 0;
    while (::waitpid(pid, &ignored, 0) < 0 && errno == EINTR) {
    }
    throw InterruptedError("stopped while reading " + file.string());
  }
  if (late) {
    ::kill(pid, SIGKILL);
    int ignored = 0;
    while (::waitpid(pid, &ignored, 0) < 0 && errno == EINTR) {
    }
    std::ostringstream ss;
    ss << "cannot read the mesh: the reader (" << readerName << ") did not finish within " << std::lround(allowed) << " s; ";
    if (slowBecause.empty()) ss << "the file is malformed (the reader loops on it) or far too big";
    else ss << slowBecause << ", or the file is malformed or far too big";
    throw InputError(file.string(), ss.str());
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFSIGNALED(status))
    throw InputError(file.string(), "cannot read the mesh: the reader (" + readerName + ") crashed on it (" +
                                        ::strsignal(WTERMSIG(status)) + "); the file is malformed or truncated");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || buffer.empty())
    throw InputError(file.string(), "cannot read the mesh: the reader (" + readerName + ") failed on it");
  if (buffer[0] != 0) throw InputError("", buffer.substr(1));
  struct stat written {};
  if (::fstat(memory.fd, &written) != 0 || written.st_size <= 0)
    throw InputError(file.string(), "cannot read the mesh: the reader (" + readerName + ") gave no result");
  const auto bytes = static_cast<std::size_t>(written.st_size);
  void* at = ::mmap(nullptr, bytes, PROT_READ, MAP_SHARED, memory.fd, 0);
  if (at == MAP_FAILED) throw InputError(file.string(), std::string("cannot read the mesh: cannot map the reader's result (") + std::strerror(errno) + ")");
  const std::unique_ptr<void, std::function<void(void*)>> mapped(at, [bytes](void* p) { ::munmap(p, bytes); });
  return decode(std::string_view(static_cast<const char*>(at), bytes), file.string());
}

}  // namespace vantage

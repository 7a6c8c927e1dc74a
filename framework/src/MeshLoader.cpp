// Shared by the mesh loaders: cleaning a raw triangle soup, and running a reader library in a
// child process.
#include "vantage/MeshLoader.h"

#include <poll.h>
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
#include <set>
#include <sstream>
#include <type_traits>
#include <unordered_map>

#include "vantage/Error.h"
#include "vantage/Termination.h"

namespace fs = std::filesystem;

namespace vantage {
namespace {

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const noexcept {
    // Unsigned arithmetic: wrapping is the intent (and defined).
    return static_cast<std::size_t>(static_cast<std::uint64_t>(k.x) * 73856093ULL ^ static_cast<std::uint64_t>(k.y) * 19349663ULL ^
                                    static_cast<std::uint64_t>(k.z) * 83492791ULL);
  }
};

void compactVertices(TriangleMesh& mesh) {
  std::vector<int> used(mesh.vertices.size(), -1);
  std::vector<Vec3> vertices;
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

// A flat byte encoding of a LoadedMesh, for the pipe from the reading child.
class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <class T>
  void putVector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void putString(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes.append(s);
  }
  std::string bytes;
};

class Reader {
 public:
  Reader(const std::string& bytes, std::size_t at, const std::string& file) : bytes_(bytes), at_(at), file_(file) {}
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
    std::vector<T> v(static_cast<std::size_t>(n));
    take(v.data(), v.size() * sizeof(T));
    return v;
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
  const std::string& bytes_;
  std::size_t at_;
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

std::string encode(const LoadedMesh& m) {
  Writer w;
  w.putVector(m.mesh.vertices);
  w.putVector(m.mesh.triangles);
  w.putVector(m.mesh.faceIds);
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
  return std::move(w.bytes);
}

LoadedMesh decode(const std::string& bytes, std::size_t at, const std::string& file) {
  Reader r(bytes, at, file);
  LoadedMesh m;
  m.mesh.vertices = r.getVector<Vec3>();
  m.mesh.triangles = r.getVector<Vec3i>();
  m.mesh.faceIds = r.getVector<int>();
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

  // Weld: first vertex of each cluster wins, in input order (deterministic).
  std::unordered_map<CellKey, std::vector<int>, CellHash> grid;
  std::vector<int> remap(raw.vertices.size());
  TriangleMesh mesh;
  const double cell = std::max(tol, diagLen * 1e-12);
  auto key = [&](const Vec3& p) {
    return CellKey{static_cast<std::int64_t>(std::floor(p.x() / cell)), static_cast<std::int64_t>(std::floor(p.y() / cell)),
                   static_cast<std::int64_t>(std::floor(p.z() / cell))};
  };
  for (std::size_t i = 0; i < raw.vertices.size(); ++i) {
    const Vec3& p = raw.vertices[i];
    const CellKey k = key(p);
    int found = -1;
    for (std::int64_t dx = -1; dx <= 1 && found < 0; ++dx)
      for (std::int64_t dy = -1; dy <= 1 && found < 0; ++dy)
        for (std::int64_t dz = -1; dz <= 1 && found < 0; ++dz) {
          auto it = grid.find(CellKey{k.x + dx, k.y + dy, k.z + dz});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if ((mesh.vertices[static_cast<std::size_t>(j)] - p).norm() <= tol) {
              found = j;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(mesh.vertices.size());
      mesh.vertices.push_back(p);
      grid[k].push_back(found);
    }
    remap[i] = found;
  }
  diag.weldedVertices = raw.vertices.size() - mesh.vertices.size();

  std::set<std::array<int, 3>> seen;
  if (kept) kept->clear();
  for (std::size_t t = 0; t < raw.triangles.size(); ++t) {
    Vec3i tri(remap[static_cast<std::size_t>(raw.triangles[t][0])], remap[static_cast<std::size_t>(raw.triangles[t][1])],
              remap[static_cast<std::size_t>(raw.triangles[t][2])]);
    const Vec3 a = mesh.vertices[static_cast<std::size_t>(tri[0])], b = mesh.vertices[static_cast<std::size_t>(tri[1])],
               c = mesh.vertices[static_cast<std::size_t>(tri[2])];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || (b - a).cross(c - a).norm() <= 1e-14 * diagLen * diagLen) {
      ++diag.degenerateRemoved;
      continue;
    }
    std::array<int, 3> sorted{tri[0], tri[1], tri[2]};
    std::sort(sorted.begin(), sorted.end());
    if (!seen.insert(sorted).second) {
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
  int fds[2];
  if (::pipe(fds) != 0) return read();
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
      payload += encode(read());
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
  return decode(buffer, 1, file.string());
}

}  // namespace vantage

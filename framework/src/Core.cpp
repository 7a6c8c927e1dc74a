#include <cmath>
// Out-of-line destructors (they anchor each interface's type information in the host library,
// so dynamic_cast works across plugin boundaries) and small enum conversions.
#include <algorithm>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>

#include "vantage/Accessibility.h"
#include "vantage/Approach.h"
#include "vantage/Cone.h"
#include "vantage/Error.h"
#include "vantage/Guard.h"
#include "vantage/Exporter.h"
#include "vantage/MeshLoader.h"
#include "vantage/Probe.h"
#include "vantage/Progress.h"
#include "vantage/Scene.h"
#include "vantage/SetCover.h"
#include "vantage/Termination.h"
#include "vantage/Visibility.h"

namespace vantage {

ConfigError::ConfigError(std::string file, int line, int column, std::string key, const std::string& what)
    : Error(ErrorKind::Config,
            file + (line > 0 ? ":" + std::to_string(line) + (column > 0 ? ":" + std::to_string(column) : "") : "") +
                ": " + (key.empty() ? std::string() : "'" + key + "': ") + what),
      file_(std::move(file)), line_(line), column_(column), key_(std::move(key)), detail_(what) {}

Object::~Object() = default;
Plugin::~Plugin() = default;
DirectionCone::~DirectionCone() = default;
ConeRepresentation::~ConeRepresentation() = default;
ExactConeForm::~ExactConeForm() = default;
ExactConeReader::~ExactConeReader() = default;
AccessibilityBackend::~AccessibilityBackend() = default;

void checkQuery(const std::string& backend, const AccessibilityQuery& query) {
  const Segment& seg = query.segment;
  if (!(seg.near >= 0) || !(seg.far > seg.near) || !(seg.radius >= 0) || std::isnan(seg.far))
    throw PluginError(backend + ": invalid segment (near " + std::to_string(seg.near) + ", far " + std::to_string(seg.far) +
                      ", radius " + std::to_string(seg.radius) + ")");
  for (const auto& p : query.points)
    if (!p.allFinite()) throw PluginError(backend + ": a query point has a NaN or infinite coordinate");
}

std::vector<ConePtr> AccessibilityBackend::faceCones(const FaceQuery&, const ConeRepresentation&, const Termination&,
                                                     ProgressReporter&) {
  throw PluginError(pluginName() + ": this backend computes cones of points only, not of whole faces");
}

bool tipCentreRegion(const Scene& scene, const Feature& feature, double offset, FaceRegion& region, std::string& why,
                     Vec3* planeNormal) {
  if (feature.face < 0) throw InputError("", "feature '" + feature.name + "' is not a face of a body");
  const Body* body = scene.find(feature.body);
  if (!body) throw InputError("", "feature '" + feature.name + "': body '" + feature.body + "' is not in the scene");
  region = FaceRegion{feature.name, {}};
  Vec3 normal = Vec3::Zero();
  bool planar = true;
  for (std::size_t t = 0; t < body->mesh.triangles.size(); ++t) {
    if (body->mesh.faceIds[t] != feature.face) continue;
    const Vec3 n = body->mesh.areaNormal(t).normalized();
    if (normal.isZero()) normal = n;
    planar = planar && (n - normal).norm() < 1e-9;
    region.triangles.push_back({body->mesh.vertex(t, 0), body->mesh.vertex(t, 1), body->mesh.vertex(t, 2)});
  }
  if (region.triangles.empty())
    throw InputError("", "feature '" + feature.name + "': body '" + feature.body + "' has no face " + std::to_string(feature.face));
  if (planeNormal) *planeNormal = planar ? normal : Vec3::Zero();
  if (offset > 0 && !planar) {
    why = "curved face with an offset: its tip-centre surface is not a polygon";
    return false;
  }
  for (auto& tri : region.triangles)
    for (auto& v : tri) v += offset * normal;
  return true;
}

ProbeModel::~ProbeModel() = default;

std::vector<ConePtr> pointConesInBatches(const ProbeContext& ctx, std::span<const Vec3> points, const Segment& segment,
                                         std::size_t batch) {
  std::vector<ConePtr> out;
  out.reserve(points.size());
  batch = std::max<std::size_t>(batch, 1);
  for (std::size_t base = 0; base < points.size(); base += batch) {
    const std::size_t count = std::min(batch, points.size() - base);
    AccessibilityQuery q{points.subspan(base, count), segment};
    auto part = ctx.backend.pointCones(q, ctx.cones, ctx.stop, ctx.progress);
    checkCones("accessibility backend '" + ctx.backend.pluginName() + "'", part, count, ctx.cones.pluginName());
    for (auto& c : part) out.push_back(std::move(c));
  }
  return out;
}
SetCoverSolver::~SetCoverSolver() = default;
VisibilityBackend::~VisibilityBackend() = default;
ApproachVerifier::~ApproachVerifier() = default;
MeshLoader::~MeshLoader() = default;
PlanExporter::~PlanExporter() = default;
ProgressReporter::~ProgressReporter() = default;

NullProgress& NullProgress::instance() {
  static NullProgress progress;
  return progress;
}

std::shared_ptr<Object> adoptObject(Object* object, std::shared_ptr<const void> library) {
  object->library_ = library;
  // The deleter is compiled here, in the host library: destroying the object first and the
  // library reference afterwards never returns into code that was just unmapped.
  return std::shared_ptr<Object>(object, [library](Object* p) mutable {
    delete p;
    library.reset();
  });
}

const char* toString(SamplingPolicy policy) {
  switch (policy) {
    case SamplingPolicy::Center: return "center";
    case SamplingPolicy::Pessimistic: return "pessimistic";
    case SamplingPolicy::Optimistic: return "optimistic";
    case SamplingPolicy::Exact: return "exact";
  }
  return "?";
}

const char* toString(SetCoverStatus status) {
  switch (status) {
    case SetCoverStatus::Optimal: return "optimal";
    case SetCoverStatus::Feasible: return "feasible";
    case SetCoverStatus::Infeasible: return "infeasible";
    case SetCoverStatus::Stopped: return "stopped";
  }
  return "?";
}

const char* toString(ApproachStatus status) {
  switch (status) {
    case ApproachStatus::Verified: return "verified";
    case ApproachStatus::NoPath: return "no-path";
    case ApproachStatus::InvalidGoal: return "invalid-goal";
    case ApproachStatus::InvalidStart: return "invalid-start";
    case ApproachStatus::Timeout: return "timeout";
  }
  return "?";
}

const char* toString(BodyRole role) {
  switch (role) {
    case BodyRole::Workpiece: return "workpiece";
    case BodyRole::Fixture: return "fixture";
    case BodyRole::Obstacle: return "obstacle";
    case BodyRole::KeepOut: return "keep_out";
  }
  return "?";
}

const char* toString(SolidPrimitive::Kind kind) {
  switch (kind) {
    case SolidPrimitive::Kind::None: return "none";
    case SolidPrimitive::Kind::Box: return "box";
    case SolidPrimitive::Kind::Sphere: return "sphere";
    case SolidPrimitive::Kind::Cylinder: return "cylinder";
  }
  return "?";
}

std::optional<BodyRole> parseBodyRole(const std::string& text) {
  if (text == "workpiece") return BodyRole::Workpiece;
  if (text == "fixture") return BodyRole::Fixture;
  if (text == "obstacle") return BodyRole::Obstacle;
  if (text == "keep_out") return BodyRole::KeepOut;
  return std::nullopt;
}

// --- Termination -------------------------------------------------------------------------

namespace {
std::atomic<bool> gInterrupted{false};
}

Termination::Termination(std::function<bool()> predicate)
    : predicate_(std::make_shared<std::function<bool()>>(std::move(predicate))) {}

bool Termination::operator()() const {
  if (gInterrupted.load(std::memory_order_relaxed)) return true;
  return predicate_ && (*predicate_)();
}

Termination Termination::after(std::chrono::duration<double> limit) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(limit);
  return Termination([deadline] { return std::chrono::steady_clock::now() >= deadline; });
}

Termination operator||(const Termination& a, const Termination& b) {
  return Termination([a, b] { return a() || b(); });
}

void Termination::interrupt() noexcept { gInterrupted.store(true); }
void Termination::clearInterrupt() noexcept { gInterrupted.store(false); }
bool Termination::interrupted() noexcept { return gInterrupted.load(); }

// --- Scene -------------------------------------------------------------------------------

const FaceInfo* Body::faceInfo(int id) const {
  for (const auto& f : faces)
    if (f.id == id) return &f;
  return nullptr;
}

const Body* Scene::find(const std::string& name) const {
  for (const auto& body : bodies)
    if (body.name == name) return &body;
  return nullptr;
}

const Body* Scene::workpiece() const {
  for (const auto& body : bodies)
    if (body.role == BodyRole::Workpiece) return &body;
  return nullptr;
}

Box3 Scene::bounds() const {
  Box3 box;
  for (const auto& body : bodies) box.extend(body.mesh.bounds());
  return box;
}

std::size_t Scene::triangleCount() const {
  std::size_t n = 0;
  for (const auto& body : bodies) n += body.mesh.triangleCount();
  return n;
}

ObstacleSet ObstacleSet::all(const Scene& scene) {
  ObstacleSet set;
  for (const auto& body : scene.bodies) set.bodies.push_back(&body);
  return set;
}

std::size_t ObstacleSet::triangleCount() const {
  std::size_t n = 0;
  for (const Body* body : bodies) n += body->mesh.triangleCount();
  return n;
}

Box3 ObstacleSet::bounds() const {
  Box3 box;
  for (const Body* body : bodies) box.extend(body->mesh.bounds());
  return box;
}

}  // namespace vantage

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "Job.h"
#include "vantage/MeshGeometry.h"
#include "vantage/MeshLoader.h"
#include "vantage/Primitives.h"
#include "vantage/Visibility.h"

namespace vantage::app {

double unitToMillimetres(const ConfigNode& node) {
  const std::string u = node.asChoice({"mm", "cm", "m", "in", "inch", "um"});
  if (u == "mm") return 1.0;
  if (u == "cm") return 10.0;
  if (u == "m") return 1000.0;
  if (u == "um") return 1e-3;
  return 25.4;
}

namespace {

Isometry3 parseTransform(const ConfigNode& node, double scale) {
  Isometry3 t = Isometry3::Identity();
  if (!node.defined()) return t;
  node.allowOnly({"translation", "rotation_deg"});
  if (node["rotation_deg"].defined()) {
    const Vec3 r = node["rotation_deg"].asVec3() * (M_PI / 180.0);
    // Fixed-axis X, then Y, then Z rotations (R = Rz * Ry * Rx).
    t.linear() = (Eigen::AngleAxisd(r.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(r.y(), Vec3::UnitY()) *
                  Eigen::AngleAxisd(r.x(), Vec3::UnitX()))
                     .toRotationMatrix();
  }
  if (node["translation"].defined()) t.translation() = node["translation"].asVec3() * scale;
  return t;
}

nlohmann::json diagnosticsJson(const MeshDiagnostics& d) {
  return {{"input_triangles", d.inputTriangles}, {"input_vertices", d.inputVertices},
          {"welded_vertices", d.weldedVertices},  {"degenerate_removed", d.degenerateRemoved},
          {"duplicate_removed", d.duplicateRemoved}, {"open_edges", d.openEdges},
          {"non_manifold_edges", d.nonManifoldEdges}, {"inconsistent_edges", d.inconsistentEdges},
          {"closed", d.closed()}, {"face_ids", d.faceIdSource}, {"signed_volume", d.signedVolume},
          {"warnings", d.warnings}};
}

/// Diagnostics of a mesh made here (a primitive, a split piece, an assembly part) rather than
/// read and cleaned by a loader: its edges, size, faces and volume.
MeshDiagnostics derivedDiagnostics(const TriangleMesh& mesh, const std::string& faceIdSource, int faces) {
  MeshDiagnostics d;
  analyseEdges(mesh, d);
  d.inputTriangles = mesh.triangleCount();
  d.faces = faces;
  d.faceIdSource = faceIdSource;
  d.signedVolume = signedVolume(mesh);
  return d;
}

/// Appends triangle t of `from` to `to`, with its face id; `map` takes from's vertex indices to
/// to's (vertices are copied the first time they are used).
void copyTriangle(const TriangleMesh& from, std::size_t t, TriangleMesh& to, std::map<int, int>& map) {
  Vec3i tri;
  for (int k = 0; k < 3; ++k) {
    const int v = from.triangles[t][k];
    auto [it, fresh] = map.emplace(v, static_cast<int>(to.vertices.size()));
    if (fresh) to.vertices.push_back(from.vertices[static_cast<std::size_t>(v)]);
    tri[k] = it->second;
  }
  to.triangles.push_back(tri);
  to.faceIds.push_back(from.faceIds[t]);
}

/// Connected components (triangles joined across shared edges: bodies that only touch at a
/// vertex stay apart), in order of their first triangle.
std::vector<TriangleMesh> splitComponents(const TriangleMesh& mesh) {
  std::vector<int> parent(mesh.triangles.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  std::map<std::pair<int, int>, int> firstWithEdge;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const auto e = std::minmax(mesh.triangles[t][k], mesh.triangles[t][(k + 1) % 3]);
      auto [it, fresh] = firstWithEdge.emplace(std::make_pair(e.first, e.second), static_cast<int>(t));
      if (!fresh) parent[static_cast<std::size_t>(find(static_cast<int>(t)))] = find(it->second);
    }
  std::map<int, std::size_t> index;
  std::vector<TriangleMesh> parts;
  std::vector<std::map<int, int>> remap;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const int root = find(static_cast<int>(t));
    auto [it, inserted] = index.emplace(root, parts.size());
    if (inserted) {
      parts.emplace_back();
      remap.emplace_back();
    }
    copyTriangle(mesh, t, parts[it->second], remap[it->second]);
  }
  return parts;
}


nlohmann::json placementJson(const Isometry3& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({t.linear()(r, 0), t.linear()(r, 1), t.linear()(r, 2)});
  return {{"translation", toJson(Vec3(t.translation()))}, {"rotation", rows}};
}

std::string lowerExtension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool reads(const MeshLoader& loader, const std::string& ext) {
  const auto exts = loader.extensions();
  return std::find(exts.begin(), exts.end(), ext) != exts.end();
}

/// The loader for each mesh file: the configured one (`loader:`, default mesh-assimp) for the
/// extensions it lists; for another extension, meshLoaderFor's (the first loaded mesh plugin
/// that lists it, with its defaults); for an extension none lists, the configured one, which
/// tries (assimp reads many more formats than it lists, and says so when it cannot).
class LoaderChoice {
 public:
  LoaderChoice(const ConfigNode& root, PluginHost& host)
      : host_(host), choice_(parsePluginChoice(root["loader"], "mesh", host, "mesh-assimp")) {}

  std::shared_ptr<MeshLoader> forFile(const std::filesystem::path& file, SceneSetup& setup) {
    if (!configured_) configured_ = host_.create<MeshLoader>("mesh", choice_.name, choice_.params);
    std::shared_ptr<MeshLoader> loader = configured_;
    if (!reads(*configured_, lowerExtension(file))) {
      auto [it, fresh] = byExtension_.emplace(lowerExtension(file), nullptr);
      if (fresh) it->second = meshLoaderFor(host_, file);
      if (it->second) loader = it->second;
    }
    // The report names each loader the scene used, once.
    if (used_.insert(loader->pluginName()).second) {
      setup.loaderName += (setup.loaderName.empty() ? "" : ", ") + loader->pluginName();
      setup.loaderVersion += (setup.loaderVersion.empty() ? "" : ", ") + loader->pluginVersion();
    }
    return loader;
  }

 private:
  PluginHost& host_;
  PluginChoice choice_;
  std::shared_ptr<MeshLoader> configured_;
  std::map<std::string, std::shared_ptr<MeshLoader>> byExtension_;
  std::set<std::string> used_;
};

}  // namespace

std::shared_ptr<MeshLoader> meshLoaderFor(PluginHost& host, const std::filesystem::path& file) {
  const std::string ext = lowerExtension(file);
  for (const auto& name : host.available("mesh")) {
    auto loader = host.create<MeshLoader>("mesh", name, ParamValues::defaults(host.factory("mesh", name).parameters));
    if (reads(*loader, ext)) return loader;
  }
  return nullptr;
}

TriangleMesh triangleRange(const TriangleMesh& mesh, std::size_t first, std::size_t count) {
  TriangleMesh part;
  std::map<int, int> map;
  for (std::size_t t = first; t < first + count; ++t) copyTriangle(mesh, t, part, map);
  return part;
}

SceneSetup loadScene(const ConfigNode& root, PluginHost& host, double configUnitMm, ProgressReporter& progress) {
  SceneSetup setup;
  ConfigNode sceneNode = root.require("scene");
  sceneNode.allowOnly({"bodies"});
  ConfigNode bodies = sceneNode.require("bodies");
  bodies.expectSequence();
  if (bodies.size() == 0) bodies.fail("the scene needs at least one body");

  LoaderChoice loaders(root, host);
  std::set<std::string> names;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    ConfigNode b = bodies.at(i);
    b.allowOnly({"name", "mesh", "box", "sphere", "cylinder", "role", "transform", "units", "split"});
    Body body;
    std::vector<MeshPart> parts;  // an assembly's part instances
    body.name = b.require("name").asString();
    if (body.name.empty()) b["name"].fail("a body name may not be empty");
    if (!names.insert(body.name).second) b["name"].fail("duplicate body name '" + body.name + "'");
    const std::string role = b["role"].defined() ? b["role"].asChoice({"workpiece", "fixture", "obstacle", "keep_out"}) : "obstacle";
    body.role = *parseBodyRole(role);
    const double bodyUnitMm = b["units"].defined() ? unitToMillimetres(b["units"]) : configUnitMm;
    const double scale = bodyUnitMm / configUnitMm;
    if (b["mesh"].defined() + b["box"].defined() + b["sphere"].defined() + b["cylinder"].defined() != 1)
      b.fail("a body needs exactly one of 'mesh', 'box', 'sphere' or 'cylinder'");
    if (body.role == BodyRole::KeepOut && b["mesh"].defined())
      b["role"].fail("a keep_out volume must be a box, sphere or cylinder (a solid the approach check tests exactly), "
                     "not a mesh");
    if (b["mesh"].defined()) {
      const auto path = b["mesh"].asPath(true);
      const auto loader = loaders.forFile(path, setup);
      progress.message("loading " + path.filename().string());
      LoadedMesh loaded;
      try {
        loaded = loader->load(path);
      } catch (const InputError& e) {
        throw InputError("", std::string(e.what()) + " (scene.bodies[" + std::to_string(i) + "].mesh, " +
                                 root.source().file.string() + ":" + std::to_string(b["mesh"].line()) + ")");
      }
      body.mesh = std::move(loaded.mesh);
      body.diagnostics = std::move(loaded.diagnostics);
      body.faces = std::move(loaded.faces);
      parts = std::move(loaded.parts);
      body.source = path.string();
      if (scale != 1.0) {
        for (auto& v : body.mesh.vertices) v *= scale;
        for (auto& f : body.faces) f.area *= scale * scale;
        for (auto& part : parts) {
          part.placement.translation() *= scale;
          for (auto& f : part.faces) f.area *= scale * scale;
        }
      }
    } else {
      if (b["box"].defined()) {
        ConfigNode box = b["box"];
        box.allowOnly({"min", "max"});
        const Vec3 lo = box.require("min").asVec3() * scale, hi = box.require("max").asVec3() * scale;
        if (!(lo.array() < hi.array()).all()) box.fail("box min must be smaller than max in every coordinate");
        body = boxBody(body.name, body.role, lo, hi);
      } else if (b["sphere"].defined()) {
        ConfigNode sp = b["sphere"];
        sp.allowOnly({"center", "radius", "segments"});
        const double r = sp.require("radius").asDouble() * scale;
        if (!(r > 0)) sp["radius"].fail("the radius must be greater than 0");
        const int seg = sp["segments"].defined() ? static_cast<int>(sp["segments"].asInt(6, 1024)) : 32;
        const Vec3 c = sp.require("center").asVec3() * scale;
        body.mesh = TriangleMesh::sphere(c, r, seg);
        body.source = "sphere";
        body.solid.kind = SolidPrimitive::Kind::Sphere;
        body.solid.pose.translation() = c;
        body.solid.size = Vec3::Constant(r);
      } else {
        ConfigNode cy = b["cylinder"];
        cy.allowOnly({"from", "to", "radius", "segments"});
        const Vec3 from = cy.require("from").asVec3() * scale, to = cy.require("to").asVec3() * scale;
        if ((to - from).norm() <= 0) cy["to"].fail("the cylinder's ends must differ");
        const double r = cy.require("radius").asDouble() * scale;
        if (!(r > 0)) cy["radius"].fail("the radius must be greater than 0");
        const int seg = cy["segments"].defined() ? static_cast<int>(cy["segments"].asInt(3, 1024)) : 32;
        body.mesh = TriangleMesh::cylinder(from, to, r, seg);
        body.source = "cylinder";
        body.solid.kind = SolidPrimitive::Kind::Cylinder;
        body.solid.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), (to - from).normalized()).toRotationMatrix();
        body.solid.pose.translation() = 0.5 * (from + to);
        body.solid.size = Vec3(r, r, (to - from).norm());
      }
      body.diagnostics = derivedDiagnostics(body.mesh, "primitive", body.mesh.faceCount());
    }
    body.transform = parseTransform(b["transform"], scale);
    body.mesh.transform(body.transform);
    body.solid.pose = body.transform * body.solid.pose;
    if (!parts.empty()) {
      // An assembly: a body per part instance, named <body>/<instance path>.
      if (b["split"].defined() && b["split"].asBool())
        b["split"].fail("the file is an assembly of " + std::to_string(parts.size()) +
                        " parts, and each is a body of its own already; 'split' applies to single meshes");
      for (auto& p : parts) {
        Body part;
        part.name = body.name + "/" + p.name;
        if (!names.insert(part.name).second) b["name"].fail("part body name '" + part.name + "' is already taken");
        part.role = body.role;
        part.transform = body.transform;
        part.source = body.source;
        part.mesh = triangleRange(body.mesh, p.firstTriangle, p.triangles);
        part.faces = std::move(p.faces);
        part.diagnostics = derivedDiagnostics(part.mesh, body.diagnostics.faceIdSource, static_cast<int>(part.faces.size()));
        setup.bodyReports.push_back({{"name", part.name},
                                     {"role", toString(part.role)},
                                     {"source", part.source},
                                     {"part_of", body.name},
                                     {"product", p.product},
                                     {"placement", placementJson(body.transform * p.placement)},
                                     {"triangles", part.mesh.triangleCount()},
                                     {"faces", part.faces.size()},
                                     {"diagnostics", diagnosticsJson(part.diagnostics)},
                                     {"face_table", faceTable(part.mesh, part.faces)}});
        setup.scene.bodies.push_back(std::move(part));
      }
      for (const auto& w : body.diagnostics.warnings) progress.message(body.name + ": " + w);
      continue;
    }
    if (b["split"].defined() && b["split"].asBool()) {
      if (!b["mesh"].defined()) b["split"].fail("'split' applies to mesh bodies");
      auto pieces = splitComponents(body.mesh);
      for (std::size_t k = 0; k < pieces.size(); ++k) {
        Body part = body;
        part.name = body.name + "." + std::to_string(k + 1);
        if (!names.insert(part.name).second) b["name"].fail("split body name '" + part.name + "' is already taken");
        part.mesh = std::move(pieces[k]);
        part.diagnostics = derivedDiagnostics(part.mesh, body.diagnostics.faceIdSource, part.mesh.faceCount());
        setup.bodyReports.push_back({{"name", part.name},
                                     {"role", toString(part.role)},
                                     {"source", part.source},
                                     {"split_from", body.name},
                                     {"triangles", part.mesh.triangleCount()},
                                     {"faces", part.mesh.faceCount()},
                                     {"diagnostics", diagnosticsJson(part.diagnostics)}});
        setup.scene.bodies.push_back(std::move(part));
      }
      continue;
    }
    nlohmann::json report = {{"name", body.name},
                             {"role", toString(body.role)},
                             {"source", body.source},
                             {"solid", toString(body.solid.kind)},
                             {"triangles", body.mesh.triangleCount()},
                             {"faces", body.mesh.faceCount()},
                             {"diagnostics", diagnosticsJson(body.diagnostics)},
                             {"face_table", faceTable(body.mesh, body.faces)}};
    for (const auto& w : body.diagnostics.warnings) progress.message(body.name + ": " + w);
    if (!body.mesh.bounds().isEmpty()) {
      const Box3 bb = body.mesh.bounds();
      const double reach = std::max(bb.min().cwiseAbs().maxCoeff(), bb.max().cwiseAbs().maxCoeff());
      if (reach > kCoordinateLimitMm) {
        std::ostringstream ss;
        ss << "body '" << body.name << "' reaches " << reach << " mm from the origin, beyond what Vantage takes (1e7 mm, "
           << "10 km: the backends compute in single precision); check the units, or move it near the origin with `transform`";
        b.fail(ss.str());
      }
    }
    setup.bodyReports.push_back(std::move(report));
    setup.scene.bodies.push_back(std::move(body));
  }
  return setup;
}

namespace {
// Points of one face of a body, with the entry's samples and inset (default: 2 % of the face's
// own size, so points stay off its edges).
/// A face that cannot be sampled (too small for the inset, no area) is a config error at the
/// entry, or, with `whyNot`, its reason there and no points.
std::vector<SurfacePoint> sampleFeatureFace(const ConfigNode& f, const Body& body, int face, double diag,
                                            std::string* whyNot = nullptr) {
  FaceSamplingOptions opt;
  opt.samples = f["samples"].defined() ? static_cast<int>(f["samples"].asInt(1, 100000)) : 5;
  opt.seed = static_cast<std::uint64_t>(face);
  if (f["inset"].defined()) {
    opt.inset = f["inset"].asDouble(0.0, diag);
  } else {
    Box3 fb;
    for (std::size_t t = 0; t < body.mesh.triangles.size(); ++t)
      if (body.mesh.faceIds[t] == face)
        for (int k = 0; k < 3; ++k) fb.extend(body.mesh.vertex(t, k));
    opt.inset = fb.isEmpty() ? 0.0 : 0.02 * fb.diagonal().norm();
  }
  try {
    return sampleFace(body.mesh, face, opt);
  } catch (const InputError& e) {
    // A face that exists but cannot be sampled is left out when the caller allows; an id the
    // body does not have is the config's error.
    if (whyNot && std::find(body.mesh.faceIds.begin(), body.mesh.faceIds.end(), face) != body.mesh.faceIds.end()) {
      *whyNot = e.what();
      return {};
    }
    (f["face"].defined() ? f["face"] : f).fail(std::string(e.what()) + " (body '" + body.name + "', face " +
                                               std::to_string(face) + ")");
  }
}
}  // namespace

void checkReach(const ConfigNode& at, const Vec3& p) {
  const double reach = p.cwiseAbs().maxCoeff();
  if (reach > kCoordinateLimitMm) {
    std::ostringstream ss;
    ss << "a coordinate of " << reach << " mm is beyond what Vantage takes (1e7 mm, 10 km, from the origin: the "
       << "backends compute in single precision); check the units, or move the scene near the origin";
    at.fail(ss.str());
  }
}

namespace {
bool isInteger(const std::string& text) {
  std::size_t i = text.size() > 1 && (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (i == text.size()) return false;
  for (; i < text.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return false;
  return true;
}

// `face: 12` is face id 12; `face: top` the face the file names "top".
int faceByIdOrName(const ConfigNode& node, const Body& body) {
  if (!node.isScalar()) node.fail("expected a face id (an integer) or a face name");
  const std::string text = node.asString();
  if (isInteger(text)) return static_cast<int>(node.asInt(0, 1 << 30));
  std::vector<int> ids;
  std::vector<std::string> names;
  for (const auto& f : body.faces) {
    if (f.name == text) ids.push_back(f.id);
    if (!f.name.empty()) names.push_back(f.name);
  }
  if (ids.size() == 1) return ids.front();
  if (ids.size() > 1) {
    std::string list;
    for (int id : ids) list += (list.empty() ? "" : ", ") + std::to_string(id);
    node.fail("body '" + body.name + "' has " + std::to_string(ids.size()) + " faces named '" + text + "' (ids " + list +
              "): give the id");
  }
  if (names.empty())
    node.fail("no face named '" + text + "': the file of body '" + body.name +
              "' names none of its faces; give a face id (vantage faces FILE lists them) or a point on the face (face_at)");
  const std::string near = closestMatch(text, names);
  node.fail("body '" + body.name + "' has no face named '" + text + "'" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
}

// `face_at: [x, y, z]`: the face whose triangles pass nearest the point, which must lie within 1 %
// of the body's size of it and clearly nearer it than any other face (not on an edge between two).
int faceAt(const ConfigNode& node, const Body& body) {
  const Vec3 p = node.asVec3();
  checkReach(node, p);
  std::map<int, double> nearest;
  for (std::size_t t = 0; t < body.mesh.triangleCount(); ++t) {
    const double d = geometry::pointTriangleDistance(p, body.mesh.vertex(t, 0), body.mesh.vertex(t, 1), body.mesh.vertex(t, 2));
    auto [it, fresh] = nearest.emplace(body.mesh.faceIds[t], d);
    if (!fresh) it->second = std::min(it->second, d);
  }
  const double size = body.mesh.bounds().diagonal().norm();
  int best = -1, second = -1;
  for (const auto& [id, d] : nearest) {
    if (best < 0 || d < nearest[best]) {
      second = best;
      best = id;
    } else if (second < 0 || d < nearest[second]) {
      second = id;
    }
  }
  if (best < 0) node.fail("body '" + body.name + "' has no triangles");
  std::ostringstream what;
  what.precision(4);
  if (nearest[best] > 0.01 * size) {
    what << "the point is " << nearest[best] << " from body '" << body.name << "' (nearest face " << best
         << "); a point on the face is expected, within " << 0.01 * size;
    node.fail(what.str());
  }
  if (second >= 0 && nearest[second] - nearest[best] <= 1e-6 * size) {
    what << "the point lies on the edge between faces " << best << " and " << second << " of body '" << body.name
         << "'; move it into the face meant";
    node.fail(what.str());
  }
  return best;
}
}  // namespace

std::vector<Feature> loadFeatures(const ConfigNode& root, const Scene& scene, const Termination& stop,
                                  ProgressReporter& progress, std::vector<LeftOut>* leftOut) {
  ConfigNode list = root.require("features");
  list.expectSequence();
  if (list.size() == 0) list.fail("at least one feature is needed");
  progress.begin("features", list.size());
  struct EndProgress {
    ProgressReporter& p;
    ~EndProgress() { p.end(); }
  } endProgress{progress};
  std::vector<Feature> features;
  std::set<std::string> names;
  std::map<std::string, std::string> stems;  // the picture files' names, checked before any work
  const double diag = scene.bounds().diagonal().norm();
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (stop()) throw InterruptedError("stopped while sampling the features (" + std::to_string(i) + " of " +
                                       std::to_string(list.size()) + " done)");
    progress.advance(i);
    ConfigNode f = list.at(i);
    if (f.isMap() && f["all_faces"].defined()) {
      // Every face of a body, one feature each, named <prefix><id>.
      f.allowOnly({"all_faces", "body", "samples", "inset", "prefix"});
      if (!f["all_faces"].asBool()) f["all_faces"].fail("all_faces must be true when given");
      const Body* body = f["body"].defined() ? scene.find(f["body"].asString()) : scene.workpiece();
      if (!body) {
        if (f["body"].defined()) f["body"].fail("no body named '" + f["body"].asString() + "' in the scene");
        f.fail("all_faces needs 'body', or a body with role workpiece");
      }
      const std::string prefix = f["prefix"].defined() ? f["prefix"].asString() : "face";
      std::set<int> ids(body->mesh.faceIds.begin(), body->mesh.faceIds.end());
      for (int id : ids) {
        if (stop()) throw InterruptedError("stopped while sampling the faces of '" + body->name + "'");
        Feature feature;
        feature.name = prefix + std::to_string(id);
        if (!names.insert(feature.name).second) f.fail("duplicate feature name '" + feature.name + "'");
        claimFileStem(stems, feature.name, f, "feature");
        feature.body = body->name;
        feature.face = id;
        std::string why;
        feature.points = sampleFeatureFace(f, *body, id, diag, leftOut ? &why : nullptr);
        if (!why.empty()) {
          leftOut->push_back({feature.name, why, f.line()});
          continue;
        }
        features.push_back(std::move(feature));
      }
      continue;
    }
    f.allowOnly({"name", "points", "normals", "face", "face_at", "body", "samples", "inset"});
    Feature feature;
    feature.name = f.require("name").asString();
    if (feature.name.empty()) f["name"].fail("a feature name may not be empty");
    if (!names.insert(feature.name).second) f["name"].fail("duplicate feature name '" + feature.name + "'");
    claimFileStem(stems, feature.name, f["name"], "feature");
    const bool hasPoints = f["points"].defined(), hasFace = f["face"].defined() || f["face_at"].defined();
    if (f["face"].defined() && f["face_at"].defined()) f["face_at"].fail("give 'face' or 'face_at', not both");
    if (hasPoints == hasFace) f.fail("a feature needs exactly one of 'points', 'face' or 'face_at'");
    if (hasPoints) {
      for (const char* k : {"samples", "inset", "body"})
        if (f[k].defined()) f[k].fail(std::string("'") + k + "' applies to face features only");
      const auto pts = f["points"].asVec3List();
      if (pts.empty()) f["points"].fail("at least one point is needed");
      std::vector<Vec3> normals;
      if (f["normals"].defined()) {
        normals = f["normals"].asVec3List();
        if (normals.size() != pts.size()) f["normals"].fail("needs one normal per point (" + std::to_string(pts.size()) + ")");
        for (std::size_t k = 0; k < normals.size(); ++k)
          if (normals[k].norm() < 1e-12) f["normals"].at(k).fail("a normal may not be the zero vector");
      }
      for (std::size_t k = 0; k < pts.size(); ++k) {
        checkReach(f["points"].at(k), pts[k]);
        SurfacePoint sp;
        sp.position = pts[k];
        if (!normals.empty()) sp.normal = normals[k].normalized();
        feature.points.push_back(sp);
      }
    } else {
      if (f["normals"].defined()) f["normals"].fail("'normals' applies to point features only");
      const Body* body = nullptr;
      if (f["body"].defined()) {
        feature.body = f["body"].asString();
        body = scene.find(feature.body);
        if (!body) f["body"].fail("no body named '" + feature.body + "' in the scene");
      } else {
        body = scene.workpiece();
        if (!body) f.fail("a face feature needs 'body', or a body with role workpiece");
        feature.body = body->name;
      }
      feature.face = f["face"].defined() ? faceByIdOrName(f["face"], *body) : faceAt(f["face_at"], *body);
      std::string why;
      feature.points = sampleFeatureFace(f, *body, feature.face, diag, leftOut ? &why : nullptr);
      if (!why.empty()) {
        leftOut->push_back({feature.name, why, f.line()});
        continue;
      }
    }
    features.push_back(std::move(feature));
  }
  // Something must be left to plan: with every feature left out, the first one's reason is the error.
  if (features.empty() && leftOut && !leftOut->empty())
    list.fail("no feature can be sampled; '" + leftOut->front().name + "': " + leftOut->front().reason);
  return features;
}

}  // namespace vantage::app

// vantage._core: the planning library for Python (docs/python.md). Scenes from files or numpy
// arrays, features, the plugin listing, plan_inspection() on a problem built in Python, run() on
// a config (a dict or a YAML file) returning an inspection or calibration plan; cones and
// visibility matrices as numpy arrays; errors as Python exceptions with the
// messages the command line prints. Long calls release the GIL; a progress callback is called
// with it held, and an exception it raises (KeyboardInterrupt too) stops the plan.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include <unistd.h>

#include "Job.h"
#include "vantage/Cone.h"
#include "vantage/CubeMap.h"
#include "vantage/Feature.h"
#include "vantage/MeshLoader.h"
#include "vantage/PluginHost.h"
#include "vantage/Primitives.h"
#include "vantage/planning/Calibration.h"
#include "vantage/planning/Inspection.h"

namespace py = pybind11;
namespace fs = std::filesystem;
using namespace vantage;

namespace {

PluginHost& host() {
  static PluginHost h;
  return h;
}

/// JSON to Python through the json module (the report's own encoding).
py::object toPython(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::array_t<double> vec3Array(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = v[i][k];
  return a;
}

py::array_t<double> vec3(const Vec3& v) { return vec3Array({v}).reshape({3}); }

Vec3 toVec3(const py::handle& h, const std::string& what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.size() != 3) throw py::value_error(what + ": expected 3 numbers");
  const Vec3 v(a.at(0), a.at(1), a.at(2));
  if (!v.allFinite()) throw py::value_error(what + ": not finite");
  return v;
}

std::vector<Vec3> toVec3List(const py::handle& h, const std::string& what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 2 || a.shape(1) != 3) throw py::value_error(what + ": expected an (n, 3) array");
  std::vector<Vec3> out;
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    out.emplace_back(r(i, 0), r(i, 1), r(i, 2));
    if (!out.back().allFinite()) throw py::value_error(what + ": row " + std::to_string(i) + " is not finite");
  }
  return out;
}

BodyRole toRole(const std::string& role) {
  const auto r = parseBodyRole(role);
  if (!r) throw py::value_error("role '" + role + "': expected workpiece, fixture, obstacle or keep_out");
  return *r;
}

/// A plugin chosen from Python: "name" or {"plugin": name, "params": {...}}, read as the config
/// reads a section (the same checks and messages), from YAML text the Python side wrote.
template <class Interface>
std::shared_ptr<Interface> choose(const std::string& yaml, const std::string& key, const std::string& kind,
                                  const std::string& fallback = {}) {
  const ConfigNode root = ConfigNode::loadString(yaml, "<python>");
  return app::createChosen<Interface, false>(host(), parsePluginChoice(root[key], kind, host(), fallback), root[key]);
}

/// Progress to a Python callable (stage, done, total), with the GIL held; the first exception it
/// raises is kept, and stops the run.
class PyProgress final : public ProgressReporter {
 public:
  explicit PyProgress(py::object callback) : callback_(std::move(callback)) {}
  void begin(const std::string& stage, std::size_t total) override {
    stage_ = stage;
    total_ = total;
    call(0);
  }
  void advance(std::size_t done) override { call(done); }
  void end() override { call(total_); }
  /// The texts are the plan's warnings, which the plan returns.
  void message(const std::string&) override {}
  bool failed() const { return failed_; }
  void rethrow() {
    if (error_) {
      py::gil_scoped_acquire gil;
      error_->restore();
      error_.reset();
      throw py::error_already_set();
    }
  }

 private:
  void call(std::size_t done) {
    if (callback_.is_none() || failed_) return;
    std::lock_guard lock(mutex_);
    py::gil_scoped_acquire gil;
    try {
      callback_(stage_, done, total_);
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
      failed_ = true;
    }
  }
  py::object callback_;
  std::mutex mutex_;
  std::string stage_;
  std::size_t total_ = 0;
  std::atomic<bool> failed_{false};
  std::optional<py::error_already_set> error_;
};

struct PyScene {
  std::shared_ptr<Scene> scene = std::make_shared<Scene>();
  void check(const std::string& name) const {
    if (name.empty()) throw py::value_error("a body needs a name");
    if (scene->find(name)) throw py::value_error("the scene has a body named '" + name + "' already");
  }
  void addMesh(const std::string& name, const py::handle& vertices, const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& faces,
               const std::string& role, const std::optional<py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>>& faceIds) {
    check(name);
    Body b;
    b.name = name;
    b.role = toRole(role);
    b.source = "numpy";
    b.mesh.vertices = toVec3List(vertices, "vertices");
    if (faces.ndim() != 2 || faces.shape(1) != 3) throw py::value_error("faces: expected an (m, 3) array of vertex indices");
    auto f = faces.unchecked<2>();
    const auto n = static_cast<std::int64_t>(b.mesh.vertices.size());
    for (py::ssize_t i = 0; i < faces.shape(0); ++i) {
      for (int k = 0; k < 3; ++k)
        if (f(i, k) < 0 || f(i, k) >= n)
          throw py::value_error("faces: row " + std::to_string(i) + " names vertex " + std::to_string(f(i, k)) + " of " +
                                std::to_string(n));
      b.mesh.triangles.emplace_back(static_cast<int>(f(i, 0)), static_cast<int>(f(i, 1)), static_cast<int>(f(i, 2)));
    }
    if (faceIds) {
      if (faceIds->ndim() != 1 || faceIds->shape(0) != faces.shape(0))
        throw py::value_error("face_ids: expected one id per triangle");
      for (py::ssize_t i = 0; i < faceIds->shape(0); ++i) b.mesh.faceIds.push_back(static_cast<int>(faceIds->at(i)));
    } else {
      b.mesh.faceIds.assign(b.mesh.triangles.size(), 0);
    }
    analyseEdges(b.mesh, b.diagnostics);
    b.diagnostics.signedVolume = signedVolume(b.mesh);
    b.diagnostics.faces = b.mesh.faceCount();
    b.diagnostics.faceIdSource = faceIds ? "given" : "one face";
    scene->bodies.push_back(std::move(b));
  }
  void addBox(const std::string& name, const py::handle& lo, const py::handle& hi, const std::string& role) {
    check(name);
    const Vec3 a = toVec3(lo, "min"), c = toVec3(hi, "max");
    if ((a.array() >= c.array()).any()) throw py::value_error("box '" + name + "': min must lie below max on every axis");
    scene->bodies.push_back(boxBody(name, toRole(role), a, c));
  }
  void addFile(const std::string& name, const fs::path& file, const std::string& role) {
    check(name);
    if (!fs::exists(file)) throw InputError(file.string(), "no such file");
    auto loader = app::meshLoaderFor(host(), file);
    if (!loader) throw InputError(file.string(), "no mesh loader lists the extension '" + file.extension().string() + "'");
    LoadedMesh loaded;
    {
      py::gil_scoped_release release;
      loaded = loader->load(file);
    }
    if (!loaded.parts.empty())
      throw InputError(file.string(), "an assembly of " + std::to_string(loaded.parts.size()) +
                                          " parts: load it through a config (scene.bodies) to make each a body");
    Body b;
    b.name = name;
    b.role = toRole(role);
    b.source = file.string();
    b.mesh = std::move(loaded.mesh);
    b.diagnostics = std::move(loaded.diagnostics);
    b.faces = std::move(loaded.faces);
    scene->bodies.push_back(std::move(b));
  }
};

Feature pointFeature(const std::string& name, const py::handle& points, const py::object& normals) {
  Feature f;
  f.name = name;
  const auto p = toVec3List(points, "points of feature '" + name + "'");
  if (p.empty()) throw py::value_error("feature '" + name + "' has no point");
  std::vector<Vec3> n(p.size(), Vec3::Zero());
  if (!normals.is_none()) {
    n = toVec3List(normals, "normals of feature '" + name + "'");
    if (n.size() != p.size()) throw py::value_error("feature '" + name + "': one normal per point");
  }
  for (std::size_t i = 0; i < p.size(); ++i) f.points.push_back({p[i], n[i], -1});
  return f;
}

Feature faceFeature(const PyScene& s, const std::string& name, const std::string& body, int face, int samples, double inset) {
  const Body* b = s.scene->find(body);
  if (!b) throw py::value_error("feature '" + name + "': the scene has no body '" + body + "'");
  Feature f;
  f.name = name;
  f.body = body;
  f.face = face;
  FaceSamplingOptions o;
  o.samples = samples;
  o.inset = inset;
  f.points = sampleFace(b->mesh, face, o);
  return f;
}

/// The plan, held with the problem it answers (names and points).
struct PyPlan {
  planning::InspectionProblem problem;
  planning::InspectionPlan plan;
  std::vector<std::string> warnings;  ///< the input's and the planner's
  std::string name(std::size_t f) const { return problem.features[f].name; }
};

/// A calibration plan, held with the problem it answers (target names and points).
struct PyCalibration {
  planning::CalibrationProblem problem;
  planning::CalibrationPlan plan;
  std::string name(std::size_t j) const { return problem.targets[j].name; }
};

py::array_t<bool> bitmapArray(const CubeBitmap& bits) {
  const int n = bits.resolution();
  py::array_t<bool> a({6, n, n});
  auto m = a.mutable_unchecked<3>();
  for (int face = 0; face < 6; ++face)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) m(face, r, c) = bits.test(cubemap::bitIndex(face, r, c, n));
  return a;
}

py::array_t<double> freeDirections(const DirectionCone& cone, int n) {
  const CubeBitmap bits = cone.rasterize(n);
  std::vector<Vec3> out;
  for (int face = 0; face < 6; ++face)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c)
        if (bits.test(cubemap::bitIndex(face, r, c, n))) out.push_back(cubemap::pixelCenter(face, r, c, n));
  return vec3Array(out);
}

py::dict stateDict(const ProbeState& s) {
  py::dict d;
  d["setup_direction"] = vec3(s.setupDirection);
  d["tip_direction"] = vec3(s.tipDirection);
  d["head_angles"] = s.indexed ? py::cast(std::vector<double>{s.headA, s.headB}) : py::none();
  return d;
}

py::dict approachDict(const planning::ApproachOutcome& a) {
  py::dict d;
  d["verified"] = a.verified;
  d["status"] = a.status;
  d["reason"] = a.reason;
  d["planner"] = a.planner;
  d["verifier"] = a.verifier;
  d["length"] = a.length;
  py::list paths;
  for (const auto& p : a.points) paths.append(vec3Array(p.path));
  d["paths"] = paths;
  return d;
}

planning::InspectionPlan planWithProgress(const planning::InspectionProblem& problem, const Termination& stop,
                                          const py::object& progress) {
  PyProgress reporter(progress);
  // Stops when the callback raised, besides the job's own termination.
  const Termination both([&stop, &reporter] { return reporter.failed() || stop(); });
  planning::InspectionPlan plan;
  {
    py::gil_scoped_release release;
    plan = planning::planInspection(problem, both, reporter);
  }
  reporter.rethrow();
  return plan;
}

PyPlan planInspection(const PyScene& scene, std::vector<Feature> features, const std::string& sections,
                      const py::object& candidates, bool blockers, const py::object& progress) {
  PyPlan out;
  planning::InspectionProblem& p = out.problem;
  p.scene = scene.scene;
  p.features = std::move(features);
  p.probe = choose<ProbeModel>(sections, "probe", "probe", "straight");
  p.backend = choose<AccessibilityBackend>(sections, "accessibility", "accessibility");
  const ConfigNode root = ConfigNode::loadString(sections, "<python>");
  const std::string rep = p.backend->capabilities().coneRepresentation;
  p.cones = choose<ConeRepresentation>(sections, "cone", "cone", rep.empty() ? "cubemap" : rep);
  p.solver = choose<SetCoverSolver>(sections, "setup_cover", "set-cover", "exact");
  if (root["approach"].defined()) p.approach = choose<ApproachVerifier>(sections, "approach", "approach");
  p.setups = app::readSetups(root, 1.0);
  p.machine = app::readMachine(root, 1.0);
  p.sequence = app::readSequence(root);
  if (!candidates.is_none()) {
    // Candidates are directions of any kind: with a `setups` section other than from: any they conflict.
    if (root["setups"].defined() && p.setups.from != planning::SetupSource::Any)
      throw py::value_error("candidates apply to setups: {from: any}, and the sections give setups.from " +
                            std::string(planning::toString(p.setups.from)));
    p.setups.from = planning::SetupSource::Any;
  }
  if (py::isinstance<py::int_>(candidates)) {
    p.candidates.resolution = candidates.cast<int>();
  } else if (!candidates.is_none()) {
    p.candidates.directions = toVec3List(candidates, "candidates");
    if (p.candidates.directions.empty()) throw py::value_error("candidates: at least one direction is needed");
  }
  p.findBlockers = blockers;
  out.warnings = planning::inputWarnings(p);
  out.plan = planWithProgress(p, Termination(), progress);  // checks the problem first (ProblemError)
  for (const auto& w : out.plan.plan.warnings) out.warnings.push_back(w);
  for (const auto& w : out.plan.sequence.warnings) out.warnings.push_back(w);
  return out;
}

ConfigNode readConfig(const py::object& config, bool allowConfigPlugins) {
  ConfigNode root = py::isinstance<py::str>(config) && config.cast<std::string>().find('\n') != std::string::npos
                        ? ConfigNode::loadString(config.cast<std::string>(), fs::current_path() / "<dict>")
                        : ConfigNode::loadFile(config.cast<fs::path>());
  return app::openConfig(root, host(), allowConfigPlugins);
}

py::object run(const py::object& config, const py::object& progress, bool allowConfigPlugins) {
  const ConfigNode root = readConfig(config, allowConfigPlugins);
  const std::string task = root.require("task").asChoice({"inspection", "calibration"});
  if (task == "calibration") {
    app::RunOptions options;
    PyProgress reporter(progress);
    app::CalibrationJob job = app::readCalibration(root, host(), reporter, options);
    const Termination both([&job, &reporter] { return reporter.failed() || job.stop(); });
    PyCalibration out;
    out.problem = job.problem;
    {
      py::gil_scoped_release release;
      out.plan = planning::planCalibration(job.problem, both, reporter);
    }
    reporter.rethrow();
    return py::cast(std::move(out));
  }
  app::RunOptions options;
  PyProgress reader(progress);
  app::InspectionJob job = app::readInspection(root, host(), reader, options);
  PyPlan out;
  out.problem = job.problem;
  out.warnings = job.warnings;
  out.plan = planWithProgress(job.problem, job.stop, progress);
  for (const auto& w : out.plan.plan.warnings) out.warnings.push_back(w);
  for (const auto& w : out.plan.sequence.warnings) out.warnings.push_back(w);
  return py::cast(std::move(out));
}

py::dict runToFolder(const py::object& config, const fs::path& out, bool images, bool allowConfigPlugins) {
  app::RunOptions options;
  options.outputOverride = out;
  options.images = images;
  options.allowConfigPlugins = allowConfigPlugins;
  ConfigNode root = readConfig(config, allowConfigPlugins);
  app::RunResult r;
  {
    py::gil_scoped_release release;
    const std::string task = root.require("task").asChoice({"inspection", "calibration"});
    r = task == "calibration" ? app::runCalibration(root, host(), NullProgress::instance(), options)
                              : app::runInspection(root, host(), NullProgress::instance(), options);
  }
  py::dict d;
  d["report"] = r.report;
  d["summary"] = toPython(r.summary);
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "Vantage: accessibility and visibility planning for dimensional metrology (docs/python.md)";
  m.attr("__version__") = VANTAGE_VERSION;

  // Errors: one class per kind, each with the command line's exit code.
  static py::exception<Error> error(m, "Error");
  static py::exception<ConfigError> configError(m, "ConfigError", error.ptr());
  static py::exception<InputError> inputError(m, "InputError", error.ptr());
  static py::exception<PluginError> pluginError(m, "PluginError", error.ptr());
  static py::exception<InterruptedError> interrupted(m, "Interrupted", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      const py::object kind = e.kind() == ErrorKind::Config        ? py::object(configError)
                              : e.kind() == ErrorKind::Input       ? py::object(inputError)
                              : e.kind() == ErrorKind::Plugin      ? py::object(pluginError)
                              : e.kind() == ErrorKind::Interrupted ? py::object(interrupted)
                                                                   : py::object(error);
      py::object value = kind(e.what());
      value.attr("exit_code") = e.exitCode();
      PyErr_SetObject(kind.ptr(), value.ptr());
    }
  });

  m.def("_add_plugin_folder", [](const fs::path& folder) {
    host().addSearchPath(folder);
    host().discover();
  });
  m.def(
      "plugins",
      []() {
        py::list out;
        for (const auto& r : host().records()) {
          py::dict d;
          d["kind"] = r.kind;
          d["name"] = r.name;
          d["version"] = r.version;
          d["state"] = toString(r.state);
          d["file"] = r.file;
          d["message"] = r.message;
          d["description"] = r.description;
          out.append(d);
        }
        return out;
      },
      "Every plugin library found and every plugin it offers, with its load state.");

  py::class_<DirectionCone, std::shared_ptr<DirectionCone>>(m, "Cone", "A set of directions on the unit sphere.")
      .def_property_readonly("representation", &DirectionCone::representation)
      .def_property_readonly("solid_angle", &DirectionCone::solidAngle, "steradians (4 pi: every direction)")
      .def_property_readonly("is_empty", &DirectionCone::isEmpty)
      .def_property_readonly("is_full", &DirectionCone::isFull)
      .def(
          "contains", [](const DirectionCone& c, const py::handle& d) { return c.contains(toVec3(d, "direction").normalized()); },
          py::arg("direction"))
      .def(
          "bitmap", [](const DirectionCone& c, int n) { return bitmapArray(c.rasterize(n)); }, py::arg("resolution") = 64,
          "The centre-sampled cube map (docs/design.md §4) as a (6, N, N) bool array: face, row, column.")
      .def("directions", &freeDirections, py::arg("resolution") = 64,
           "The centres of the cube-map pixels in the cone, as an (n, 3) array of unit directions.")
      .def("serialize", [](const DirectionCone& c) { return toPython(c.serialize()); });

  py::class_<PyScene>(m, "Scene", "Bodies placed in world coordinates (millimetres).")
      .def(py::init<>())
      .def("add_mesh", &PyScene::addMesh, py::arg("name"), py::arg("vertices"), py::arg("faces"),
           py::arg("role") = "workpiece", py::arg("face_ids") = py::none(),
           "A body from an (n, 3) vertex array and an (m, 3) triangle array (outward normals by the right-hand rule).")
      .def("add_box", &PyScene::addBox, py::arg("name"), py::arg("min"), py::arg("max"), py::arg("role") = "obstacle",
           "A box, checked as the solid it is; faces 0-5: -X +X -Y +Y -Z +Z.")
      .def("add_file", &PyScene::addFile, py::arg("name"), py::arg("file"), py::arg("role") = "workpiece",
           "A body from a mesh or CAD file, through the mesh loader that lists its extension.")
      .def_property_readonly("bodies",
                             [](const PyScene& s) {
                               std::vector<std::string> names;
                               for (const auto& b : s.scene->bodies) names.push_back(b.name);
                               return names;
                             })
      .def_property_readonly("triangle_count", [](const PyScene& s) { return s.scene->triangleCount(); })
      .def("face_count", [](const PyScene& s, const std::string& body) {
        const Body* b = s.scene->find(body);
        if (!b) throw py::value_error("the scene has no body '" + body + "'");
        return b->mesh.faceCount();
      });

  py::class_<Feature>(m, "Feature", "What is measured: tip-centre points, or points sampled on a face.")
      .def(py::init(&pointFeature), py::arg("name"), py::arg("points"), py::arg("normals") = py::none())
      .def_static("face", &faceFeature, py::arg("scene"), py::arg("name"), py::arg("body"), py::arg("face"),
                  py::arg("samples") = 5, py::arg("inset") = 0.0)
      .def_readonly("name", &Feature::name)
      .def_property_readonly("points", [](const Feature& f) {
        std::vector<Vec3> p;
        for (const auto& s : f.points) p.push_back(s.position);
        return vec3Array(p);
      });

  py::class_<PyPlan>(m, "InspectionPlan", "A plan: every feature's cones, the setups and the PIPs.")
      .def_property_readonly("status", [](const PyPlan& p) {
        return p.plan.status == planning::PlanStatus::Complete ? "complete" : "interrupted";
      })
      .def_property_readonly("stopped_in", [](const PyPlan& p) { return p.plan.stoppedIn; })
      .def_property_readonly("features", [](const PyPlan& p) {
        std::vector<std::string> n;
        for (const auto& f : p.problem.features) n.push_back(f.name);
        return n;
      })
      .def_property_readonly("cones", [](const PyPlan& p) {
        py::dict out;
        for (std::size_t f = 0; f < p.plan.cones.size(); ++f) {
          const auto& c = p.plan.cones[f];
          py::dict d;
          d["points"] = vec3Array(c.points);
          d["gac"] = std::const_pointer_cast<DirectionCone>(c.gac);
          d["wgac"] = std::const_pointer_cast<DirectionCone>(c.wgac);
          d["accessible"] = !c.gac->isEmpty();
          out[py::str(p.name(f))] = d;
        }
        return out;
      }, "Per feature name: points, gac and wgac (Cone), accessible.")
      .def_property_readonly("setups", [](const PyPlan& p) {
        py::list out;
        for (const auto& s : p.plan.plan.setups) {
          py::dict d;
          d["direction"] = vec3(s.direction);
          py::list f, c;
          for (auto i : s.features) f.append(p.name(i));
          for (auto i : s.covers) c.append(p.name(i));
          d["features"] = f;
          d["covers"] = c;
          py::list o;
          for (const auto& x : s.orientations) {
            py::dict od = stateDict(x.state);
            py::list names;
            for (auto i : x.features) names.append(p.name(i));
            od["features"] = names;
            o.append(od);
          }
          d["orientations"] = o;
          const std::size_t at = out.size();
          if (at < p.plan.alignments.size()) d["alignment"] = toPython(app::alignmentJson(p.problem.features, p.plan.alignments[at]));
          out.append(d);
        }
        return out;
      }, "Per setup: direction, features measured, features it covers, orientations (bent probes), and its alignment: "
         "{'kind': 'datums', 'datums': [...]} (primary first) or {'kind': 'operator', 'reason': ...}.")
      .def_property_readonly("geometry", [](const PyPlan& p) {
        py::dict out;
        for (std::size_t f = 0; f < p.plan.geometry.size(); ++f) {
          const auto& g = p.plan.geometry[f];
          if (!g) continue;
          py::dict d;
          d["type"] = planning::toString(g->kind);
          d["point"] = vec3(g->point);
          d[g->kind == planning::SurfaceKind::Plane ? "normal" : "axis"] = vec3(g->direction);
          if (g->kind == planning::SurfaceKind::Cylinder) {
            d["radius"] = g->radius;
            d["length"] = g->length;
            d["arc_deg"] = g->arcDeg;
            d["inner"] = g->inner;
          }
          d["deviation"] = g->deviation;
          d["from_file"] = g->fromFile;
          out[py::str(p.name(f))] = d;
        }
        return out;
      }, "Per face feature whose face is a plane or a cylinder: its fitted surface (docs/planning.md).")
      .def_property_readonly("pips", [](const PyPlan& p) {
        py::list out;
        for (const auto& x : p.plan.plan.pips) {
          py::dict d = stateDict(x.state);
          d["feature"] = p.name(x.feature);
          d["setup"] = x.setup;
          d["setup_direction"] = vec3(x.setupDirection);
          d["tip_length"] = x.tipLength ? py::cast(*x.tipLength) : py::none();
          d["points"] = vec3Array(p.plan.cones[x.feature].points);
          d["approach"] = x.approach ? py::object(approachDict(*x.approach)) : py::none();
          d["probing_angle_deg"] = x.probeAngleDeg;
          d["clearance_deg"] = x.clearanceDeg ? py::cast(*x.clearanceDeg) : py::none();
          py::list moves;
          for (const auto& move : x.probing) {
            py::dict md;
            md["surface"] = vec3(move.surface);
            md["normal"] = move.normal ? py::object(vec3(*move.normal)) : py::none();
            md["tip"] = vec3(move.tip);
            md["approach"] = vec3(move.approach);
            md["exit"] = vec3Array(move.exit);
            md["clear"] = vec3(move.clear);
            md["approach_distance"] = move.approachDistance;
            md["angle_deg"] = move.angleDeg;
            md["verified"] = move.verified;
            md["collision"] = move.collision;
            moves.append(md);
          }
          d["probing"] = moves;
          out.append(d);
        }
        return out;
      })
      .def_property_readonly("sequence", [](const PyPlan& p) {
        // Per setup its points in measuring order and every move (docs/report.md, `sequence`).
        py::list out;
        for (const auto& s : p.plan.sequence.setups) {
          py::dict d;
          d["setup"] = s.setup;
          d["seconds"] = s.seconds;
          d["lower_bound_s"] = s.lowerBound;
          d["optimal"] = s.optimal;
          d["solver"] = s.solver;
          d["index_changes"] = s.indexChanges;
          d["transits"] = s.transits;
          py::list order, moves;
          for (const auto& [pip, point] : s.order) order.append(py::make_tuple(pip, point));
          for (const auto& mv : s.moves) {
            py::dict md;
            md["kind"] = planning::toString(mv.kind);
            md["waypoints"] = vec3Array(mv.waypoints);
            md["seconds"] = mv.seconds;
            md["pip"] = mv.pip ? py::cast(*mv.pip) : py::none();
            md["point"] = mv.point ? py::cast(*mv.point) : py::none();
            md["verified"] = mv.verified;
            if (mv.kind == planning::MoveKind::Transit) md["planner"] = mv.planner;
            moves.append(md);
          }
          d["order"] = order;
          d["moves"] = moves;
          out.append(d);
        }
        return out;
      })
      .def_property_readonly("cycle_time_s", [](const PyPlan& p) {
        const auto& c = p.plan.sequence.cycle;
        py::dict d;
        d["total"] = c.total;
        d["setup_changes"] = c.setupChanges;
        d["index_changes"] = c.indexChanges;
        d["moves"] = c.moves;
        d["probing"] = c.probing;
        d["lower_bound"] = p.plan.sequence.lowerBound;
        d["optimal"] = p.plan.sequence.optimal;
        return d;
      })
      .def_property_readonly("cover", [](const PyPlan& p) {
        const auto& c = p.plan.plan.cover;
        py::dict d;
        d["solver"] = c.solver;
        d["size"] = c.size;
        d["cost"] = c.cost;
        d["lower_bound"] = c.bent ? c.setupLowerBound : c.lowerBound;
        d["optimal"] = c.optimal;
        d["status"] = toString(c.status);
        d["note"] = c.note;
        if (c.bent) {
          d["orientations"] = c.orientations;
          d["tilt_deg"] = c.tiltDeg;
        }
        d["clearance_deg"] = c.clearanceDeg;
        py::list levels;
        for (const auto& l : c.levels) {
          py::dict level;
          level["level"] = l.name;
          level["value"] = l.value;
          level["proven"] = l.proven;
          levels.append(level);
        }
        d["levels"] = levels;
        return d;
      })
      .def_property_readonly("margins", [](const PyPlan& p) {
        py::dict out;
        for (const auto& [f, margin] : p.plan.margins) {
          py::dict d;
          d["clearance_mm"] = margin.clearanceMm;
          d["margin_deg"] = margin.angleRad ? py::cast(*margin.angleRad * 180 / M_PI) : py::none();
          d["marginal"] = margin.marginal;
          out[py::str(p.name(f))] = d;
        }
        return out;
      })
      .def_property_readonly("blockers", [](const PyPlan& p) {
        py::dict out;
        for (const auto& [f, list] : p.plan.blockers) {
          py::list l;
          for (const auto& b : list) {
            py::dict d;
            d["body"] = b.body;
            d["role"] = toString(b.role);
            d["blocked_solid_angle_sr"] = b.blockedSolidAngle;
            d["alone_leaves_accessible"] = b.aloneLeavesAccessible;
            l.append(d);
          }
          out[py::str(p.name(f))] = l;
        }
        return out;
      })
      .def_property_readonly("unapproachable", [](const PyPlan& p) {
        std::vector<std::string> n;
        for (auto f : p.plan.plan.unapproachable) n.push_back(p.name(f));
        return n;
      })
      .def_property_readonly("warnings", [](const PyPlan& p) { return p.warnings; })
      .def_property_readonly("accessible_count", [](const PyPlan& p) { return p.plan.accessibleCount(); })
      .def("__repr__", [](const PyPlan& p) {
        return "<vantage.InspectionPlan " + std::string(p.plan.status == planning::PlanStatus::Complete ? "complete" : "interrupted") +
               ": " + std::to_string(p.problem.features.size()) + " features, " + std::to_string(p.plan.accessibleCount()) +
               " accessible, " + std::to_string(p.plan.plan.cover.size) + " setups>";
      });

  py::class_<PyCalibration>(m, "CalibrationPlan",
                            "A station plan: the observation positions, the visibility matrix, the stations.")
      .def_property_readonly("status", [](const PyCalibration& p) {
        return p.plan.status == planning::PlanStatus::Complete ? "complete" : "interrupted";
      })
      .def_property_readonly("stopped_in", [](const PyCalibration& p) { return p.plan.stoppedIn; })
      .def_property_readonly("targets", [](const PyCalibration& p) {
        py::list out;
        for (std::size_t j = 0; j < p.problem.targets.size(); ++j) {
          const auto& t = p.problem.targets[j];
          py::dict d;
          d["name"] = t.name;
          d["point"] = vec3(t.point);
          d["seen"] = j < p.plan.seen.size() && p.plan.seen.test(j);
          d["inside"] = j < p.plan.insideOf.size() && !p.plan.insideOf[j].empty() ? py::cast(p.plan.insideOf[j]) : py::none();
          const int s = j < p.plan.cover.stationOf.size() ? p.plan.cover.stationOf[j] : -1;
          d["station"] = s >= 0 ? py::cast(s) : py::none();
          const auto& u = p.plan.uncertainty;
          d["uncertainty"] = j < u.targets.size() && std::isfinite(u.targets[j]) ? py::cast(u.targets[j]) : py::none();
          d["network_uncertainty"] = j < u.network.size() && std::isfinite(u.network[j]) ? py::cast(u.network[j]) : py::none();
          out.append(d);
        }
        return out;
      }, "Per target: name, point, seen, inside (a body or None), station (an index into stations, or None), "
         "uncertainty and network_uncertainty (expanded, k = 2, from its station and in the network's frame, or None).")
      .def_property_readonly("positions", [](const PyCalibration& p) { return vec3Array(p.plan.positions); },
                             "The observation positions, an (n, 3) array.")
      .def_property_readonly("visibility", [](const PyCalibration& p) {
        const auto& rows = p.plan.matrix.rows;
        const auto t = static_cast<py::ssize_t>(p.plan.matrix.targets);
        py::array_t<bool> a({static_cast<py::ssize_t>(rows.size()), t});
        auto cells = a.mutable_unchecked<2>();
        for (std::size_t i = 0; i < rows.size(); ++i)
          for (py::ssize_t j = 0; j < t; ++j) cells(static_cast<py::ssize_t>(i), j) = rows[i].test(static_cast<std::size_t>(j));
        return a;
      }, "visibility[i, j]: target j is seen from position i (a boolean array).")
      .def_property_readonly("stations", [](const PyCalibration& p) {
        py::list out;
        const auto& c = p.plan.cover;
        for (std::size_t s = 0; s < c.stations.size(); ++s) {
          py::dict d;
          d["position"] = c.stations[s];
          d["point"] = vec3(p.plan.positions[c.stations[s]]);
          py::list measures, sees;
          for (auto j : c.assignment[s]) measures.append(p.name(j));
          for (std::size_t j = 0; j < p.problem.targets.size(); ++j)
            if (p.plan.matrix.rows[c.stations[s]].test(j)) sees.append(p.name(j));
          d["targets"] = measures;
          d["sees"] = sees;
          out.append(d);
        }
        return out;
      }, "Per station: position (its index), point, targets (measured from it), sees.")
      .def_property_readonly("cover", [](const PyCalibration& p) {
        const auto& c = p.plan.cover;
        py::dict d;
        d["solver"] = c.solver;
        d["size"] = c.stations.size();
        d["lower_bound"] = c.lowerBound;
        d["optimal"] = c.optimal();
        d["status"] = toString(c.status);
        d["note"] = c.note;
        d["candidates"] = c.candidates;
        d["registration"] = c.registration;
        d["connected"] = c.connected;
        py::list links;
        for (const auto& l : c.links) {
          py::dict ld;
          ld["stations"] = py::make_tuple(l.a, l.b);
          py::list shared;
          for (auto k : l.shared) shared.append(p.plan.references[k].name);
          ld["shared"] = shared;
          links.append(ld);
        }
        d["links"] = links;
        return d;
      }, "The cover: solver, size, lower_bound, optimal, status, note, candidates; registration (a network was "
         "asked for), connected, links (per linked pair of stations: stations (indices into stations), shared "
         "(the reference points both see)).")
      .def_property_readonly("spacing", [](const PyCalibration& p) {
        const auto& s = p.plan.spacing;
        py::dict d;
        d["spacing"] = s.spacing > 0 ? py::cast(s.spacing) : py::none();
        d["bound"] = s.bound > 0 ? py::cast(s.bound) : py::none();
        d["bound_met"] = s.boundMet;
        d["reason"] = s.reason;
        d["delta_min"] = s.gap ? py::cast(s.gap->delta) : py::none();
        py::list rounds;
        for (const auto& r : p.plan.rounds) {
          py::dict rd;
          rd["spacing"] = r.spacing > 0 ? py::cast(r.spacing) : py::none();
          rd["new_positions"] = r.newPositions;
          rd["positions"] = r.positions;
          rd["targets_seen"] = r.targetsSeen;
          rounds.append(rd);
        }
        d["rounds"] = rounds;
        return d;
      }, "How the positions were placed: spacing, bound, bound_met, reason, delta_min, rounds.")
      .def_property_readonly("unseen", [](const PyCalibration& p) {
        py::list out;
        for (const auto& u : p.plan.unseen) {
          py::dict d;
          d["name"] = p.name(u.target);
          d["reason"] = u.reason;
          d["admissible_positions"] = u.admissiblePositions;
          d["blocked_by"] = u.blockedBy;
          out.append(d);
        }
        return out;
      })
      .def_property_readonly("warnings", [](const PyCalibration& p) { return p.plan.warnings; })
      .def("__repr__", [](const PyCalibration& p) {
        return "<vantage.CalibrationPlan " + std::string(p.plan.status == planning::PlanStatus::Complete ? "complete" : "interrupted") +
               ": " + std::to_string(p.problem.targets.size()) + " targets, " + std::to_string(p.plan.seen.count()) + " seen, " +
               std::to_string(p.plan.positions.size()) + " positions, " + std::to_string(p.plan.cover.stations.size()) + " stations>";
      });

  m.def("_plan_inspection", &planInspection, py::arg("scene"), py::arg("features"), py::arg("sections"),
        py::arg("candidates"), py::arg("blockers"), py::arg("progress"));
  m.def("_run", &run, py::arg("config"), py::arg("progress"), py::arg("allow_config_plugins"));
  m.def("_run_to_folder", &runToFolder, py::arg("config"), py::arg("out"), py::arg("images"), py::arg("allow_config_plugins"));
}

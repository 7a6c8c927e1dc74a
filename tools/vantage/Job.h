#pragma once
// The jobs behind `vantage run` (inspection and calibration planning), shared by the CLI, the
// Python module and the end-to-end tests: each reads its config into a problem of the planning
// library and writes the plan as a report.
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vantage/Approach.h"
#include "vantage/Config.h"
#include "vantage/CubeMap.h"
#include "vantage/Feature.h"
#include "vantage/Guard.h"
#include "vantage/MeshLoader.h"
#include "vantage/PluginHost.h"
#include "vantage/Progress.h"
#include "vantage/Scene.h"
#include "vantage/planning/Calibration.h"
#include "vantage/planning/Distribution.h"
#include "vantage/planning/Inspection.h"
#include "Limits.h"
#include "OutputFolder.h"
#include "vantage/Exporter.h"

namespace vantage::app {

/// Length units a config may use; factor to millimetres.
double unitToMillimetres(const ConfigNode& node);

struct SceneSetup {
  Scene scene;
  std::vector<nlohmann::json> bodyReports;
  std::string loaderName, loaderVersion;
};

/// Reads `scene.bodies` (meshes through the `loader` plugin, inline boxes), with transforms and units.
/// The first loaded mesh plugin (by name) whose extensions() list the file's extension, with its
/// defaults; null when none does.
std::shared_ptr<MeshLoader> meshLoaderFor(PluginHost& host, const std::filesystem::path& file);

/// The triangles [first, first + count) of a mesh (an assembly part's range), with only the
/// vertices they use.
TriangleMesh triangleRange(const TriangleMesh& mesh, std::size_t first, std::size_t count);

SceneSetup loadScene(const ConfigNode& root, PluginHost& host, double configUnitMm, ProgressReporter& progress);

/// Coordinates are taken within 1e7 mm (10 km) of the origin: the backends compute in single
/// precision (Embree, OpenGL), which beyond it loses millimetres and, far enough, aborts.
constexpr double kCoordinateLimitMm = 1e7;
/// A config error at `at` when the point (in mm) lies beyond kCoordinateLimitMm.
void checkReach(const ConfigNode& at, const Vec3& pointMm);

/// A feature the job leaves out, with why: the rest is planned, and the run exits with 6.
struct LeftOut {
  std::string name, reason;
  int line = 0;  ///< of its entry in the config
};

/// Reads `features` against a loaded scene, sampling face features; shows progress by feature
/// and stops (InterruptedError) between features when `stop` says so. A face feature that cannot
/// be sampled (too small for its inset, no area) is a config error, or, given `leftOut`, is left
/// out and listed there (at least one feature must remain).
std::vector<Feature> loadFeatures(const ConfigNode& root, const Scene& scene, const Termination& stop = Termination(),
                                  ProgressReporter& progress = NullProgress::instance(), std::vector<LeftOut>* leftOut = nullptr);

/// One approach verification the inspection planner made (vantage/planning/Inspection.h).
using planning::ApproachEvent;

struct RunOptions {
  std::filesystem::path outputOverride;  ///< --out
  bool validateOnly = false;
  bool images = true;
  /// --allow-config-plugins: load the plugins of the config's plugin_path folders even when they
  /// are not trusted (docs/plugins.md, "Trust").
  bool allowConfigPlugins = false;
  /// Called after every approach verification of the inspection job (in the job's thread).
  std::function<void(const ApproachEvent&)> approachObserver;
  /// `run` under an MPI launcher (Mpi.h): rank 0 plans with the cones and visibility rows dealt
  /// over the ranks; another rank reads the job, serves rank 0 and writes nothing.
  std::shared_ptr<planning::Cluster> cluster;
};

struct RunResult {
  std::filesystem::path report;  ///< empty when validating
  nlohmann::json summary;        ///< a few headline figures for the CLI
};

/// Parses and runs (or only validates) a config. Throws vantage::Error subclasses.
RunResult runConfig(const std::filesystem::path& configFile, PluginHost& host, ProgressReporter& progress,
                    const RunOptions& options);

RunResult runInspection(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);

using Clock = std::chrono::steady_clock;

/// What every job holds besides its planning problem: read the same way by each (openJob(),
/// loadJobScene(), closeJob()), for its report.
struct JobCommon {
  SceneSetup scene;     ///< the bodies' reports and the loader (its scene moved into the problem)
  std::string units;    ///< the config's length unit, as it names it
  double unitMm = 1.0;  ///< millimetres per config unit
  ResourceLimits limits;
  MemoryEstimate memory;
  Termination stop;  ///< the interrupt and limits.time_s, counted from `started`
  std::filesystem::path outDir;
  bool images = true;
  std::vector<std::shared_ptr<PlanExporter>> exporters;
  Clock::time_point started, read;
};

/// The opening of every job's reading: the clock started; only the job's own sections and those
/// every job has (task, units, scene, output, loader, plugin_path, limits, exports) allowed; the
/// limits and their termination (the time limit counts from here: loading is part of the job);
/// the units; the output folder and pictures (the `output` section with the command line's).
void openJob(const ConfigNode& root, const std::vector<std::string>& sections, const RunOptions& options, JobCommon& job);
/// The scene of the config (loadScene), held for the problem; its bodies' reports stay in the job.
std::shared_ptr<const Scene> loadJobScene(const ConfigNode& root, PluginHost& host, ProgressReporter& progress,
                                          JobCommon& job);
/// The close of every job's reading: the exporters, the memory estimate checked against
/// limits.memory_mb, the time reading ended.
void closeJob(const ConfigNode& root, PluginHost& host, const std::string& reportSchema, MemoryEstimate memory,
              JobCommon& job);

/// An inspection config read into a planning problem (the YAML adapter of the planning library),
/// with what the report needs besides: checked as run would check it, before any work.
struct InspectionJob : JobCommon {
  planning::InspectionProblem problem;
  std::vector<LeftOut> leftOut;
  std::vector<std::string> warnings;  ///< inputWarnings()
};

/// `setups`: {from: stable | axes | list | any, directions, margin, max_probe_angle_deg} (docs/config.md);
/// without the section, stable poses, or any direction when the config has `candidates` (which
/// apply to from: any only). Lengths in the config's units; `unitMm` scales the defaults.
planning::SetupOptions readSetups(const ConfigNode& root, double unitMm);
/// `machine`: {table, clearance, approach_distance, move_speed, acceleration, probing_speed,
/// index_time, setup_change_time, volume} (docs/config.md), the same way.
planning::MachineModel readMachine(const ConfigNode& root, double unitMm);
/// The config's `sequence` section (docs/config.md): how each setup's points are ordered.
planning::SequenceOptions readSequence(const ConfigNode& root);

/// Reads and checks an inspection config: plugins, scene, features, candidates, limits (config
/// errors at their lines; a ProblemError of the planning library at its section's line).
InspectionJob readInspection(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);

/// YAML to JSON for echoing configs (numbers, booleans and .inf kept as such).
nlohmann::json yamlToJson(const YAML::Node& node);
/// The config as the report echoes it (yamlToJson), or, when it has over 500,000 values with its
/// aliases expanded (a 1 MB file can stand for hundreds of MB), a note saying so and naming the file.
nlohmann::json configEcho(const ConfigNode& root);
/// The fields every report and benchmark file opens with: its schema, the version that wrote it,
/// the task (when given), the config's file and the config as echoed (configEcho).
nlohmann::json reportHeader(const std::string& schema, const ConfigNode& root, const std::string& task = {});
/// A unit vector or a point as [x, y, z].
nlohmann::json toJson(const Vec3& v);

/// Writes a cube-map bitmap as an unfolded cross (4N x 3N) PNG; free pixels light.
void writeCubeCrossPng(const std::filesystem::path& file, const CubeBitmap& free, const std::vector<Vec3>& marks);

/// `vantage bench`: every backend of the config's `bench` section on its inspection job, or,
/// when the section lists `planners`, every approach planner on the job's verifications.
RunResult runBench(const std::filesystem::path& configFile, PluginHost& host, ProgressReporter& progress,
                   const RunOptions& options);

/// The other kinds' benchmarks behind `vantage bench` (BenchKinds.cpp): visibility backends and
/// set-cover solvers on a calibration config (`bench: {visibility, solvers}`), mesh loaders on
/// any (`bench: {loaders}`), and a suite of bench configs (`bench: {suite}`).
RunResult runCalibrationBench(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);
RunResult runLoaderBench(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);
RunResult runBenchSuite(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);
/// bench.html beside bench.json: its rows as tables by kind, with SVG plots (speed against
/// problem size per kind, mismatch against the reference) written beside it and drawn in the page.
void writeBenchSummary(OutputFolder& folder, const nlohmann::json& bench);
/// The approach-planner benchmark behind `vantage bench` (a `bench: {planners: [...]}` section).
RunResult runApproachBench(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);

/// Loads a config and discovers plugins: the host's trusted folders, and the config's plugin_path
/// folders when each is trusted already or `allowConfigPlugins` is set (else a config error at the
/// folder's line, before any code is loaded).
ConfigNode openConfig(const std::filesystem::path& configFile, PluginHost& host, bool allowConfigPlugins);
/// The same for a config already parsed (from text: the Python module's dicts).
ConfigNode openConfig(ConfigNode root, PluginHost& host, bool allowConfigPlugins);

/// A calibration config read into a planning problem, with what the report needs besides:
/// checked as run would check it, before any work.
struct CalibrationJob : JobCommon {
  planning::CalibrationProblem problem;
  /// The error model as the config gives it: range µm, range µm/m, angle µrad (for the report).
  std::array<double, 3> errorModelGiven{10, 1, 6};
};

/// Reads and checks a calibration config: plugins, scene, targets, observation space, instrument,
/// limits (config errors at their lines; a ProblemError of the planning library at its section's).
CalibrationJob readCalibration(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);

/// Writes a finished calibration plan into the job's folder: report.json (vantage.calibration/1),
/// the pictures, the HTML page and the exporters' files.
RunResult writeCalibrationReport(const ConfigNode& root, const CalibrationJob& job, const planning::CalibrationPlan& plan,
                                 OutputFolder& out, ProgressReporter& progress);

/// readCalibration(), planCalibration() and writeCalibrationReport(); a stopped plan leaves a
/// partial report saying so and throws InterruptedError.
RunResult runCalibration(const ConfigNode& root, PluginHost& host, ProgressReporter& progress, const RunOptions& options);

/// The report's `mpi` section of a distributed run: {ranks, busy_s, chunks} (docs/report.md);
/// null for a run of one process.
nlohmann::json clusterReport(const planning::Cluster* cluster);

/// A plugin's name, version and parameter values for reports.
nlohmann::json pluginJson(const Plugin& plugin);

/// The `output` section ({dir, images}) with the command line's --out and --no-images applied.
std::filesystem::path outputDir(const ConfigNode& root, const RunOptions& options, bool& images);

/// Writes a JSON report, pretty-printed, whole or not at all (writeFileAtomically); a Runtime
/// error when the file cannot be written.
void writeJson(const std::filesystem::path& file, const nlohmann::json& value);

/// Creates the plugin a config section chose; inconsistent parameters become config errors at
/// the parameter's line. Backends, solvers and verifiers are put behind the guard that checks
/// what they return, unless `guard` is false (the planning library guards its plugins itself).
template <class Interface, bool guard = true>
std::shared_ptr<Interface> createChosen(PluginHost& host, const PluginChoice& choice, const ConfigNode& section) {
  try {
    auto made = host.create<Interface>(choice.kind, choice.name, choice.params);
    if constexpr (guard && requires { guarded(made); }) return guarded(std::move(made));
    else return made;
  } catch (const ParameterError& e) {
    ConfigNode at = section["params"][e.parameter()];
    if (!at.defined()) at = section;
    at.fail(e.what());
  }
}

/// An RGB picture with the few drawing operations the reports need, saved as PNG.
class Canvas {
 public:
  Canvas(int width, int height, std::array<std::uint8_t, 3> background = {255, 255, 255});
  int width() const { return w_; }
  int height() const { return h_; }
  void pixel(int x, int y, std::array<std::uint8_t, 3> c);
  void fillTriangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c, std::array<std::uint8_t, 3> colour);
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, std::array<std::uint8_t, 3> colour);
  void disc(const Eigen::Vector2d& centre, double radius, std::array<std::uint8_t, 3> colour);
  void save(const std::filesystem::path& file) const;

 private:
  int w_, h_;
  std::vector<std::uint8_t> rgb_;
};

/// The colour of a setup in the pictures and the HTML report (-1: not planned).
std::array<std::uint8_t, 3> setupColour(int setup);
/// Every body seen from direction `from` (orthographic, fitted), rendered offscreen (OSMesa): the
/// faces of face features in the colour of the setup that measures them (setupOf[f], -1 for
/// none), point features as dots.
void renderPlanPicture(const std::filesystem::path& file, const Scene& scene, const std::vector<Feature>& features,
                       const std::vector<int>& setupOf, const Vec3& from, int width = 800, int height = 600);
/// A cone's free directions as an equirectangular map (longitude across, latitude up) and as a
/// sphere seen from the first mark (else from (1, -1.3, 1)); `marks` (e.g. the setup direction)
/// as red crosses.
void writeConeMapPng(const std::filesystem::path& file, const CubeBitmap& free, const std::vector<Vec3>& marks);
void writeConeSpherePng(const std::filesystem::path& file, const CubeBitmap& free, const std::vector<Vec3>& marks);
/// report.html beside report.json: one self-contained page (pictures embedded) with the summary,
/// the tables and the pictures of an inspection or calibration report.
/// `viewer`: the 3-D view's data beyond the report (Viewer.h), null for none.
void writeHtmlReport(const std::filesystem::path& outDir, const nlohmann::json& report, const nlohmann::json& viewer);
/// Text made safe in HTML: & < > " written as entities.
std::string htmlEscape(const std::string& text);

/// Safe file name part.
std::string fileStem(const std::string& name);
/// Checks, before any work, that `name` gives picture files of its own: at most 200 bytes, and
/// no other name of `stems` cleans to the same stem ("a/b" and "a_b"); a config error at `at`.
void claimFileStem(std::map<std::string, std::string>& stems, const std::string& name, const ConfigNode& at,
                   const std::string& what);

}  // namespace vantage::app

namespace vantage::app {
/// One row per face id of a mesh: triangles, area, area-weighted normal, centroid, flatness.
/// A row per face id: triangles, area, mean normal, centroid, planarity, and what the file says of
/// the face (name, colour, surface type, exact area, entity) where `faces` has it.
/// The `exports` section: each entry an exporter plugin ({plugin, params}) that reads reports of
/// `schema` (a config error otherwise).
std::vector<std::shared_ptr<PlanExporter>> loadExporters(const ConfigNode& root, PluginHost& host, const std::string& schema);
/// Runs them on the finished report, each into a stage of the folder whose files are then moved
/// in (OutputFolder::adopt: none may replace the job's own); returns the report's `exports` list
/// (plugin, files).
nlohmann::json runExporters(const std::vector<std::shared_ptr<PlanExporter>>& exporters, const nlohmann::json& report,
                            OutputFolder& out, ProgressReporter& progress);

nlohmann::json faceTable(const TriangleMesh& mesh, const std::vector<FaceInfo>& faces = {});

/// How a setup's program aligns the part, as the report holds it (docs/report.md,
/// `setups[].alignment`); the Python module gives the same.
nlohmann::json alignmentJson(const std::vector<Feature>& features, const planning::SetupAlignment& alignment);
}  // namespace vantage::app

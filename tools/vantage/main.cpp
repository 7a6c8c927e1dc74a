// vantage: the command-line front end. Exit codes (docs/cli.md): 0 success, 1 runtime failure,
// 2 usage, 3 configuration error, 4 input file error, 5 plugin error, 6 partial success (some
// features left out, named), 130 interrupted.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "Job.h"
#include "Mpi.h"
#include "vantage/MeshLoader.h"
#include "vantage/Termination.h"

namespace {

using namespace vantage;

class TerminalProgress final : public ProgressReporter {
 public:
  explicit TerminalProgress(bool quiet) : quiet_(quiet), tty_(isatty(STDERR_FILENO) != 0) {}
  void begin(const std::string& stage, std::size_t total) override {
    stage_ = stage;
    total_ = total;
    start_ = std::chrono::steady_clock::now();
    lastPrint_ = start_;
    lastFraction_ = -1;
    if (!quiet_ && !tty_) std::cerr << "[" << stage_ << "] started, " << total_ << " items\n";
    draw(0);
  }
  void advance(std::size_t done) override { draw(done); }
  void end() override {
    if (quiet_) return;
    const double s = elapsed();
    if (tty_) std::cerr << "\r\033[K";
    std::cerr << "[" << stage_ << "] done: " << total_ << " in " << std::fixed << std::setprecision(2) << s << " s\n";
    std::cerr.unsetf(std::ios::floatfield);
  }
  void message(const std::string& text) override {
    if (quiet_) return;
    if (tty_) std::cerr << "\r\033[K";
    std::cerr << text << "\n";
  }

 private:
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  void draw(std::size_t done) {
    if (quiet_ || total_ == 0) return;
    const double fraction = static_cast<double>(done) / static_cast<double>(total_);
    const auto now = std::chrono::steady_clock::now();
    if (tty_) {
      if (now - lastPrint_ < std::chrono::milliseconds(100) && done != total_ && done != 0) return;
      lastPrint_ = now;
      const double s = elapsed(), rate = s > 0 ? static_cast<double>(done) / s : 0;
      const double left = rate > 0 ? static_cast<double>(total_ - done) / rate : 0;
      const int width = 30, filled = static_cast<int>(fraction * width);
      std::cerr << "\r\033[K[" << stage_ << "] [" << std::string(static_cast<std::size_t>(filled), '#')
                << std::string(static_cast<std::size_t>(width - filled), '.') << "] " << done << "/" << total_ << "  "
                << std::fixed << std::setprecision(1) << rate << "/s  " << left << " s left" << std::flush;
      std::cerr.unsetf(std::ios::floatfield);
    } else if (fraction - lastFraction_ >= 0.25 && done > 0 && done < total_) {
      lastFraction_ = fraction;
      std::cerr << "[" << stage_ << "] " << done << "/" << total_ << "\n";
    }
  }
  bool quiet_, tty_;
  std::string stage_;
  std::size_t total_ = 0;
  std::chrono::steady_clock::time_point start_, lastPrint_;
  double lastFraction_ = -1;
};

void onSignal(int) { Termination::interrupt(); }

int usage(std::ostream& os, int code) {
  os << "usage: vantage <command> [options]\n\n"
        "commands:\n"
        "  run CONFIG [--out DIR] [--quiet] [--no-images]   run the job a YAML config describes\n"
        "  validate CONFIG                                  check a config (keys, plugins, files, features)\n"
        "  bench CONFIG [--out DIR] [--quiet]               time the backends (or approach planners) its bench section lists\n"
        "  plugins [--verbose]                              list plugins, their kind, version and load state\n"
        "  faces MESH [--json]                              list a mesh's face ids (area, normal, centroid)\n"
        "  --version, --help\n\n"
        "options of every command:\n"
        "  --plugin-path DIR         trust DIR and load its plugins (may be repeated)\n"
        "options of run, validate and bench:\n"
        "  --allow-config-plugins    load the plugins of the config's plugin_path folders, trusted or not\n\n"
        "plugins are loaded from trusted folders only: next to the program (../lib/vantage/plugins),\n"
        "VANTAGE_PLUGIN_PATH (colon-separated), ~/.config/vantage/plugin-path and --plugin-path; a\n"
        "config's plugin_path must name one of them, or be allowed with --allow-config-plugins.\n"
        "exit codes: 0 ok, 1 runtime failure, 2 usage, 3 config error, 4 input file error,\n"
        "            5 plugin error, 6 partial (features left out, named), 130 interrupted\n";
  return code;
}

int listPlugins(PluginHost& host, bool verbose) {
  host.discover();
  std::cout << "search path:\n";
  for (const auto& p : host.searchPath()) std::cout << "  " << p.string() << "\n";
  // The name column is as wide as the longest name, plus two spaces.
  std::size_t nameWidth = 16;
  for (const auto& r : host.records()) nameWidth = std::max(nameWidth, r.name.size() + 2);
  const int nw = static_cast<int>(nameWidth);
  std::cout << "\n" << std::left << std::setw(14) << "KIND" << std::setw(nw) << "NAME" << std::setw(9) << "VERSION"
            << std::setw(20) << "STATE" << "LIBRARY\n";
  int bad = 0;
  for (const auto& r : host.records()) {
    std::cout << std::setw(14) << (r.kind.empty() ? "-" : r.kind) << std::setw(nw) << r.name << std::setw(9)
              << (r.version.empty() ? "-" : r.version) << std::setw(20) << toString(r.state) << r.file.filename().string()
              << "\n";
    if (r.state != LoadState::Loaded) {
      ++bad;
      std::cout << "    why: " << r.message << "\n";
    }
    if (verbose && r.state == LoadState::Loaded) {
      std::cout << "    " << r.description << "\n    interface " << r.interfaceId << "\n";
      for (const auto& p : r.parameters)
        std::cout << "    - " << p.name << " (" << toString(p.type) << ", default " << p.defaultText() << ", "
                  << p.rangeText() << "): " << p.description << "\n";
    }
  }
  if (host.records().empty()) std::cout << "(no plugin found)\n";
  return 0;
}

int listFaces(PluginHost& host, const std::string& file, bool asJson) {
  host.discover();
  const auto loader = app::meshLoaderFor(host, file);
  if (!loader)
    throw InputError(file, "no loaded mesh plugin reads '" + std::filesystem::path(file).extension().string() +
                               "' files (vantage plugins lists them)");
  const auto loaded = loader->load(file);
  // One table per part of an assembly, else one.
  struct Table {
    std::string part;
    TriangleMesh mesh;
    nlohmann::json rows;
  };
  std::vector<Table> tables;
  if (loaded.parts.empty()) {
    tables.push_back({"", loaded.mesh, app::faceTable(loaded.mesh, loaded.faces)});
  } else {
    for (const auto& p : loaded.parts) {
      TriangleMesh m = app::triangleRange(loaded.mesh, p.firstTriangle, p.triangles);
      auto rows = app::faceTable(m, p.faces);
      tables.push_back({p.name, std::move(m), std::move(rows)});
    }
  }
  // The size, and what it suggests of the file's unit: mesh formats carry none (read as mm).
  const Box3 box = loaded.mesh.bounds();
  const Vec3 size = box.isEmpty() ? Vec3::Zero() : Vec3(box.max() - box.min());
  const double across = size.norm();
  const bool cad = loaded.diagnostics.faceIdSource == "b-rep";
  std::string unitHint;
  if (!cad && across > 0 && across < 1)
    unitHint = "the part is under 1 mm across: if the file is in metres, give its body `units: m`";
  else if (!cad && across > 1e5)
    unitHint = "the part is over 100 m across: if the file is in micrometres, give its body `units: um`";
  else if (!cad && across > 0 && across < 40)
    unitHint = "the part is under 40 mm across: if the file is in inches, give its body `units: in`";
  if (!unitHint.empty()) std::cerr << "vantage: note: " << unitHint << "\n";
  if (asJson) {
    if (loaded.parts.empty()) {
      std::cout << tables.front().rows.dump(1) << "\n";
    } else {
      nlohmann::json parts = nlohmann::json::array();
      for (const auto& t : tables) parts.push_back({{"part", t.part}, {"faces", t.rows}});
      std::cout << parts.dump(1) << "\n";
    }
    return 0;
  }
  std::cout << file << ": " << loaded.mesh.triangleCount() << " triangles, " << loaded.diagnostics.faces << " faces ("
            << loaded.diagnostics.faceIdSource << ", " << loader->pluginName() << ")";
  if (!loaded.parts.empty()) std::cout << ", " << loaded.parts.size() << " parts";
  std::cout << "\n";
  {
    std::ostringstream os;
    os << std::setprecision(6) << "size " << size.x() << " x " << size.y() << " x " << size.z() << " mm, from ["
       << box.min().x() << ", " << box.min().y() << ", " << box.min().z() << "] to [" << box.max().x() << ", "
       << box.max().y() << ", " << box.max().z() << "]"
       << (cad ? " (the file's own unit, converted to mm)" : " (the file carries no unit: read as mm)");
    std::cout << os.str() << "\n";
  }

  // A face as a program measures it: "plane", "bore D35.000 360deg", "boss D30.000 90deg", or "-".
  auto geometryText = [](const nlohmann::json& row) -> std::string {
    if (!row.contains("geometry")) return "-";
    const auto& g = row["geometry"];
    if (g.at("type") == "plane") return "plane";
    char text[64];
    std::snprintf(text, sizeof text, "%s D%.3f %.0fdeg", g.at("inner").get<bool>() ? "bore" : "boss", 2 * g.at("radius").get<double>(),
                  g.at("arc_deg").get<double>());
    return text;
  };
  auto vec = [](const nlohmann::json& v) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << "[" << v[0].get<double>() << ", " << v[1].get<double>() << ", "
       << v[2].get<double>() << "]";
    return os.str();
  };
  for (const auto& t : tables) {
    if (!t.part.empty()) std::cout << "\npart " << t.part << ": " << t.mesh.triangleCount() << " triangles\n";
    std::cout << std::left << std::setw(6) << "ID" << std::setw(6) << "TRIS" << std::setw(14) << "AREA" << std::setw(30)
              << "NORMAL" << std::setw(34) << "CENTROID" << std::setw(8) << "PLANAR" << std::setw(11) << "SURFACE"
              << std::setw(24) << "GEOMETRY" << "NAME\n";
    for (const auto& row : t.rows)
      std::cout << std::setw(6) << row["id"].get<int>() << std::setw(6) << row["triangles"].get<std::size_t>() << std::setw(14)
                << row["area"].get<double>() << std::setw(30) << vec(row["normal"]) << std::setw(34) << vec(row["centroid"])
                << std::setw(8) << (row["planar"].get<bool>() ? "yes" : "no") << std::setw(11)
                << row.value("surface", std::string("-")) << std::setw(24) << geometryText(row) << row.value("name", std::string("")) << "\n";
  }
  return 0;
}

/// The arguments of run, validate and bench: the CONFIG and each command's options (run: --out,
/// --quiet, --no-images; validate: --quiet, --no-images; bench: --out, --quiet). None, with the
/// reason said, when they do not parse.
struct JobArgs {
  app::RunOptions options;
  bool quiet = false;
  std::string config;
};

std::optional<JobArgs> jobArgs(const std::vector<std::string>& args, bool allowConfigPlugins) {
  const std::string& cmd = args[0];
  JobArgs out;
  out.options.allowConfigPlugins = allowConfigPlugins;
  out.options.validateOnly = cmd == "validate";
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--quiet" || args[i] == "-q") out.quiet = true;
    else if (args[i] == "--no-images" && cmd != "bench") out.options.images = false;
    else if (args[i] == "--out" && i + 1 < args.size() && cmd != "validate") out.options.outputOverride = args[++i];
    else if (!args[i].empty() && args[i][0] != '-' && out.config.empty()) out.config = args[i];
    else {
      std::cerr << "vantage: unexpected argument '" << args[i] << "'\n";
      return std::nullopt;
    }
  }
  if (out.config.empty()) {
    std::cerr << "vantage: " << cmd << " needs a CONFIG file\n";
    return std::nullopt;
  }
  return out;
}

// The command line's work; `cluster`: the processes of an MPI launch (Mpi.h), or none.
int runMain(int argc, char** argv, const std::shared_ptr<planning::Cluster>& cluster) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return usage(std::cerr, 2);
  // Options every command takes, wherever they stand.
  std::vector<std::string> trusted;
  bool allowConfigPlugins = false;
  for (std::size_t i = 1; i < args.size();) {
    if (args[i] == "--plugin-path") {
      if (i + 1 >= args.size()) {
        std::cerr << "vantage: --plugin-path needs a folder\n";
        return usage(std::cerr, 2);
      }
      trusted.push_back(args[i + 1]);
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
    } else if (args[i].rfind("--plugin-path=", 0) == 0) {
      trusted.push_back(args[i].substr(14));
      args.erase(args.begin() + static_cast<long>(i));
    } else if (args[i] == "--allow-config-plugins" && (args[0] == "run" || args[0] == "validate" || args[0] == "bench")) {
      allowConfigPlugins = true;
      args.erase(args.begin() + static_cast<long>(i));
    } else {
      ++i;
    }
  }
  const std::string cmd = args[0];
  // Under an MPI launcher only `run` is dealt over the ranks; rank 0 does every other command.
  const bool worker = cluster && cluster->rank() != 0;
  if (worker && cmd != "run") return 0;
  if (cmd == "--help" || cmd == "-h" || cmd == "help") return usage(std::cout, 0);
  if (cmd == "--version") {
    std::cout << "vantage " << VANTAGE_VERSION << " (plugin ABI " << kAbiVersion << ")\n";
    return 0;
  }
  try {
    PluginHost host;
    for (const auto& folder : trusted) host.addSearchPath(folder);
    if (cmd == "plugins") {
      bool verbose = false;
      for (std::size_t i = 1; i < args.size(); ++i) {
        if (args[i] == "--verbose" || args[i] == "-v") verbose = true;
        else return usage(std::cerr, 2);
      }
      return listPlugins(host, verbose);
    }
    if (cmd == "faces") {
      if (args.size() < 2 || args.size() > 3 || (args.size() == 3 && args[2] != "--json")) return usage(std::cerr, 2);
      return listFaces(host, args[1], args.size() == 3);
    }
    if (cmd != "bench" && cmd != "run" && cmd != "validate") {
      std::cerr << "vantage: unknown command '" << cmd << "'\n";
      return usage(std::cerr, 2);
    }
    const std::optional<JobArgs> job = jobArgs(args, allowConfigPlugins);
    if (!job) return usage(std::cerr, 2);
    const app::RunOptions& options = job->options;
    const std::string& config = job->config;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    TerminalProgress progress(job->quiet);
    if (cmd == "bench") {
      auto result = app::runBench(config, host, progress, options);
      std::cout << "results: " << result.summary["results"] << "\nreport:  " << result.report.string() << "\n";
      return 0;
    }
    if (worker) {
      // Another rank: reads the same job, then computes what rank 0 deals; a job it cannot read
      // fails every chunk with why, so that rank 0 names this rank and the reason.
      app::RunOptions served = options;
      served.cluster = cluster;
      TerminalProgress quiet(true);
      try {
        app::runConfig(config, host, quiet, served);
      } catch (const std::exception& e) {
        const std::string why = e.what();
        cluster->serve([why](const std::string&, const std::string&, const std::string&) -> std::string {
          throw Error(ErrorKind::Runtime, "it could not read the job: " + why);
        });
      }
      return 0;
    }
    {  // run, validate
      app::RunOptions distributed = options;
      if (cmd == "run") distributed.cluster = cluster;
      auto result = app::runConfig(config, host, progress, distributed);
      const bool calibration = result.summary.value("task", "") == "calibration";
      if (options.validateOnly && result.summary.value("task", "") == "bench") {
        std::cout << config << ": valid (a bench suite of " << result.summary["configs"] << " configs, each valid)\n";
      } else if (options.validateOnly && calibration) {
        std::cout << config << ": valid (" << result.summary["bodies"] << " bodies, " << result.summary["targets"]
                  << " targets)\n";
      } else if (calibration) {
        const auto& s = result.summary;
        std::cout << "targets:   " << s["targets"] << " (" << s["seen"] << " seen from some position)\n"
                  << "positions: " << s["positions"] << "\n"
                  << "stations:  " << s["stations"] << (s["optimal"].get<bool>() ? " (proven optimal)" : " (not proven optimal)")
                  << "\nreport:    " << result.report.string() << "\n";
      } else if (options.validateOnly) {
        std::cout << config << ": valid (" << result.summary["bodies"] << " bodies, " << result.summary["features"]
                  << " features, " << result.summary["points"] << " points)\n";
        if (result.summary.value("left_out", 0) > 0) {
          std::cout << "left out: " << result.summary["left_out"] << " features (named above); a run plans the rest and exits with 6\n";
          return 6;
        }
      } else {
        const auto& s = result.summary;
        std::cout << "features: " << s["features"] << " (" << s["accessible"] << " measured by the plan)\n"
                  << "setups:   " << s["setups"] << (s["optimal"].get<bool>() ? " (proven optimal)" : " (not proven optimal)")
                  << "\n";
        if (s.contains("orientations"))
          std::cout << "probe orientations: " << s["orientations"] << " (" << s["pips"] << " PIPs, each checked exactly; "
                    << std::lround(s.value("tilt_deg", 0.0)) << " degrees of tilt from the ram in all)\n";
        if (s.value("pips", 0) > 0) {
          char line[160];
          std::snprintf(line, sizeof line, "clearance: %.1f degrees, the least of the PIPs' (%s)\n", s.value("clearance_deg", 0.0),
                        s.value("clearance_proven", false) ? "proven largest" : "not proven largest");
          std::cout << line;
        }
        if (s.contains("cycle_time_s")) {
          const auto& c = s["cycle_time_s"];
          char line[320];
          std::snprintf(line, sizeof line,
                        "cycle time: %.1f s (setup changes %.1f, head indexes %.1f, moves %.1f, probing %.1f; sequence %s)\n",
                        c["total"].get<double>(), c["setup_changes"].get<double>(), c["index_changes"].get<double>(),
                        c["moves"].get<double>(), c["probing"].get<double>(),
                        s["sequence_optimal"].get<bool>()
                            ? "proven optimal"
                            : ("within " + std::to_string(static_cast<int>(std::ceil(100 * s["sequence_gap"].get<double>()))) +
                               "% of its lower bound")
                                  .c_str());
          std::cout << line;
        }
        if (s.value("marginal", 0) > 0)
          std::cout << "marginal: " << s["marginal"]
                    << " planned features (a direction one pixel off the setup is blocked: see their clearance_mm)\n";
        std::cout << "report:   " << result.report.string() << "\n";
        bool partial = false;
        if (s.value("left_out", 0) > 0) {
          std::cout << "left out: " << s["left_out"] << " features (named in the report's left_out)\n";
          partial = true;
        }
        if (s.value("unmeasurable", 0) > 0) {
          std::cout << "unmeasurable: " << s["unmeasurable"]
                    << " accessible features no allowed setup measures (named above and in the report's inaccessible)\n";
          partial = true;
        }
        if (partial) return 6;
      }
      return 0;
    }
  } catch (const Error& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return e.exitCode();
  } catch (const std::bad_alloc&) {
    std::cerr << "vantage: error: out of memory: the job needs more than the machine could give (lower the resolution, "
                 "the number of points or the mesh's size, or set limits.memory_mb to be refused early)\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << "vantage: error: " << e.path1().string() << ": " << e.code().message() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "vantage: internal error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::shared_ptr<planning::Cluster> cluster;
  try {
    cluster = app::openCluster(argc, argv);
  } catch (const Error& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return e.exitCode();
  }
  const int code = runMain(argc, argv, cluster);
  return cluster ? app::closeCluster(*cluster, code) : code;
}

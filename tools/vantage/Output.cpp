#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include <png.h>

#include "Job.h"
#include "Limits.h"
#include "StageStop.h"
#include "vantage/Error.h"
#include "vantage/Files.h"

namespace fs = std::filesystem;

namespace vantage::app {

nlohmann::json toJson(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

nlohmann::json yamlToJson(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return nullptr;
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& item : node) a.push_back(yamlToJson(item));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : node) o[kv.first.Scalar()] = yamlToJson(kv.second);
      return o;
    }
    case YAML::NodeType::Scalar: {
      const std::string& s = node.Scalar();
      if (node.Tag() == "!") return s;  // quoted: keep as text
      std::int64_t i;
      if (YAML::convert<std::int64_t>::decode(node, i)) return i;
      double d;
      if (YAML::convert<double>::decode(node, d)) return std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(s);
      bool b;
      if (YAML::convert<bool>::decode(node, b)) return b;
      return s;
    }
  }
  return nullptr;
}

nlohmann::json reportHeader(const std::string& schema, const ConfigNode& root, const std::string& task) {
  nlohmann::json out = {{"schema", schema},
                        {"vantage_version", VANTAGE_VERSION},
                        {"config_file", root.source().file.string()},
                        {"config", configEcho(root)}};
  if (!task.empty()) out["task"] = task;
  return out;
}

nlohmann::json configEcho(const ConfigNode& root) {
  // Counted first (cheap: distinct nodes), so that a huge expansion is never converted.
  constexpr double kMaxValues = 500000;
  if (const double n = root.expandedValues(kMaxValues); n > kMaxValues)
    return {{"omitted", "the config, with its aliases expanded, has more than 500,000 values: not repeated here; it is " +
                            root.source().file.string()}};
  return yamlToJson(root.yaml());
}

std::string fileStem(const std::string& name) {
  std::string out;
  for (char c : name) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? "feature" : out;
}

void claimFileStem(std::map<std::string, std::string>& stems, const std::string& name, const ConfigNode& at,
                   const std::string& what) {
  const std::string stem = fileStem(name);
  // 200 leaves room for the longest suffix ("_sphere.png") and a temporary's prefix within 255.
  if (stem.size() > 200)
    at.fail("a " + what + " name gives the names of its picture files, so it may have at most 200 bytes; this one has " +
            std::to_string(stem.size()));
  const auto [it, fresh] = stems.emplace(stem, name);
  if (!fresh)
    at.fail("the " + what + "s '" + it->second + "' and '" + name + "' would write the same picture files (" + stem +
            "*.png): a file name keeps only letters, digits, '-' and '_'; rename one");
}

void writeCubeCrossPng(const fs::path& file, const CubeBitmap& free, const std::vector<Vec3>& marks) {
  const int n = free.resolution();
  const int scale = std::max(1, 128 / n);  // faces at least 128 pixels wide
  const int w = 4 * n * scale, h = 3 * n * scale;
  Canvas canvas(w, h);
  // Horizontal cross: +Y above +Z; -X, +Z, +X, -Z across; -Y below.
  const int origin[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
  auto put = [&](int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) { canvas.pixel(x, y, {r, g, b}); };
  for (int f = 0; f < 6; ++f)
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const bool ok = free.test(f, r, c);
        for (int i = 0; i < scale; ++i)
          for (int j = 0; j < scale; ++j)
            put((origin[f][0] * n + c) * scale + j, (origin[f][1] * n + r) * scale + i, ok ? 140 : 50, ok ? 210 : 50,
                ok ? 140 : 60);
      }
  for (const auto& d : marks) {
    const auto p = cubemap::locate(d, n);
    const int x = (origin[p.face][0] * n + p.col) * scale + scale / 2, y = (origin[p.face][1] * n + p.row) * scale + scale / 2;
    const int arm = std::max(3, n * scale / 24);
    for (int k = -arm; k <= arm; ++k) {
      put(x + k, y, 220, 30, 30);
      put(x, y + k, 220, 30, 30);
    }
  }
  canvas.save(file);
}

nlohmann::json pluginJson(const Plugin& p) {
  nlohmann::json params = nlohmann::json::object();
  for (const auto& [k, v] : p.parameters().all())
    std::visit(
        [&params, &k = k](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, double>) params[k] = std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(".inf");
          else params[k] = x;
        },
        v);
  return {{"name", p.pluginName()}, {"version", p.pluginVersion()}, {"params", params}};
}

fs::path outputDir(const ConfigNode& root, const RunOptions& options, bool& images) {
  fs::path outDir = "out";
  images = options.images;
  if (root["output"].defined()) {
    ConfigNode o = root["output"];
    o.allowOnly({"dir", "images", "raster_resolution", "viewer"});
    if (o["viewer"].defined()) o["viewer"].asBool();  // checked here, read by the job (viewerWanted)
    if (o["raster_resolution"].defined()) o["raster_resolution"].asInt(1, 1024);  // checked here, read by the job
    // Unlike input files, the output folder is relative to the working directory: running an
    // example from the repository root writes ./out/report.json.
    if (o["dir"].defined()) outDir = o["dir"].asString();
    if (o["images"].defined()) images = images && o["images"].asBool();
  }
  if (!options.outputOverride.empty()) outDir = options.outputOverride;
  return outDir;
}

void writeJson(const fs::path& file, const nlohmann::json& value) { writeFileAtomically(file, value.dump(1) + "\n"); }

Canvas::Canvas(int width, int height, std::array<std::uint8_t, 3> background)
    : w_(width), h_(height), rgb_(static_cast<std::size_t>(width) * height * 3) {
  for (std::size_t k = 0; k < rgb_.size(); k += 3) std::copy(background.begin(), background.end(), rgb_.begin() + static_cast<long>(k));
}

void Canvas::pixel(int x, int y, std::array<std::uint8_t, 3> c) {
  if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
  std::copy(c.begin(), c.end(), rgb_.begin() + static_cast<long>((static_cast<std::size_t>(y) * w_ + x) * 3));
}

void Canvas::fillTriangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                          std::array<std::uint8_t, 3> colour) {
  const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  if (area == 0 || !std::isfinite(area)) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
  const int x1 = std::min(w_ - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
  const int y1 = std::min(h_ - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
  auto edge = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, double x, double y) {
    return (q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x());
  };
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      const double e0 = edge(a, b, px, py), e1 = edge(b, c, px, py), e2 = edge(c, a, px, py);
      if ((e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0)) pixel(x, y, colour);
    }
}

void Canvas::line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, std::array<std::uint8_t, 3> colour) {
  const double len = (b - a).norm();
  if (!std::isfinite(len)) return;
  const int steps = std::max(1, static_cast<int>(std::ceil(len)));
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(k) / steps);
    pixel(static_cast<int>(std::floor(p.x())), static_cast<int>(std::floor(p.y())), colour);
  }
}

void Canvas::disc(const Eigen::Vector2d& c, double r, std::array<std::uint8_t, 3> colour) {
  for (int y = static_cast<int>(std::floor(c.y() - r)); y <= static_cast<int>(std::ceil(c.y() + r)); ++y)
    for (int x = static_cast<int>(std::floor(c.x() - r)); x <= static_cast<int>(std::ceil(c.x() + r)); ++x)
      if ((Eigen::Vector2d(x + 0.5, y + 0.5) - c).norm() <= r) pixel(x, y, colour);
}

void Canvas::save(const fs::path& file) const {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(w_);
  image.height = static_cast<png_uint_32>(h_);
  image.format = PNG_FORMAT_RGB;
  // Encoded in memory, then written whole (writeFileAtomically).
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, rgb_.data(), w_ * 3, nullptr))
    throw Error(ErrorKind::Runtime, "cannot encode " + file.string() + ": " + image.message);
  std::string bytes(size, '\0');
  if (!png_image_write_to_memory(&image, bytes.data(), &size, 0, rgb_.data(), w_ * 3, nullptr))
    throw Error(ErrorKind::Runtime, "cannot encode " + file.string() + ": " + image.message);
  bytes.resize(size);
  writeFileAtomically(file, bytes);
}

ConfigNode openConfig(const fs::path& configFile, PluginHost& host, bool allowConfigPlugins) {
  return openConfig(ConfigNode::loadFile(configFile), host, allowConfigPlugins);
}

ConfigNode openConfig(ConfigNode root, PluginHost& host, bool allowConfigPlugins) {
  if (root["plugin_path"].defined()) {
    ConfigNode pp = root["plugin_path"];
    pp.expectSequence();
    std::vector<fs::path> folders;
    for (std::size_t i = 0; i < pp.size(); ++i) {
      const fs::path dir = pp.at(i).asPath(true);
      // A config is data that travels with parts; the code its folders hold runs when they load.
      if (!allowConfigPlugins && !host.trusts(dir))
        pp.at(i).fail("the plugin folder " + dir.string() +
                      " is not trusted, and its libraries would run as soon as they load; run with "
                      "--allow-config-plugins if you trust this config, or trust the folder: --plugin-path " +
                      dir.string() + ", VANTAGE_PLUGIN_PATH or a line in " +
                      (PluginHost::userTrustFile().empty() ? std::string("~/.config/vantage/plugin-path")
                                                           : PluginHost::userTrustFile().string()));
      folders.push_back(dir);
    }
    for (const auto& dir : folders) host.addSearchPath(dir);
  }
  host.discover();
  return root;
}

RunResult runConfig(const fs::path& configFile, PluginHost& host, ProgressReporter& progress, const RunOptions& options) {
  ConfigNode root = openConfig(configFile, host, options.allowConfigPlugins);
  if (!root["task"].defined() && root["bench"].defined() && root["bench"].isMap() && root["bench"]["suite"].defined()) {
    // A bench suite (docs/cli.md, bench) has no job of its own: validate checks each config it lists.
    if (!options.validateOnly) root.fail("a bench suite has no task to run: run it with `vantage bench " + configFile.string() + "`");
    return runBenchSuite(root, host, progress, options);
  }
  const std::string task = root.require("task").asChoice({"inspection", "calibration"});
  // The tests' stop (StageStop.h); without VANTAGE_TEST_STOP_AT the progress goes straight on.
  const ConfigNode limitsNode = root["limits"];
  std::optional<StageStop> testStop =
      StageStop::fromEnvironment(progress, limitsNode.defined() && limitsNode.isMap() && limitsNode["time_s"].defined());
  ProgressReporter& shown = testStop ? static_cast<ProgressReporter&>(*testStop) : progress;
  try {
    if (task == "calibration") return runCalibration(root, host, shown, options);
    return runInspection(root, host, shown, options);
  } catch (const InterruptedError& e) {
    // Not a signal: the job's own time limit stopped it; say so.
    const ResourceLimits limits = loadLimits(root);
    if (!Termination::interrupted() && limits.timeSeconds > 0) {
      std::ostringstream ss;
      ss << "the time limit (limits.time_s = " << limits.timeSeconds << " s) was reached: " << e.what();
      throw InterruptedError(ss.str());
    }
    throw;
  }
}

}  // namespace vantage::app

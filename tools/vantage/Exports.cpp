// The `exports` section: exporter plugins run on the finished report.
#include "Job.h"

namespace vantage::app {

std::vector<std::shared_ptr<PlanExporter>> loadExporters(const ConfigNode& root, PluginHost& host, const std::string& schema) {
  std::vector<std::shared_ptr<PlanExporter>> out;
  ConfigNode list = root["exports"];
  if (!list.defined()) return out;
  list.expectSequence();
  for (std::size_t i = 0; i < list.size(); ++i) {
    ConfigNode entry = list.at(i);
    const PluginChoice choice = parsePluginChoice(entry, "export", host);
    auto exporter = createChosen<PlanExporter>(host, choice, entry);
    const auto schemas = exporter->schemas();
    if (std::find(schemas.begin(), schemas.end(), schema) == schemas.end()) {
      std::string known;
      for (const auto& s : schemas) known += (known.empty() ? "" : ", ") + s;
      entry.fail("exporter '" + choice.name + "' reads " + known + " reports, and this job writes " + schema);
    }
    out.push_back(std::move(exporter));
  }
  return out;
}

nlohmann::json runExporters(const std::vector<std::shared_ptr<PlanExporter>>& exporters, const nlohmann::json& report,
                            const std::filesystem::path& outDir, ProgressReporter& progress) {
  nlohmann::json done = nlohmann::json::array();
  for (const auto& e : exporters) {
    progress.message("exporting with " + e->pluginName());
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : e->write(report, outDir)) files.push_back(f.lexically_relative(outDir).generic_string());
    done.push_back({{"plugin", pluginJson(*e)}, {"files", files}});
  }
  return done;
}

}  // namespace vantage::app

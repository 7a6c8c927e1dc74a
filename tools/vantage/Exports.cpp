// The `exports` section: exporter plugins run on the finished report.
#include <map>

#include "Job.h"

namespace vantage::app {

std::vector<std::shared_ptr<PlanExporter>> loadExporters(const ConfigNode& root, PluginHost& host, const std::string& schema) {
  std::vector<std::shared_ptr<PlanExporter>> out;
  ConfigNode list = root["exports"];
  if (!list.defined()) return out;
  list.expectSequence();
  std::map<std::string, std::string> taken;  // an exporter's `file` -> who writes it
  for (const char* own : {"report.json", "report.html", "plan.png", "plan_below.png", "top.png"}) taken[own] = "the job";
  for (std::size_t i = 0; i < list.size(); ++i) {
    ConfigNode entry = list.at(i);
    const PluginChoice choice = parsePluginChoice(entry, "export", host);
    auto exporter = createChosen<PlanExporter>(host, choice, entry);
    // An exporter's output file, when its parameters name one, checked before any work: none may
    // replace the job's own files or another exporter's (OutputFolder::adopt enforces it too).
    if (choice.params.has("file")) {
      if (const auto* name = std::get_if<std::string>(&choice.params.all().at("file"))) {
        const std::string who = "exporter '" + choice.name + "' (exports entry " + std::to_string(i + 1) + ")";
        ConfigNode at = entry["params"].defined() && entry["params"]["file"].defined() ? entry["params"]["file"] : entry;
        const bool ours = name->rfind("cones/", 0) == 0 || name->rfind("targets/", 0) == 0 || (!name->empty() && (*name)[0] == '.');
        const auto [it, fresh] = taken.emplace(*name, who);
        if (ours || !fresh)
          at.fail("'" + *name + "' is written by " + (ours ? std::string("the job") : it->second) +
                  "; give this exporter another file name");
      }
    }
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
                            OutputFolder& out, ProgressReporter& progress) {
  nlohmann::json done = nlohmann::json::array();
  for (const auto& e : exporters) {
    progress.message("exporting with " + e->pluginName());
    const std::filesystem::path stage = out.stage();
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : out.adopt(stage, e->write(report, stage), e->pluginName()))
      files.push_back(f.lexically_relative(out.dir()).generic_string());
    done.push_back({{"plugin", pluginJson(*e)}, {"files", files}});
  }
  return done;
}

}  // namespace vantage::app

// The opening and close that the inspection and calibration jobs' readers share (Job.h).
#include "Job.h"
#include "Limits.h"
#include "StageStop.h"

namespace vantage::app {

void openJob(const ConfigNode& root, const std::vector<std::string>& sections, const RunOptions& options, JobCommon& job) {
  job.started = Clock::now();
  std::vector<std::string> allowed = {"task", "units", "scene", "output", "loader", "plugin_path", "limits", "exports"};
  allowed.insert(allowed.end(), sections.begin(), sections.end());
  root.allowOnly(allowed);
  job.limits = loadLimits(root);
  job.stop = jobTermination(job.limits) || StageStop::timeLimitPassed();  // the latter: the tests' stop
  job.unitMm = root["units"].defined() ? unitToMillimetres(root["units"]) : 1.0;
  job.units = root["units"].defined() ? root["units"].asString() : "mm";
  job.images = options.images;
  job.outDir = outputDir(root, options, job.images);
}

std::shared_ptr<const Scene> loadJobScene(const ConfigNode& root, PluginHost& host, ProgressReporter& progress,
                                          JobCommon& job) {
  job.scene = loadScene(root, host, job.unitMm, progress);
  auto scene = std::make_shared<const Scene>(std::move(job.scene.scene));
  job.scene.scene = Scene();
  return scene;
}

void closeJob(const ConfigNode& root, PluginHost& host, const std::string& reportSchema, MemoryEstimate memory,
              JobCommon& job) {
  job.exporters = loadExporters(root, host, reportSchema);
  job.memory = std::move(memory);
  checkMemory(job.limits, job.memory);
  job.read = Clock::now();
}

nlohmann::json clusterReport(const planning::Cluster* cluster) {
  if (!planning::distributed(cluster)) return nullptr;
  return {{"ranks", cluster->ranks()},
          {"busy_s", cluster->busySeconds()},
          {"chunks", cluster->chunksComputed()},
          {"tasks", cluster->chunksByTask()}};
}

}  // namespace vantage::app

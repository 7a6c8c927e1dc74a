#pragma once
// Exporters: a finished job's plan written for other tools (a CMM's DMIS program, ...). An
// exporter reads the job's report, the documented schema (docs/report.md), so that it needs
// nothing the report does not say, and a report from an earlier run can be exported again.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vantage/Plugin.h"

namespace vantage {

class PlanExporter : public Plugin {
 public:
  static constexpr const char* kInterfaceId = "vantage.PlanExporter/1";
  static constexpr const char* kKind = "export";  ///< what configs and manifests call the kind
  ~PlanExporter() override;
  /// The report schemas it reads ("vantage.inspection/1", ...).
  virtual std::vector<std::string> schemas() const = 0;
  /// Writes its files into `dir` (which exists) and returns their paths. Throws InputError when
  /// the report lacks what it needs.
  virtual std::vector<std::filesystem::path> write(const nlohmann::json& report, const std::filesystem::path& dir) const = 0;
};

}  // namespace vantage

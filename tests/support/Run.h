#pragma once
// Running configs and the CLI from tests.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include "Job.h"
#include "support/Fixtures.h"
#include "support/Shell.h"

namespace vantage::test {

using nlohmann::json;

/// A whole text file.
inline std::string readText(const std::filesystem::path& p) {
  std::ifstream is(p);
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

inline json readJson(const std::filesystem::path& p) {
  std::ifstream is(p);
  return json::parse(is);
}

inline json runToReport(const std::filesystem::path& config, const std::filesystem::path& out) {
  app::RunOptions opt;
  opt.outputOverride = out;
  auto r = app::runConfig(config, host(), NullProgress::instance(), opt);
  EXPECT_EQ(r.report, out / "report.json");
  return readJson(r.report);
}

/// Runs `vantage ARGS`; with a time limit, a run that hangs is killed and exits with 124.
/// `environment`: variables set for the run alone ("NAME=value ...", may be empty).
inline Cli cliWith(const std::string& environment, const std::string& args, int timeoutSeconds = 0) {
  const std::string limit = timeoutSeconds > 0 ? "timeout " + std::to_string(timeoutSeconds) + " " : "";
  return shell((environment.empty() ? "" : environment + " ") + limit + std::string(VANTAGE_BINARY_DIR) + "/bin/vantage " + args);
}

inline Cli cli(const std::string& args, int timeoutSeconds = 0) { return cliWith("", args, timeoutSeconds); }

}  // namespace vantage::test

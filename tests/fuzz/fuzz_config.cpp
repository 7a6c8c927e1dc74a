// libFuzzer target: the YAML configuration, as `vantage validate` reads it: parsed, every key,
// plugin and parameter checked, the scene loaded and the features resolved. The file is written
// two folders below a folder holding `data` (a link to the project's data), so the bundled
// examples' relative mesh paths (../../data/...) resolve from the seeds.
#include <system_error>

#include "FuzzSupport.h"
#include "Job.h"
#include "vantage/Error.h"
#include "vantage/Progress.h"

using namespace vantage;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto file = [] {
    const auto root = fuzz::scratch();
    std::error_code ec;
    std::filesystem::create_directory_symlink(VANTAGE_DATA_DIR, root / "data", ec);
    std::filesystem::create_directories(root / "configs" / "examples");
    return root / "configs" / "examples" / "input.yaml";
  }();
  fuzz::writeBytes(file, data, size);
  app::RunOptions options;
  options.validateOnly = true;
  try {
    (void)app::runConfig(file, fuzz::host(), NullProgress::instance(), options);
  } catch (const Error&) {
  }
  return 0;
}

// A library whose code runs the moment it is loaded, before any plugin symbol is looked up: what a
// hostile plugin_path folder would hold. It leaves a file where VANTAGE_TEST_CONSTRUCTOR_MARK says,
// so a test can tell whether the host opened it.
#include <cstdio>
#include <cstdlib>

namespace {
__attribute__((constructor)) void leaveAMark() {
  if (const char* mark = std::getenv("VANTAGE_TEST_CONSTRUCTOR_MARK")) {
    if (std::FILE* f = std::fopen(mark, "w")) {
      std::fputs("the constructor ran\n", f);
      std::fclose(f);
    }
  }
}
}  // namespace

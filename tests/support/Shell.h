#pragma once
// Running a shell command line and collecting its output: the tests' cli() (support/Run.h) and
// the conformance kit, which runs the `vantage` program beside it.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace vantage::test {

struct Cli {
  int exit;
  std::string out;
};

/// Runs a shell command line, its stderr with its stdout; the exit status and the output.
inline Cli shell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return {127, "cannot run: " + cmd};
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

}  // namespace vantage::test

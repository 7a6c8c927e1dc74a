#pragma once
// Shared by the libFuzzer targets: the plugin host, a scratch folder, and the rule every target
// enforces. Bad input must end in a vantage::Error (a clear message, a documented exit code);
// any other exception escapes the target, and libFuzzer reports it as a crash, like a sanitizer
// report or a signal.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "vantage/PluginHost.h"

namespace vantage::fuzz {

/// The project's plugins, found next to the fuzzer as for `vantage`.
inline PluginHost& host() {
  static PluginHost h;
  static const bool discovered = (h.discover(), true);
  (void)discovered;
  return h;
}

/// A private folder for the files a target must write (loaders and configs read files).
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("vantage-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void writeBytes(const std::filesystem::path& file, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", file.c_str());
    std::abort();
  }
}

/// An invariant of a successful parse failed: a bug, reported as a crash.
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "fuzz: invariant broken: %s\n", what);
  std::abort();
}

}  // namespace vantage::fuzz

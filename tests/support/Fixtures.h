#pragma once
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "vantage/Accessibility.h"
#include "vantage/Cone.h"
#include "vantage/MeshLoader.h"
#include "vantage/PluginHost.h"

namespace vantage::test {

inline std::filesystem::path dataDir() { return VANTAGE_TEST_DATA_DIR; }
inline std::filesystem::path sourceDir() { return VANTAGE_SOURCE_DIR; }

/// True in the sanitizer build (VANTAGE_SANITIZE), where code runs 20-40x slower. Tests keep
/// running every backend on the same inputs there (that is what the sanitizers check) but the
/// brute-force references in the tests check fewer pixels or cases, chosen at random.
#ifndef VANTAGE_TEST_SANITIZED
#define VANTAGE_TEST_SANITIZED 0  // programs outside tests/ (the benchmarks) that share the fixtures
#endif
inline constexpr bool kSanitized = VANTAGE_TEST_SANITIZED;

/// The host with the project's plugins (found next to the test binary, as for `vantage`).
inline PluginHost& host() {
  static PluginHost h;
  static const bool discovered = (h.discover(), true);
  (void)discovered;
  return h;
}

inline ParamValues params(const std::string& kind, const std::string& name,
                          std::initializer_list<std::pair<const char*, ParamValue>> values = {}) {
  ParamValues p = ParamValues::defaults(host().factory(kind, name).parameters);
  for (const auto& [k, v] : values) p.set(k, v);
  return p;
}

/// What an accessibility backend declares (its default instance).
inline AccessibilityCapabilities accessibilityCapabilities(const std::string& name) {
  return host().create<AccessibilityBackend>("accessibility", name, params("accessibility", name))->capabilities();
}

/// Whether a backend declares the policy (by name) and the segment's kind.
inline bool supports(const std::string& name, const std::string& policy, const Segment& seg = {}) {
  const auto caps = accessibilityCapabilities(name);
  bool ok = false;
  for (auto p : caps.policies) ok = ok || policy == toString(p);
  if ((seg.near > 0 || !std::isinf(seg.far)) && !caps.truncated) ok = false;
  if (seg.radius > 0 && !caps.dilated) ok = false;
  return ok;
}

inline Body loadBody(const std::string& file, const std::string& name, BodyRole role = BodyRole::Workpiece) {
  auto loader = host().create<MeshLoader>("mesh", "mesh-assimp", params("mesh", "mesh-assimp"));
  auto loaded = loader->load(dataDir() / file);
  Body b;
  b.name = name;
  b.role = role;
  b.mesh = std::move(loaded.mesh);
  b.diagnostics = std::move(loaded.diagnostics);
  b.source = file;
  return b;
}

inline Scene loadScene(const std::string& file) {
  Scene s;
  s.bodies.push_back(loadBody(file, "part"));
  return s;
}

}  // namespace vantage::test

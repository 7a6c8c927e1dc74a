#pragma once
// vantage-conformance, the conformance kit (docs/plugins.md, "Conformance"): the suites that every
// plugin of a kind must pass, run on one plugin file. The suites are parametrized by the plugin
// names the file provides (subjects()), filled by main() before GoogleTest registers them. Their
// references are written here, independently of the framework's algorithms: slab tests and
// sampled distances against solid boxes, brute-force set covers.
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vantage/Accessibility.h"
#include "vantage/PluginHost.h"
#include "vantage/Primitives.h"
#include "vantage/Scene.h"

namespace vantage::kit {

/// The host: the plugin file under test, then the installed plugins (the references some suites
/// use, such as the raster backend that the probe suite analyses probes with).
PluginHost& host();

/// The plugins of `kind` the file under test provides.
const std::vector<std::string>& subjects(const std::string& kind);
void addSubject(const std::string& kind, const std::string& name);

/// A plugin of the host with its default parameters.
template <class Interface>
std::shared_ptr<Interface> make(const std::string& kind, const std::string& name) {
  return host().create<Interface>(kind, name, ParamValues::defaults(host().factory(kind, name).parameters));
}

/// Whether the host has a plugin (a reference a suite needs).
bool has(const std::string& kind, const std::string& name);

/// GoogleTest's names for parameters: the plugin's name with '-' as '_'.
std::string testName(const ::testing::TestParamInfo<std::string>& info);

/// The cell the accessibility and probe suites use (solid boxes, as boxBody() makes them): a
/// plate, a wall standing on it and a bridge over it; `withObstacles` false: the plate alone.
Scene cell(bool withObstacles = true);

/// Whether every direction within `angle` of d (d, and five rings of twelve around it) gives the
/// same answer of `blocked`; that answer, or none when they differ (d is near an edge).
std::optional<bool> clearly(const std::function<bool(const Vec3&)>& blocked, const Vec3& d, double angle);

/// Directions spread over the sphere (a Fibonacci lattice, turned off the coordinate planes), for
/// checks that sample directions.
std::vector<Vec3> sphereDirections(std::size_t count);

/// A rotation taking +z to d (any one: the suites' probes are checked about their axis too).
Mat3 frameAlong(const Vec3& d);

}  // namespace vantage::kit

#pragma once
// What a plugin library exports and what every plugin object derives from.
//
// A plugin library (a MODULE named vantage_plugin_<name>.so) exports two C symbols:
//   int vantage_plugin_abi;                                   must equal kAbiVersion
//   const vantage::PluginManifest* vantage_plugin_manifest(); its factories
// The host reads the ABI integer before it touches any C++ type of the library, so a library
// built against another interface version is refused with a message instead of crashing.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vantage/Parameters.h"

namespace vantage {

/// Bumped whenever any interface header changes incompatibly.
inline constexpr int kAbiVersion = 1;

/// Base of everything a plugin creates. Holds the library it came from, so the object's code
/// cannot be unmapped while the object lives.
class Object {
 public:
  Object() = default;
  Object(const Object&) = default;
  Object& operator=(const Object&) = default;
  virtual ~Object();

 protected:
  /// Wraps a freshly allocated object of this plugin into a shared_ptr that keeps the library
  /// loaded. The control block and deleter are created in the host library, not in the plugin.
  template <class T>
  std::shared_ptr<T> own(T* object) const {
    return std::static_pointer_cast<T>(adoptObject(object, library_));
  }

 private:
  friend class PluginHost;
  friend std::shared_ptr<Object> adoptObject(Object* object, std::shared_ptr<const void> library);
  std::shared_ptr<const void> library_;
};

std::shared_ptr<Object> adoptObject(Object* object, std::shared_ptr<const void> library);

/// Common base of plugin instances (backends, solvers, ...).
class Plugin : public Object {
 public:
  ~Plugin() override;
  const std::string& pluginName() const noexcept { return name_; }
  const std::string& pluginVersion() const noexcept { return version_; }
  const ParamValues& parameters() const noexcept { return params_; }

 private:
  friend class PluginHost;
  friend void adoptIdentity(Plugin& to, const Plugin& from);
  std::string name_;
  std::string version_;
  ParamValues params_;
};

/// Gives `to` the name, version and parameters of `from` (a wrapper standing for a plugin).
void adoptIdentity(Plugin& to, const Plugin& from);

/// One factory of a plugin library.
struct PluginFactory {
  std::string kind;         ///< "mesh", "cone", "accessibility", "probe", "visibility", "set-cover", "approach"
  std::string name;         ///< what a config names, e.g. "discrete-gl"
  std::string interfaceId;  ///< the interface's kInterfaceId it was built against
  std::string version;      ///< the plugin's own version
  std::string description;
  std::vector<ParamSpec> parameters;
  std::function<Plugin*(const ParamValues&)> create;
};

struct PluginManifest {
  std::string library;  ///< human name of the library
  std::vector<PluginFactory> factories;
};

}  // namespace vantage

/// Defines the two exported symbols of a plugin library. Use once per library:
///   VANTAGE_PLUGIN_LIBRARY(manifestFunction)
/// where manifestFunction is `const vantage::PluginManifest& f()`.
#define VANTAGE_PLUGIN_LIBRARY(manifestFunction)                                          \
  extern "C" __attribute__((visibility("default"))) const int vantage_plugin_abi =       \
      vantage::kAbiVersion;                                                               \
  extern "C" __attribute__((visibility("default"))) const vantage::PluginManifest*        \
  vantage_plugin_manifest() {                                                             \
    return &manifestFunction();                                                           \
  }

#pragma once
// What every plugin object derives from, and a plugin library's manifest. What a library
// exports, and the build record the host checks first: vantage/PluginLibrary.h.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vantage/Parameters.h"

namespace vantage {

/// Bumped whenever a vocabulary type that crosses the boundary changes its layout (tests/test_abi.cpp
/// fails until it is, and until tests/abi/layout.txt records the new layout) or any interface
/// header changes incompatibly. 2: Body gained faces and solid, the build record.
inline constexpr int kAbiVersion = 2;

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

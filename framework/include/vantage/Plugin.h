#pragma once
// What every plugin object derives from, and a plugin library's manifest. What a library
// exports, and the build record the host checks first: vantage/PluginLibrary.h.
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "vantage/Parameters.h"

namespace vantage {

/// Bumped whenever a vocabulary type that crosses the boundary changes its layout (tests/test_abi.cpp
/// fails until it is, and until tests/abi/layout.txt records the new layout) or any interface
/// header changes incompatibly. 2: Body gained faces and solid, the build record. 3: set-cover side
/// constraints (SideConstraint, SetCoverProblem::constraints, SetCoverCapabilities::constrained),
/// the floor observation space (ObservationSpace::Kind::Floor and its fields). 4: accessibility
/// capabilities' resolution. 5: ApproachRequest::start (transits).
inline constexpr int kAbiVersion = 5;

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

/// A factory of `Interface` plugins (ConeRepresentation, ProbeModel, ...): the kind and the
/// interface id are the interface's own (`kKind`, `kInterfaceId`), and `create` must return an
/// object of that interface, so a factory cannot name one kind and build another.
///   factoryOf<ConeRepresentation>("cubemap", "1.0.0", "Direction cones as ...",
///                                 {ParamSpec::integer("resolution", 32, 1, 1024, "...")},
///                                 [](const ParamValues& p) { return new CubeMapRepresentation(p); });
template <class Interface, class Create>
PluginFactory factoryOf(std::string name, std::string version, std::string description, std::vector<ParamSpec> parameters,
                        Create create) {
  using Made = std::invoke_result_t<Create&, const ParamValues&>;
  static_assert(std::is_pointer_v<Made> && std::is_base_of_v<Interface, std::remove_pointer_t<Made>>,
                "factoryOf<Interface>: create(params) must return a new object of a class derived from Interface");
  return PluginFactory{Interface::kKind,
                       std::move(name),
                       Interface::kInterfaceId,
                       std::move(version),
                       std::move(description),
                       std::move(parameters),
                       [create = std::move(create)](const ParamValues& p) -> Plugin* {
                         return static_cast<Interface*>(create(p));
                       }};
}

struct PluginManifest {
  std::string library;  ///< human name of the library
  std::vector<PluginFactory> factories;
};

}  // namespace vantage

// Factories that go wrong in the ways a host must survive: another interface version, a
// create function that throws, a duplicate name, an unknown kind, a library built with other
// flags. Selected by VARIANT.
#include <stdexcept>

#include "vantage/Cone.h"
#include "vantage/PluginLibrary.h"

namespace {
const vantage::PluginManifest& manifest() {
#if VARIANT == 1
  static const vantage::PluginManifest m{"interface-mismatch",
      {vantage::PluginFactory{"cone", "old-cone", "vantage.ConeRepresentation/0", "0.1", "built against an old interface", {},
                              [](const vantage::ParamValues&) -> vantage::Plugin* { return nullptr; }}}};
#elif VARIANT == 2
  static const vantage::PluginManifest m{"throwing",
      {vantage::PluginFactory{"cone", "throwing-cone", vantage::ConeRepresentation::kInterfaceId, "0.1", "throws in create", {},
                              [](const vantage::ParamValues&) -> vantage::Plugin* { throw std::runtime_error("no licence found"); }}}};
#elif VARIANT == 3
  static const vantage::PluginManifest m{"duplicate",
      {vantage::PluginFactory{"cone", "cubemap", vantage::ConeRepresentation::kInterfaceId, "9.9", "a second cubemap", {},
                              [](const vantage::ParamValues&) -> vantage::Plugin* { return nullptr; }}}};
#elif VARIANT == 4
  static const vantage::PluginManifest m{"unknown-kind",
      {vantage::PluginFactory{"teleporter", "beam", "vantage.Teleporter/1", "0.1", "not a kind the host knows", {},
                              [](const vantage::ParamValues&) -> vantage::Plugin* { return nullptr; }}}};
#elif VARIANT == 6
  // A valid manifest in a library built with other flags (see CMakeLists.txt): the host refuses
  // it by its build record and never calls this.
  static const vantage::PluginManifest m{"misbuilt",
      {vantage::PluginFactory{"cone", "misbuilt-cone", vantage::ConeRepresentation::kInterfaceId, "0.1", "built with other flags", {},
                              [](const vantage::ParamValues&) -> vantage::Plugin* { return nullptr; }}}};
#elif VARIANT == 5
  static const vantage::PluginManifest m = []() -> vantage::PluginManifest { throw std::runtime_error("manifest exploded"); }();
#endif
  return m;
}
}  // namespace
VANTAGE_PLUGIN_LIBRARY(manifest)

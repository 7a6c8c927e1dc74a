// Exports the ABI integer and a manifest by hand, without the build record that
// VANTAGE_PLUGIN_LIBRARY (vantage/PluginLibrary.h) adds: the host refuses it before the manifest.
#include "vantage/Plugin.h"

extern "C" __attribute__((visibility("default"))) const int vantage_plugin_abi = vantage::kAbiVersion;
extern "C" __attribute__((visibility("default"))) const vantage::PluginManifest* vantage_plugin_manifest() {
  __builtin_trap();  // never called: the build record is checked first
}
